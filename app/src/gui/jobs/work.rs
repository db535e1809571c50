//! Jobs a worker runs from a request of plain data: running a model,
//! training. The page encodes the request, the worker (a thread on the
//! desktop, a web worker in a browser) begins it and steps it, and its
//! events come back encoded.

use std::sync::Arc;

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::reporter::Reporter;
use crate::gui::platform::{self, Control, FromWorker, Post};

/// Whether a job has more to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    More,
    Done,
}

/// One slice of a job at a time: between slices the worker hears pause
/// and cancel (a browser's worker only hears them then).
pub type Stepper<E> = Box<dyn FnMut(&Reporter<E>) -> Step>;

/// A job a worker can run (each is in [`serve`](super::serve::serve)'s table).
pub trait Work: Serialize + DeserializeOwned + 'static {
    type Event: Serialize + DeserializeOwned + Send + 'static;
    /// The job's name in the worker's table.
    const KIND: &'static str;
    /// Whether it computes on the worker's threads (a browser then starts
    /// a pool of them); a job that does not starts sooner.
    const THREADED: bool = true;
    /// Begins the job; the stepper does the rest.
    fn begin(self, r: &Reporter<Self::Event>) -> Stepper<Self::Event>;
}

/// Decodes a request for `W`, begins it and drives it to its end.
pub fn run<W: Work>(request: &[u8], post: Post, control: Arc<Control>) {
    let Some(work) = platform::decode::<W>(request) else {
        post(FromWorker::End);
        return;
    };
    let events = post.clone();
    let progress = post.clone();
    let reporter = Reporter::new(
        Box::new(move |e: W::Event| events(FromWorker::Event(platform::encode(&e)))),
        Box::new(move |d, t| {
            let clamp = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
            progress(FromWorker::Progress(clamp(d), clamp(t)))
        }),
        control.clone(),
    );
    let mut stepper = work.begin(&reporter);
    platform::drive(
        Box::new(move || stepper(&reporter) == Step::More),
        control,
        Box::new(move || post(FromWorker::End)),
    );
}
