//! Runs a trained model on an open scene, off the UI thread.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, channel};

use travlab_core::infer::{Prediction, Watch, predict_with};
use travlab_core::scene::Scene;
use travlab_core::train::Model;

use crate::bank::BankView;

/// A prediction and its seconds; `None` when cancelled.
type Outcome = anyhow::Result<Option<(Prediction, f64)>>;
type Done = Option<(Prediction, f64, Option<BankView>)>;

/// A prediction in flight: the scene it is for, its result to come, how
/// far it is, and the flag that cancels it.
struct Job {
    source: PathBuf,
    rx: Receiver<anyhow::Result<Done>>,
    /// Patches done (high 32 bits) and in all (low 32).
    progress: Arc<AtomicU64>,
    cancel: Arc<AtomicBool>,
}

/// The model folder and the one prediction in flight.
#[derive(Default)]
pub struct ModelRunner {
    /// The model folder; `sample_scenes/model` when it is there and none was chosen.
    pub dir: Option<PathBuf>,
    job: Option<Job>,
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
        let p = self.job.as_ref()?.progress.load(Ordering::Relaxed);
        Some(((p >> 32) as u32, p as u32))
    }

    /// Asks the prediction in flight to stop after its current patches.
    pub fn cancel(&self) {
        if let Some(job) = &self.job {
            job.cancel.store(true, Ordering::Relaxed);
        }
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
        let progress = Arc::new(AtomicU64::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let (p, c) = (progress.clone(), cancel.clone());
        super::platform::spawn(move || {
            let start = std::time::Instant::now();
            let mut report = |done: usize, total: usize| {
                p.store(((done as u64) << 32) | total as u64, Ordering::Relaxed);
                !c.load(Ordering::Relaxed)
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
                    Ok(Some((
                        p,
                        start.elapsed().as_secs_f64(),
                        BankView::of(&model)?,
                    )))
                });
            let _ = tx.send(outcome);
        });
        self.job = Some(Job {
            source,
            rx,
            progress,
            cancel,
        });
        Ok(())
    }

    /// The finished prediction, once, with the scene it is for.
    pub fn poll(&mut self) -> Option<(PathBuf, Outcome)> {
        let outcome = match self.job.as_ref()?.rx.try_recv() {
            Ok(o) => o,
            Err(std::sync::mpsc::TryRecvError::Empty) => return None,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                Err(anyhow::anyhow!("the model thread stopped"))
            }
        };
        let source = self.job.take()?.source;
        Some((
            source,
            outcome.map(|done| {
                done.map(|(p, secs, bank)| {
                    self.bank = bank;
                    (p, secs)
                })
            }),
        ))
    }
}
