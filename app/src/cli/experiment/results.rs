//! `results.jsonl`: one object a finished run, appended as each ends, read
//! back to resume and to write the tables.

use std::fs;
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use travlab_core::bank::health::BankHealth;
use travlab_core::metrics::{ClassIdCounts, Confusion};

/// One finished run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub run: String,
    /// The training protocol and the scenes' regime the run was part of.
    #[serde(default)]
    pub protocol: String,
    #[serde(default)]
    pub regime: String,
    pub objective: String,
    /// `|S| / |Q|`.
    pub support_ratio: f64,
    pub support_scenes: usize,
    pub query_scenes: usize,
    pub proxies_per_class: usize,
    pub seed: u64,
    pub miou: f64,
    pub tpe: Option<f64>,
    /// TPE as the paper's Eq. 6 prints it.
    #[serde(default)]
    pub tpe_paper: Option<f64>,
    pub iou_positive: f64,
    pub iou_negative: f64,
    /// Steps in which the network trained (the warm-up apart).
    pub network_steps: usize,
    /// Every step, the warm-up's included.
    pub steps: usize,
    /// The bank's health at the last epoch's end, as `travlab inspect`
    /// reports it (occupancy over the last epoch's points); `None` for
    /// `supervised`.
    pub bank: Option<BankHealth>,
    /// Epochs of the run (the budget curve's differ from the protocol's).
    #[serde(default)]
    pub epochs: usize,
    /// Seconds of the whole run (training and scoring) ...
    pub seconds: f64,
    /// ... and of its training alone. A run resumed after an interruption
    /// counts only the epochs it trained after `resumed_at_epoch`.
    #[serde(default)]
    pub train_seconds: f64,
    /// The epochs a checkpoint held when the run went on after an
    /// interruption; 0 for a run trained at one go.
    #[serde(default)]
    pub resumed_at_epoch: usize,
    /// Each eval scene's counts, in the set's order.
    #[serde(default)]
    pub per_scene: Vec<Confusion>,
    /// The eval scenes' counts by class id (synthetic material, dataset
    /// class).
    #[serde(default, alias = "per_class", skip_serializing_if = "Vec::is_empty")]
    pub by_class_id: Vec<ClassIdCounts>,
}

impl RunResult {
    /// The training time of the epochs before a resume, estimated at the
    /// resumed part's rate (0 for a run trained at one go).
    pub fn missing_seconds(&self) -> f64 {
        let after = self.epochs.saturating_sub(self.resumed_at_epoch);
        if self.resumed_at_epoch == 0 || after == 0 {
            return 0.0;
        }
        self.train_seconds * self.resumed_at_epoch as f64 / after as f64
    }
}

/// The results so far; a line cut short by an interruption is skipped.
pub fn load(path: &Path) -> Result<Vec<RunResult>> {
    let text = match fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("{}: cannot read", path.display())),
    };
    Ok(text
        .lines()
        .filter_map(|line| serde_json::from_str(line).ok())
        .collect())
}

/// Appends one result as a line of its own, flushed to disk.
pub fn append(path: &Path, result: &RunResult) -> Result<()> {
    let mut file = fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("{}: cannot open", path.display()))?;
    // A line cut short before (a crash mid-write) ends here, not in this one.
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let ends_clean = len == 0
        || fs::read(path)
            .map(|b| b.last() == Some(&b'\n'))
            .unwrap_or(true);
    let mut line = if ends_clean {
        String::new()
    } else {
        "\n".to_string()
    };
    line.push_str(&serde_json::to_string(result)?);
    line.push('\n');
    file.write_all(line.as_bytes())
        .and_then(|_| file.sync_data())
        .with_context(|| format!("{}: cannot write", path.display()))
}

#[cfg(test)]
pub mod tests {
    use super::*;

    pub fn result(run: &str) -> RunResult {
        RunResult {
            run: run.into(),
            protocol: "paper".into(),
            regime: "hard".into(),
            objective: "traverse".into(),
            support_ratio: 0.04,
            support_scenes: 4,
            query_scenes: 100,
            proxies_per_class: 128,
            seed: 0,
            miou: 0.8,
            tpe: Some(0.7),
            tpe_paper: Some(0.6),
            iou_positive: 0.9,
            iou_negative: 0.7,
            network_steps: 96,
            steps: 108,
            bank: None,
            epochs: 50,
            seconds: 1.0,
            train_seconds: 0.8,
            resumed_at_epoch: 0,
            per_scene: Vec::new(),
            by_class_id: Vec::new(),
        }
    }

    #[test]
    fn a_resumed_run_counts_its_earlier_epochs_at_the_rate_of_its_later_ones() {
        let mut r = result("traverse-r4-k128-s0");
        r.epochs = 50;
        r.train_seconds = 100.0;
        assert_eq!(r.missing_seconds(), 0.0, "trained at one go");
        r.resumed_at_epoch = 30;
        assert!((r.missing_seconds() - 150.0).abs() < 1e-9);
        r.resumed_at_epoch = 50;
        assert_eq!(r.missing_seconds(), 0.0, "nothing trained after the resume");
    }

    #[test]
    fn results_append_and_survive_a_line_cut_short() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.jsonl");
        assert!(load(&path).unwrap().is_empty());
        append(&path, &result("a")).unwrap();
        // An interrupted write leaves half a line.
        let mut f = fs::OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"{\"run\":\"b\",\"obj").unwrap();
        append(&path, &result("c")).unwrap();
        let runs: Vec<String> = load(&path).unwrap().into_iter().map(|r| r.run).collect();
        assert_eq!(runs, vec!["a", "c"]);
    }
}
