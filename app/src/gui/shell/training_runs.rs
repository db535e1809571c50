//! The shell's side of training: which set the panel trains on, starting,
//! pausing and cancelling a run, and taking its news each frame.

use std::fs;
use std::path::{Path, PathBuf};
use travlab_core::scene::Label;
use travlab_core::train::TrainConfig;
use travlab_core::{Scene, SceneSet};

use crate::gui::jobs::Job;
use crate::gui::jobs::predict_work::ModelSource;
use crate::gui::jobs::train_run::TrainNews;
use crate::gui::jobs::train_work::{TrainScenes, TrainWork};
use crate::gui::panels::context::PanelCtx;
use crate::gui::panels::news::PanelNews;
use crate::gui::panels::training::{TrainRun, free_model_dir, set_of};
use crate::gui::platform::{self, CAPS};
use crate::gui::shell::TravlabApp;
use crate::gui::workspace::DocId;

impl TravlabApp {
    /// The set the panel trains on: the open scene set, else the one the
    /// open scene belongs to.
    fn resolve_training_set(&mut self) {
        let key = match &self.sets.scene_list {
            Some(l) => Some(l.set.path.clone()),
            None => self.document().map(|d| d.source.clone()),
        };
        if key.is_none() || key == self.sets.training_resolved_for {
            return;
        }
        self.sets.training_resolved_for = key;
        let wanted = match &self.sets.scene_list {
            Some(l) => Some(l.set.path.clone()),
            None => self
                .document()
                .and_then(|d| set_of(&d.source))
                .map(|s| s.path),
        };
        let have = self.panels.training.set.as_ref().map(|s| s.path.clone());
        if wanted.is_none() || wanted == have {
            return;
        }
        let set = match &self.sets.scene_list {
            Some(l) => Some(l.set.clone()),
            None => wanted.and_then(|p| SceneSet::open(&p).ok()),
        };
        if let Some(set) = set {
            self.panels.hear(PanelNews::TrainingSet(set));
        }
    }

    /// The set's support scenes that are open, each with its document's
    /// index: they train as they are on screen, saved or not.
    fn open_support(&self) -> Vec<(PathBuf, DocId)> {
        let Some(set) = &self.panels.training.set else {
            return Vec::new();
        };
        let canon = |p: &Path| p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
        set.support
            .iter()
            .filter_map(|p| {
                let want = canon(p);
                let (i, _) = self
                    .workspace
                    .iter()
                    .find(|(_, d)| canon(&d.source) == want)?;
                Some((p.clone(), i))
            })
            .collect()
    }

    /// Starts a new run from the panel's settings (`fine_tune`: from the
    /// current model).
    pub fn start_training(&mut self, fine_tune: bool) {
        if self.jobs.training.as_ref().is_some_and(TrainRun::running) {
            self.info("a training run is in flight: cancel it first");
            return;
        }
        self.resolve_training_set();
        let from = if fine_tune {
            match self.jobs.model.source() {
                Some(d) => Some(d),
                None => {
                    self.error("nothing to fine-tune: train a model or choose one (Model…)");
                    return;
                }
            }
        } else {
            None
        };
        // Unsaved labels go to the autosave first: a failed run loses nothing.
        self.autosave_all();
        let p = &self.panels.training;
        let config = if fine_tune {
            TrainConfig {
                epochs: p.tune_epochs,
                learning_rate: p.tune_learning_rate,
                ..p.base.clone()
            }
        } else {
            TrainConfig {
                objective: p.objective,
                epochs: p.epochs,
                learning_rate: p.learning_rate,
                seed: p.seed,
                ..p.base.clone()
            }
        };
        if let Err(e) = config.validate() {
            self.error(e.to_string());
            return;
        }
        let planned = if CAPS.file_paths {
            self.set_scenes(fine_tune, from.as_ref())
        } else {
            self.page_scenes()
        };
        let (scenes, out, n) = match planned {
            Ok(p) => p,
            Err(e) => {
                self.error(e);
                return;
            }
        };
        let Some(ctx) = self.host.ctx.clone() else {
            return;
        };
        let work = TrainWork {
            config,
            from,
            scenes,
            out: out.clone(),
        };
        let run = TrainRun::new(fine_tune, out, Job::start(&ctx, &work));
        let into = run.out_text();
        self.jobs.training = Some(run);
        self.panels.hear(PanelNews::TrainingStarted);
        self.info(format!(
            "{} into {into} ({n} support scenes as on screen)",
            if fine_tune { "fine-tuning" } else { "training" },
        ));
    }

