//! `travlab train`: trains a model on a scene set's query and support
//! scenes, with a progress bar, a checkpoint each epoch and `--resume`.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use travlab_core::train::{Model, ModelInfo};
use travlab_core::train::{StepReport, TrainConfig, Trainer, find_checkpoint};
use travlab_core::{Role, SceneSet};

use super::names::objective;
use crate::recording::{self, LabelsAre, Layout, SinkArgs, TrainingLog};
use crate::training::config::overlay_config;
use crate::training::data::load_data;
use crate::training::eval::evaluate_with;
use crate::training::folder::{RunFolder, same_folder};
use crate::training::start;
use crate::training::steps::{Flow, run_steps};

#[derive(Debug, Args)]
pub struct TrainArgs {
    /// The scene set (folder or scenes.toml): its query and support scenes are trained on.
    #[arg(long)]
    pub scenes: PathBuf,
    /// Model folder to write (model.safetensors, model.json, checkpoint/, reports.jsonl).
    #[arg(long)]
    pub out: PathBuf,
    /// supervised, proxy, traverse-no-reinit or traverse (the method; the default).
    #[arg(long)]
    pub objective: Option<String>,
    /// Epochs (the paper: 50).
    #[arg(long)]
    pub epochs: Option<usize>,
    #[arg(long)]
    pub seed: Option<u64>,
    /// A TOML file overriding any field of the training configuration.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The schedule to start from, before --config's keys: `paper` (Adam
    /// 1e-4 for network and proxies, 50 epochs of one episode per query
    /// scene, 5 of them proxies only) or `fast`; without it, the defaults.
    #[arg(long)]
    pub protocol: Option<String>,
    /// Go on from the last checkpoint in --out (its configuration; --epochs may lengthen the run).
    #[arg(long)]
    pub resume: bool,
    /// Fine-tune the model in this folder instead of training a new one: its
    /// configuration, --config's keys laid over it, --epochs more epochs
    /// (default: a third of its run's) from --learning-rate (default: the
    /// rate its run ended at), no warm-up.
    #[arg(long, value_name = "MODEL")]
    pub from: Option<PathBuf>,
    /// The starting learning rate of a fine-tune (--from).
    #[arg(long)]
    pub learning_rate: Option<f64>,
    /// Also keep the model of every epoch, as --out/epochs/NN (each a model
    /// folder for `infer` and `eval`).
    #[arg(long)]
    pub keep_epochs: bool,
    #[command(flatten)]
    pub rerun: SinkArgs,
}

/// The configuration a fresh run trains with: the protocol's (or the
/// defaults), then the file, then the flags.
fn fresh_config(args: &TrainArgs) -> Result<TrainConfig> {
    let base = match &args.protocol {
        Some(name) => super::names::protocol(name)?.config(),
        None => TrainConfig::default(),
    };
    let mut config = match &args.config {
        Some(path) => overlay_config(&base, path)?,
        None => base,
    };
    if let Some(name) = &args.objective {
        config.objective = objective(name)?;
    }
    if let Some(e) = args.epochs {
        config.epochs = e;
    }
    if let Some(s) = args.seed {
        config.seed = s;
    }
    config.validate()?;
    Ok(config)
}

/// The trainer of a fine-tune of the model in `from` on `set`.
fn fine_tune_trainer(args: &TrainArgs, from: &Path, set: &SceneSet) -> Result<(Trainer, usize)> {
    if args.resume || args.objective.is_some() || args.seed.is_some() {
        bail!("--from fine-tunes a model as it is: --resume, --objective and --seed do not apply");
    }
    if same_folder(from, &args.out) {
        bail!("--out must be a folder of its own, not the model being fine-tuned");
    }
    let mut model = Model::load(from)?;
    if let Some(path) = &args.config {
        model.config = overlay_config(&model.config, path)?;
        model.config.validate()?;
    }
    let (epochs, rate) = model.config.fine_tune_defaults();
    let epochs = args.epochs.unwrap_or(epochs);
    let rate = args.learning_rate.unwrap_or(rate);
    start::fine_tune(model, epochs, rate, set, &|_| None)
}

/// The configuration of the run checkpointed in `out`.
fn checkpoint_config(out: &Path) -> Result<TrainConfig> {
    let Some(dir) = find_checkpoint(out) else {
        bail!(
            "{}: no checkpoint to resume (train without --resume to start a run here)",
            out.display()
        );
    };
    let path = dir.join("model.json");
    let text =
        fs::read_to_string(&path).with_context(|| format!("{}: cannot read", path.display()))?;
    let info: ModelInfo =
        serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(info.config)
}

