//! A run's steps, for the command line and the app alike: each step's
//! report into the run folder (a checkpoint at each epoch's end), the model
//! saved at the end, and one message when a step fails.

use anyhow::{Context, Result, anyhow};
use travlab_core::train::{StepReport, Trainer};

use super::folder::RunFolder;

/// What the caller wants before the next step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    Go,
    Stop,
}

/// How the steps ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ended {
    /// Every epoch ran; the model is saved in the run folder.
    Done,
    /// `flow` said stop, in this epoch; the last epoch's checkpoint stays.
    Stopped { epoch: usize },
}

/// One step of `trainer`, its report into `folder` when there is one.
pub fn next_step(trainer: &mut Trainer, folder: Option<&mut RunFolder>) -> Result<StepReport> {
    let report = trainer.step().map_err(|e| match &folder {
        Some(f) => anyhow!(
            "training stopped: {e} (the last good checkpoint is in {})",
            f.out.join("checkpoint").display()
        ),
        None => anyhow!("training stopped: {e}"),
    })?;
    if let Some(f) = folder {
        f.step(&report, trainer)?;
    }
    Ok(report)
}

/// Steps `trainer` to its end, or until `flow` says stop; `each` sees every
/// report after the run folder has it.
pub fn run_steps(
    trainer: &mut Trainer,
    folder: &mut RunFolder,
    mut flow: impl FnMut() -> Flow,
    mut each: impl FnMut(&StepReport, &Trainer) -> Result<()>,
) -> Result<Ended> {
    while !trainer.done() {
        if flow() == Flow::Stop {
            return Ok(Ended::Stopped {
                epoch: trainer.epoch(),
            });
        }
        let report = next_step(trainer, Some(folder))?;
        each(&report, trainer)?;
    }
    trainer
        .model
        .save(&folder.out)
        .with_context(|| format!("{}: cannot save the model", folder.out.display()))?;
    Ok(Ended::Done)
}
