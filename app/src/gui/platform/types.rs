//! The platform's plain types, the same on every target.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// What this platform can do, for the parts of the app that need it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Caps {
    /// Work off the UI thread (running a model, training, counting labels).
    pub threads: bool,
    /// Files by path: scene sets, saving beside the scan, autosave.
    pub file_paths: bool,
    /// Streaming to a Rerun viewer.
    pub rerun: bool,
}

/// A file for the app to open: a path, or bytes the browser read.
pub enum Incoming {
    Path(PathBuf),
    Bytes {
        name: String,
        bytes: Result<Vec<u8>, String>,
    },
}

/// Files picked or dropped, handed to the next frame (the browser reads
/// them asynchronously).
#[derive(Clone, Default)]
pub struct Inbox(Arc<Mutex<Vec<Incoming>>>);

impl Inbox {
    pub fn push(&self, incoming: Incoming) {
        if let Ok(mut v) = self.0.lock() {
            v.push(incoming);
        }
    }

    pub fn take(&self) -> Vec<Incoming> {
        self.0
            .lock()
            .map(|mut v| v.drain(..).collect())
            .unwrap_or_default()
    }
}
