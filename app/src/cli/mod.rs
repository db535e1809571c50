//! `travlab <subcommand>`: the command line.

mod bench;
mod bench_brush;
mod bench_log;
mod chart;
mod class_names;
mod convert;
pub mod eval;
mod experiment;
mod infer;
mod info;
mod inspect;
mod names;
mod simulate;
mod synth;
pub mod train;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "travlab",
    version,
    about = "Where can a ground robot drive? Traversability from LiDAR point clouds.",
    long_about = "Where can a ground robot drive? Traversability from LiDAR point clouds.\n\n\
                  With no subcommand, opens the app: on PATH (a scene or a scene set) when given, \
                  else on sample_scenes/ when it is here.",
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// A scene (.ply, SemanticKITTI .bin) or a scene set (folder or scenes.toml) to open in the app.
    pub path: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Describe a scene (PLY or SemanticKITTI .bin) or a scene set.
    Info {
        /// A scene file, a scene set folder or its scenes.toml.
        path: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Convert a scene from any format to any other: PLY, PCD, LAS/LAZ, SemanticKITTI.
    Convert {
        /// Input scene: .ply, .pcd, .las, .laz, or a SemanticKITTI velodyne .bin (its .label is found by the dataset layout or beside it).
        input: PathBuf,
        /// Output scene: .ply (binary little-endian), .pcd (binary), .las or .laz (LAS 1.4, labels as classification), or .bin (writes the .label too when there are class ids).
        output: PathBuf,
        /// The LAS classification negative points are written with (positive is ground, 2).
        #[arg(long, default_value_t = travlab_core::io::las::NEGATIVE_CLASS)]
        las_negative_class: u8,
    },
    /// Evaluate on a scene set's eval scenes: mIoU, IoU per class, TPE.
    Eval {
        /// The scene set (folder or scenes.toml).
        #[arg(long)]
        scenes: PathBuf,
        /// Evaluate a trained model folder.
        #[arg(long)]
        model: Option<PathBuf>,
        /// Evaluate the geometric baseline (height above ground, slope).
        #[arg(long)]
        heuristic: bool,
        /// Print one JSON object: miou, iou_positive, iou_negative, tpe, points, scenes.
        #[arg(long)]
        json: bool,
    },
    /// Train a model on a scene set's query and support scenes.
    Train(train::TrainArgs),
    /// Predict scenes with a trained model; writes PLY with pred_* properties.
    Infer {
        /// The model folder (model.safetensors + model.json).
        #[arg(long)]
        model: PathBuf,
        /// Output folder (or one .ply for one scene).
        #[arg(long)]
        out: PathBuf,
        /// Scenes to predict (.ply or SemanticKITTI .bin).
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        #[command(flatten)]
        rerun: crate::recording::SinkArgs,
    },
    /// The proxy bank's health: distinct and occupied proxies per class,
    /// the closest positive/negative pair.
    Inspect {
        /// The model folder.
        #[arg(long)]
        model: PathBuf,
        /// Count the points of this scene set's scenes that take each proxy.
        #[arg(long)]
        scenes: Option<PathBuf>,
        /// Print one JSON object: positive and negative ({proxies, distinct,
        /// occupied}), closest_cross_cosine, cross_pairs_above_0_9.
        #[arg(long)]
        json: bool,
    },
    /// Generate a synthetic off-road scene set (a tracked robot on a mountain trail).
    Synth(synth::SynthArgs),
    /// The paper's experiments: every objective (ProtoNet, MPTI and the
    /// method's ablation) at support ratios 4, 2 and 1 %, and the proxy
    /// count K; results.jsonl, results.md and PNG plots. Resumes.
    Experiment(experiment::ExperimentArgs),
    /// A simulated annotator on scans with ground truth: strokes where a
    /// strategy says (random, where to label next, grown, or accepting the
    /// model's confident predictions), a fine-tune a round, the held-out
    /// mIoU against strokes; JSONL, summary.md and a PNG plot. Resumes.
    Simulate(simulate::SimulateArgs),
    /// Measure travlab's speed on this machine.
    Bench {
        #[command(subcommand)]
        what: bench::BenchCommand,
    },
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    let Some(command) = cli.command else {
        let path = cli.path.or_else(|| {
            let bundled = PathBuf::from("sample_scenes");
            bundled.join("scenes.toml").is_file().then_some(bundled)
        });
        if let Some(p) = &path
            && !p.exists()
        {
            anyhow::bail!("{}: no such file or folder", p.display());
        }
        return crate::gui::run_native(path);
    };
    match command {
        Command::Info { path, json } => info::run(&path, json),
        Command::Convert {
            input,
            output,
            las_negative_class,
        } => convert::run(&input, &output, Some(las_negative_class)),
        Command::Eval {
            scenes,
            model,
            heuristic,
            json,
        } => eval::run(&scenes, model.as_deref(), heuristic, json),
        Command::Train(args) => train::run(&args),
        Command::Infer {
            model,
            out,
            scenes,
            rerun,
        } => infer::run(&model, &out, &scenes, &rerun),
        Command::Inspect {
            model,
            scenes,
            json,
        } => inspect::run(&model, scenes.as_deref(), json),
        Command::Synth(args) => synth::run(&args),
        Command::Experiment(args) => experiment::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Bench { what } => bench::run(what),
    }
}
