//! The app's shell, [`TravlabApp`]: what it holds and the order of a
//! frame. It gathers the panels' commands and applies them at the frame's
//! end; its methods sit one concern a file below (files, labels, jobs,
//! training, messages, Rerun).
mod accept;
mod actions;
mod automation;
mod decoding;
mod files;
mod folders;
mod grow_brush;
mod highlighting;
mod job_news;
mod labels;
mod message_log;
mod predictions;
mod recovery;
mod rerun_live;
mod sequence;
mod training_runs;

use std::path::PathBuf;

use eframe::egui;

use crate::gui::command::{Command, Commands};
pub use crate::gui::jobs::registry::Jobs;
pub use crate::gui::messages::Message;
use crate::gui::messages::toasts;
use crate::gui::panels::Panels;
use crate::gui::panels::context::PanelCtx;
use crate::gui::panels::news::PanelNews;
use crate::gui::platform::{self, Inbox};
use crate::gui::shortcuts;
use crate::gui::view::camera::framing_bounds;
use crate::gui::view::colors::{ColorMode, Coloring, coloring};
use crate::gui::view::tools::Tools;
use crate::gui::view::viewport::Viewport;
use crate::gui::workspace::document::Document;
use crate::gui::workspace::history::Stroke;
use crate::gui::workspace::scene_list::SceneList;
use crate::gui::workspace::{DocId, Workspace};

pub struct TravlabApp {
    /// The open documents and the active one.
    pub workspace: Workspace,
    /// The scene set or folder open beside them.
    pub sets: Sets,
    /// How the active scene is shown and brushed.
    pub view: ViewState,
    /// Work off the frame: file reads, label counts, the model's runs.
    pub jobs: Jobs,
    pub panels: Panels,
    pub messages: Vec<Message>,
    /// What the platform hands the app, and what a driving script reads.
    pub(crate) host: Host,
    /// What the panels asked for this frame.
    pub(crate) commands: Commands,
}

/// The scene list beside the documents.
#[derive(Default)]
pub struct Sets {
    pub scene_list: Option<SceneList>,
    /// A scene set to open once a frame gives us the context.
    pub(crate) pending_set: Option<PathBuf>,
    /// What the training set was last resolved for (the scene list's set
    /// or the active scene), so it is looked up once, not every frame.
    pub(crate) training_resolved_for: Option<PathBuf>,
}

/// The viewport, the tools and what they hold between frames.
pub struct ViewState {
    pub tools: Tools,
    pub viewport: Viewport,
    pub color_mode: ColorMode,
    pub(crate) coloring: Option<Coloring>,
    /// The stroke being painted, committed on release.
    pub(crate) stroke: Option<Stroke>,
    /// Points picked out in the viewport.
    pub(crate) highlighted: Option<crate::gui::view::highlight::Highlight>,
    pub(crate) reframe: bool,
    pub(crate) last_camera: Option<crate::gui::view::camera::Camera>,
    /// Time the last brush selection took, for the status bar.
    pub last_select_ms: f32,
    pub grow: crate::gui::view::grow::GrowState,
    pub accept: crate::gui::view::accept::AcceptState,
}

/// The platform's side: its inbox, a model arriving file by file, the
/// egui context, the Rerun link, and what automation reads.
#[derive(Default)]
pub(crate) struct Host {
    pub(crate) inbox: Inbox,
    /// A model's files as they arrive one by one (a browser's).
    pub(crate) pending_model: travlab_core::train::ModelFiles,
    /// Whether a script drives the page (`?automation`).
    pub(crate) automation: bool,
    /// When the first scene was drawn, on the platform's clock.
    pub(crate) first_draw_ms: Option<f64>,
    /// The active document's positive and negative labels, at a label revision.
    pub(crate) automation_counts: Option<((DocId, u64), [usize; 2])>,
    pub(crate) ctx: Option<egui::Context>,
    /// The live link to a Rerun viewer.
    pub(crate) rerun: Option<platform::RerunLink>,
    pub(crate) last_autosave_s: Option<f64>,
}

