//! Work off the UI thread, one way for all of it: a [`Job`] is started in
//! the platform's worker (a thread, or a browser's web worker) from a
//! request of plain data ([`work::Work`]), reports events and progress,
//! and can be paused and cancelled; the frame polls it.

pub mod decode_queue;
pub mod decode_work;
mod job;
pub mod label_counts;
pub mod predict_runner;
pub mod predict_work;
pub mod registry;
pub mod reporter;
pub mod serve;
pub mod train_run;
pub mod train_work;
mod wire_prediction;
pub mod wire_scene;
pub mod work;

pub use job::Job;
pub use reporter::Reporter;
