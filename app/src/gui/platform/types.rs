//! The platform's plain types, the same on every target.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// What this platform can do, for the parts of the app that need it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Caps {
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
    /// A folder a browser was given (picked or dropped): its top, the path
    /// of every file in it (`top/...`), and the text of its top's `.toml`
    /// files (`scenes.toml`, `train.toml`). Its files are read when asked
    /// for ([`read_listed`](super::read_listed)).
    Folder {
        root: PathBuf,
        files: Vec<PathBuf>,
        texts: Vec<(PathBuf, String)>,
    },
    /// A file of such a folder, read; a SemanticKITTI scan comes with its
    /// `.label` when the folder has one.
    Listed {
        path: PathBuf,
        bytes: Result<Vec<u8>, String>,
        labels: Option<Vec<u8>>,
    },
    /// The bundled sample's query scenes and `train.toml`, which a
    /// browser trains on.
    SampleQuery {
        scenes: Vec<(String, Vec<u8>)>,
        train_toml: String,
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

    pub fn set_paused(&self, paused: bool) {
        self.paused.store(paused, Ordering::Relaxed);
    }

    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    pub fn set_progress(&self, done: usize, total: usize) {
        let clamp = |v: usize| u32::try_from(v).unwrap_or(u32::MAX) as u64;
        self.progress
            .store((clamp(done) << 32) | clamp(total), Ordering::Relaxed);
    }

    pub fn progress(&self) -> (u32, u32) {
        let p = self.progress.load(Ordering::Relaxed);
        ((p >> 32) as u32, p as u32)
    }
}

/// What the page tells a job's worker.
#[derive(Debug, Serialize, Deserialize)]
pub enum ToWorker {
    /// Run the job of this kind on this request.
    Start {
        kind: String,
        #[serde(with = "serde_bytes")]
        request: Vec<u8>,
    },
    Pause(bool),
    Cancel,
}

/// What a job's worker tells the page.
#[derive(Debug, Serialize, Deserialize)]
pub enum FromWorker {
    /// One of the job's events, encoded.
    Event(#[serde(with = "serde_bytes")] Vec<u8>),
    Progress(u32, u32),
    /// The threads the worker computes on, said as it starts a job.
    Threads(u32),
    /// The job panicked with this message (a browser's worker then stops:
    /// wasm32 cannot unwind).
    Panicked(String),
    /// The job has ended: no more events.
    End,
}

/// How a job's worker speaks to the page.
pub type Post = Arc<dyn Fn(FromWorker) + Send + Sync>;

/// Begins the job a worker was asked for and drives it (with
/// [`drive`](super::drive)) until it posts [`FromWorker::End`].
pub type Serve = fn(kind: &str, request: &[u8], post: Post, control: Arc<Control>);

/// A job's request or event as bytes: CBOR, which keeps serde's optional
/// fields (a step report's) as they are.
pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    let mut bytes = Vec::new();
    // Writing to a Vec fails only for values serde cannot write at all.
    let _ = ciborium::into_writer(value, &mut bytes);
    bytes
}

/// The value [`encode`] wrote, or `None` for bytes that are not one.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Option<T> {
    ciborium::from_reader(bytes).ok()
}
