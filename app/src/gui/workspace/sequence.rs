//! A folder of scans walked in name order, and which scan is on screen.

use std::path::{Path, PathBuf};

#[derive(Clone, Debug)]
pub struct Sequence {
    pub dir: PathBuf,
    pub scans: Vec<PathBuf>,
    /// The scan on screen, an index into `scans`.
    pub at: usize,
}

impl Sequence {
    pub fn new(dir: PathBuf, scans: Vec<PathBuf>) -> Sequence {
        Sequence { dir, scans, at: 0 }
    }

    pub fn current(&self) -> &Path {
        &self.scans[self.at]
    }

    /// The scan one step on (or back), if there is one.
    pub fn step(&self, forward: bool) -> Option<usize> {
        match forward {
            true => (self.at + 1 < self.scans.len()).then_some(self.at + 1),
            false => self.at.checked_sub(1),
        }
    }

    /// "scan 3 of 120: 000002.bin"
    pub fn position_text(&self) -> String {
        let name = self
            .current()
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        format!("scan {} of {}: {name}", self.at + 1, self.scans.len())
    }
}