/// Means of the reports of one epoch.
#[derive(Default)]
struct EpochSums {
    steps: usize,
    loss: f64,
    regression: f64,
    segmentation: f64,
    unlabeled: f64,
}

impl EpochSums {
    fn add(&mut self, r: &StepReport) {
        self.steps += 1;
        self.loss += r.loss;
        self.regression += r.regression;
        self.segmentation += r.segmentation;
        self.unlabeled += r.unlabeled;
    }

    fn line(&self, r: &StepReport, epochs: usize, seconds: f64) -> String {
        let n = self.steps.max(1) as f64;
        let distinct = |h: &travlab_core::bank::health::BankHealth| {
            format!("{}/{}", h.positive.distinct, h.negative.distinct)
        };
        let bank = match (&r.bank, &r.bank_after_reinit) {
            (Some(before), Some(after)) => {
                let lost = r.reinit_lost_distinct();
                format!(
                    "  distinct {} (re-initialised {}: distinct {}{})",
                    distinct(before),
                    r.reinitialised,
                    distinct(after),
                    if lost.is_empty() {
                        String::new()
                    } else {
                        format!(", FEWER {} distinct than before", lost.join(" and "))
                    }
                )
            }
            (Some(before), None) => format!("  distinct {}", distinct(before)),
            _ => String::new(),
        };
        format!(
            "epoch {:>3}/{epochs}  loss {:.4}  reg {:.4}  seg {:.4}  unl {:.4}  lr {:.2e}  empty proxies {}{}{}  {:.0} s",
            r.epoch + 1,
            self.loss / n,
            self.regression / n,
            self.segmentation / n,
            self.unlabeled / n,
            r.learning_rate,
            r.empty_proxies,
            bank,
            if r.warmup { "  warm-up" } else { "" },
            seconds,
        )
    }
}

