//! The model folder a run writes.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use travlab_core::train::{StepReport, Trainer};

/// The files a run writes into its model folder: `reports.jsonl` line by
/// line, the checkpoint at each epoch's end, the model at the end.
pub struct RunFolder {
    pub out: PathBuf,
    reports_path: PathBuf,
    reports: fs::File,
}

impl RunFolder {
    /// `fresh`: a new run replaces any reports there; else they are appended to.
    pub fn open(out: &Path, fresh: bool) -> Result<RunFolder> {
        fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
        let reports_path = out.join("reports.jsonl");
        if fresh {
            let _ = fs::remove_file(&reports_path);
        }
        let reports = fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&reports_path)
            .with_context(|| format!("{}: cannot open", reports_path.display()))?;
        Ok(RunFolder {
            out: out.to_path_buf(),
            reports_path,
            reports,
        })
    }

    /// Appends `report`; at an epoch's end, writes the checkpoint too.
    pub fn step(&mut self, report: &StepReport, trainer: &Trainer) -> Result<()> {
        writeln!(self.reports, "{}", serde_json::to_string(report)?)
            .with_context(|| format!("{}: cannot write", self.reports_path.display()))?;
        if report.epoch_end {
            trainer.save_checkpoint(&self.out)?;
        }
        Ok(())
    }
}

/// Whether two paths name one folder (the same files), where both exist.
pub fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}
