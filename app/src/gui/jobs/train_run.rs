//! A training run as the panel holds and draws it: its progress, its
//! reports, the loss curves and the eval figures before and after.

use std::path::PathBuf;

use eframe::egui;
use egui_plot::{Legend, Line, Plot, PlotPoints};
use travlab_core::metrics::Metrics;
use travlab_core::train::StepReport;

use crate::gui::jobs::Job;
use crate::gui::jobs::predict_work::ModelSource;
use crate::gui::jobs::train_work::TrainEvent;
use crate::gui::platform;

/// A run started from the panel: in flight, or the last one.
pub struct TrainRun {
    pub fine_tune: bool,
    /// The model folder; `None` in a browser, where the model is `model`.
    pub out: Option<PathBuf>,
    /// The trained model's files, where there is no folder.
    pub model: Option<travlab_core::train::ModelFiles>,
    pub job: Option<Job<TrainEvent>>,
    pub paused: bool,
    pub status: String,
    pub total_steps: usize,
    pub steps_per_epoch: usize,
    pub reports: Vec<StepReport>,
    /// Each report's step time where it ran.
    pub step_seconds: Vec<f64>,
    pub before: Option<Metrics>,
    pub after: Option<Metrics>,
    /// When the step rate was last measured from (the platform's
    /// milliseconds), and the steps done then.
    pub(crate) rate_origin: Option<(f64, usize)>,
    /// How it ended, when it has.
    pub ended: Option<Result<String, String>>,
}

/// What a run's events since the last frame mean to the app: lines for
/// the message log, and the model a finished run made.
#[derive(Debug, Default)]
pub struct TrainNews {
    pub notes: Vec<Result<String, String>>,
    pub finished: Option<ModelSource>,
}

impl TrainRun {
    /// Takes the job's events into the run (progress, reports, how it
    /// ended); what the app should hear of them.
    pub fn take_events(&mut self) -> TrainNews {
        let mut news = TrainNews::default();
        let Some(job) = &mut self.job else {
            return news;
        };
        let events = job.poll();
        if events.is_empty() && job.is_finished() && self.ended.is_none() {
            if job.was_cancelled() {
                let text = "cancelled".to_string();
                self.ended = Some(Ok(text.clone()));
                news.notes.push(Ok(format!("training {text}")));
            } else {
                let e = "the training worker stopped".to_string();
                self.ended = Some(Err(e.clone()));
                news.notes.push(Err(format!("training: {e}")));
            }
        }
        for event in events {
            self.take_event(event, &mut news);
        }
        if self.ended.is_some() {
            self.job = None;
            self.status = "done".into();
        }
        news
    }

    fn take_event(&mut self, event: TrainEvent, news: &mut TrainNews) {
        match event {
            TrainEvent::Status(s) => self.status = s,
            TrainEvent::Started {
                total_steps,
                steps_per_epoch,
            } => {
                self.total_steps = total_steps;
                self.steps_per_epoch = steps_per_epoch.max(1);
                self.status = "training".into();
                self.rate_origin = Some((platform::now_ms(), 0));
            }
            TrainEvent::Step { report, seconds } => {
                self.reports.push(*report);
                self.step_seconds.push(seconds);
            }
            TrainEvent::Before(m) => self.before = Some(m),
            TrainEvent::After(m) => self.after = Some(m),
            TrainEvent::Finished { out, model, secs } => {
                let text = match &out {
                    Some(o) => format!(
                        "trained in {}; model in {}",
                        duration_text(secs),
                        o.display()
                    ),
                    None => format!(
                        "trained in {}; Download model saves it",
                        duration_text(secs)
                    ),
                };
                self.ended = Some(Ok(text.clone()));
                news.notes.push(Ok(text));
                self.model = model.clone();
                news.finished = match (out, model) {
                    (Some(o), _) => Some(ModelSource::Dir(o)),
                    (None, Some(files)) => Some(ModelSource::Files {
                        name: "the model trained here".into(),
                        files,
                    }),
                    (None, None) => None,
                };
            }
            TrainEvent::Cancelled { out, epoch } => {
                let text = match out {
                    Some(o) => format!(
                        "cancelled in epoch {}; the last epoch's checkpoint is in {}",
                        epoch + 1,
                        o.join("checkpoint").display()
                    ),
                    None => format!("cancelled in epoch {}", epoch + 1),
                };
                self.ended = Some(Ok(text.clone()));
                news.notes.push(Ok(text));
            }
            TrainEvent::Failed(e) => {
                self.ended = Some(Err(e.clone()));
                news.notes.push(Err(format!("training: {e}")));
            }
        }
    }

