//! A model run on a scene's points, as the worker gets and does it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use travlab_core::infer::{Prediction, Watch, predict_with};
use travlab_core::train::{Model, ModelFiles};

use super::reporter::Reporter;
use super::work::{Step, Stepper, Work};
use crate::bank::BankView;
use crate::gui::platform;

/// A prediction and its seconds; `None` when cancelled.
#[derive(Debug, Serialize, Deserialize)]
pub struct Predicted {
    #[serde(with = "super::wire_prediction")]
    pub prediction: Prediction,
    pub secs: f64,
    /// The proxy bank of the model that predicted (none for `supervised`).
    pub bank: Option<BankView>,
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
    #[serde(with = "super::wire_scene::positions")]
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
