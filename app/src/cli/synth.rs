//! `travlab synth`: synthetic off-road scene sets.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Result, bail};
use clap::Args;
use travlab_core::synth::{self, SynthConfig};

#[derive(Debug, Args)]
pub struct SynthArgs {
    /// Folder to write the scene set into (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed: the same seed gives the same scenes, on every machine.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Points per scene.
    #[arg(long, default_value_t = 4_000_000)]
    pub points: usize,
    /// Number of query scenes (self-supervised: where the robot drove).
    #[arg(long, default_value_t = 8)]
    pub query: usize,
    /// Number of support scenes (evident regions brushed positive / negative).
    #[arg(long, default_value_t = 2)]
    pub support: usize,
    /// Number of eval scenes (full ground truth).
    #[arg(long, default_value_t = 2)]
    pub eval: usize,
    /// `broad`: support strokes on every material; `hard`: only on the
    /// robot's track, one ground kind and two obstacle kinds a scene, other
    /// kinds in other scenes (the paper's few-shot setting).
    #[arg(long, default_value = "broad")]
    pub regime: String,
    /// Write N consecutive scans along one drive through one world
    /// (`scan_000.ply` ..., each with ground truth) instead of a scene
    /// set: a sequence for the app and `travlab simulate`.
    #[arg(long, value_name = "N")]
    pub sequence: Option<usize>,
}

pub fn run(args: &SynthArgs) -> Result<()> {
    if args.points == 0 {
        bail!("--points must be at least 1");
    }
    if args.points > travlab_core::io::ply::MAX_POINTS {
        bail!("--points {} is more than a scene may hold", args.points);
    }
    if let Some(n) = args.sequence {
        return sequence(args, n);
    }
    let regime = super::names::regime(&args.regime)?;
    let config = SynthConfig {
        seed: args.seed,
        points: args.points,
        query: args.query,
        support: args.support,
        eval: args.eval,
        regime,
        ..SynthConfig::default()
    };
    let start = Instant::now();
    let mut wrote = wrote_line();
    synth::write_set(&args.out, &config, |_, _, path| wrote(path))?;
    println!(
        "scene set {} ({} query, {} support, {} eval, {} points each, {} regime) in {:.1} s",
        args.out.display(),
        args.query,
        args.support,
        args.eval,
        args.points,
        regime.name(),
        start.elapsed().as_secs_f32()
    );
    Ok(())
}

fn sequence(args: &SynthArgs, n: usize) -> Result<()> {
    if n == 0 {
        bail!("--sequence must be at least 1 scan");
    }
    let start = Instant::now();
    let mut wrote = wrote_line();
    let limits = travlab_core::synth::RobotLimits::default();
    synth::write_sequence(&args.out, args.seed, args.points, n, &limits, |_, path| {
        wrote(path)
    })?;
    println!(
        "sequence {} ({n} scans along one drive, {} points each, with ground truth) in {:.1} s",
        args.out.display(),
        args.points,
        start.elapsed().as_secs_f32()
    );
    Ok(())
}

/// Prints "wrote PATH in S s" for each file, timed from the last.
fn wrote_line() -> impl FnMut(&std::path::Path) {
    let mut last = Instant::now();
    move |path| {
        println!(
            "wrote {} in {:.1} s",
            path.display(),
            last.elapsed().as_secs_f32()
        );
        last = Instant::now();
    }
}
