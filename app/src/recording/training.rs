//! A training run on the `step` timeline: every loss term, the learning
//! rate and the empty proxies each step; at each epoch's end the bank's
//! health, the bank itself and a prediction of one eval scene, so the
//! segmentation is seen forming.

use std::time::{Duration, Instant};

use anyhow::{Result, anyhow};
use rerun::{RecordingStream, Scalars, SeriesLines};
use travlab_core::Scene;
use travlab_core::infer::{Prediction, predict};
use travlab_core::train::{Model, StepReport};

use super::bank::{log_bank, log_health};
use super::scene::{LabelsAre, SceneViews, Timing};
use crate::bank::{BankView, Occupancy};

/// The share of training time that logging may take: the eval scene's
/// prediction is skipped at an epoch's end when it would go over (the
/// SDK's own threads take about as much again on 2 cores).
pub const BUDGET: f64 = 0.025;

struct EvalScene {
    views: SceneViews,
    scene: Scene,
}

pub struct TrainingLog {
    rec: RecordingStream,
    eval: Option<EvalScene>,
    started: Instant,
    /// Time spent logging, predictions included.
    spent: Duration,
    /// The last prediction's time, to foresee the next.
    predict_cost: Duration,
    occupancy: Option<Occupancy>,
    /// Epochs whose eval scene was predicted.
    pub predicted: Vec<usize>,
}

const LOSSES: [(&str, &str); 5] = [
    ("loss/total", "loss"),
    ("loss/regression", "Lreg"),
    ("loss/segmentation", "segmentation"),
    ("loss/unlabeled", "Lu"),
    ("loss/regulariser", "regulariser"),
];

impl TrainingLog {
    /// Starts the log; `eval` is the eval scene predicted each epoch (its
    /// name and scene), logged with its ground truth at step 0.
    pub fn new(rec: RecordingStream, eval: Option<(String, Scene)>) -> Result<TrainingLog> {
        for (path, name) in LOSSES {
            rec.log_static(path, &SeriesLines::new().with_names([name]))?;
        }
        rec.set_time_sequence("step", 0);
        rec.set_time_sequence("epoch", 0);
        let eval = match eval {
            Some((name, scene)) => {
                let mut views = SceneViews::new(&name, scene.positions_m.clone(), Timing::Timed);
                views.log_contexts(&rec)?;
                views.log_labels(&rec, &scene.labels, LabelsAre::Truth)?;
                Some(EvalScene { views, scene })
            }
            None => None,
        };
        Ok(TrainingLog {
            rec,
            eval,
            started: Instant::now(),
            spent: Duration::ZERO,
            predict_cost: Duration::ZERO,
            occupancy: None,
            predicted: Vec::new(),
        })
    }

    fn at(&self, r: &StepReport) {
        self.rec.set_time_sequence("step", r.step as i64);
        self.rec.set_time_sequence("epoch", r.epoch as i64 + 1);
    }

    /// The step's scalars; at an epoch's end also the bank and, within
    /// [`BUDGET`], the eval scene's prediction. At the last epoch
    /// (`last`) the prediction waits for [`TrainingLog::final_prediction`]:
    /// the run's own evaluation makes it.
    pub fn step(&mut self, r: &StepReport, model: &Model, last: bool) -> Result<()> {
        let t0 = Instant::now();
        self.at(r);
        let values = [
            r.loss,
            r.regression,
            r.segmentation,
            r.unlabeled,
            r.regulariser,
        ];
        for ((path, _), v) in LOSSES.iter().zip(values) {
            self.rec.log(*path, &Scalars::single(v))?;
        }
        self.rec
            .log("train/learning_rate", &Scalars::single(r.learning_rate))?;
        if r.epoch_end {
            self.epoch_end(r, model, last)?;
        }
        self.spent += t0.elapsed();
        Ok(())
    }

    fn epoch_end(&mut self, r: &StepReport, model: &Model, last: bool) -> Result<()> {
        self.rec.log(
            "train/empty_proxies",
            &Scalars::single(r.empty_proxies as f64),
        )?;
        if let Some(h) = &r.bank {
            log_health(&self.rec, h, Some(r.reinitialised))?;
        }
        // Distinct proxies right after a re-initialisation: it must not lower them.
        if let Some(h) = &r.bank_after_reinit {
            for (class, c) in [("positive", &h.positive), ("negative", &h.negative)] {
                self.rec.log(
                    format!("health/distinct_after_reinit/{class}"),
                    &Scalars::single(c.distinct as f64),
                )?;
            }
        }
        let elapsed = self.started.elapsed().as_secs_f64();
        let affordable = (self.spent + self.predict_cost).as_secs_f64() <= BUDGET * elapsed;
        if let Some(eval) = &self.eval
            && affordable
            && !last
        {
            let t0 = Instant::now();
            let s = &eval.scene;
            let pred = predict(model, &s.positions_m, s.intensity.as_deref())
                .map_err(|e| anyhow!("predicting the eval scene: {e}"))?;
            self.predict_cost = t0.elapsed();
            self.log_prediction(&pred, model, r.epoch)?;
        }
        if !last {
            self.log_bank(model)?;
        }
        Ok(())
    }

    fn log_prediction(&mut self, pred: &Prediction, model: &Model, epoch: usize) -> Result<()> {
        let per_class = model.bank().map(|b| b.config.per_class);
        if let Some(eval) = &mut self.eval {
            eval.views.log_prediction(&self.rec, pred, per_class)?;
            self.predicted.push(epoch);
        }
        if let Some(k) = per_class {
            self.occupancy = Some(Occupancy::of(pred, 2 * k));
        }
        Ok(())
    }

    /// The last epoch's prediction of the eval scene (`None` for a set
    /// without one), made by the run's evaluation of the saved model, at
    /// the last step; then the bank.
    pub fn final_prediction(
        &mut self,
        pred: Option<&Prediction>,
        model: &Model,
        last: &StepReport,
    ) -> Result<()> {
        let t0 = Instant::now();
        self.at(last);
        if let Some(p) = pred {
            self.log_prediction(p, model, last.epoch)?;
        }
        self.log_bank(model)?;
        self.spent += t0.elapsed();
        Ok(())
    }

    fn log_bank(&mut self, model: &Model) -> Result<()> {
        if let Some(bank) = BankView::of(model)? {
            let occupancy = self
                .occupancy
                .clone()
                .unwrap_or_else(|| Occupancy::new(bank.proxies()));
            log_bank(&self.rec, &bank, &occupancy, Timing::Timed)?;
        }
        Ok(())
    }

    /// The share of the run's time that went to logging.
    pub fn overhead(&self) -> f64 {
        self.spent.as_secs_f64() / self.started.elapsed().as_secs_f64().max(1e-9)
    }

    /// Sends what is buffered and closes the sinks.
    pub fn finish(self) -> Result<()> {
        self.rec
            .flush_blocking()
            .map_err(|e| anyhow!("rerun: the recording could not be sent in full: {e}"))
    }
}
