//! Every background job the app runs, in one place the shell owns: the
//! files being read, the scene list's label counts, the model's runs on a
//! scene and the training run. The shell polls them once a frame
//! ([`Jobs::poll`]); what they said comes back as [`JobNews`], which the
//! shell applies as commands at the frame's end.

use std::path::PathBuf;

use eframe::egui;

use crate::gui::jobs::Job;
use crate::gui::jobs::decode_queue::{Decoding, Read};
use crate::gui::jobs::predict_runner::{Finished, ModelRunner};
use crate::gui::jobs::train_run::{TrainNews, TrainRun};
use crate::gui::workspace::scene_list::Counts;

/// The jobs, by name.
#[derive(Default)]
pub struct Jobs {
    /// Files being read into scenes, in workers.
    pub decoding: Decoding,
    /// Counting the scene list's labels from its files.
    pub(crate) counting: Option<Job<(PathBuf, Counts)>>,
    /// The model's runs on the open scene.
    pub(crate) model: ModelRunner,
    /// The training or fine-tuning run the training panel started.
    pub training: Option<TrainRun>,
}

/// What a job said since the last frame.
pub enum JobNews {
    /// A file read into a scene (or not), and what it was read for.
    Read(Read),
    /// A scene list file's label counts.
    Counted(PathBuf, Counts),
    /// The model's run on a scene ended.
    Predicted(Finished),
    /// The training run's progress was taken in; what the app should hear.
    Trained(TrainNews),
}

impl std::fmt::Debug for JobNews {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            JobNews::Read((path, _, scene)) => {
                write!(f, "Read({}, ok: {})", path.display(), scene.is_ok())
            }
            JobNews::Counted(path, _) => write!(f, "Counted({})", path.display()),
            JobNews::Predicted(done) => write!(f, "Predicted({})", done.source.display()),
            JobNews::Trained(news) => write!(f, "Trained({news:?})"),
        }
    }
}

impl Jobs {
    /// The names of the jobs in flight, in the order they are polled.
    pub fn running(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        if self.decoding.is_busy() {
            names.push("reading files");
        }
        if self.counting.as_ref().is_some_and(|j| !j.is_finished()) {
            names.push("counting labels");
        }
        if self.model.running() {
            names.push("running the model");
        }
        if self.training.as_ref().is_some_and(TrainRun::running) {
            names.push("training");
        }
        names
    }

    /// Polls every job once; what they said, in the order above. `wake`
    /// is woken when a job has more to say.
    pub fn poll(&mut self, wake: &egui::Context) -> Vec<JobNews> {
        let mut news: Vec<JobNews> = self
            .decoding
            .poll(wake)
            .into_iter()
            .map(JobNews::Read)
            .collect();
        if let Some(job) = &mut self.counting {
            news.extend(job.poll().into_iter().map(|(p, c)| JobNews::Counted(p, c)));
        }
        if self.model.running() {
            wake.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if let Some(done) = self.model.poll() {
            news.push(JobNews::Predicted(done));
        }
        if let Some(run) = &mut self.training {
            let trained = run.take_events();
            if !trained.notes.is_empty() || trained.finished.is_some() {
                news.push(JobNews::Trained(trained));
            }
        }
        news
    }
}
