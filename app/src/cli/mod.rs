//! `travlab <subcommand>`: the command line.

mod bench;
mod convert;
mod info;
mod synth;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "travlab",
    version,
    about = "Where can a ground robot drive? Traversability from LiDAR point clouds."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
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
    /// Convert SemanticKITTI to PLY and back, or PLY ASCII to binary.
    Convert {
        /// Input scene: .ply, or a SemanticKITTI velodyne .bin (its .label is found by the dataset layout or beside it).
        input: PathBuf,
        /// Output scene: .ply (binary little-endian) or .bin (writes the .label too when there are class ids).
        output: PathBuf,
    },
    /// Generate a synthetic off-road scene set (a tracked robot on a mountain trail).
    Synth(synth::SynthArgs),
    /// Measure travlab's speed on this machine.
    Bench {
        #[command(subcommand)]
        what: bench::BenchCommand,
    },
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Info { path, json } => info::run(&path, json),
        Command::Convert { input, output } => convert::run(&input, &output),
        Command::Synth(args) => synth::run(&args),
        Command::Bench { what } => bench::run(what),
    }
}
