//! `travlab simulate --scenes PATH --out DIR`: a simulated annotator on
//! scans with ground truth. Each round it brushes a few evident strokes
//! where a strategy says, fine-tunes the model on what it has labelled and
//! scores the scans' held-out halves; the rounds go to `DIR/RUN/rounds.jsonl`
//! (a run is a strategy and a seed), a run cut short goes on from its last
//! round, and `DIR/summary.md` and `DIR/simulate.png` say how many strokes
//! each strategy needs to reach mIoU 0.85 and 0.90.

mod report;
mod run;
mod scans;
mod state;

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;
use travlab_core::simulate::Strategy;
use travlab_core::train::Model;

use run::{Settings, simulate};

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scans with ground truth: a scene set (its eval scenes), a folder of
    /// scans (a sequence, in name order) or one scan.
    #[arg(long)]
    pub scenes: PathBuf,
    /// Folder for the runs, summary.md and simulate.png; a run found there
    /// goes on from its last round.
    #[arg(long)]
    pub out: PathBuf,
    /// Strategies, comma-separated: random, label-next, label-next+grow, accept.
    #[arg(
        long,
        default_value = "random,label-next,label-next+grow,accept",
        value_delimiter = ','
    )]
    pub strategy: Vec<String>,
    /// Seeds, comma-separated (the strokes' radii and random centres).
    #[arg(long, default_value = "0", value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// Rounds (with --sequence: at most this many a scan).
    #[arg(long, default_value_t = 10)]
    pub rounds: usize,
    /// Strokes a round (shared among the scans; with --sequence, on the scan at hand).
    #[arg(long, default_value_t = 4)]
    pub strokes: usize,
    /// The model to start from (default: the bundled sample_scenes/model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Fine-tune steps a round.
    #[arg(long, default_value_t = 20)]
    pub tune_steps: usize,
    /// The scans one after another, as an annotator walks a sequence: the
    /// next scan comes when this one's held-out mIoU reaches --target (or
    /// after --rounds); the model and the labels carry over.
    #[arg(long)]
    pub sequence: bool,
    /// The held-out mIoU a scan of a sequence is done at.
    #[arg(long, default_value_t = 0.90)]
    pub target: f64,
    /// A scene set whose query and support scenes every fine-tune also
    /// learns from (as the app's fine-tune learns from the open set):
    /// without it, a fine-tune sees only the strokes of the scans.
    #[arg(long, value_name = "SET")]
    pub with: Option<PathBuf>,
    /// A training configuration (TOML, any field of TrainConfig) laid over
    /// the model's for its fine-tunes.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Azimuth sectors a scan is cut into: the even ones are brushed, the
    /// odd ones scored.
    #[arg(long, default_value_t = 8)]
    pub sectors: usize,
}

pub fn run(args: &SimulateArgs) -> Result<()> {
    if args.rounds == 0 || args.strokes == 0 || args.tune_steps == 0 {
        bail!("--rounds, --strokes and --tune-steps must each be at least 1");
    }
    if args.sectors < 2 {
        bail!("--sectors must be at least 2 (one half brushed, one scored)");
    }
    if !(0.0..=1.0).contains(&args.target) {
        bail!("--target is an mIoU, between 0 and 1");
    }
    let strategies = args
        .strategy
        .iter()
        .map(|s| super::names::strategy(s.trim()))
        .collect::<Result<Vec<Strategy>>>()?;
    if args.seeds.is_empty() || strategies.is_empty() {
        bail!("give at least one strategy and one seed");
    }
    let scans = scans::load(&args.scenes)?;
    let with = match &args.with {
        Some(p) => scans::training_scenes(p)?,
        None => scans::Replay::default(),
    };
    let model_dir = args
        .model
        .clone()
        .unwrap_or_else(|| PathBuf::from("sample_scenes/model"));
    let mut model = Model::load(&model_dir)
        .with_context(|| format!("{}: cannot load the model", model_dir.display()))?;
    if let Some(path) = &args.config {
        model.config = crate::training::config::overlay_config(&model.config, path)?;
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create the folder", args.out.display()))?;
    let settings = Settings {
        scenes: args.scenes.display().to_string(),
        scans: scans.iter().map(|s| s.name.clone()).collect(),
        model: model_dir.display().to_string(),
        rounds: args.rounds,
        sequence_rounds: args.sequence.then_some(args.rounds),
        strokes: args.strokes,
        tune_steps: args.tune_steps,
        sequence: args.sequence,
        target: args.target,
        sectors: args.sectors,
        with: args.with.as_ref().map(|p| p.display().to_string()),
        config: match &args.config {
            Some(p) => Some(std::fs::read_to_string(p)?),
            None => None,
        },
    };
    let points: usize = scans.iter().map(|s| s.scene.len()).sum();
    println!(
        "{} scan(s), {points} points; {} strateg{} x {} seed(s); {} rounds of {} stroke(s), {} fine-tune steps each",
        scans.len(),
        strategies.len(),
        if strategies.len() == 1 { "y" } else { "ies" },
        args.seeds.len(),
        args.rounds,
        args.strokes,
        args.tune_steps,
    );
    // Seed by seed, so that a comparison of every strategy comes first.
    for &seed in &args.seeds {
        for &strategy in &strategies {
            simulate(&args.out, &settings, &scans, &with, &model, strategy, seed)?;
            report::write(&args.out, args.sequence, args.target, args.rounds)?;
        }
    }
    let summary = report::write(&args.out, args.sequence, args.target, args.rounds)?;
    println!("{summary}");
    println!(
        "wrote {} and {}",
        args.out.join("summary.md").display(),
        args.out.join("simulate.png").display()
    );
    Ok(())
}
