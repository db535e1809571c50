//! Files waiting for a reader and being read: each in a worker of its own
//! ([`DecodeWork`]), a few at a time; a scene set's files queue behind.

use std::collections::VecDeque;
use std::path::PathBuf;

use eframe::egui;
use travlab_core::Scene;

use super::Job;
use super::decode_work::{DecodeEvent, DecodeWork};

/// Workers reading at once.
const AT_ONCE: usize = 2;

/// What a file's scene is for, once read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Then {
    /// Opened as a document (dropped or picked bytes).
    Open,
    /// A browser's folder's file, as the folder's reads say.
    Listed,
}

struct Reading {
    job: Job<DecodeEvent>,
    path: PathBuf,
    then: Then,
    answered: bool,
}

/// A file read: its path, what it is for, its scene or its one error line.
pub type Read = (PathBuf, Then, Result<Scene, String>);

#[derive(Default)]
pub struct Decoding {
    waiting: VecDeque<(DecodeWork, Then)>,
    reading: Vec<Reading>,
}

impl Decoding {
    /// Whether a file is still being read or waits to be.
    pub fn is_busy(&self) -> bool {
        !self.waiting.is_empty() || !self.reading.is_empty()
    }

    /// Reads `work`'s file in a worker, for `then`.
    pub fn push(&mut self, work: DecodeWork, then: Then, wake: &egui::Context) {
        self.waiting.push_back((work, then));
        self.start(wake);
    }

    fn start(&mut self, wake: &egui::Context) {
        while self.reading.len() < AT_ONCE
            && let Some((work, then)) = self.waiting.pop_front()
        {
            self.reading.push(Reading {
                job: Job::start(wake, &work),
                path: work.path,
                then,
                answered: false,
            });
        }
    }

    /// The files read since the last poll; a reader that stopped without a
    /// scene (a panic in a browser's worker) gives its file an error.
    pub fn poll(&mut self, wake: &egui::Context) -> Vec<Read> {
        let mut read = Vec::new();
        self.reading.retain_mut(|r| {
            for event in r.job.poll() {
                r.answered = true;
                read.push((r.path.clone(), r.then, event.and_then(Scene::try_from)));
            }
            if r.job.is_finished() && !r.answered {
                let why = r.job.panicked().map_or_else(
                    || "its reader stopped".to_string(),
                    |p| format!("its reader failed ({p})"),
                );
                read.push((r.path.clone(), r.then, Err(format!("not read: {why}"))));
            }
            !r.job.is_finished()
        });
        self.start(wake);
        read
    }
}
