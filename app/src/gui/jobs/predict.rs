//! Runs a trained model on an open scene, in a worker.

use std::path::{Path, PathBuf};

use eframe::egui;
use serde::{Deserialize, Serialize};

use travlab_core::infer::{Prediction, Watch, predict_with};
use travlab_core::train::{Model, ModelFiles};

use crate::bank::BankView;
use crate::gui::jobs::work::{Step, Stepper, Work};
use crate::gui::jobs::{Job, Reporter};
use crate::gui::platform;

/// A prediction and its seconds; `None` when cancelled.
#[derive(Debug, Serialize, Deserialize)]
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

/// Where a model comes from: a folder, or its two files' bytes (what a
/// browser fetched, opened or trained).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum ModelSource {
    Dir(PathBuf),
    Files { name: String, files: ModelFiles },
}

impl ModelSource {
    pub fn load(&self) -> anyhow::Result<Model> {
        Ok(match self {
            ModelSource::Dir(dir) => Model::load(dir)?,
            ModelSource::Files { name, files } => Model::from_bytes(files, Path::new(name))?,
        })
    }

    /// The configuration in its `model.json`, read without building the
    /// network.
    pub fn config(&self) -> anyhow::Result<travlab_core::train::TrainConfig> {
        let json = match self {
            ModelSource::Dir(dir) => std::fs::read(dir.join("model.json"))?,
            ModelSource::Files { files, .. } => files.json.clone(),
        };
        Ok(serde_json::from_slice::<travlab_core::train::ModelInfo>(&json)?.config)
    }

    pub fn name(&self) -> String {
        match self {
            ModelSource::Dir(dir) => dir.display().to_string(),
            ModelSource::Files { name, .. } => name.clone(),
        }
    }
}

/// A model run on one scene's points, as the worker gets it.
#[derive(Serialize, Deserialize)]
pub struct PredictWork {
    pub model: ModelSource,
    pub positions: Vec<[f32; 3]>,
    pub intensity: Option<Vec<f32>>,
}

/// What the worker says: the outcome, or why there is none.
pub type PredictEvent = Result<Option<Predicted>, String>;

impl Work for PredictWork {
    type Event = PredictEvent;
    const KIND: &'static str = "predict";

    fn begin(self, _: &Reporter<PredictEvent>) -> Stepper<PredictEvent> {
        let mut work = Some(self);
        Box::new(move |r| {
            if let Some(w) = work.take() {
                r.send(w.run(r).map_err(|e| format!("{e:#}")));
            }
            Step::Done
        })
    }
}

impl PredictWork {
    fn run(self, r: &Reporter<PredictEvent>) -> anyhow::Result<Option<Predicted>> {
        let start = platform::now_ms();
        let model = self.model.load()?;
        let mut report = |done: usize, total: usize| {
            r.set_progress(done, total);
            !r.control().is_cancelled()
        };
        // Embeddings too: the grow brush compares them.
        let watch = Watch {
            embeddings: true,
            progress: &mut report,
        };
        let Some(p) = predict_with(&model, &self.positions, self.intensity.as_deref(), watch)?
        else {
            return Ok(None);
        };
        Ok(Some(Predicted {
            prediction: p,
            secs: (platform::now_ms() - start) / 1000.0,
            bank: BankView::of(&model)?,
        }))
    }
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
