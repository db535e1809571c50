//! `travlab bench log`: what logging a training run to Rerun costs. Trains
//! the same run with and without `--rrd` (alternating, twice each) and
//! prints both times and the overhead (the goal: under 5 %).

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};

/// One `travlab train` run of this binary; its wall time in seconds and,
/// with a recording, the share of the run the log says it took.
fn train_once(args: &[&str], out: &Path, rrd: Option<&Path>) -> Result<(f64, Option<String>)> {
    let exe = std::env::current_exe().context("finding the travlab binary")?;
    let mut cmd = Command::new(exe);
    cmd.arg("train").args(args).arg("--out").arg(out);
    if let Some(r) = rrd {
        cmd.arg("--rrd").arg(r);
    }
    let started = Instant::now();
    let output = cmd.output().context("running travlab train")?;
    let secs = started.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        bail!(
            "travlab train failed: {}",
            stderr.lines().last().unwrap_or("")
        );
    }
    let said = stderr
        .lines()
        .find(|l| l.starts_with("rerun: logged"))
        .map(str::to_string);
    Ok((secs, said))
}

pub fn run(scenes: &Path, config: &Path, epochs: usize) -> Result<()> {
    let dir = tempfile::tempdir().context("a scratch folder")?;
    let epochs = epochs.to_string();
    let args = [
        "--scenes",
        scenes.to_str().context("a UTF-8 path")?,
        "--config",
        config.to_str().context("a UTF-8 path")?,
        "--epochs",
        &epochs,
    ];
    let (mut plain, mut logged, mut said) = (Vec::new(), Vec::new(), None);
    for round in 0..2 {
        plain.push(train_once(&args, &dir.path().join(format!("plain{round}")), None)?.0);
        let rrd = dir.path().join(format!("run{round}.rrd"));
        let (secs, s) = train_once(
            &args,
            &dir.path().join(format!("logged{round}")),
            Some(&rrd),
        )?;
        logged.push(secs);
        said = s;
    }
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let (a, b) = (best(&plain), best(&logged));
    println!(
        "training {} on {} for {epochs} epochs (best of 2): {a:.1} s without logging, {b:.1} s with --rrd: {:+.1} % (goal: under 5 %)",
        config.display(),
        scenes.display(),
        100.0 * (b / a - 1.0)
    );
    if let Some(s) = said {
        println!("  {s}");
    }
    Ok(())
}