impl TravlabApp {
    /// `has_gl`: whether a GL context will draw the points.
    pub fn new(has_gl: bool) -> TravlabApp {
        TravlabApp {
            workspace: Workspace::default(),
            sets: Sets::default(),
            view: ViewState {
                tools: Tools::default(),
                viewport: Viewport::new(has_gl),
                color_mode: ColorMode::Label,
                coloring: None,
                stroke: None,
                highlighted: None,
                reframe: false,
                last_camera: None,
                last_select_ms: 0.0,
                grow: Default::default(),
                accept: Default::default(),
            },
            jobs: Jobs::default(),
            panels: Panels::default(),
            messages: Vec::new(),
            host: Host::default(),
            commands: Commands::default(),
        }
    }

    pub fn document(&self) -> Option<&Document> {
        self.workspace.active_doc()
    }

    pub fn document_mut(&mut self) -> Option<&mut Document> {
        self.workspace.active_doc_mut()
    }

    /// Shows `doc` as the active scene.
    pub fn add_document(&mut self, doc: Document) -> DocId {
        let id = self.workspace.add(doc);
        self.activate(id, true);
        id
    }

    pub fn activate(&mut self, id: DocId, reframe: bool) {
        if !self.workspace.contains(id) {
            return;
        }
        self.finish_stroke();
        self.cancel_grow();
        self.cancel_accept();
        self.workspace.set_active(id);
        let doc = &self.workspace[id];
        // The view is framed once the frame knows the viewport's size.
        self.view.reframe |= reframe;
        if let Some((lo, hi)) = doc.scene.bounds_m() {
            let (a, b) = self.view.tools.band_m;
            if a < lo[2] - 1.0 || b > hi[2] + 1.0 || a >= b {
                self.view.tools.band_m = (lo[2], hi[2]);
            }
        }
        if !self.view.color_mode.available(doc) {
            self.view.color_mode = ColorMode::Label;
        }
        let c = coloring(doc, self.view.color_mode);
        let positions = &doc.scene.positions_m;
        self.view
            .viewport
            .with_gpu(|g| g.set_scene(positions, c.colors.clone()));
        self.view.coloring = Some(c);
    }

