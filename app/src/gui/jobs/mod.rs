//! Work off the UI thread, one way for all of it: a [`Job`] is spawned on
//! the platform, reports events and progress, and can be paused and
//! cancelled; the frame polls it.

mod job;
pub mod predict;
pub mod train_job;
pub mod train_run;

pub use job::{Control, Job, Reporter};
