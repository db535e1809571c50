//! Runs a trained model on an open scene, in a worker.

use std::path::PathBuf;

use eframe::egui;
use travlab_core::train::ModelFiles;

use super::job::Job;
use super::predict_work::{ModelSource, PredictEvent, PredictWork, Predicted};
use crate::bank::BankView;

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
    job: Job<PredictEvent>,
}

/// The model and the one prediction in flight.
#[derive(Default)]
pub struct ModelRunner {
    /// The model folder; `sample_scenes/model` when it is there and none was chosen.
    pub dir: Option<PathBuf>,
    /// A model held as bytes, which wins over `dir` (a browser's models).
    pub files: Option<(String, ModelFiles)>,
    job: Option<InFlight>,
    /// The proxy bank of the model that made the last prediction.
    pub bank: Option<BankView>,
    /// Seconds the last run took in its worker, from loading the model to
    /// the prediction.
    pub last_run_s: Option<f64>,
}

const BUNDLED: &str = "sample_scenes/model";

impl ModelRunner {
    pub fn model_dir(&self) -> Option<PathBuf> {
        self.dir.clone().or_else(|| {
            let bundled = PathBuf::from(BUNDLED);
            bundled.join("model.json").is_file().then_some(bundled)
        })
    }

    /// The model the next prediction or fine-tune uses.
    pub fn source(&self) -> Option<ModelSource> {
        match &self.files {
            Some((name, files)) => Some(ModelSource::Files {
                name: name.clone(),
                files: files.clone(),
            }),
            None => self.model_dir().map(ModelSource::Dir),
        }
    }

    /// What names the model: its folder, or the name of the model in bytes.
    pub fn source_name(&self) -> Option<String> {
        match &self.files {
            Some((name, _)) => Some(name.clone()),
            None => self.model_dir().map(|d| d.display().to_string()),
        }
    }

    pub fn dir_text(&self) -> String {
        match self.source_name() {
            Some(d) => format!("model: {d}"),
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

    /// Predicts the points of the scene opened from `source` in a worker.
    pub fn start(
        &mut self,
        source: PathBuf,
        positions: Vec<[f32; 3]>,
        intensity: Option<Vec<f32>>,
        ctx: &egui::Context,
    ) -> anyhow::Result<()> {
        anyhow::ensure!(!self.running(), "the model is already running");
        let model = self.source().ok_or_else(|| {
            anyhow::anyhow!(
                "no model: choose a model folder (Model…) or train one with `travlab train`"
            )
        })?;
        let work = PredictWork {
            model,
            positions,
            intensity,
        };
        let job = Job::start(ctx, &work);
        self.job = Some(InFlight { source, job });
        Ok(())
    }

    /// The finished prediction, once, with the scene it is for; its bank
    /// becomes the bank the inspector shows.
    pub fn poll(&mut self) -> Option<Finished> {
        let f = self.job.as_mut()?;
        let outcome = match f.job.poll().pop() {
            Some(o) => o.map_err(anyhow::Error::msg),
            None if f.job.is_finished() && f.job.was_cancelled() => Ok(None),
            None if f.job.is_finished() => Err(anyhow::anyhow!("the model's worker stopped")),
            None => return None,
        };
        let source = self.job.take()?.source;
        if let Ok(Some(p)) = &outcome {
            self.bank = p.bank.clone();
        }
        Some(Finished { source, outcome })
    }
}
