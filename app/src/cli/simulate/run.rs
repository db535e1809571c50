//! One simulated run (a strategy and a seed): rounds of strokes, each
//! followed by a fine-tune and the held-out scores, kept round by round.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use travlab_core::infer::{Prediction, Watch, predict_with};
use travlab_core::metrics::Confusion;
use travlab_core::simulate::{Brushed, Scan, Strategy};
use travlab_core::train::Model;
use travlab_core::{Label, Scene};

use super::scans::{Replay, TruthScan};
use super::state::{Progress, Record, RunDir};
use crate::training::data::data_from_scenes;
use crate::training::start::fine_tune_from;

/// What makes two runs comparable; a run found with other settings is not
/// resumed. More `--rounds` go on where a run of every scan together
/// stopped; a sequence's scans behind it are not brushed again, so there
/// the rounds are part of the settings.
#[derive(Debug, Serialize)]
pub struct Settings {
    pub scenes: String,
    pub scans: Vec<String>,
    pub model: String,
    #[serde(skip)]
    pub rounds: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sequence_rounds: Option<usize>,
    pub strokes: usize,
    pub tune_steps: usize,
    pub sequence: bool,
    pub target: f64,
    pub sectors: usize,
    pub with: Option<String>,
    /// The text of the configuration laid over the model's.
    pub config: Option<String>,
}

impl Settings {
    /// Whether settings kept as text are these: paths compared as the
    /// files they name (`./sample_scenes/` is `sample_scenes`), the rest
    /// as written.
    pub fn same_as(&self, stored: &str) -> bool {
        let (Ok(now), Ok(then)) = (
            serde_json::to_value(self),
            serde_json::from_str::<serde_json::Value>(stored),
        ) else {
            return false;
        };
        let (Some(now), Some(then)) = (now.as_object(), then.as_object()) else {
            return false;
        };
        let keys = |m: &serde_json::Map<String, serde_json::Value>| -> Vec<String> {
            m.keys().cloned().collect()
        };
        keys(now) == keys(then)
            && now.iter().all(|(k, a)| {
                let b = &then[k];
                match (k.as_str(), a.as_str(), b.as_str()) {
                    ("scenes" | "model" | "with", Some(a), Some(b)) => same_path(a, b),
                    _ => a == b,
                }
            })
    }
}

/// Two paths naming one file or folder (as text where either is missing).
fn same_path(a: &str, b: &str) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => Path::new(a).components().eq(Path::new(b).components()),
    }
}

/// The run's moving parts: the scans being brushed and the model.
struct Sim<'a> {
    scans: &'a [TruthScan],
    with: &'a Replay,
    sims: Vec<Scan>,
    model: Model,
    strategy: Strategy,
    seed: u64,
    settings: &'a Settings,
    /// The fine-tunes' starting rate: where the model's own run ended.
    learning_rate: f64,
}

