//! The training panel: train a model on the open scene set, or fine-tune
//! the current one on the support scenes as they are on screen; progress,
//! live loss curves, and the eval scenes' figures before and after.

use std::fs;
use std::path::{Path, PathBuf};

use eframe::egui;
use travlab_core::SceneSet;
use travlab_core::sceneset::{Role, SCENES_TOML};
use travlab_core::train::{Objective, TrainConfig};

use super::context::PanelCtx;
use crate::gui::command::{Command, Commands};
use crate::gui::jobs::predict_work::ModelSource;
pub use crate::gui::jobs::train_run::TrainRun;
use crate::gui::jobs::train_run::{loss_plot, metrics_ui};
use crate::gui::platform::CAPS;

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
    /// The folder name the panel chose (a fine-tune gets one of its own
    /// while the field still holds it).
    pub(crate) auto_out: String,
    /// A browser's query scenes (the bundled sample's, or an opened scene
    /// set's), by name.
    pub page_query: Vec<(String, travlab_core::Scene)>,
    /// An opened scene set's support scenes, in a browser.
    pub page_support: Vec<(String, travlab_core::Scene)>,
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
            auto_out: String::new(),
            page_query: Vec::new(),
            page_support: Vec::new(),
        }
    }
}

/// `models/NN-name` in the set's folder, the first not yet there.
pub fn free_model_dir(set: &SceneSet, name: &str) -> PathBuf {
    let models = set.dir().join("models");
    (1..)
        .map(|i| models.join(format!("{i:02}-{name}")))
        .find(|p| !p.exists())
        .expect("some number is free")
}

/// The scene set `path` belongs to: a `scenes.toml` in its folder or one
/// of the two above that lists it.
pub fn set_of(path: &Path) -> Option<SceneSet> {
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
    pub fn take_set(&mut self, set: SceneSet) {
        let toml = set.dir().join(TRAIN_TOML);
        let text = toml
            .is_file()
            .then(|| fs::read_to_string(&toml).map_err(|e| e.to_string()));
        self.take_set_with(set, text);
    }

    /// A browser's scene set (its `train.toml` text, if it has one): its
    /// query and support scenes replace the page's as they are read.
    pub fn take_page_set(&mut self, set: SceneSet, train_toml: Option<&str>) {
        self.page_query.clear();
        self.page_support.clear();
        self.take_set_with(set, train_toml.map(|t| Ok(t.to_string())));
    }

    fn take_set_with(&mut self, set: SceneSet, train_toml: Option<Result<String, String>>) {
        self.problem = None;
        let toml = set.dir().join(TRAIN_TOML);
        (self.base, self.base_from) = match train_toml {
            Some(text) => match text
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
            },
            None => (TrainConfig::default(), "travlab's defaults".into()),
        };
        self.objective = self.base.objective;
        self.epochs = self.base.epochs;
        self.learning_rate = self.base.learning_rate;
        self.seed = self.base.seed;
        self.set = Some(set);
        self.fresh_out();
    }

    /// A browser's query scenes and the configuration they came with (the
    /// bundled sample's `train.toml`).
    pub fn take_page_scenes(&mut self, query: Vec<(String, travlab_core::Scene)>, toml: &str) {
        if self.set.is_some() {
            // A scene set opened before the sample came trains on its own.
            return;
        }
        if let Ok(c) = toml::from_str::<TrainConfig>(toml) {
            self.base = c;
            self.base_from = "the sample's train.toml".into();
            self.objective = self.base.objective;
            self.epochs = self.base.epochs;
            self.learning_rate = self.base.learning_rate;
            self.seed = self.base.seed;
        }
        self.page_query = query;
    }

    /// Whether a browser's scene of `role` named `name` would train in
    /// the page: a query or support scene not learnt yet.
    pub fn wants_page_scene(&self, role: Role, name: &str) -> bool {
        let scenes = match role {
            Role::Query => &self.page_query,
            Role::Support => &self.page_support,
            _ => return false,
        };
        !scenes.iter().any(|(n, _)| n == name)
    }

    /// A browser's query or support scene, once each: it trains in the page.
    pub fn take_page_scene(&mut self, role: Role, name: String, scene: travlab_core::Scene) {
        if !self.wants_page_scene(role, &name) {
            return;
        }
        match role {
            Role::Query => self.page_query.push((name, scene)),
            Role::Support => self.page_support.push((name, scene)),
            Role::Eval => {}
        }
    }

    /// The next run's folder: a free one beside the set (each run, and
    /// each set, writes a folder of its own).
    pub fn fresh_out(&mut self) {
        if let Some(set) = &self.set {
            self.out = free_model_dir(set, self.objective.name())
                .display()
                .to_string();
            self.auto_out = self.out.clone();
        }
    }

    /// Fills the fine-tune fields from `model`: the rate its run ended at.
    fn take_model(&mut self, source: &ModelSource) {
        let key = PathBuf::from(source.name());
        if self.tune_from.as_ref() == Some(&key) {
            return;
        }
        self.tune_from = Some(key);
        if let Ok(config) = source.config() {
            (self.tune_epochs, self.tune_learning_rate) = config.fine_tune_defaults();
        }
    }
}

