//! Runs a trained model on an open scene, off the UI thread.

use std::path::PathBuf;

use eframe::egui;

use travlab_core::infer::{Prediction, Watch, predict_with};
use travlab_core::scene::Scene;
use travlab_core::train::Model;

use crate::bank::BankView;
use crate::gui::jobs::{Job, Reporter};

/// A prediction and its seconds; `None` when cancelled.
#[derive(Debug)]
pub struct Predicted {
    pub prediction: Prediction,
    pub secs: f64,
    /// The proxy bank of the model that predicted (none for `supervised`).
    pub bank: Option<BankView>,
}

/// What a run of the model gives: `None` when it was cancelled.
pub type Outcome = anyhow::Result<Option<Predicted>>;

/// A prediction and the scene it is for.
pub struct Finished {
    pub source: PathBuf,
    pub outcome: Outcome,
}

/// A prediction in flight and the scene it is for.
struct InFlight {
    source: PathBuf,
    job: Job<Outcome>,
}

/// The model folder and the one prediction in flight.
#[derive(Default)]
pub struct ModelRunner {
    /// The model folder; `sample_scenes/model` when it is there and none was chosen.
    pub dir: Option<PathBuf>,
    job: Option<InFlight>,
    /// The proxy bank of the model that made the last prediction.
    pub bank: Option<BankView>,
}

const BUNDLED: &str = "sample_scenes/model";

impl ModelRunner {
    pub fn model_dir(&self) -> Option<PathBuf> {
        self.dir.clone().or_else(|| {
            let bundled = PathBuf::from(BUNDLED);
            bundled.join("model.json").is_file().then_some(bundled)
        })
    }

    pub fn dir_text(&self) -> String {
        match self.model_dir() {
            Some(d) => format!("model: {}", d.display()),
            None => "no model chosen".to_string(),
        }
    }

    pub fn running(&self) -> bool {
        self.job.is_some()
    }

    /// Patches done and in all (0 of 0 while the model loads).
    pub fn progress(&self) -> Option<(u32, u32)> {
        Some(self.job.as_ref()?.job.progress())
    }

    /// Asks the prediction in flight to stop after its current patches.
    pub fn cancel(&self) {
        if let Some(f) = &self.job {
            f.job.cancel();
        }
    }

    /// Predicts `scene` (opened from `source`) in a background thread.
    pub fn start(
        &mut self,
        source: PathBuf,
        scene: Scene,
        ctx: &egui::Context,
    ) -> anyhow::Result<()> {
        anyhow::ensure!(!self.running(), "the model is already running");
        let dir = self.model_dir().ok_or_else(|| {
            anyhow::anyhow!(
                "no model: choose a model folder (Model…) or train one with `travlab train`"
            )
        })?;
        let job = Job::spawn(ctx, move |r: Reporter<Outcome>| {
            let start = std::time::Instant::now();
            let control = r.control();
            let mut report = |done: usize, total: usize| {
                control.set_progress(done, total);
                !control.is_cancelled()
            };
            let outcome = Model::load(&dir)
                .map_err(anyhow::Error::from)
                .and_then(|model| {
                    // Embeddings too: the grow brush compares them.
                    let watch = Watch {
                        embeddings: true,
                        progress: &mut report,
                    };
                    let positions = &scene.positions_m;
                    let Some(p) =
                        predict_with(&model, positions, scene.intensity.as_deref(), watch)?
                    else {
                        return Ok(None);
                    };
                    Ok(Some(Predicted {
                        prediction: p,
                        secs: start.elapsed().as_secs_f64(),
                        bank: BankView::of(&model)?,
                    }))
                });
            r.send(outcome);
        });
        self.job = Some(InFlight { source, job });
        Ok(())
    }

    /// The finished prediction, once, with the scene it is for; its bank
    /// becomes the bank the inspector shows.
    pub fn poll(&mut self) -> Option<Finished> {
        let f = self.job.as_mut()?;
        let outcome = match f.job.poll().pop() {
            Some(o) => o,
            None if f.job.is_finished() => Err(anyhow::anyhow!("the model thread stopped")),
            None => return None,
        };
        let source = self.job.take()?.source;
        if let Ok(Some(p)) = &outcome {
            self.bank = p.bank.clone();
        }
        Some(Finished { source, outcome })
    }
}