    /// The scene set's scenes, its open support scenes as on screen, and
    /// the model folder the run writes.
    fn set_scenes(
        &self,
        fine_tune: bool,
        from: Option<&ModelSource>,
    ) -> Result<(TrainScenes, Option<PathBuf>, usize), String> {
        let Some(set) = self.panels.training.set.clone() else {
            return Err("training needs a scene set: open one (a folder with scenes.toml)".into());
        };
        let on_screen: Vec<(PathBuf, Scene)> = self
            .open_support()
            .into_iter()
            .map(|(p, i)| (p, self.workspace[i].scene.clone()))
            .collect();
        let p = &self.panels.training;
        let out = if p.out == p.auto_out {
            let kind = if fine_tune {
                "finetune"
            } else {
                p.objective.name()
            };
            free_model_dir(&set, kind)
        } else {
            PathBuf::from(p.out.trim())
        };
        if out.as_os_str().is_empty() {
            return Err("choose an output folder for the model".into());
        }
        if let Some(ModelSource::Dir(d)) = from
            && d == &out
        {
            return Err("the fine-tuned model needs a folder of its own, not the model's".into());
        }
        fs::create_dir_all(&out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
        let n = on_screen.len();
        Ok((
            TrainScenes::Set {
                path: set.path.clone(),
                on_screen,
            },
            Some(out),
            n,
        ))
    }

    /// In a browser: the query scenes (the bundled sample's, or the opened
    /// scene set's), the set's support scenes, and every open scene with
    /// labels as a support scene (in place of its file's, as on the
    /// desktop); the model comes back to the page.
    fn page_scenes(&self) -> Result<(TrainScenes, Option<PathBuf>, usize), String> {
        let query = self.panels.training.page_query.clone();
        if query.is_empty() {
            return Err(if self.panels.training.set.is_some() {
                "the scene set's query scenes have not been read yet: try again in a moment".into()
            } else {
                "the sample's query scenes have not arrived yet: try again in a moment".into()
            });
        }
        let on_screen: Vec<(String, Scene)> = self
            .workspace
            .iter()
            .filter(|(_, d)| d.scene.labels.iter().any(|l| *l != Label::Unlabeled))
            .map(|(_, d)| (d.name(), d.scene.clone()))
            .collect();
        let open: Vec<String> = self
            .workspace
            .iter()
            .map(|(_, d)| d.source.display().to_string())
            .collect();
        let support: Vec<(String, Scene)> = self
            .panels
            .training
            .page_support
            .iter()
            .filter(|(name, _)| !open.contains(name))
            .cloned()
            .chain(on_screen)
            .collect();
        if support.is_empty() {
            return Err(
                "nothing to learn from: brush some traversable and non-traversable points first"
                    .into(),
            );
        }
        let n = support.len();
        Ok((TrainScenes::Given { query, support }, None, n))
    }

    pub fn pause_training(&mut self, paused: bool) {
        if let Some(run) = &mut self.jobs.training
            && let Some(job) = &run.job
        {
            job.set_paused(paused);
            run.paused = paused;
            if !paused {
                run.rate_origin = Some((platform::now_ms(), run.steps_done()));
            }
        }
    }

    pub fn cancel_training(&mut self) {
        if let Some(job) = self.jobs.training.as_ref().and_then(|r| r.job.as_ref()) {
            job.cancel();
        }
    }

    /// Whether a training run is in flight.
    pub fn training_running(&self) -> bool {
        self.jobs.training.as_ref().is_some_and(TrainRun::running)
    }

    /// The panel's run, for tests and the status bar.
    pub fn training_run(&self) -> Option<&TrainRun> {
        self.jobs.training.as_ref()
    }

    /// A training run's news: its notes as messages; a finished run's
    /// model runs on the open scene.
    pub(crate) fn take_training_news(&mut self, news: TrainNews) {
        for n in news.notes {
            match n {
                Ok(t) => self.info(t),
                Err(e) => self.error(e),
            }
        }
        if let Some(source) = news.finished {
            match source {
                ModelSource::Dir(d) => self.set_model_dir(d),
                ModelSource::Files { name, files } => self.jobs.model.files = Some((name, files)),
            }
            if self.workspace.active().is_some() && !self.jobs.model.running() {
                self.run_model();
            }
        }
    }

    /// The training window, on the set it would train on now.
    pub(crate) fn training_ui(&mut self, ctx: &eframe::egui::Context) {
        if !self.panels.training.open {
            return;
        }
        self.resolve_training_set();
        let on_screen: Vec<DocId> = if CAPS.file_paths {
            self.open_support().into_iter().map(|(_, id)| id).collect()
        } else {
            self.workspace
                .iter()
                .filter(|(_, d)| d.scene.labels.iter().any(|l| *l != Label::Unlabeled))
                .map(|(id, _)| id)
                .collect()
        };
        let unsaved = on_screen
            .iter()
            .filter(|id| self.workspace[**id].is_dirty())
            .count();
        let support_on_screen = (on_screen.len(), unsaved);
        self.with_panel(
            |a| &mut a.panels.training,
            |p, cx, out| {
                let cx = PanelCtx {
                    support_on_screen,
                    ..*cx
                };
                p.show(ctx, &cx, out)
            },
        );
    }

    /// The scene set dialog of the training panel.
    pub(crate) fn choose_training_set(&mut self) {
        let Some(path) = platform::pick_scene_set() else {
            return;
        };
        match SceneSet::open(&path) {
            Ok(set) => self.panels.hear(PanelNews::TrainingSet(set)),
            Err(e) => self.error(e.to_string()),
        }
    }
}