/// Runs (or goes on with) `strategy` at `seed` into `out/STRATEGY-sSEED`.
pub fn simulate(
    out: &Path,
    settings: &Settings,
    scans: &[TruthScan],
    with: &Replay,
    start: &Model,
    strategy: Strategy,
    seed: u64,
) -> Result<()> {
    let name = format!("{}-s{seed}", strategy.name());
    let dir = RunDir {
        dir: out.join(&name),
    };
    std::fs::create_dir_all(&dir.dir)?;
    let text = serde_json::to_string(settings)?;
    let mut sims: Vec<Scan> = scans
        .iter()
        .map(|s| {
            Scan::new(
                s.scene.positions_m.clone(),
                s.scene.labels.clone(),
                settings.sectors,
                0,
            )
        })
        .collect();
    for (scan, truth) in sims.iter().zip(scans) {
        let count = |work: bool, class: Label| {
            (0..scan.len())
                .filter(|&i| scan.work[i] == work && scan.truth[i] == class)
                .count()
        };
        for (work, part) in [(true, "brushed"), (false, "scored")] {
            if count(work, Label::Positive) == 0 || count(work, Label::Negative) == 0 {
                bail!(
                    "{}: its {part} half ({} of {} sectors) lacks ground truth of one class; the simulation needs both classes in both halves",
                    truth.name,
                    settings.sectors.div_ceil(2),
                    settings.sectors
                );
            }
        }
    }
    let (progress, model) = match dir.load(|stored| settings.same_as(stored))? {
        Some((progress, model, labels)) => {
            let lengths: Vec<usize> = scans.iter().map(|s| s.scene.len()).collect();
            if progress.lengths != lengths {
                bail!(
                    "{}: its scans had other point counts; use another --out or remove it",
                    dir.dir.display()
                );
            }
            for ((scan, labels), &strokes) in sims.iter_mut().zip(labels).zip(&progress.strokes) {
                scan.restore(labels, strokes);
            }
            (progress, model)
        }
        None => {
            let progress = Progress {
                settings: text,
                records: Vec::new(),
                strokes: vec![0; scans.len()],
                lengths: scans.iter().map(|s| s.scene.len()).collect(),
                scan: 0,
            };
            (progress, deep_copy(start)?)
        }
    };
    let last = progress.records.last().map(|r| r.round);
    match last {
        Some(r) if !settings.sequence && r >= settings.rounds => {
            eprintln!("{name}: all {r} rounds are here; kept");
        }
        Some(r) => eprintln!("{name}: going on after round {r}"),
        None => {}
    }
    let mut sim = Sim {
        scans,
        with,
        sims,
        model,
        strategy,
        seed,
        settings,
        learning_rate: start.config.fine_tune_defaults().1,
    };
    if settings.sequence {
        sim.sequence(&dir, progress, &name)
    } else {
        sim.together(&dir, progress, &name)
    }
}

/// Each scan's share of a round's `strokes`: they go round the scans that
/// still have evident points to brush, so a scan brushed out gives its
/// share to the rest.
fn stroke_shares(open: &[bool], round: usize, strokes: usize) -> Vec<usize> {
    let at: Vec<usize> = (0..open.len()).filter(|&j| open[j]).collect();
    let mut shares = vec![0; open.len()];
    if at.is_empty() {
        return shares;
    }
    for s in 0..strokes {
        shares[at[(round * strokes + s) % at.len()]] += 1;
    }
    shares
}

/// A model of its own (a clone shares its variables).
fn deep_copy(model: &Model) -> Result<Model> {
    let files = model.to_bytes()?;
    Ok(Model::from_bytes(&files, Path::new("."))?)
}

