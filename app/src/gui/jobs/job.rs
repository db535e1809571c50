//! A background job: its events, progress, pause and cancel.

use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::sync::{Arc, Mutex};

use eframe::egui;
use serde::de::DeserializeOwned;

use super::reporter::Reporter;
use super::serve::serve;
use super::work::Work;
use crate::gui::platform::{self, Control, FromWorker};

/// The UI's side of a job in flight.
pub struct Job<E> {
    rx: Receiver<E>,
    control: Arc<Control>,
    /// The worker it runs in, for a job started with [`Job::start`].
    worker: Option<platform::Worker>,
    finished: bool,
    /// What the job panicked with, where its worker said.
    panicked: Arc<Mutex<Option<String>>>,
}

impl<E: Send + 'static> Job<E> {
    /// Runs `work` on the platform's background thread (inline in a
    /// browser); `wake` repaints at each event.
    pub fn spawn(wake: &egui::Context, work: impl FnOnce(Reporter<E>) + Send + 'static) -> Job<E> {
        let (tx, rx) = channel();
        let control = Arc::new(Control::default());
        let wake = wake.clone();
        let tx = Mutex::new(tx);
        let progress_control = control.clone();
        let reporter = Reporter::new(
            Box::new(move |e| {
                if let Ok(tx) = tx.lock() {
                    let _ = tx.send(e);
                }
                wake.request_repaint();
            }),
            Box::new(move |d, t| progress_control.set_progress(d, t)),
            control.clone(),
        );
        platform::spawn(move || work(reporter));
        Job {
            rx,
            control,
            worker: None,
            finished: false,
            panicked: Arc::default(),
        }
    }
}

impl<E: DeserializeOwned + Send + 'static> Job<E> {
    /// Runs `work` in a worker: a thread on the desktop, a web worker in a
    /// browser (so the page never waits on it). The request and the events
    /// cross as bytes on both, so the desktop runs what the browser does.
    pub fn start<W: Work<Event = E>>(wake: &egui::Context, work: &W) -> Job<E> {
        let (tx, rx) = channel::<E>();
        let control = Arc::new(Control::default());
        let tx: Mutex<Option<Sender<E>>> = Mutex::new(Some(tx));
        let wake = wake.clone();
        let shown = control.clone();
        let panicked: Arc<Mutex<Option<String>>> = Arc::default();
        let said = panicked.clone();
        let on = move |m: FromWorker| {
            match m {
                FromWorker::Event(bytes) => {
                    if let (Some(e), Ok(tx)) = (platform::decode::<E>(&bytes), tx.lock())
                        && let Some(tx) = tx.as_ref()
                    {
                        let _ = tx.send(e);
                    }
                }
                FromWorker::Progress(d, t) => shown.set_progress(d as usize, t as usize),
                // The platform's (a browser's worker says it; the status bar shows it).
                FromWorker::Threads(_) => {}
                FromWorker::Panicked(why) => {
                    if let Ok(mut p) = said.lock() {
                        *p = Some(why);
                    }
                }
                // Dropping the sender tells `poll` the job has ended.
                FromWorker::End => {
                    if let Ok(mut tx) = tx.lock() {
                        tx.take();
                    }
                }
            }
            wake.request_repaint();
        };
        let request = platform::encode(work);
        let worker = platform::Worker::start(W::KIND, W::THREADED, request, Arc::new(on), serve);
        Job {
            rx,
            control,
            worker: Some(worker),
            finished: false,
            panicked,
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

    /// What the job panicked with, if its worker said so before it stopped.
    pub fn panicked(&self) -> Option<String> {
        self.panicked.lock().ok().and_then(|p| p.clone())
    }

    /// Done and total, as the job last said.
    pub fn progress(&self) -> (u32, u32) {
        self.control.progress()
    }

    pub fn set_paused(&self, paused: bool) {
        self.control.set_paused(paused);
        if let Some(w) = &self.worker {
            w.set_paused(paused);
        }
    }

    /// Whether the UI asked it to stop (a job that ends without its last
    /// word after this was cancelled, not lost).
    pub fn was_cancelled(&self) -> bool {
        self.control.is_cancelled()
    }

    pub fn cancel(&self) {
        self.control.cancel();
        if let Some(w) = &self.worker {
            w.cancel();
        }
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
            r.set_progress(3, 7);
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
