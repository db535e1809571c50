//! Runs a trained model on an open scene, off the UI thread.

use std::path::PathBuf;
use std::sync::mpsc::{Receiver, channel};

use travlab_core::infer::{Prediction, predict};
use travlab_core::scene::Scene;
use travlab_core::train::Model;

use crate::recording::BankView;

type Outcome = anyhow::Result<(Prediction, f64)>;
type Job = (Prediction, f64, Option<BankView>);

/// The model folder and the one prediction in flight.
#[derive(Default)]
pub struct ModelRunner {
    /// The model folder; `sample_scenes/model` when it is there and none was chosen.
    pub dir: Option<PathBuf>,
    job: Option<(PathBuf, Receiver<anyhow::Result<Job>>)>,
    /// The proxy bank of the model that made the last prediction.
    pub bank: Option<BankView>,
}

const BUNDLED: &str = "sample_scenes/model";

impl ModelRunner {
    fn model_dir(&self) -> Option<PathBuf> {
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

    /// Predicts `scene` (opened from `source`) in a background thread.
    pub fn start(&mut self, source: PathBuf, scene: Scene) -> anyhow::Result<()> {
        anyhow::ensure!(!self.running(), "the model is already running");
        let dir = self.model_dir().ok_or_else(|| {
            anyhow::anyhow!(
                "no model: choose a model folder (Model…) or train one with `travlab train`"
            )
        })?;
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let start = std::time::Instant::now();
            let outcome = Model::load(&dir)
                .map_err(anyhow::Error::from)
                .and_then(|model| {
                    let p = predict(&model, &scene.positions_m, scene.intensity.as_deref())?;
                    Ok((p, start.elapsed().as_secs_f64(), BankView::of(&model)?))
                });
            let _ = tx.send(outcome);
        });
        self.job = Some((source, rx));
        Ok(())
    }

    /// The finished prediction, once, with the scene it is for.
    pub fn poll(&mut self) -> Option<(PathBuf, Outcome)> {
        let (_, rx) = self.job.as_ref()?;
        let outcome = match rx.try_recv() {
            Ok(o) => o,
            Err(std::sync::mpsc::TryRecvError::Empty) => return None,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                Err(anyhow::anyhow!("the model thread stopped"))
            }
        };
        let (source, _) = self.job.take()?;
        Some((
            source,
            outcome.map(|(p, secs, bank)| {
                self.bank = bank;
                (p, secs)
            }),
        ))
    }
}
