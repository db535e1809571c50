//! What can stop a training run.

use crate::io::IoError;

/// The error type of training: the user's data or configuration, the run
/// itself, files, or (a defect, never the user's input) a tensor operation.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The data cannot train (no query or no support scenes, ...).
    #[error("{0}")]
    Data(String),
    /// The configuration cannot train, with what to change.
    #[error(transparent)]
    Config(#[from] crate::train::config::InvalidConfig),
    /// `step` after the last epoch.
    #[error("training is done: {epochs} epochs")]
    Done { epochs: usize },
    /// The loss stopped being a number.
    #[error(
        "the loss became {value} at step {step} (epoch {epoch}): stopped, the last good checkpoint is kept"
    )]
    Diverged {
        value: f64,
        step: usize,
        epoch: usize,
    },
    #[error(transparent)]
    Io(#[from] IoError),
    #[error("tensor operation failed: {0}")]
    Tensor(#[from] candle_core::Error),
}
