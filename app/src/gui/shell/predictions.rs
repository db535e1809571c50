//! Running a model on the open scene in the background.

use std::path::PathBuf;

use crate::gui::jobs::predict_runner::Finished;
use crate::gui::jobs::predict_work::Predicted;
use crate::gui::panels::news::PanelNews;
use crate::gui::shell::TravlabApp;
use crate::gui::view::colors::ColorMode;

impl TravlabApp {
    pub(crate) fn cancel_model(&mut self) {
        self.jobs.model.cancel();
    }

    pub(crate) fn run_model(&mut self) {
        let Some(doc) = self.document() else { return };
        let positions = doc.scene.positions_m.clone();
        let intensity = doc.scene.intensity.clone();
        let source = doc.source.clone();
        let ctx = self.host.ctx.clone().unwrap_or_default();
        if let Err(e) = self.jobs.model.start(source, positions, intensity, &ctx) {
            self.error(format!("{e:#}"));
        } else {
            self.info("running the model…");
        }
    }

    /// The model's run on a scene ended: its prediction shown (where the
    /// scene is still open), its time said.
    pub(crate) fn take_prediction(&mut self, Finished { source, outcome }: Finished) {
        match outcome {
            Ok(None) => self.info("the model's run was cancelled"),
            Ok(Some(Predicted {
                prediction, secs, ..
            })) => {
                let Some(i) = self.workspace.find_source(&source) else {
                    return;
                };
                let r = prediction.resampling;
                self.workspace[i].prediction = Some(prediction);
                self.workspace[i].prediction_rev += 1;
                self.panels.hear(PanelNews::PredictionArrived {
                    id: i,
                    doc: &self.workspace[i],
                });
                let resampled = r
                    .how()
                    .map(|how| format!(" (denser than the model's points: {how})"))
                    .unwrap_or_default();
                self.info(format!("model ran in {secs:.1} s{resampled}"));
                self.jobs.model.last_run_s = Some(secs);
                if self.workspace.active() == Some(i) {
                    self.set_color_mode(ColorMode::Prediction);
                }
                self.prediction_arrived_for_accept(i);
                self.suggest_on_arrival(i);
            }
            Err(e) => self.error(format!("model: {e:#}")),
        }
    }
}

impl TravlabApp {
    /// The model folder "Run model" uses (default: `sample_scenes/model` when
    /// the app runs from the repository).
    pub fn set_model_dir(&mut self, dir: PathBuf) {
        self.jobs.model.dir = Some(dir);
        self.jobs.model.files = None;
    }

    /// Whether a prediction is being computed.
    pub fn model_running(&self) -> bool {
        self.jobs.model.running()
    }

    /// Patches done and in all of the prediction in flight.
    pub fn model_progress(&self) -> Option<(u32, u32)> {
        self.jobs.model.progress()
    }
}