    /// What panels read this frame.
    pub(crate) fn panel_ctx(&self) -> PanelCtx<'_> {
        PanelCtx {
            workspace: &self.workspace,
            model: &self.jobs.model,
            training_run: self.jobs.training.as_ref(),
            scene_list: self.sets.scene_list.as_ref(),
            tools: &self.view.tools,
            grow: &self.view.grow,
            accept: &self.view.accept,
            color_mode: self.view.color_mode,
            highlight: self.highlighted(),
            messages: &self.messages,
            message_log_open: self.panels.message_log.open,
            stroke_len: self.view.stroke.as_ref().map_or(0, |s| s.len()),
            last_select_ms: self.view.last_select_ms,
            point_size_px: self.view.viewport.point_size_px,
            rerun_live: self.host.rerun.is_some(),
            support_on_screen: (0, 0),
        }
    }

    /// Shows a panel the app holds: it is taken out while it draws, so it
    /// may read the rest of the app, and its commands join the frame's.
    pub(crate) fn with_panel<P: Default>(
        &mut self,
        panel: impl Fn(&mut TravlabApp) -> &mut P,
        show: impl FnOnce(&mut P, &PanelCtx<'_>, &mut Commands),
    ) {
        let mut p = std::mem::take(panel(self));
        let mut out = std::mem::take(&mut self.commands);
        show(&mut p, &self.panel_ctx(), &mut out);
        *panel(self) = p;
        self.commands = out;
    }

    /// One frame of the whole app inside `ui`.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.host.ctx.is_none() {
            self.host.automation = platform::automation(&ctx);
            if self.workspace.is_empty() {
                platform::open_bundled(&self.host.inbox, &ctx);
            }
        }
        self.host.ctx = Some(ctx.clone());
        self.view.grow.retain(&self.workspace);
        self.view.accept.retain(&self.workspace);
        if let Some(path) = self.sets.pending_set.take() {
            self.open_set(&path, &ctx);
        }
        platform::take_dropped(&self.host.inbox, &ctx);
        self.take_inbox(&ctx);
        self.take_storage_news();
        // The jobs' news joins the frame's commands, applied at its end.
        for news in self.jobs.poll(&ctx) {
            self.commands.push(Command::Job(Box::new(news)));
        }
        for action in shortcuts::pressed(&ctx) {
            self.commands.push(Command::Action(action));
        }
        self.autosave_tick(&ctx);

        egui::Panel::top("menu").show(ui, |ui| {
            self.with_panel(|a| &mut a.panels.menu_bar, |p, cx, out| p.show(ui, cx, out))
        });
        egui::Panel::bottom("status").show(ui, |ui| {
            self.with_panel(
                |a| &mut a.panels.status_bar,
                |p, cx, out| p.show(ui, cx, out),
            )
        });
        egui::Panel::left("scenes")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.with_panel(
                        |a| &mut a.panels.scenes_panel,
                        |p, cx, out| p.show(ui, cx, out),
                    )
                });
            });
        egui::Panel::right("tools")
            .resizable(true)
            .default_size(250.0)
            .show(ui, |ui| {
                self.with_panel(
                    |a| &mut a.panels.tools_panel,
                    |p, cx, out| p.show(ui, cx, out),
                )
            });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            if std::mem::take(&mut self.view.reframe)
                && let Some(bounds) = self
                    .document()
                    .and_then(|d| framing_bounds(&d.scene.positions_m))
            {
                let rect = ui.available_rect_before_wrap();
                self.view.viewport.camera =
                    crate::gui::view::camera::Camera::framing_in(bounds, rect);
            }
            let has_scene = self.workspace.active().is_some();
            // A scene opened at a frame's end is first drawn by the next.
            if has_scene && self.host.first_draw_ms.is_none() {
                self.host.first_draw_ms = Some(platform::now_ms());
            }
            let legend = self.view.coloring.as_ref().map(|c| &c.legend);
            let gestures = self
                .view
                .viewport
                .ui(ui, &mut self.view.tools, has_scene, legend);
            for region in gestures.regions {
                self.commands.push(Command::Paint(region));
            }
            if gestures.stroke_ended {
                self.commands.push(Command::EndStroke);
            }
            self.prepare_brush(ui);
        });
        self.with_panel(
            |a| &mut a.panels.show_help,
            |open, _, _| shortcuts::help_ui(&ctx, open),
        );
        self.training_ui(&ctx);
        self.with_panel(
            |a| &mut a.panels.proxies,
            |p, cx, out| p.show(&ctx, cx, out),
        );
        self.with_panel(
            |a| &mut a.panels.label_next,
            |p, cx, out| p.show(&ctx, cx, out),
        );
        self.with_panel(
            |a| &mut a.panels.message_log,
            |p, cx, out| p.show(&ctx, cx, out),
        );
        self.with_panel(
            |a| &mut a.panels.recovery,
            |p, cx, out| p.show(&ctx, cx, out),
        );
        let commands = self.commands.take();
        // A brush held still paints every frame; only what else changed
        // asks for another.
        if commands.iter().any(|c| !matches!(c, Command::Paint(_))) {
            ctx.request_repaint();
        }
        for command in commands {
            self.apply(&ctx, command);
        }
        // After the commands, so that what they said shows this frame.
        let now = ctx.input(|i| i.time);
        self.panels.hear(PanelNews::Toasts {
            shown: toasts(&mut self.messages, now),
            corner: self.view.viewport.rect.left_bottom(),
        });
        self.with_panel(|a| &mut a.panels.toasts, |p, cx, out| p.show(&ctx, cx, out));
        self.sync_rerun();
        self.publish_automation();
    }
}
