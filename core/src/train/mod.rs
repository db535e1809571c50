//! Training: the trainer is a value you step, not a loop you call.
//! `Trainer::new(config, data)?`, then `step()` until `done()`; each step
//! returns a [`StepReport`]. It never logs, sleeps or spawns: the CLI and the
//! app call `step` and show the reports.

pub mod adam;
pub mod augment;
pub mod checkpoint;
pub mod config;
pub mod data;
pub mod epoch_support;
pub mod error;
pub mod init;
pub mod model;
pub mod objective;
mod phases;
mod prefetch;
mod prepared;
pub mod protocol;
pub mod run_state;
pub mod trainer;

pub use checkpoint::find_checkpoint;
pub use config::{Objective, TrainConfig};
pub use data::{SceneData, TrainData};
pub use error::TrainError;
pub use model::{FORMAT_VERSION, Model, ModelFiles, ModelInfo, Segmenter};
pub use protocol::Protocol;
pub use trainer::{StepReport, Trainer};
