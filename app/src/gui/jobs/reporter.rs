//! A job's side of itself: it sends events, says how far it is, and reads
//! whether it should pause or stop.

use std::sync::Arc;

use crate::gui::platform::Control;

/// The job's side: send events (each wakes the UI), say how far it is,
/// read the control.
pub struct Reporter<E> {
    sink: Box<dyn Fn(E) + Send + Sync>,
    progress: Box<dyn Fn(usize, usize) + Send + Sync>,
    control: Arc<Control>,
}

impl<E> Reporter<E> {
    pub fn new(
        sink: Box<dyn Fn(E) + Send + Sync>,
        progress: Box<dyn Fn(usize, usize) + Send + Sync>,
        control: Arc<Control>,
    ) -> Reporter<E> {
        Reporter {
            sink,
            progress,
            control,
        }
    }

    pub fn send(&self, event: E) {
        (self.sink)(event);
    }

    pub fn set_progress(&self, done: usize, total: usize) {
        (self.progress)(done, total);
    }

    pub fn control(&self) -> &Control {
        &self.control
    }
}
