//! `travlab experiment --out DIR [--quick] [--protocol P] [--regime R]`:
//! the paper's Table 1 (every objective at support ratios 4, 2 and 1 %),
//! Table 2 (`traverse` over the proxy count K) and the budget curve, trained
//! and scored run by run as child `travlab train` and `travlab eval`
//! processes, each finished run kept in `DIR/results.jsonl` so that an
//! interrupted experiment resumes; then the Markdown tables with paired
//! bootstrap intervals, and the PNG plots.

pub(super) mod cells;
mod errors;
mod plan;
mod plot;
mod pool;
mod report;
mod results;
mod run;
mod sets;
mod verdict;

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use plan::Plan;

#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// Folder for the scenes, the runs, results.jsonl, results.md and the plots.
    #[arg(long)]
    pub out: PathBuf,
    /// The same grid, small: one seed, three proxy counts, short runs on
    /// small scenes (under 10 minutes on 2 cores).
    #[arg(long)]
    pub quick: bool,
    /// Take this scene set (its query, support and eval scenes) instead of
    /// generating one; it needs 4 % of its query scenes in support scenes.
    #[arg(long)]
    pub scenes: Option<PathBuf>,
    /// A training configuration (TOML, any field of TrainConfig) laid over
    /// the protocol's for every run; each run then takes its objective,
    /// seed and proxy count from the grid.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Runs at a time, one thread each.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// The training protocol: `paper` (the paper's schedule) or `fast`.
    #[arg(long, default_value = "paper")]
    pub protocol: String,
    /// The generated scenes' regime: `hard` (support brushed on the track,
    /// a ground kind and two obstacle kinds a scene) or `broad` (on every
    /// material).
    #[arg(long, default_value = "hard")]
    pub regime: String,
    /// Run only these objectives' cells (comma-separated names); the
    /// tables keep the others' rows empty until they run.
    #[arg(long, value_delimiter = ',')]
    pub objectives: Vec<String>,
    /// Write results.md and the plots from the runs finished so far and
    /// run nothing (to read a grid that runs in parts).
    #[arg(long)]
    pub tables_only: bool,
}

pub fn run(args: &ExperimentArgs) -> Result<()> {
    if args.jobs == 0 {
        bail!("--jobs must be at least 1");
    }
    let (p, r) = (
        super::names::protocol(&args.protocol)?,
        super::names::regime(&args.regime)?,
    );
    let mut plan = if args.quick {
        Plan::quick(p, r)
    } else {
        Plan::full(p, r)
    };
    if let Some(path) = &args.config {
        plan.config = crate::training::config::overlay_config(&plan.config, path)?;
    }
    plan.fit_budgets();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create", args.out.display()))?;
    let started = Instant::now();
    let sets = sets::prepare(&args.out, &plan, args.scenes.as_deref(), |m| {
        eprintln!("{m}")
    })?;
    let results_path = args.out.join("results.jsonl");
    let mut done = results::load(&results_path)?;
    // A given set has no regime of the generator's.
    let regime = match args.scenes {
        Some(_) => "given",
        None => plan.regime.name(),
    };
    if let Some(other) = done
        .iter()
        .find(|d| (d.protocol.as_str(), d.regime.as_str()) != (plan.protocol.name(), regime))
    {
        bail!(
            "{}: holds runs of protocol '{}' on '{}' scenes, not '{}' on '{}': choose another --out",
            results_path.display(),
            other.protocol,
            other.regime,
            plan.protocol.name(),
            regime
        );
    }
    let only = args
        .objectives
        .iter()
        .map(|n| super::names::objective(n))
        .collect::<Result<Vec<_>>>()?;
    let all: Vec<plan::Run> = plan
        .runs()
        .into_iter()
        .filter(|r| only.is_empty() || only.contains(&r.objective))
        .collect();
    let todo: VecDeque<plan::Run> = all
        .iter()
        .filter(|r| !done.iter().any(|d| d.run == r.name()) && !args.tables_only)
        .copied()
        .collect();
    if args.tables_only {
        eprintln!(
            "tables of {} of {} runs finished in {}",
            all.iter()
                .filter(|r| done.iter().any(|d| d.run == r.name()))
                .count(),
            all.len(),
            results_path.display()
        );
    } else if todo.len() < all.len() {
        eprintln!(
            "resuming: {} of {} runs finished in {}",
            all.len() - todo.len(),
            all.len(),
            results_path.display()
        );
    }
    let bar = ProgressBar::new(all.len() as u64).with_position((all.len() - todo.len()) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {elapsed} ({eta} left) {msg}")
            .expect("a valid template"),
    );
    let exe = std::env::current_exe().context("cannot find the travlab binary")?;
    let runner = run::Runner {
        exe: &exe,
        out: &args.out,
        plan: &plan,
        regime,
        sets: &sets,
    };
    let finished = pool::run_all(
        todo,
        args.jobs,
        |r| runner.run(r),
        plan::Run::name,
        |result| {
            results::append(&results_path, &result)?;
            bar.inc(1);
            bar.set_message(format!(
                "last: {} mIoU {:.3} ({:.0} s)",
                result.run, result.miou, result.seconds
            ));
            done.push(result);
            Ok(())
        },
    );
    if finished.is_err() {
        bar.abandon();
    }
    finished?;
    bar.finish_and_clear();
    let table = report::markdown(&plan, &sets, &done);
    let md = args.out.join("results.md");
    std::fs::write(&md, &table).with_context(|| format!("{}: cannot write", md.display()))?;
    let plots = plot::write_all(&args.out, &plan, &done)?;
    println!("{table}");
    println!(
        "{} runs in {}; {} and {} plots in {} ({:.1} min this time)",
        done.len(),
        results_path.display(),
        md.display(),
        plots,
        args.out.display(),
        started.elapsed().as_secs_f64() / 60.0
    );
    Ok(())
}
