//! A simulated run's record (one line a round) and its state after the
//! last round (the fine-tuned model, every scan's labels), kept so that a
//! run cut short goes on where it stopped. The state is written into a
//! fresh folder and swapped in whole: a crash leaves the last round's.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use travlab_core::Label;
use travlab_core::io::{FormatError, write_atomic};
use travlab_core::simulate::Brushed;
use travlab_core::train::Model;

/// One round of one run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Record {
    pub strategy: String,
    pub seed: u64,
    /// The scan at hand (a sequence); `None` when every scan is brushed together.
    pub scan: Option<usize>,
    /// 0: the model before any stroke (of this scan, in a sequence).
    pub round: usize,
    /// Strokes so far (in a sequence: on this scan).
    pub strokes: usize,
    /// Points labelled so far (in a sequence: on this scan), by strokes, grows and acceptance.
    pub labelled: usize,
    /// What this round added.
    pub brushed: Brushed,
    /// Labelled points whose label is not their ground truth.
    pub wrong: usize,
    /// The held-out halves' mIoU (in a sequence: this scan's).
    pub miou: f64,
    pub iou_positive: f64,
    pub iou_negative: f64,
    /// Held-out points with ground truth.
    pub points: u64,
    /// The round's seconds: strokes, fine-tune and predictions.
    pub seconds: f64,
}

/// Where a run stands after its last finished round.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Progress {
    /// The settings the run was made with, as text.
    pub settings: String,
    pub records: Vec<Record>,
    /// Strokes so far on each scan (random strokes take the classes in turn).
    pub strokes: Vec<usize>,
    /// Each scan's length, to split `labels.bin`.
    pub lengths: Vec<usize>,
    /// The scan at hand (a sequence).
    pub scan: usize,
}

/// A run's last state: where it stands, its model, each scan's labels.
pub type Saved = (Progress, Model, Vec<Vec<Label>>);

/// A run's folder: `rounds.jsonl` and `state/`.
pub struct RunDir {
    pub dir: PathBuf,
}

impl RunDir {
    fn state(&self) -> PathBuf {
        self.dir.join("state")
    }

    /// The state of the last finished round, with its model and labels, if
    /// there is one; an error where its settings (as text) are not `same`.
    pub fn load(&self, same: impl Fn(&str) -> bool) -> Result<Option<Saved>> {
        let (state, fresh) = (self.state(), self.dir.join("state.new"));
        // A crash between the two renames leaves only the new folder.
        if !state.join("progress.json").is_file() && fresh.join("progress.json").is_file() {
            fs::rename(&fresh, &state)?;
        }
        let path = state.join("progress.json");
        if !path.is_file() {
            return Ok(None);
        }
        let text = fs::read_to_string(&path)?;
        let progress: Progress = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a simulation's progress", path.display()))?;
        if !same(&progress.settings) {
            bail!(
                "{}: a run made with other settings is here; use another --out or remove it",
                self.dir.display()
            );
        }
        let model = Model::load(&state)
            .with_context(|| format!("{}: cannot load the run's model", state.display()))?;
        let bytes = fs::read(state.join("labels.bin"))?;
        if bytes.len() != progress.lengths.iter().sum::<usize>() {
            bail!("{}: labels.bin does not match the scans", state.display());
        }
        let mut labels = Vec::new();
        let mut at = 0;
        for &n in &progress.lengths {
            labels.push(
                bytes[at..at + n]
                    .iter()
                    .map(|&b| Label::from_u8(b).unwrap_or(Label::Unlabeled))
                    .collect(),
            );
            at += n;
        }
        // A crash after the swap but before the records were written.
        write_records(&self.dir.join("rounds.jsonl"), &progress.records)?;
        Ok(Some((progress, model, labels)))
    }

    /// Keeps a finished round: the state swapped in whole, then the
    /// records written out as JSON lines.
    pub fn save(&self, progress: &Progress, model: &Model, labels: &[&[Label]]) -> Result<()> {
        let (state, fresh, old) = (
            self.state(),
            self.dir.join("state.new"),
            self.dir.join("state.old"),
        );
        let _ = fs::remove_dir_all(&fresh);
        fs::create_dir_all(&fresh)?;
        model.save(&fresh)?;
        let bytes: Vec<u8> = labels
            .iter()
            .flat_map(|l| l.iter().map(|&v| v as u8))
            .collect();
        // Synced before the swap: a crash after it finds them whole.
        write_bytes(&fresh.join("labels.bin"), &bytes)?;
        write_bytes(
            &fresh.join("progress.json"),
            serde_json::to_string(progress)?.as_bytes(),
        )?;
        let _ = fs::remove_dir_all(&old);
        if state.exists() {
            fs::rename(&state, &old)?;
        }
        fs::rename(&fresh, &state)?;
        let _ = fs::remove_dir_all(&old);
        write_records(&self.dir.join("rounds.jsonl"), &progress.records)
    }
}

fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic(path, |w| {
        w.write_all(bytes)
            .map_err(|e| FormatError::new(e.to_string()))
    })?;
    Ok(())
}

fn write_records(path: &Path, records: &[Record]) -> Result<()> {
    write_atomic(path, |w| {
        for r in records {
            let line = serde_json::to_string(r).map_err(|e| FormatError::new(e.to_string()))?;
            writeln!(w, "{line}").map_err(|e| FormatError::new(e.to_string()))?;
        }
        Ok(())
    })?;
    Ok(())
}

/// Every run's records under `out` (each `RUN/rounds.jsonl`), in name order.
pub fn all_records(out: &Path) -> Result<Vec<Record>> {
    let mut dirs: Vec<PathBuf> = fs::read_dir(out)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("rounds.jsonl").is_file())
        .collect();
    dirs.sort();
    let mut out = Vec::new();
    for d in dirs {
        let path = d.join("rounds.jsonl");
        for (n, line) in fs::read_to_string(&path)?.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            out.push(
                serde_json::from_str(line).with_context(|| {
                    format!("{}:{}: not a round's record", path.display(), n + 1)
                })?,
            );
        }
    }
    Ok(out)
}