pub fn run(args: &TrainArgs) -> Result<()> {
    let set = SceneSet::open(&args.scenes)?;
    let out = &args.out;
    let coarsened;
    if args.learning_rate.is_some() && args.from.is_none() {
        bail!(
            "--learning-rate is for a fine-tune (--from MODEL); a new run takes it from --config"
        );
    }
    if args.protocol.is_some() && args.from.is_some() {
        bail!(
            "--protocol is for a new run; a fine-tune (--from MODEL) keeps its model's configuration"
        );
    }
    let mut trainer = if let Some(from) = &args.from {
        let (t, denser) = fine_tune_trainer(args, from, &set)?;
        coarsened = denser;
        t
    } else if args.resume {
        let saved = checkpoint_config(out)?;
        if let Some(name) = &args.objective
            && objective(name)? != saved.objective
        {
            bail!(
                "--objective {name} differs from the checkpoint's ({}): resume keeps the run's configuration",
                saved.objective.name()
            );
        }
        if args.seed.is_some_and(|s| s != saved.seed)
            || args.config.is_some()
            || args.protocol.is_some()
        {
            bail!(
                "--seed, --config and --protocol cannot change a run being resumed: it keeps its configuration"
            );
        }
        let mut saved = saved;
        let (data, denser) = load_data(&set, &mut saved)?;
        coarsened = denser;
        Trainer::resume(out, data, args.epochs)?
    } else {
        let config = fresh_config(args)?;
        let (trainer, denser) = start::fresh(config, &set, &|_| None)?;
        coarsened = denser;
        if find_checkpoint(out).is_some() {
            eprintln!(
                "{}: replacing the run there (pass --resume to continue it)",
                out.display()
            );
        }
        trainer
    };
    if trainer.done() {
        bail!(
            "{}: the run has done all its {} epochs (pass a larger --epochs to go on)",
            out.display(),
            trainer.config.run_epochs()
        );
    }
    let config = trainer.config.clone();
    eprintln!(
        "training {} on {} ({} query, {} support scenes), {} epochs of {} steps ({} network steps{}), patches of {} points, grid {} m, point spacing {:.3} m{}",
        config.objective.name(),
        set.path.display(),
        set.query.len(),
        set.support.len(),
        config.run_epochs(),
        trainer.steps_per_epoch(),
        config.network_epochs() * trainer.steps_per_epoch(),
        match (config.warmup_at(0), config.warmup_on_top) {
            (false, _) => "",
            (true, false) => "; the warm-up is the first epochs",
            (true, true) => "; the warm-up on top",
        },
        config.patch_points,
        config.grid_m,
        config.point_spacing_m,
        if coarsened > 0 {
            format!(" ({coarsened} denser scenes sub-sampled to it)")
        } else {
            String::new()
        }
    );
    let mut folder = RunFolder::open(out, !args.resume)?;
    let mut log = open_log(args, &set, out);
    let bar = ProgressBar::with_draw_target(
        Some(trainer.total_steps() as u64),
        ProgressDrawTarget::stderr_with_hz(4),
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} steps  epoch {prefix}  {msg}  {elapsed_precise} ETA {eta}",
        )
        .expect("a valid template"),
    );
    bar.set_position(trainer.steps_done() as u64);
    bar.reset_eta();
    let started = Instant::now();
    let mut epoch_started = Instant::now();
    let mut sums = EpochSums::default();
    let mut last_report = None;
    let run_epochs = config.run_epochs();
    let each = |report: &StepReport, trainer: &Trainer| -> Result<()> {
        sums.add(report);
        last_report = Some(report.clone());
        if let Some(l) = &mut log
            && let Err(e) = l.step(report, &trainer.model, trainer.done())
        {
            // Logging is for looking: a failure costs the recording, not the run.
            bar.println(format!(
                "rerun: {e:#}; training goes on without the recording"
            ));
            log = None;
        }
        bar.set_message(format!(
            "loss {:.4} (reg {:.4} seg {:.4} unl {:.4})",
            report.loss, report.regression, report.segmentation, report.unlabeled
        ));
        bar.inc(1);
        if report.epoch_end {
            if args.keep_epochs {
                let dir = out.join("epochs").join(format!("{:02}", report.epoch + 1));
                trainer.model.save(&dir)?;
            }
            let line = sums.line(report, run_epochs, epoch_started.elapsed().as_secs_f64());
            if bar.is_hidden() {
                eprintln!("{line}");
            } else {
                bar.println(line);
            }
            sums = EpochSums::default();
            epoch_started = Instant::now();
        }
        bar.set_prefix(format!("{}/{run_epochs}", trainer.epoch() + 1));
        Ok(())
    };
    bar.set_prefix(format!("{}/{run_epochs}", trainer.epoch() + 1));
    if let Err(e) = run_steps(&mut trainer, &mut folder, || Flow::Go, each) {
        bar.abandon();
        return Err(e);
    }
    bar.finish_and_clear();
    eprintln!(
        "trained in {:.1} s ({} network steps); model in {}",
        started.elapsed().as_secs_f64(),
        trainer.network_steps(),
        out.display()
    );
    // What the annotator or researcher wants next: how good is it? (Its
    // prediction of the first eval scene is the recording's last.)
    let mut first = None;
    let metrics = if set.eval.is_empty() {
        None
    } else {
        let keep = |i: usize, p: &travlab_core::infer::Prediction| {
            if i == 0 && log.is_some() {
                first = Some(p.clone());
            }
        };
        Some(evaluate_with(&set, Some(&trainer.model), keep)?)
    };
    if let (Some(mut l), Some(last)) = (log, last_report) {
        if let Err(e) = l.final_prediction(first.as_ref(), &trainer.model, &last) {
            eprintln!("rerun: {e:#}");
        }
        let (overhead, predicted) = (l.overhead(), l.predicted.len());
        match l.finish() {
            Ok(()) => eprintln!(
                "rerun: logged {predicted} eval-scene predictions; logging took {:.1} % of the run",
                100.0 * overhead
            ),
            Err(e) => eprintln!("{e:#}"),
        }
    }
    if let Some(metrics) = metrics {
        let what = format!("model {} ({})", out.display(), config.objective.name());
        super::eval::print_metrics(&metrics, &what, &set);
    }
    Ok(())
}

/// The recording of a run, where `--rerun`, `--connect` or `--rrd` ask for
/// one: a sink that does not open is one line, and training goes on.
fn open_log(args: &TrainArgs, set: &SceneSet, out: &Path) -> Option<TrainingLog> {
    if !args.rerun.any() {
        return None;
    }
    let eval = match set.scenes(Role::Eval).first() {
        Some(path) => match set.load(path, Role::Eval) {
            Ok(file) => Some((recording::scene_name(path), file.scene)),
            Err(e) => {
                eprintln!("rerun: {e}; the recording has no eval scene");
                None
            }
        },
        None => None,
    };
    let roots: Vec<String> = eval.iter().map(|(n, _)| recording::scene_root(n)).collect();
    let bp = recording::blueprint(&roots, Layout::Training, LabelsAre::Truth);
    let opened = recording::open(&args.rerun, &format!("train {}", out.display()), bp);
    for e in &opened.failed {
        eprintln!("{e:#}; training goes on without it");
    }
    let stream = opened.stream?;
    match TrainingLog::new(stream, eval) {
        Ok(l) => Some(l),
        Err(e) => {
            eprintln!("rerun: {e:#}; training goes on without the recording");
            None
        }
    }
}
