//! The training panel: train a model on the open scene set, or fine-tune
//! the current one on the support scenes as they are on screen; progress,
//! live loss curves, and the eval scenes' figures before and after.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use eframe::egui;
use travlab_core::sceneset::{Role, SCENES_TOML};
use travlab_core::train::{Model, Objective, TrainConfig};
use travlab_core::{Scene, SceneSet};

use super::app::TravlabApp;
use super::train_job::{self, TrainEvent, TrainSpec};
pub use super::train_run::TrainRun;
use super::train_run::{duration_text, loss_plot, metrics_ui};
use super::workspace::DocId;

/// The configuration file a scene set brings beside its `scenes.toml`.
pub const TRAIN_TOML: &str = "train.toml";

pub struct TrainPanel {
    pub open: bool,
    pub set: Option<SceneSet>,
    /// Why the set or its configuration could not be read.
    pub problem: Option<String>,
    /// The set's `train.toml`, or the defaults.
    pub base: TrainConfig,
    pub base_from: String,
    pub objective: Objective,
    pub epochs: usize,
    pub learning_rate: f64,
    pub seed: u64,
    pub tune_epochs: usize,
    pub tune_learning_rate: f64,
    /// The model the fine-tune fields were filled from.
    tune_from: Option<PathBuf>,
    pub out: String,
    /// What the set was last resolved for (the scene list's set or the
    /// active scene), so it is looked up once, not every frame.
    resolved_for: Option<PathBuf>,
    /// The folder name the panel chose (a fine-tune gets one of its own
    /// while the field still holds it).
    auto_out: String,
    pub run: Option<TrainRun>,
}

impl Default for TrainPanel {
    fn default() -> TrainPanel {
        let base = TrainConfig::default();
        TrainPanel {
            open: false,
            set: None,
            problem: None,
            objective: base.objective,
            epochs: base.epochs,
            learning_rate: base.learning_rate,
            seed: base.seed,
            tune_epochs: 10,
            tune_learning_rate: base.learning_rate,
            tune_from: None,
            base,
            base_from: "travlab's defaults".into(),
            out: String::new(),
            resolved_for: None,
            auto_out: String::new(),
            run: None,
        }
    }
}

/// `models/NN-name` in the set's folder, the first not yet there.
fn free_model_dir(set: &SceneSet, name: &str) -> PathBuf {
    let models = set.dir().join("models");
    (1..)
        .map(|i| models.join(format!("{i:02}-{name}")))
        .find(|p| !p.exists())
        .expect("some number is free")
}

/// The scene set `path` belongs to: a `scenes.toml` in its folder or one
/// of the two above that lists it.
fn set_of(path: &Path) -> Option<SceneSet> {
    let scan = path.canonicalize().ok()?;
    scan.ancestors().skip(1).take(3).find_map(|dir| {
        let toml = dir.join(SCENES_TOML);
        let set = SceneSet::open(&toml).ok().filter(|_| toml.is_file())?;
        let listed = Role::ALL.iter().any(|&r| {
            set.scenes(r)
                .iter()
                .any(|p| p.canonicalize().is_ok_and(|p| p == scan))
        });
        listed.then_some(set)
    })
}

impl TrainPanel {
    /// Takes `set` and the configuration it brings.
    fn take_set(&mut self, set: SceneSet) {
        self.problem = None;
        let toml = set.dir().join(TRAIN_TOML);
        (self.base, self.base_from) = if toml.is_file() {
            match fs::read_to_string(&toml)
                .map_err(|e| e.to_string())
                .and_then(|t| toml::from_str::<TrainConfig>(&t).map_err(|e| e.to_string()))
            {
                Ok(c) => (c, toml.display().to_string()),
                Err(e) => {
                    self.problem = Some(format!(
                        "{}: {}; using the defaults",
                        toml.display(),
                        travlab_core::io::one_line(&e)
                    ));
                    (TrainConfig::default(), "travlab's defaults".into())
                }
            }
        } else {
            (TrainConfig::default(), "travlab's defaults".into())
        };
        self.objective = self.base.objective;
        self.epochs = self.base.epochs;
        self.learning_rate = self.base.learning_rate;
        self.seed = self.base.seed;
        self.out = free_model_dir(&set, self.objective.name())
            .display()
            .to_string();
        self.auto_out = self.out.clone();
        self.set = Some(set);
    }

