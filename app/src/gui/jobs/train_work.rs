//! A training run of the app, in a worker: on the desktop it writes the
//! same model folder as `travlab train` (reports, a checkpoint each epoch,
//! the model) and evaluates the set's eval scenes before (a fine-tune) and
//! after; in a browser the model comes back as its two files. It can be
//! paused and cancelled between steps.

use std::path::PathBuf;

use anyhow::Result;
use serde::{Deserialize, Serialize};
use travlab_core::metrics::Metrics;
use travlab_core::train::{ModelFiles, StepReport, TrainConfig, TrainData, Trainer};
use travlab_core::{Scene, SceneSet};

use super::predict_work::ModelSource;
use super::reporter::Reporter;
use super::work::{Step, Stepper, Work};
use crate::gui::platform;
use crate::training::data::{data_from_scenes, load_data_with};
use crate::training::eval::evaluate;
use crate::training::folder::RunFolder;
use crate::training::start;
use crate::training::steps::next_step;

/// The scenes a run learns from.
#[derive(Serialize, Deserialize)]
pub enum TrainScenes {
    /// A scene set on disk, with its support scenes as the app holds them
    /// (labels not yet saved), by path.
    Set {
        path: PathBuf,
        on_screen: Vec<(PathBuf, Scene)>,
    },
    /// The scenes themselves, by name (a browser's, which has no paths).
    Given {
        query: Vec<(String, Scene)>,
        support: Vec<(String, Scene)>,
    },
}

/// What a run is asked to do.
#[derive(Serialize, Deserialize)]
pub struct TrainWork {
    /// A new run's whole configuration; a fine-tune takes its epochs and
    /// learning rate.
    pub config: TrainConfig,
    /// Fine-tune this model instead of training a new one.
    pub from: Option<ModelSource>,
    pub scenes: TrainScenes,
    /// The model folder; `None`: the model comes back as bytes.
    pub out: Option<PathBuf>,
}

/// What the run tells the app.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum TrainEvent {
    Status(String),
    Started {
        total_steps: usize,
        steps_per_epoch: usize,
    },
    Step {
        report: Box<StepReport>,
        /// The step's own time where it ran (the worker's, in a browser).
        seconds: f64,
    },
    /// The eval scenes' figures of the starting model (a fine-tune).
    Before(Metrics),
    After(Metrics),
    Finished {
        out: Option<PathBuf>,
        /// The model, where there is no folder.
        model: Option<ModelFiles>,
        secs: f64,
    },
    Cancelled {
        out: Option<PathBuf>,
        epoch: usize,
    },
    Failed(String),
}

impl Work for TrainWork {
    type Event = TrainEvent;
    const KIND: &'static str = "train";

    fn begin(self, r: &Reporter<TrainEvent>) -> Stepper<TrainEvent> {
        match Run::begin(self, r) {
            Ok(mut run) => Box::new(move |r| match run.step(r) {
                Ok(step) => step,
                Err(e) => {
                    r.send(TrainEvent::Failed(format!("{e:#}")));
                    Step::Done
                }
            }),
            Err(e) => {
                r.send(TrainEvent::Failed(format!("{e:#}")));
                Box::new(|_| Step::Done)
            }
        }
    }
}

/// Loads a run's scenes at a configuration's spacing.
type Load = dyn Fn(&mut TrainConfig) -> Result<(TrainData, usize)>;

/// A run under way.
struct Run {
    trainer: Trainer,
    folder: Option<RunFolder>,
    set: Option<SceneSet>,
    started_ms: f64,
}

impl Run {
    fn begin(work: TrainWork, r: &Reporter<TrainEvent>) -> Result<Run> {
        let started_ms = platform::now_ms();
        let TrainWork {
            config,
            from,
            scenes,
            out,
        } = work;
        r.send(TrainEvent::Status("loading the scenes…".into()));
        let (set, load): (Option<SceneSet>, Box<Load>) = match scenes {
            TrainScenes::Set { path, on_screen } => {
                let set = SceneSet::open(&path)?;
                let s = set.clone();
                let load = move |c: &mut TrainConfig| {
                    let on_screen = |p: &std::path::Path| {
                        on_screen
                            .iter()
                            .find(|(q, _)| q == p)
                            .map(|(_, s)| s.clone())
                    };
                    load_data_with(&s, c, &on_screen)
                };
                (Some(set), Box::new(load))
            }
            TrainScenes::Given { query, support } => (
                None,
                Box::new(move |c: &mut TrainConfig| {
                    data_from_scenes(query.clone(), support.clone(), c, "the page's scenes")
                }),
            ),
        };
        let with_eval = set.as_ref().filter(|s| !s.eval.is_empty());
        let trainer = match &from {
            Some(source) => {
                let model = source.load()?;
                if let Some(set) = with_eval {
                    r.send(TrainEvent::Status(
                        "evaluating the model before fine-tuning…".into(),
                    ));
                    r.send(TrainEvent::Before(evaluate(set, Some(&model))?));
                }
                start::fine_tune_from(model, config.epochs, config.learning_rate, &*load)?.0
            }
            None => start::fresh_from(config, &*load)?.0,
        };
        let folder = out.map(|o| RunFolder::open(&o, true)).transpose()?;
        r.send(TrainEvent::Started {
            total_steps: trainer.total_steps(),
            steps_per_epoch: trainer.steps_per_epoch(),
        });
        Ok(Run {
            trainer,
            folder,
            set,
            started_ms,
        })
    }

    fn step(&mut self, r: &Reporter<TrainEvent>) -> Result<Step> {
        let out = self.folder.as_ref().map(|f| f.out.clone());
        if r.control().is_cancelled() {
            r.send(TrainEvent::Cancelled {
                out,
                epoch: self.trainer.epoch(),
            });
            return Ok(Step::Done);
        }
        if !self.trainer.done() {
            let start_ms = platform::now_ms();
            let report = Box::new(next_step(&mut self.trainer, self.folder.as_mut())?);
            let seconds = (platform::now_ms() - start_ms) / 1000.0;
            r.send(TrainEvent::Step { report, seconds });
            return Ok(Step::More);
        }
        let model = match &out {
            Some(dir) => {
                self.trainer.model.save(dir).map_err(|e| {
                    anyhow::anyhow!("{}: cannot save the model: {e}", dir.display())
                })?;
                None
            }
            None => Some(self.trainer.model.to_bytes()?),
        };
        let secs = (platform::now_ms() - self.started_ms) / 1000.0;
        if let Some(set) = self.set.as_ref().filter(|s| !s.eval.is_empty()) {
            r.send(TrainEvent::Status("evaluating the trained model…".into()));
            r.send(TrainEvent::After(evaluate(set, Some(&self.trainer.model))?));
        }
        r.send(TrainEvent::Finished { out, model, secs });
        Ok(Step::Done)
    }
}
