//! Work off the UI thread, one way for all of it: a [`Job`] is spawned on
//! the platform, reports events and progress, and can be paused and
//! cancelled; the frame polls it.

mod job;
pub use job::{Control, Job, Reporter};
