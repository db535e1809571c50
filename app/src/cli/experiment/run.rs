//! One run of the grid: `travlab train` on its ratio's training set into
//! `DIR/runs/NAME`, `travlab eval` on the eval scenes, the budget and the
//! bank's health from the run's reports.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use travlab_core::metrics::Metrics;
use travlab_core::train::{StepReport, TrainConfig, find_checkpoint};

use super::plan::{Plan, Run};
use super::results::RunResult;
use super::sets::RatioSets;

pub struct Runner<'a> {
    pub exe: &'a Path,
    pub out: &'a Path,
    pub plan: &'a Plan,
    /// The scenes' regime, or `given`.
    pub regime: &'a str,
    pub sets: &'a [RatioSets],
}

impl Runner<'_> {
    pub fn run(&self, r: &Run) -> Result<RunResult> {
        let name = r.name();
        let sets = self
            .sets
            .iter()
            .find(|s| s.ratio == r.ratio)
            .context("a run at a ratio with no set")?;
        let runs = self.out.join("runs");
        let dir = runs.join(&name);
        let config_path = dir.join("config.toml");
        let config: TrainConfig = r.config(&self.plan.config);
        let config_text = toml::to_string(&config)?;
        // A run cut short goes on from its last checkpoint when it was
        // started with this configuration; otherwise it starts again.
        let resumable = find_checkpoint(&dir).is_some()
            && fs::read_to_string(&config_path).ok().as_deref() == Some(config_text.as_str());
        let resumed_at_epoch = if resumable {
            finished_epochs(&dir.join("reports.jsonl"))
        } else {
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir)
                .with_context(|| format!("{}: cannot create", dir.display()))?;
            fs::write(&config_path, &config_text)
                .with_context(|| format!("{}: cannot write", config_path.display()))?;
            0
        };
        let log = runs.join(format!("{name}.log"));
        let start = Instant::now();
        let mut args: Vec<&std::ffi::OsStr> = vec![
            "train".as_ref(),
            "--scenes".as_ref(),
            sets.train.as_os_str(),
            "--out".as_ref(),
            dir.as_os_str(),
        ];
        if resumable {
            args.push("--resume".as_ref());
        } else {
            args.extend(["--config".as_ref(), config_path.as_os_str()]);
        }
        // Trained to its end before the interruption: only its scoring was lost.
        let trained = resumable
            && resumed_at_epoch >= config.run_epochs()
            && dir.join("model.safetensors").is_file();
        if !trained {
            self.child(&log, &args)?;
        }
        let train_seconds = start.elapsed().as_secs_f64();
        let scores = self.child(
            &log,
            &[
                "eval".as_ref(),
                "--scenes".as_ref(),
                sets.eval.as_os_str(),
                "--model".as_ref(),
                dir.as_os_str(),
                "--json".as_ref(),
            ],
        )?;
        let metrics: Metrics = serde_json::from_str(scores.trim())
            .with_context(|| format!("{}: eval printed no metrics", log.display()))?;
        let reports = read_reports(&dir.join("reports.jsonl"))?;
        let last = reports.last().context("the run wrote no reports")?;
        let bank = reports.iter().rev().find_map(|r| r.bank);
        Ok(RunResult {
            run: name,
            protocol: self.plan.protocol.name().to_string(),
            regime: self.regime.to_string(),
            objective: r.objective.name().to_string(),
            support_ratio: r.ratio,
            support_scenes: sets.support_scenes,
            query_scenes: sets.query_scenes,
            proxies_per_class: r.objective.proxies_per_class(r.per_class),
            seed: r.seed,
            miou: metrics.miou,
            tpe: metrics.tpe,
            tpe_paper: metrics.tpe_paper,
            iou_positive: metrics.iou_positive,
            iou_negative: metrics.iou_negative,
            network_steps: last.network_steps,
            steps: last.step,
            // Only an objective with a bank reports one.
            bank,
            epochs: config.epochs,
            seconds: start.elapsed().as_secs_f64(),
            train_seconds,
            resumed_at_epoch,
            per_scene: metrics.per_scene,
            by_class_id: metrics.by_class_id,
        })
    }

    /// Runs `travlab ARGS` on one thread, its stderr appended to `log`;
    /// returns its stdout (also logged).
    fn child(&self, log: &PathBuf, args: &[&std::ffi::OsStr]) -> Result<String> {
        let err = fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(log)
            .with_context(|| format!("{}: cannot open", log.display()))?;
        let output = Command::new(self.exe)
            .args(args)
            .env("RAYON_NUM_THREADS", "1")
            .stdin(Stdio::null())
            .stderr(err)
            .output()
            .with_context(|| format!("cannot start {}", self.exe.display()))?;
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        let _ = fs::OpenOptions::new()
            .append(true)
            .open(log)
            .and_then(|mut f| std::io::Write::write_all(&mut f, stdout.as_bytes()));
        if !output.status.success() {
            let tail: Vec<String> = fs::read_to_string(log)
                .unwrap_or_default()
                .lines()
                .rev()
                .take(3)
                .map(str::to_string)
                .collect();
            bail!(
                "travlab {} failed ({}): {}",
                args.first()
                    .map(|a| a.to_string_lossy())
                    .unwrap_or_default(),
                output.status,
                tail.into_iter().rev().collect::<Vec<_>>().join(" / ")
            );
        }
        Ok(stdout)
    }
}

fn read_reports(path: &Path) -> Result<Vec<StepReport>> {
    let text =
        fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
    text.lines()
        .map(|l| {
            serde_json::from_str(l)
                .with_context(|| format!("{}: a report does not parse", path.display()))
        })
        .collect()
}

/// Epochs a run's reports say were finished (0 without reports).
fn finished_epochs(path: &Path) -> usize {
    read_reports(path)
        .map(|r| r.iter().filter(|r| r.epoch_end).count())
        .unwrap_or(0)
}
