//! A background job: its events, progress, pause and cancel.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};

use eframe::egui;

use crate::gui::platform;

/// What the UI asks of a job and what the job says of its progress.
#[derive(Default)]
pub struct Control {
    paused: AtomicBool,
    cancelled: AtomicBool,
    /// Done (high 32 bits) of total (low 32).
    progress: AtomicU64,
}

impl Control {
    pub fn is_paused(&self) -> bool {
        self.paused.load(Ordering::Relaxed)
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    pub fn set_progress(&self, done: usize, total: usize) {
        let clamp = |v: usize| u32::try_from(v).unwrap_or(u32::MAX) as u64;
        self.progress
            .store((clamp(done) << 32) | clamp(total), Ordering::Relaxed);
    }

    fn progress(&self) -> (u32, u32) {
        let p = self.progress.load(Ordering::Relaxed);
        ((p >> 32) as u32, p as u32)
    }
}

/// The job's side: send events (each wakes the UI) and read the control.
pub struct Reporter<E> {
    tx: Sender<E>,
    wake: egui::Context,
    control: Arc<Control>,
}

impl<E> Reporter<E> {
    pub fn send(&self, event: E) {
        let _ = self.tx.send(event);
        self.wake.request_repaint();
    }

    pub fn control(&self) -> &Control {
        &self.control
    }
}

/// The UI's side of a job in flight.
pub struct Job<E> {
    rx: Receiver<E>,
    control: Arc<Control>,
    finished: bool,
}

impl<E: Send + 'static> Job<E> {
    /// Runs `work` on the platform's background thread; `wake` repaints at
    /// each event.
    pub fn spawn(wake: &egui::Context, work: impl FnOnce(Reporter<E>) + Send + 'static) -> Job<E> {
        let (tx, rx) = channel();
        let control = Arc::new(Control::default());
        let reporter = Reporter {
            tx,
            wake: wake.clone(),
            control: control.clone(),
        };
        platform::spawn(move || work(reporter));
        Job {
            rx,
            control,
            finished: false,
        }
    }
}

impl<E> Job<E> {
    /// The events since the last poll; after the job's end, nothing.
    pub fn poll(&mut self) -> Vec<E> {
        let mut events = Vec::new();
        loop {
            match self.rx.try_recv() {
                Ok(e) => events.push(e),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    self.finished = true;
                    break;
                }
            }
        }
        events
    }

    /// Whether the job has ended and every event was polled.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// Done and total, as the job last said.
    pub fn progress(&self) -> (u32, u32) {
        self.control.progress()
    }

    pub fn set_paused(&self, paused: bool) {
        self.control.paused.store(paused, Ordering::Relaxed);
    }

    pub fn cancel(&self) {
        self.control.cancelled.store(true, Ordering::Relaxed);
    }
}

/// A job nobody will poll stops at its next check.
impl<E> Drop for Job<E> {
    fn drop(&mut self) {
        self.cancel();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_progress_and_the_end_reach_the_ui() {
        let ctx = egui::Context::default();
        let (go, wait) = channel::<()>();
        let mut job = Job::spawn(&ctx, move |r: Reporter<u32>| {
            r.send(1);
            r.control().set_progress(3, 7);
            let _ = wait.recv();
            if r.control().is_cancelled() {
                r.send(2);
            }
        });
        let mut seen = Vec::new();
        while seen.is_empty() {
            seen.extend(job.poll());
        }
        assert_eq!(seen, [1]);
        job.cancel();
        go.send(()).unwrap();
        while !job.is_finished() {
            seen.extend(job.poll());
        }
        assert_eq!(seen, [1, 2]);
        assert_eq!(job.progress(), (3, 7));
        assert!(job.poll().is_empty());
    }
}
