//! A training run of the app, on its own thread: it writes the same model
//! folder as `travlab train` (reports, a checkpoint each epoch, the model),
//! evaluates the set's eval scenes before (a fine-tune) and after, and can
//! be paused and cancelled between steps.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Result;
use eframe::egui;
use travlab_core::metrics::Metrics;
use travlab_core::train::{Model, StepReport, TrainConfig, Trainer};
use travlab_core::{Scene, SceneSet};

use crate::gui::jobs::{Control, Job, Reporter};
use crate::training::eval::evaluate;
use crate::training::folder::RunFolder;
use crate::training::start;
use crate::training::steps::{Ended, Flow, run_steps};

/// What a run is asked to do.
pub struct TrainSpec {
    pub set: SceneSet,
    /// A new run's whole configuration; a fine-tune takes its epochs and
    /// learning rate.
    pub config: TrainConfig,
    /// Fine-tune the model in this folder instead of training a new one.
    pub from: Option<PathBuf>,
    pub out: PathBuf,
    /// Support scenes as the app holds them (labels not yet saved), by path.
    pub on_screen: Vec<(PathBuf, Scene)>,
}

/// What the run tells the app.
#[derive(Clone, Debug)]
pub enum TrainEvent {
    Status(String),
    Started {
        total_steps: usize,
        steps_per_epoch: usize,
    },
    Step(Box<StepReport>),
    /// The eval scenes' figures of the starting model (a fine-tune).
    Before(Metrics),
    After(Metrics),
    Finished {
        out: PathBuf,
        secs: f64,
    },
    Cancelled {
        out: PathBuf,
        epoch: usize,
    },
    Failed(String),
}

/// Starts `spec` in the background; `ctx` is repainted at each event.
pub fn start(spec: TrainSpec, ctx: &egui::Context) -> Job<TrainEvent> {
    Job::spawn(ctx, move |r: Reporter<TrainEvent>| {
        if let Err(e) = run(spec, r.control(), &|e| r.send(e)) {
            r.send(TrainEvent::Failed(format!("{e:#}")));
        }
    })
}

fn run(spec: TrainSpec, control: &Control, send: &dyn Fn(TrainEvent)) -> Result<()> {
    let started = Instant::now();
    let TrainSpec {
        set,
        config,
        from,
        out,
        on_screen,
    } = spec;
    let on_screen = |p: &Path| {
        on_screen
            .iter()
            .find(|(q, _)| q == p)
            .map(|(_, s)| s.clone())
    };
    send(TrainEvent::Status("loading the scenes…".into()));
    let mut trainer = match &from {
        Some(dir) => {
            let model = Model::load(dir)?;
            if !set.eval.is_empty() {
                send(TrainEvent::Status(
                    "evaluating the model before fine-tuning…".into(),
                ));
                send(TrainEvent::Before(evaluate(&set, Some(&model))?));
            }
            start::fine_tune(model, config.epochs, config.learning_rate, &set, &on_screen)?.0
        }
        None => start::fresh(config, &set, &on_screen)?.0,
    };
    let mut folder = RunFolder::open(&out, true)?;
    send(TrainEvent::Started {
        total_steps: trainer.total_steps(),
        steps_per_epoch: trainer.steps_per_epoch(),
    });
    // Paused, the run waits here between steps.
    let flow = || {
        while control.is_paused() && !control.is_cancelled() {
            std::thread::sleep(Duration::from_millis(50));
        }
        if control.is_cancelled() {
            Flow::Stop
        } else {
            Flow::Go
        }
    };
    let each = |report: &StepReport, _: &Trainer| {
        send(TrainEvent::Step(Box::new(report.clone())));
        Ok(())
    };
    if let Ended::Stopped { epoch } = run_steps(&mut trainer, &mut folder, flow, each)? {
        send(TrainEvent::Cancelled { out, epoch });
        return Ok(());
    }
    let secs = started.elapsed().as_secs_f64();
    if !set.eval.is_empty() {
        send(TrainEvent::Status("evaluating the trained model…".into()));
        send(TrainEvent::After(evaluate(&set, Some(&trainer.model))?));
    }
    send(TrainEvent::Finished { out, secs });
    Ok(())
}