impl Sim<'_> {
    /// Every scan brushed together: the round's strokes shared among them,
    /// the held-out halves scored as one.
    fn together(&mut self, dir: &RunDir, mut progress: Progress, name: &str) -> Result<()> {
        let all: Vec<usize> = (0..self.scans.len()).collect();
        let mut preds: Option<Vec<Prediction>> = None;
        for round in progress.records.len()..=self.settings.rounds {
            let t = Instant::now();
            let mut brushed = Brushed::default();
            if round > 0 {
                let before = match preds.take() {
                    Some(p) => p,
                    None => self.predict(&all)?,
                };
                let shares = stroke_shares(
                    &self.sims.iter().map(Scan::can_brush).collect::<Vec<_>>(),
                    round,
                    self.settings.strokes,
                );
                // What a scan could not brush (it ran out of evident
                // points mid-round) goes to the next scan, once round.
                let mut left = 0;
                for (j, pred) in before.iter().enumerate() {
                    let k = shares[j] + left;
                    let mut rng = self.rng(j, round);
                    let b = self.sims[j].round(self.strategy, Some(pred), k, &mut rng);
                    left = k - b.strokes;
                    brushed.add(&b);
                }
                for (j, pred) in before.iter().enumerate() {
                    if left == 0 {
                        break;
                    }
                    if !self.sims[j].can_brush() {
                        continue;
                    }
                    let mut rng = self.rng(j, round + self.settings.rounds + 1);
                    let b = self.sims[j].round(
                        self.strategy.strokes_only(),
                        Some(pred),
                        left,
                        &mut rng,
                    );
                    left -= b.strokes;
                    brushed.add(&b);
                }
                self.tune(&all)?;
            }
            let after = self.predict(&all)?;
            let mut c = Confusion::default();
            for (j, p) in after.iter().enumerate() {
                c = c.merged(&self.sims[j].score(p));
            }
            let record = self.record(None, round, brushed, &all, &c, t.elapsed().as_secs_f64());
            self.keep(dir, &mut progress, record, name)?;
            preds = Some(after);
        }
        Ok(())
    }

    /// The scans one after another: each brushed until its held-out mIoU
    /// reaches the target (or the rounds run out), the model and every
    /// label carried to the next, and fine-tunes on all labelled so far.
    fn sequence(&mut self, dir: &RunDir, mut progress: Progress, name: &str) -> Result<()> {
        while progress.scan < self.scans.len() {
            let j = progress.scan;
            let done: Vec<&Record> = progress
                .records
                .iter()
                .filter(|r| r.scan == Some(j))
                .collect();
            let mut round = done.len();
            let mut reached = done.last().is_some_and(|r| r.miou >= self.settings.target);
            let mut pred: Option<Prediction> = None;
            let seen: Vec<usize> = (0..=j).collect();
            while !reached && round <= self.settings.rounds {
                let t = Instant::now();
                let mut brushed = Brushed::default();
                if round > 0 {
                    let before = match pred.take() {
                        Some(p) => p,
                        None => self.predict(&[j])?.remove(0),
                    };
                    let mut rng = self.rng(j, round);
                    brushed = self.sims[j].round(
                        self.strategy,
                        Some(&before),
                        self.settings.strokes,
                        &mut rng,
                    );
                    self.tune(&seen)?;
                }
                let after = self.predict(&[j])?.remove(0);
                let c = self.sims[j].score(&after);
                let record =
                    self.record(Some(j), round, brushed, &[j], &c, t.elapsed().as_secs_f64());
                reached = record.miou >= self.settings.target;
                self.keep(dir, &mut progress, record, name)?;
                pred = Some(after);
                round += 1;
            }
            progress.scan += 1;
            self.save(dir, &progress)?;
        }
        Ok(())
    }

    fn rng(&self, scan: usize, round: usize) -> ChaCha8Rng {
        let key = self
            .seed
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .wrapping_add(((scan as u64) << 32) | round as u64);
        ChaCha8Rng::seed_from_u64(key)
    }

    /// The model's predictions of the scans `which` (with embeddings when
    /// the strategy grows strokes).
    fn predict(&self, which: &[usize]) -> Result<Vec<Prediction>> {
        which
            .iter()
            .map(|&j| {
                let scene = &self.scans[j].scene;
                let mut go_on = |_: usize, _: usize| true;
                let watch = Watch {
                    embeddings: self.strategy.needs_embeddings(),
                    progress: &mut go_on,
                };
                predict_with(
                    &self.model,
                    &scene.positions_m,
                    scene.intensity.as_deref(),
                    watch,
                )
                .with_context(|| format!("{}: inference failed", self.scans[j].name))?
                .ok_or_else(|| anyhow!("inference was cancelled"))
            })
            .collect()
    }

    /// Fine-tunes the model on the labelled points of the scans `which`:
    /// each whole scan is a support scene with the brushed half's labels
    /// (the held-out half unlabelled, as the unbrushed rest of a scan is in
    /// the app) and, unlabelled, a query scene; with the `--with` set's
    /// scenes. A half cut out of a scan would not do: its patches reach
    /// across the missing sectors, and the batch-norm statistics taken from
    /// them broke the model on the whole scan (0.817 to 0.48 on the
    /// sequence's first scan with no step at all).
    fn tune(&mut self, which: &[usize]) -> Result<()> {
        let (mut query, mut support) = (Vec::new(), Vec::new());
        for &j in which {
            let sim = &self.sims[j];
            let mut s: Scene = self.scans[j].scene.clone();
            s.labels = sim.learnable_labels();
            s.traversability = None;
            s.class_ids = None;
            if s.labels.iter().all(|&l| l == Label::Unlabeled) {
                continue;
            }
            let mut q = s.clone();
            q.labels = vec![Label::Unlabeled; q.len()];
            let name = self.scans[j].name.clone();
            query.push((name.clone(), q));
            support.push((name, s));
        }
        if support.is_empty() {
            return Ok(());
        }
        query.extend(self.with.query.iter().cloned());
        support.extend(self.with.support.iter().cloned());
        let mut model = deep_copy(&self.model)?;
        model.config.steps_per_epoch = self.settings.tune_steps;
        let (mut trainer, _) = fine_tune_from(model, 1, self.learning_rate, &|config| {
            data_from_scenes(
                query.clone(),
                support.clone(),
                config,
                "the simulation's scans",
            )
        })?;
        while !trainer.done() {
            trainer
                .step()
                .map_err(|e| anyhow!("fine-tune failed: {e}"))?;
        }
        self.model = trainer.model;
        Ok(())
    }

    fn record(
        &self,
        scan: Option<usize>,
        round: usize,
        brushed: Brushed,
        which: &[usize],
        c: &Confusion,
        seconds: f64,
    ) -> Record {
        Record {
            strategy: self.strategy.name().to_string(),
            seed: self.seed,
            scan,
            round,
            strokes: which.iter().map(|&j| self.sims[j].strokes()).sum(),
            labelled: which.iter().map(|&j| self.sims[j].labelled()).sum(),
            brushed,
            wrong: which.iter().map(|&j| self.sims[j].wrong()).sum(),
            miou: c.miou(),
            iou_positive: c.iou_positive(),
            iou_negative: c.iou_negative(),
            points: c.points(),
            seconds,
        }
    }

    /// Records a finished round, saves the state and says so.
    fn keep(
        &self,
        dir: &RunDir,
        progress: &mut Progress,
        record: Record,
        name: &str,
    ) -> Result<()> {
        let scan = record
            .scan
            .map(|j| format!(" scan {}/{}", j + 1, self.scans.len()))
            .unwrap_or_default();
        eprintln!(
            "{name}{scan} round {}: {} strokes, {} labelled ({} wrong), held-out mIoU {:.3} ({:.1} s)",
            record.round,
            record.strokes,
            record.labelled,
            record.wrong,
            record.miou,
            record.seconds
        );
        progress.records.push(record);
        self.save(dir, progress)
    }

    fn save(&self, dir: &RunDir, progress: &Progress) -> Result<()> {
        let mut p = progress.clone();
        p.strokes = self.sims.iter().map(Scan::strokes).collect();
        let labels: Vec<&[Label]> = self.sims.iter().map(|s| s.labels.as_slice()).collect();
        dir.save(&p, &self.model, &labels)
    }
}