impl TrainPanel {
    /// The window: the set, a new run's and a fine-tune's settings, the run
    /// in flight with its curves and figures.
    pub fn show(&mut self, ctx: &egui::Context, cx: &PanelCtx<'_>, out: &mut Commands) {
        if !self.open {
            return;
        }
        let source = cx.model.source();
        if let Some(s) = &source {
            self.take_model(s);
        }
        let model_text = cx.model.dir_text();
        let has_model = source.is_some();
        let (on_screen, unsaved) = cx.support_on_screen;
        let mut open = true;
        let mut start = None;
        let mut pause = None;
        let mut cancel = false;
        let mut choose = false;
        let mut download = None;
        let running = cx.training_run.is_some_and(TrainRun::running);
        let p = &mut *self;
        egui::Window::new("Training (Ctrl+T)")
            .open(&mut open)
            .default_width(460.0)
            .default_pos([290.0, 60.0])
            .show(ctx, |ui| {
                if CAPS.file_paths {
                    ui.horizontal(|ui| {
                        match &p.set {
                            Some(set) => ui.label(format!("scene set {}", set.path.display())),
                            None => ui.label("no scene set: open a folder with scenes.toml"),
                        };
                        choose = ui.button("Choose…").clicked();
                    });
                } else {
                    ui.label(format!(
                        "{} query scenes from the sample; the open scenes with labels are the support; defaults from {}",
                        p.page_query.len(),
                        p.base_from
                    ));
                }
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
                        on_screen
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
                    if CAPS.file_paths {
                        ui.horizontal(|ui| {
                            let label = ui.label("model folder");
                            ui.text_edit_singleline(&mut p.out).labelled_by(label.id);
                        });
                    }
                });
                let Some(run) = cx.training_run else { return };
                ui.separator();
                ui.strong(format!(
                    "{} into {}",
                    if run.fine_tune { "Fine-tune" } else { "Training" },
                    run.out_text()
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
                if let Some(files) = &run.model
                    && ui.button("Download model (model.json, model.safetensors)").clicked()
                {
                    download = Some(files.clone());
                }
                loss_plot(ui, &run.reports);
                metrics_ui(ui, run);
            });
        self.open = open;
        if choose {
            out.push(Command::ChooseTrainingSet);
        }
        if let Some(files) = download {
            out.push(Command::DownloadModel(files));
        }
        if let Some(paused) = pause {
            out.push(Command::PauseTraining(paused));
        }
        if cancel {
            out.push(Command::CancelTraining);
        }
        if let Some(fine_tune) = start {
            out.push(Command::StartTraining { fine_tune });
        }
    }
}