    /// A run just started.
    pub fn new(fine_tune: bool, out: Option<PathBuf>, job: Job<TrainEvent>) -> TrainRun {
        TrainRun {
            fine_tune,
            out,
            model: None,
            job: Some(job),
            paused: false,
            status: "starting…".into(),
            total_steps: 0,
            steps_per_epoch: 1,
            reports: Vec::new(),
            step_seconds: Vec::new(),
            before: None,
            after: None,
            rate_origin: None,
            ended: None,
        }
    }

    /// Where the model goes: its folder, or "the page" in a browser.
    pub fn out_text(&self) -> String {
        self.out
            .as_ref()
            .map_or("this page (Download model saves it)".into(), |o| {
                o.display().to_string()
            })
    }

    pub fn running(&self) -> bool {
        self.job.is_some()
    }

    pub fn steps_done(&self) -> usize {
        self.reports.last().map_or(0, |r| r.step)
    }

    /// "epoch 3/30, step 17/180, 41 s left".
    pub fn progress_text(&self) -> String {
        let done = self.steps_done();
        let per = self.steps_per_epoch.max(1);
        let epochs = self.total_steps.div_ceil(per);
        let epoch = (done / per + 1).min(epochs.max(1));
        let mut text = format!("epoch {epoch}/{epochs}, step {done}/{}", self.total_steps);
        if let Some((t0, s0)) = self.rate_origin
            && done > s0
            && !self.paused
        {
            let per_step = (crate::gui::platform::now_ms() - t0) / 1000.0 / (done - s0) as f64;
            let left = per_step * (self.total_steps.saturating_sub(done)) as f64;
            text += &format!(", ETA {}", duration_text(left));
        }
        text
    }
}

pub(crate) fn duration_text(secs: f64) -> String {
    let s = secs.round() as u64;
    if s >= 60 {
        format!("{} min {:02} s", s / 60, s % 60)
    } else {
        format!("{s} s")
    }
}

/// Every loss term by step; the empty proxies at each epoch's end.
pub(crate) fn loss_plot(ui: &mut egui::Ui, reports: &[StepReport]) {
    let series = |f: fn(&StepReport) -> f64| -> PlotPoints<'static> {
        reports
            .iter()
            .map(|r| [r.step as f64, f(r)])
            .collect::<Vec<_>>()
            .into()
    };
    Plot::new("losses")
        .height(170.0)
        .legend(Legend::default())
        .x_axis_label("step")
        .show(ui, |plot| {
            plot.line(Line::new("total", series(|r| r.loss)));
            plot.line(Line::new("regression", series(|r| r.regression)));
            plot.line(Line::new("segmentation", series(|r| r.segmentation)));
            plot.line(Line::new("unlabeled", series(|r| r.unlabeled)));
            plot.line(Line::new("regulariser", series(|r| r.regulariser)));
        });
    let empty: Vec<[f64; 2]> = reports
        .iter()
        .filter(|r| r.epoch_end)
        .map(|r| [r.step as f64, r.empty_proxies as f64])
        .collect();
    Plot::new("empty proxies")
        .height(90.0)
        .legend(Legend::default())
        .x_axis_label("step")
        .show(ui, |plot| {
            plot.line(Line::new("empty proxies", PlotPoints::from(empty)));
        });
}

/// `travlab eval`'s figures on the set's eval scenes, before and after.
pub(crate) fn metrics_ui(ui: &mut egui::Ui, run: &TrainRun) {
    if run.before.is_none() && run.after.is_none() {
        return;
    }
    ui.strong("Eval scenes (travlab eval)");
    egui::Grid::new("eval figures")
        .striped(true)
        .show(ui, |ui| {
            for head in ["", "mIoU", "IoU traversable", "IoU not traversable", "TPE"] {
                ui.label(head);
            }
            ui.end_row();
            for (name, m) in [("before", &run.before), ("after", &run.after)] {
                let Some(m) = m else { continue };
                ui.label(name);
                ui.label(format!("{:.3}", m.miou));
                ui.label(format!("{:.3}", m.iou_positive));
                ui.label(format!("{:.3}", m.iou_negative));
                ui.label(m.tpe.map_or("-".into(), |t| format!("{t:.3}")));
                ui.end_row();
            }
            if let (Some(b), Some(a)) = (&run.before, &run.after) {
                ui.label("change");
                ui.label(format!("{:+.3}", a.miou - b.miou));
                ui.end_row();
            }
        });
}