#[cfg(test)]
mod tests {
    use super::{Settings, stroke_shares};

    #[test]
    fn settings_compare_paths_as_files() {
        let settings = |scenes: &str, strokes| Settings {
            scenes: scenes.into(),
            scans: vec!["a.ply".into()],
            model: "sample_scenes/model".into(),
            rounds: 3,
            sequence_rounds: None,
            strokes,
            tune_steps: 20,
            sequence: false,
            target: 0.9,
            sectors: 8,
            with: None,
            config: None,
        };
        let dir = std::env::temp_dir().join(format!("travlab-settings-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("set")).unwrap();
        let plain = dir.join("set").display().to_string();
        let stored = serde_json::to_string(&settings(&plain, 4)).unwrap();
        let dotted = format!("{}/./set/", dir.display());
        assert!(settings(&dotted, 4).same_as(&stored));
        assert!(!settings(&dotted, 5).same_as(&stored));
        let other = dir.join("other").display().to_string();
        assert!(!settings(&other, 4).same_as(&stored));
        assert!(!settings(&plain, 4).same_as("{not json"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn strokes_go_round_the_scans_left_to_brush() {
        // Every scan open: round 1 of 3 strokes on 2 scans starts at scan 1.
        assert_eq!(stroke_shares(&[true, true], 1, 3), vec![1, 2]);
        // A scan brushed out gives its share to the others.
        assert_eq!(stroke_shares(&[true, false, true], 0, 4), vec![2, 0, 2]);
        assert_eq!(stroke_shares(&[false, false], 2, 4), vec![0, 0]);
        assert_eq!(
            stroke_shares(&[true, false, true], 5, 3)
                .iter()
                .sum::<usize>(),
            3
        );
    }
}