    /// Fills the fine-tune fields from `model`: the rate its run ended at.
    fn take_model(&mut self, dir: &Path) {
        if self.tune_from.as_deref() == Some(dir) {
            return;
        }
        self.tune_from = Some(dir.to_path_buf());
        if let Ok(m) = Model::load(dir) {
            (self.tune_epochs, self.tune_learning_rate) = m.config.fine_tune_defaults();
        }
    }
}

impl TravlabApp {
    pub(super) fn toggle_training(&mut self) {
        self.training.open = !self.training.open;
    }

    /// The set the panel trains on: the open scene set, else the one the
    /// open scene belongs to.
    fn resolve_training_set(&mut self) {
        let key = match &self.scene_list {
            Some(l) => Some(l.set.path.clone()),
            None => self.document().map(|d| d.source.clone()),
        };
        if key.is_none() || key == self.training.resolved_for {
            return;
        }
        self.training.resolved_for = key;
        let wanted = match &self.scene_list {
            Some(l) => Some(l.set.path.clone()),
            None => self
                .document()
                .and_then(|d| set_of(&d.source))
                .map(|s| s.path),
        };
        let have = self.training.set.as_ref().map(|s| s.path.clone());
        if wanted.is_none() || wanted == have {
            return;
        }
        let set = match &self.scene_list {
            Some(l) => Some(l.set.clone()),
            None => wanted.and_then(|p| SceneSet::open(&p).ok()),
        };
        if let Some(set) = set {
            self.training.take_set(set);
        }
    }

    /// The set's support scenes that are open, each with its document's
    /// index: they train as they are on screen, saved or not.
    fn open_support(&self) -> Vec<(PathBuf, DocId)> {
        let Some(set) = &self.training.set else {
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
        if self.training.run.as_ref().is_some_and(TrainRun::running) {
            self.info("a training run is in flight: cancel it first");
            return;
        }
        self.resolve_training_set();
        let Some(set) = self.training.set.clone() else {
            self.error("training needs a scene set: open one (a folder with scenes.toml)");
            return;
        };
        let from = if fine_tune {
            match self.model.model_dir() {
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
        let on_screen: Vec<(PathBuf, Scene)> = self
            .open_support()
            .into_iter()
            .map(|(p, i)| (p, self.workspace[i].scene.clone()))
            .collect();
        let p = &self.training;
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
            self.error("choose an output folder for the model");
            return;
        }
        if from.as_deref() == Some(out.as_path()) {
            self.error("the fine-tuned model needs a folder of its own, not the model's");
            return;
        }
        if let Err(e) = fs::create_dir_all(&out) {
            self.error(format!("{}: cannot create: {e}", out.display()));
            return;
        }
        let Some(ctx) = self.ctx.clone() else { return };
        let n = on_screen.len();
        let spec = TrainSpec {
            set: set.clone(),
            config,
            from,
            out: out.clone(),
            on_screen,
        };
        self.training.run = Some(TrainRun {
            fine_tune,
            out: out.clone(),
            job: Some(train_job::start(spec, &ctx)),
            paused: false,
            status: "starting…".into(),
            total_steps: 0,
            steps_per_epoch: 1,
            reports: Vec::new(),
            before: None,
            after: None,
            rate_origin: None,
            ended: None,
        });
        let next = free_model_dir(&set, self.training.objective.name());
        self.training.out = next.display().to_string();
        self.training.auto_out = self.training.out.clone();
        self.info(format!(
            "{} into {} ({n} support scenes as on screen)",
            if fine_tune { "fine-tuning" } else { "training" },
            out.display()
        ));
    }

    pub fn pause_training(&mut self, paused: bool) {
        if let Some(run) = &mut self.training.run
            && let Some(job) = &run.job
        {
            job.set_paused(paused);
            run.paused = paused;
            if !paused {
                run.rate_origin = Some((Instant::now(), run.steps_done()));
            }
        }
    }

    pub fn cancel_training(&mut self) {
        if let Some(job) = self.training.run.as_ref().and_then(|r| r.job.as_ref()) {
            job.cancel();
        }
    }

    /// Whether a training run is in flight.
    pub fn training_running(&self) -> bool {
        self.training.run.as_ref().is_some_and(TrainRun::running)
    }

    /// The panel's run, for tests and the status bar.
    pub fn training_run(&self) -> Option<&TrainRun> {
        self.training.run.as_ref()
    }

    /// Takes the run's news; a finished run's model runs on the open scene.
    pub(super) fn poll_training(&mut self) {
        let Some(run) = &mut self.training.run else {
            return;
        };
        let Some(job) = &mut run.job else { return };
        let mut finished = None;
        let mut notes = Vec::new();
        let events = job.poll();
        if events.is_empty() && job.is_finished() && run.ended.is_none() {
            let e = "the training thread stopped".to_string();
            run.ended = Some(Err(e.clone()));
            notes.push(Err(format!("training: {e}")));
        }
        for event in events {
            match event {
                TrainEvent::Status(s) => run.status = s,
                TrainEvent::Started {
                    total_steps,
                    steps_per_epoch,
                } => {
                    run.total_steps = total_steps;
                    run.steps_per_epoch = steps_per_epoch.max(1);
                    run.status = "training".into();
                    run.rate_origin = Some((Instant::now(), 0));
                }
                TrainEvent::Step(r) => run.reports.push(*r),
                TrainEvent::Before(m) => run.before = Some(m),
                TrainEvent::After(m) => run.after = Some(m),
                TrainEvent::Finished { out, secs } => {
                    let text = format!(
                        "trained in {}; model in {}",
                        duration_text(secs),
                        out.display()
                    );
                    run.ended = Some(Ok(text.clone()));
                    notes.push(Ok(text));
                    finished = Some(out);
                }
                TrainEvent::Cancelled { out, epoch } => {
                    let text = format!(
                        "cancelled in epoch {}; the last epoch's checkpoint is in {}",
                        epoch + 1,
                        out.join("checkpoint").display()
                    );
                    run.ended = Some(Ok(text.clone()));
                    notes.push(Ok(text));
                }
                TrainEvent::Failed(e) => {
                    run.ended = Some(Err(e.clone()));
                    notes.push(Err(format!("training: {e}")));
                }
            }
        }
        if run.ended.is_some() {
            run.job = None;
            run.status = "done".into();
        }
        for n in notes {
            match n {
                Ok(t) => self.info(t),
                Err(e) => self.error(e),
            }
        }
        if let Some(out) = finished {
            self.model.dir = Some(out);
            if self.workspace.active().is_some() && !self.model.running() {
                self.run_model();
            }
        }
    }

    pub(super) fn training_ui(&mut self, ctx: &egui::Context) {
        if !self.training.open {
            return;
        }
        self.resolve_training_set();
        let model_dir = self.model.model_dir();
        if let Some(dir) = &model_dir {
            self.training.take_model(dir);
        }
        let model_text = self.model.dir_text();
        let has_model = model_dir.is_some();
        let on_screen = self.open_support();
        let unsaved = on_screen
            .iter()
            .filter(|(_, i)| self.workspace[*i].is_dirty())
            .count();
        let mut open = true;
        let mut start = None;
        let mut pause = None;
        let mut cancel = false;
        let mut choose = false;
        let running = self.training_running();
        let p = &mut self.training;
        egui::Window::new("Training (Ctrl+T)")
            .open(&mut open)
            .default_width(460.0)
            .default_pos([290.0, 60.0])
            .show(ctx, |ui| {
                ui.horizontal(|ui| {
                    match &p.set {
                        Some(set) => ui.label(format!("scene set {}", set.path.display())),
                        None => ui.label("no scene set: open a folder with scenes.toml"),
                    };
                    choose = ui.button("Choose…").clicked();
                });
                if let Some(set) = &p.set {
                    ui.label(format!(
                        "{} query, {} support, {} eval scenes; defaults from {}",
                        set.query.len(),
                        set.support.len(),
                        set.eval.len(),
                        p.base_from
                    ));
                }
                if let Some(problem) = &p.problem {
                    ui.colored_label(egui::Color32::LIGHT_RED, problem);
                }
                ui.separator();
                ui.add_enabled_ui(!running, |ui| {
                    ui.strong("New model");
                    ui.horizontal(|ui| {
                        egui::ComboBox::from_label("objective")
                            .selected_text(p.objective.name())
                            .show_ui(ui, |ui| {
                                for o in Objective::ALL {
                                    ui.selectable_value(&mut p.objective, o, o.name());
                                }
                            });
                        ui.add(egui::DragValue::new(&mut p.epochs).range(1..=1000).prefix("epochs "));
                    });
                    ui.horizontal(|ui| {
                        ui.add(
                            egui::DragValue::new(&mut p.learning_rate)
                                .range(1e-6..=1.0)
                                .speed(1e-4)
                                .prefix("learning rate "),
                        );
                        ui.add(egui::DragValue::new(&mut p.seed).prefix("seed "));
                        if ui.button("Train").clicked() {
                            start = Some(false);
                        }
                    });
                    ui.separator();
                    ui.strong("Fine-tune the current model");
                    ui.label(if has_model {
                        format!("from the {model_text}")
                    } else {
                        "no model yet: train one first (or choose one: Model > Choose a model folder)".into()
                    });
                    ui.label(format!(
                        "on {} support scenes as on screen ({unsaved} with unsaved labels, autosaved first)",
                        on_screen.len()
                    ));
                    ui.horizontal(|ui| {
                        ui.add(egui::DragValue::new(&mut p.tune_epochs).range(1..=1000).prefix("epochs "));
                        ui.add(
                            egui::DragValue::new(&mut p.tune_learning_rate)
                                .range(1e-6..=1.0)
                                .speed(1e-5)
                                .prefix("learning rate "),
                        );
                        if ui.add_enabled(has_model, egui::Button::new("Fine-tune")).clicked() {
                            start = Some(true);
                        }
                    });
                    ui.horizontal(|ui| {
                        let label = ui.label("model folder");
                        ui.text_edit_singleline(&mut p.out).labelled_by(label.id);
                    });
                });
                let Some(run) = &p.run else { return };
                ui.separator();
                ui.strong(format!(
                    "{} into {}",
                    if run.fine_tune { "Fine-tune" } else { "Training" },
                    run.out.display()
                ));
                let done = run.steps_done();
                let share = done as f32 / run.total_steps.max(1) as f32;
                ui.add(egui::ProgressBar::new(share).text(run.progress_text()));
                ui.horizontal(|ui| {
                    if run.running() {
                        let label = if run.paused { "Resume" } else { "Pause" };
                        if ui.button(label).clicked() {
                            pause = Some(!run.paused);
                        }
                        cancel = ui.button("Cancel").clicked();
                    }
                    ui.label(&run.status);
                });
                match &run.ended {
                    Some(Ok(t)) => {
                        ui.label(t);
                    }
                    Some(Err(e)) => {
                        ui.colored_label(egui::Color32::LIGHT_RED, e);
                    }
                    None => {}
                }
                loss_plot(ui, &run.reports);
                metrics_ui(ui, run);
            });
        self.training.open = open;
        if choose && let Some(path) = super::platform::pick_scene_set() {
            match SceneSet::open(&path) {
                Ok(set) => self.training.take_set(set),
                Err(e) => self.error(e.to_string()),
            }
        }
        if let Some(paused) = pause {
            self.pause_training(paused);
        }
        if cancel {
            self.cancel_training();
        }
        if let Some(fine_tune) = start {
            self.start_training(fine_tune);
        }
    }
}
