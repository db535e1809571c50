//! The app: open scenes, the panels around the viewport, saving and
//! autosave, messages.

#[cfg(not(target_arch = "wasm32"))]
use std::path::Path;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use eframe::egui;
use travlab_core::scene::Scene;
#[cfg(not(target_arch = "wasm32"))]
use travlab_core::sceneset::Role;

use super::colors::{ColorMode, Coloring, coloring, label_color, rgba};
use super::document::Document;
use super::history::Stroke;
use super::scene_list::SceneList;
use super::select::Region;
use super::shortcuts::{self, Action};
use super::tools::{Paint, Tool, Tools};
use super::viewport::Viewport;

/// Unsaved work is written to the autosave file this often.
pub const AUTOSAVE_SECS: f64 = 60.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub text: String,
    pub error: bool,
}

/// A file read elsewhere (the web's file picker), handed to the next frame.
type Inbox = Arc<Mutex<Vec<(String, Result<Vec<u8>, String>)>>>;

pub struct TravlabApp {
    pub docs: Vec<Document>,
    pub active: Option<usize>,
    pub scene_list: Option<SceneList>,
    pub tools: Tools,
    pub viewport: Viewport,
    pub color_mode: ColorMode,
    coloring: Option<Coloring>,
    /// The stroke being painted, committed on release.
    stroke: Option<Stroke>,
    pub messages: Vec<Message>,
    #[cfg(not(target_arch = "wasm32"))]
    recovery: Option<(usize, super::document::Recovery)>,
    pub show_help: bool,
    last_autosave_s: Option<f64>,
    /// Time the last brush selection took, for the status bar.
    pub last_select_ms: f32,
    inbox: Inbox,
    #[cfg(not(target_arch = "wasm32"))]
    model: super::predict::ModelRunner,
    /// A scene set to open once a frame gives us the context.
    #[cfg(not(target_arch = "wasm32"))]
    pending_set: Option<PathBuf>,
    ctx: Option<egui::Context>,
    reframe: bool,
    last_camera: Option<super::camera::Camera>,
    /// Points shown and label counts, kept until labels or the band change:
    /// counting 4M points every frame would cost the frame.
    stats: Option<(StatsKey, usize, [usize; 3])>,
}

type StatsKey = (usize, u64, usize, Option<(f32, f32)>);

impl TravlabApp {
    /// `has_gl`: whether a GL context will draw the points.
    pub fn new(has_gl: bool) -> TravlabApp {
        TravlabApp {
            docs: Vec::new(),
            active: None,
            scene_list: None,
            tools: Tools::default(),
            viewport: Viewport::new(has_gl),
            color_mode: ColorMode::Label,
            coloring: None,
            stroke: None,
            messages: Vec::new(),
            #[cfg(not(target_arch = "wasm32"))]
            recovery: None,
            show_help: false,
            last_autosave_s: None,
            last_select_ms: 0.0,
            inbox: Inbox::default(),
            #[cfg(not(target_arch = "wasm32"))]
            model: Default::default(),
            #[cfg(not(target_arch = "wasm32"))]
            pending_set: None,
            ctx: None,
            reframe: false,
            last_camera: None,
            stats: None,
        }
    }

    pub fn document(&self) -> Option<&Document> {
        self.docs.get(self.active?)
    }

    pub fn document_mut(&mut self) -> Option<&mut Document> {
        self.docs.get_mut(self.active?)
    }

    pub fn info(&mut self, text: impl Into<String>) {
        self.messages.push(Message {
            text: text.into(),
            error: false,
        });
    }

    pub fn error(&mut self, text: impl Into<String>) {
        self.messages.push(Message {
            text: text.into(),
            error: true,
        });
    }

    /// Shows `doc` as the active scene.
    pub fn add_document(&mut self, doc: Document) -> usize {
        self.docs.push(doc);
        let index = self.docs.len() - 1;
        self.activate(index, true);
        index
    }

    pub fn activate(&mut self, index: usize, reframe: bool) {
        if index >= self.docs.len() {
            return;
        }
        self.finish_stroke();
        self.active = Some(index);
        self.stats = None;
        let doc = &self.docs[index];
        // The view is framed once the frame knows the viewport's size.
        self.reframe |= reframe;
        if let Some((lo, hi)) = doc.scene.bounds_m() {
            let (a, b) = self.tools.band_m;
            if a < lo[2] - 1.0 || b > hi[2] + 1.0 || a >= b {
                self.tools.band_m = (lo[2], hi[2]);
            }
        }
        if !self.color_mode.available(doc) {
            self.color_mode = ColorMode::Label;
        }
        let c = coloring(doc, self.color_mode);
        let positions = &doc.scene.positions_m;
        self.viewport
            .with_gpu(|g| g.set_scene(positions, c.colors.clone()));
        self.coloring = Some(c);
    }

    pub fn set_color_mode(&mut self, mode: ColorMode) {
        let Some(doc) = self.document() else {
            self.color_mode = mode;
            return;
        };
        if !mode.available(doc) {
            let why = match mode {
                ColorMode::Intensity => "this scene has no intensity",
                ColorMode::Truth => "this scene has no class ids or traversability",
                _ => "run a model first (Ctrl+R)",
            };
            let msg = format!("cannot colour by {}: {why}", mode.name());
            self.info(msg);
            return;
        }
        self.color_mode = mode;
        self.recolor_all();
    }

    fn recolor_all(&mut self) {
        let Some(doc) = self.document() else { return };
        let c = coloring(doc, self.color_mode);
        self.viewport.with_gpu(|g| g.set_colors(c.colors.clone()));
        self.coloring = Some(c);
    }

    /// Recolours the points a stroke, undo or redo touched.
    fn recolor(&mut self, touched: &[u32]) {
        if self.color_mode != ColorMode::Label || touched.is_empty() {
            return;
        }
        let (Some(index), Some(c)) = (self.active, self.coloring.as_mut()) else {
            return;
        };
        let labels = &self.docs[index].scene.labels;
        let (mut lo, mut hi) = (usize::MAX, 0);
        for &i in touched {
            let i = i as usize;
            c.colors[i] = rgba(label_color(labels[i]));
            lo = lo.min(i);
            hi = hi.max(i);
        }
        let span = c.colors[lo..=hi].to_vec();
        self.viewport.with_gpu(|g| g.update_colors(lo, span));
    }

    /// Paints `region` into the current stroke. Returns the points changed.
    pub fn paint(&mut self, region: &Region) -> usize {
        let Some(index) = self.active else { return 0 };
        let filter = self.tools.filter(self.viewport.point_size_px);
        let projector = self.viewport.projector();
        let doc = &mut self.docs[index];
        let start = now_ms();
        let picked = doc
            .screen_index(&projector, &filter)
            .select_unsorted(region, filter.visible_only);
        self.last_select_ms = (now_ms() - start) as f32;
        let tools = self.tools.clone();
        let stroke = self.stroke.get_or_insert_with(Stroke::default);
        let first = stroke.len();
        let changed = stroke.paint(&mut doc.scene.labels, &picked, tools.paint.label(), |old| {
            tools.takes(old)
        });
        let touched = stroke.indices[first..].to_vec();
        self.recolor(&touched);
        changed
    }

    /// Projects the scene for the brush while the view holds still and a
    /// labelling tool is out, so the first dab of a stroke does not wait.
    fn prepare_brush(&mut self, ui: &egui::Ui) {
        let still = self.last_camera == Some(self.viewport.camera);
        self.last_camera = Some(self.viewport.camera);
        if !still || self.tools.tool == Tool::Navigate || self.stroke.is_some() {
            return;
        }
        let Some(index) = self.active else { return };
        if !ui.rect_contains_pointer(self.viewport.rect) {
            return;
        }
        let filter = self.tools.filter(self.viewport.point_size_px);
        let projector = self.viewport.projector();
        self.docs[index].screen_index(&projector, &filter);
    }

    /// Commits the stroke in progress as one undo step.
    pub fn finish_stroke(&mut self) {
        let Some(stroke) = self.stroke.take() else {
            return;
        };
        if let Some(doc) = self.document_mut() {
            doc.commit(stroke);
        }
        self.refresh_counts();
    }

    pub fn undo(&mut self) {
        self.finish_stroke();
        if let Some(touched) = self.document_mut().and_then(Document::undo) {
            self.recolor(&touched);
            self.refresh_counts();
        }
    }

    pub fn redo(&mut self) {
        self.finish_stroke();
        if let Some(touched) = self.document_mut().and_then(Document::redo) {
            self.recolor(&touched);
            self.refresh_counts();
        }
    }

    fn refresh_counts(&mut self) {
        let Some(doc) = self.document() else { return };
        let (path, counts) = (doc.source.clone(), doc.scene.label_counts());
        if let Some(list) = &mut self.scene_list {
            list.set_counts(&path, counts);
        }
    }

    /// Opens a scene from bytes (the web's file picker, dropped files).
    pub fn open_bytes(&mut self, name: &str, bytes: &[u8]) {
        let lower = name.to_ascii_lowercase();
        let scene: Result<Scene, String> = if lower.ends_with(".bin") {
            travlab_core::io::kitti::read_scan(bytes).map_err(|e| e.to_string())
        } else {
            travlab_core::io::ply::read_ply(bytes)
                .map(|(s, _)| s)
                .map_err(|e| e.to_string())
        };
        match scene.and_then(|s| {
            if s.is_empty() {
                Err("the scene has no points".into())
            } else {
                Ok(s)
            }
        }) {
            Ok(scene) => {
                self.add_document(Document::new(PathBuf::from(name), scene, None));
                self.info(format!("opened {name}"));
            }
            Err(e) => self.error(format!("{name}: {e}")),
        }
    }

    fn take_inbox(&mut self) {
        let incoming: Vec<_> = self
            .inbox
            .lock()
            .map(|mut v| v.drain(..).collect())
            .unwrap_or_default();
        for (name, bytes) in incoming {
            match bytes {
                Ok(b) => self.open_bytes(&name, &b),
                Err(e) => self.error(format!("{name}: {e}")),
            }
        }
    }

    fn act(&mut self, ctx: &egui::Context, action: Action) {
        match action {
            Action::Open => self.open_dialog(ctx),
            Action::Save => self.save_active(),
            Action::SaveAs => self.save_as_dialog(),
            Action::Undo => self.undo(),
            Action::Redo => self.redo(),
            Action::Help => self.show_help = !self.show_help,
            Action::Navigate => self.tools.tool = Tool::Navigate,
            Action::Brush => self.tools.tool = Tool::Brush,
            Action::Lasso => self.tools.tool = Tool::Lasso,
            Action::PaintPositive => self.tools.paint = Paint::Positive,
            Action::PaintNegative => self.tools.paint = Paint::Negative,
            Action::Erase => self.tools.paint = Paint::Erase,
            Action::BrushSmaller => self.tools.set_radius(self.tools.radius_px / 1.25),
            Action::BrushBigger => self.tools.set_radius(self.tools.radius_px * 1.25),
            Action::PointsSmaller => {
                self.viewport.point_size_px = (self.viewport.point_size_px - 1.0).max(1.0)
            }
            Action::PointsBigger => {
                self.viewport.point_size_px = (self.viewport.point_size_px + 1.0).min(20.0)
            }
            Action::ResetView => self.reframe = true,
            Action::TopView => self.viewport.camera = self.viewport.camera.top(),
            Action::SideView => self.viewport.camera = self.viewport.camera.side(),
            Action::VisibleOnly => self.tools.visible_only = !self.tools.visible_only,
            Action::Overwrite => self.tools.overwrite = !self.tools.overwrite,
            Action::HeightBand => self.tools.height_band = !self.tools.height_band,
            Action::Color(mode) => self.set_color_mode(mode),
            Action::RunModel => self.run_model(),
            Action::NextScene | Action::PreviousScene => {
                if let Some(a) = self.active {
                    let n = self.docs.len();
                    let next = if action == Action::NextScene {
                        (a + 1) % n
                    } else {
                        (a + n - 1) % n
                    };
                    self.activate(next, false);
                }
            }
        }
    }

    /// One frame of the whole app inside `ui`.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.ctx = Some(ctx.clone());
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(path) = self.pending_set.take() {
            self.open_set(&path, &ctx);
        }
        self.take_inbox();
        self.poll_jobs(&ctx);
        for action in shortcuts::pressed(&ctx) {
            self.act(&ctx, action);
        }
        self.dropped_files(&ctx);
        self.autosave_tick(&ctx);

        egui::Panel::top("menu").show(ui, |ui| self.menu_ui(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_ui(ui));
        egui::Panel::left("scenes")
            .resizable(true)
            .default_size(260.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.scenes_ui(ui, &ctx));
            });
        egui::Panel::right("tools")
            .resizable(true)
            .default_size(250.0)
            .show(ui, |ui| self.tools_ui(ui));
        egui::CentralPanel::no_frame().show(ui, |ui| {
            if std::mem::take(&mut self.reframe)
                && let Some(bounds) = self
                    .document()
                    .and_then(|d| framing_bounds(&d.scene.positions_m))
            {
                let rect = ui.available_rect_before_wrap();
                self.viewport.camera = super::camera::Camera::framing_in(bounds, rect);
            }
            let has_scene = self.active.is_some();
            let legend = self.coloring.as_ref().map(|c| &c.legend);
            let gestures = self.viewport.ui(ui, &mut self.tools, has_scene, legend);
            for region in &gestures.regions {
                self.paint(region);
            }
            if gestures.stroke_ended {
                self.finish_stroke();
            }
            self.prepare_brush(ui);
            self.messages_ui(ui);
        });
        shortcuts::help_ui(&ctx, &mut self.show_help);
        self.recovery_ui(&ctx);
    }

    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        ui.horizontal(|ui| {
            ui.strong("travlab");
            ui.separator();
            let has_doc = self.active.is_some();
            let can_undo = self.document().is_some_and(|d| d.history.can_undo());
            let can_redo = self.document().is_some_and(|d| d.history.can_redo());
            for (enabled, text, action) in [
                (true, "Open… (Ctrl+O)", Action::Open),
                (has_doc, "Save (Ctrl+S)", Action::Save),
                (has_doc, "Save as…", Action::SaveAs),
                (can_undo, "Undo", Action::Undo),
                (can_redo, "Redo", Action::Redo),
            ] {
                if ui.add_enabled(enabled, egui::Button::new(text)).clicked() {
                    self.act(&ctx, action);
                }
            }
            ui.separator();
            #[cfg(not(target_arch = "wasm32"))]
            {
                let running = self.model.running();
                if ui
                    .add_enabled(
                        has_doc && !running,
                        egui::Button::new(if running {
                            "Running model…"
                        } else {
                            "Run model (Ctrl+R)"
                        }),
                    )
                    .clicked()
                {
                    self.run_model();
                }
                if ui
                    .button("Model…")
                    .on_hover_text(self.model.dir_text())
                    .clicked()
                    && let Some(dir) = rfd::FileDialog::new()
                        .set_title("Model folder")
                        .pick_folder()
                {
                    self.model.dir = Some(dir);
                }
                ui.separator();
            }
            ui.add(
                egui::Slider::new(&mut self.viewport.point_size_px, 1.0..=12.0).text("point size"),
            );
            if ui.button("Top").clicked() {
                self.act(&ctx, Action::TopView);
            }
            if ui.button("Side").clicked() {
                self.act(&ctx, Action::SideView);
            }
            if ui.button("Reset view").clicked() {
                self.act(&ctx, Action::ResetView);
            }
            if ui.button("Help (F1)").clicked() {
                self.show_help = !self.show_help;
            }
        });
    }

    fn status_ui(&mut self, ui: &mut egui::Ui) {
        let dt_ms = ui.input(|i| i.unstable_dt) * 1000.0;
        ui.horizontal(|ui| {
            let stats = self.stats();
            match self.document() {
                Some(doc) => {
                    let (shown, [u, p, n]) = stats.unwrap_or_default();
                    ui.label(format!(
                        "{}: {shown} of {} points shown",
                        doc.name(),
                        doc.scene.len()
                    ));
                    ui.separator();
                    ui.label(format!("labels +{p} -{n} ?{u}"));
                    ui.separator();
                    if doc.is_dirty() {
                        ui.colored_label(egui::Color32::from_rgb(240, 190, 60), "unsaved changes");
                    } else {
                        ui.label("saved");
                    }
                    ui.separator();
                    ui.label(format!("{} undo steps", doc.history.depth()));
                }
                None => {
                    ui.label("no scene open");
                }
            }
            ui.separator();
            ui.label(format!("frame {dt_ms:.1} ms"));
            if self.last_select_ms > 0.0 {
                ui.label(format!("brush {:.2} ms", self.last_select_ms));
            }
            if let Some(m) = self.messages.last() {
                ui.separator();
                let color = if m.error {
                    egui::Color32::LIGHT_RED
                } else {
                    ui.visuals().text_color()
                };
                ui.colored_label(color, &m.text);
            }
        });
    }

    fn stats(&mut self) -> Option<(usize, [usize; 3])> {
        let index = self.active?;
        let doc = &self.docs[index];
        let band = self.tools.band();
        let key = (
            index,
            doc.edits(),
            self.stroke.as_ref().map_or(0, Stroke::len),
            band,
        );
        if let Some((k, shown, counts)) = self.stats
            && k == key
        {
            return Some((shown, counts));
        }
        let shown = match band {
            Some((lo, hi)) => doc
                .scene
                .positions_m
                .iter()
                .filter(|p| (lo..=hi).contains(&p[2]))
                .count(),
            None => doc.scene.len(),
        };
        let counts = doc.scene.label_counts();
        self.stats = Some((key, shown, counts));
        Some((shown, counts))
    }

    fn scenes_ui(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) {
        ui.heading("Open scenes");
        let mut activate = None;
        let mut close = None;
        for (i, doc) in self.docs.iter().enumerate() {
            ui.horizontal(|ui| {
                let dirty = if doc.is_dirty() { " *" } else { "" };
                let role = doc
                    .role
                    .map(|r| format!(" [{}]", r.name()))
                    .unwrap_or_default();
                if ui
                    .selectable_label(
                        self.active == Some(i),
                        format!("{}{role}{dirty}", doc.name()),
                    )
                    .clicked()
                {
                    activate = Some(i);
                }
                if ui
                    .small_button("x")
                    .on_hover_text("close (unsaved labels are autosaved first)")
                    .clicked()
                {
                    close = Some(i);
                }
            });
        }
        if let Some(i) = activate {
            self.activate(i, false);
        }
        if let Some(i) = close {
            self.close(i);
        }
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(doc) = self.document()
            && !doc.is_dirty()
            && doc.support_path().is_file()
            && let Some(list) = &self.scene_list
            && !list.set.support.iter().any(|p| p == &doc.support_path())
            && ui
                .button("Add saved labels to the scene set")
                .on_hover_text("adds NAME.support.ply to scenes.toml as a support scene")
                .clicked()
        {
            self.add_to_set();
        }
        ui.separator();
        ui.heading("Scene set");
        let open: Vec<PathBuf> = self.docs.iter().map(|d| d.source.clone()).collect();
        let clicked = match &mut self.scene_list {
            Some(list) => list.ui(ui, &open),
            None => {
                ui.label("none open (open a folder with scenes.toml)");
                None
            }
        };
        let _ = ctx;
        if let Some((path, role)) = clicked {
            match self.docs.iter().position(|d| d.source == path) {
                Some(i) => self.activate(i, false),
                None => {
                    #[cfg(not(target_arch = "wasm32"))]
                    self.open_scene(&path, Some(role));
                    #[cfg(target_arch = "wasm32")]
                    let _ = role;
                }
            }
        }
    }

    fn tools_ui(&mut self, ui: &mut egui::Ui) {
        let z = self
            .document()
            .and_then(|d| d.scene.bounds_m())
            .map(|(lo, hi)| (lo[2], hi[2]))
            .unwrap_or((-1.0, 3.0));
        self.tools.ui(ui, z);
        ui.separator();
        ui.label("Colour by");
        let modes: Vec<(ColorMode, bool)> = ColorMode::ALL
            .iter()
            .map(|&m| (m, self.document().is_some_and(|d| m.available(d))))
            .collect();
        for (mode, enabled) in modes {
            let text = format!("{} ({:?})", mode.name(), mode.key());
            if ui
                .add_enabled(
                    enabled,
                    egui::Button::selectable(self.color_mode == mode, text),
                )
                .clicked()
            {
                self.set_color_mode(mode);
            }
        }
    }

    fn messages_ui(&mut self, ui: &mut egui::Ui) {
        let rect = self.viewport.rect;
        let mut dismiss = None;
        let shown: Vec<(usize, Message)> = self
            .messages
            .iter()
            .cloned()
            .enumerate()
            .rev()
            .take(4)
            .collect();
        egui::Area::new(egui::Id::unique("travlab messages"))
            .fixed_pos(rect.left_bottom() + egui::vec2(8.0, -8.0 - 28.0 * shown.len() as f32))
            .show(ui.ctx(), |ui| {
                for (i, m) in shown.iter().rev() {
                    egui::Frame::popup(ui.style()).show(ui, |ui| {
                        ui.horizontal(|ui| {
                            let color = if m.error {
                                egui::Color32::LIGHT_RED
                            } else {
                                ui.visuals().text_color()
                            };
                            ui.colored_label(color, &m.text);
                            if ui.small_button("x").clicked() {
                                dismiss = Some(*i);
                            }
                        });
                    });
                }
            });
        if let Some(i) = dismiss {
            self.messages.remove(i);
        }
    }

    fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        for file in dropped {
            #[cfg(not(target_arch = "wasm32"))]
            self.open_path(file.path(), ctx);
            #[cfg(target_arch = "wasm32")]
            {
                // The browser reads files asynchronously: they come back through the inbox.
                let inbox = Arc::clone(&self.inbox);
                let ctx = ctx.clone();
                wasm_bindgen_futures::spawn_local(async move {
                    let name = file.path().to_string_lossy().into_owned();
                    let bytes = file.bytes_async().await;
                    if let Ok(mut v) = inbox.lock() {
                        v.push((name, bytes));
                    }
                    ctx.request_repaint();
                });
            }
        }
    }

    fn close(&mut self, index: usize) {
        self.finish_stroke();
        #[cfg(not(target_arch = "wasm32"))]
        if let Err(e) = super::document::autosave(&mut self.docs[index]) {
            // Keep it open: closing now would lose the labels.
            self.error(format!("not closed, autosave failed: {e}"));
            return;
        }
        self.docs.remove(index);
        let next = match self.active {
            Some(a) if a > index => Some(a - 1),
            Some(a) if a == index => self.docs.len().checked_sub(1).map(|n| a.min(n)),
            other => other,
        };
        self.active = None;
        match next {
            Some(n) => self.activate(n, false),
            None => {
                self.coloring = None;
            }
        }
    }

    /// Autosaves every document with unsaved work not yet autosaved.
    pub fn autosave_all(&mut self) {
        self.finish_stroke();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let mut errors = Vec::new();
            for doc in &mut self.docs {
                if let Err(e) = super::document::autosave(doc) {
                    errors.push(format!("autosave failed: {e}"));
                }
            }
            for e in errors {
                self.error(e);
            }
        }
    }

    fn autosave_tick(&mut self, ctx: &egui::Context) {
        let now = ctx.input(|i| i.time);
        let last = *self.last_autosave_s.get_or_insert(now);
        if now - last >= AUTOSAVE_SECS {
            self.last_autosave_s = Some(now);
            if self.stroke.is_none() {
                self.autosave_all();
            }
        }
        if self.docs.iter().any(Document::needs_autosave) {
            ctx.request_repaint_after(std::time::Duration::from_secs_f64(
                (AUTOSAVE_SECS - (now - last)).max(1.0),
            ));
        }
    }

    pub fn save_active(&mut self) {
        self.finish_stroke();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let Some(index) = self.active else { return };
            match super::document::save(&mut self.docs[index]) {
                Ok(path) => self.info(format!("saved {}", path.display())),
                Err(e) => self.error(format!("not saved (labels kept): {e}")),
            }
        }
        #[cfg(target_arch = "wasm32")]
        self.download_active();
    }

    fn save_as_dialog(&mut self) {
        self.finish_stroke();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let Some(index) = self.active else { return };
            let doc = &self.docs[index];
            let suggested = doc.support_path();
            let mut dialog = rfd::FileDialog::new()
                .add_filter("PLY", &["ply"])
                .set_title("Save labels as");
            if let Some(dir) = suggested.parent() {
                dialog = dialog.set_directory(dir);
            }
            if let Some(name) = suggested.file_name() {
                dialog = dialog.set_file_name(name.to_string_lossy());
            }
            let Some(path) = dialog.save_file() else {
                return;
            };
            if path == doc.source {
                self.error("not saved: that is the source scan; labels go to a new file");
                return;
            }
            match travlab_core::io::write_scene(&path, &doc.scene) {
                Ok(_) => self.info(format!("saved {}", path.display())),
                Err(e) => self.error(format!("not saved (labels kept): {e}")),
            }
        }
        #[cfg(target_arch = "wasm32")]
        self.download_active();
    }

    #[cfg(target_arch = "wasm32")]
    fn download_active(&mut self) {
        let Some(doc) = self.document() else { return };
        let name = doc
            .support_path()
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        match doc.support_bytes() {
            Ok(bytes) => {
                wasm_bindgen_futures::spawn_local(async move {
                    if let Some(handle) = rfd::AsyncFileDialog::new()
                        .set_file_name(&name)
                        .save_file()
                        .await
                    {
                        let _ = handle.write(&bytes).await;
                    }
                });
                if let Some(doc) = self.document_mut() {
                    doc.mark_saved();
                }
            }
            Err(e) => self.error(format!("not saved: {e}")),
        }
    }

    fn open_dialog(&mut self, ctx: &egui::Context) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let picked = rfd::FileDialog::new()
                .add_filter("scenes and scene sets", &["ply", "bin", "toml"])
                .set_title("Open a scene or a scenes.toml")
                .pick_files();
            for path in picked.unwrap_or_default() {
                self.open_path(&path, ctx);
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            let inbox = Arc::clone(&self.inbox);
            let ctx = ctx.clone();
            wasm_bindgen_futures::spawn_local(async move {
                if let Some(files) = rfd::AsyncFileDialog::new()
                    .add_filter("scenes", &["ply", "bin"])
                    .pick_files()
                    .await
                {
                    for f in files {
                        let bytes = f.read().await;
                        if let Ok(mut v) = inbox.lock() {
                            v.push((f.file_name(), Ok(bytes)));
                        }
                    }
                    ctx.request_repaint();
                }
            });
        }
    }

    fn run_model(&mut self) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let Some(doc) = self.document() else { return };
            let scene = doc.scene.clone();
            let source = doc.source.clone();
            if let Err(e) = self.model.start(source, scene) {
                self.error(e);
            } else {
                self.info("running the model…");
            }
        }
        #[cfg(target_arch = "wasm32")]
        self.info("running a model needs the desktop app for now");
    }

    fn poll_jobs(&mut self, ctx: &egui::Context) {
        #[cfg(not(target_arch = "wasm32"))]
        if self.model.running() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        #[cfg(target_arch = "wasm32")]
        let _ = ctx;
        #[cfg(not(target_arch = "wasm32"))]
        if let Some((source, result)) = self.model.poll() {
            match result {
                Ok((prediction, secs)) => {
                    let Some(i) = self.docs.iter().position(|d| d.source == source) else {
                        return;
                    };
                    self.docs[i].prediction = Some(prediction);
                    self.info(format!("model ran in {secs:.1} s"));
                    if self.active == Some(i) {
                        self.set_color_mode(ColorMode::Prediction);
                    }
                }
                Err(e) => self.error(format!("model: {e}")),
            }
        }
    }

    fn recovery_ui(&mut self, ctx: &egui::Context) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let Some((index, recovery)) = self.recovery.clone() else {
                return;
            };
            let mut choice = None;
            egui::Modal::new(egui::Id::unique("travlab recovery")).show(ctx, |ui| {
                ui.heading("Recover unsaved labels?");
                let name = self.docs.get(index).map(Document::name).unwrap_or_default();
                let age = recovery
                    .modified
                    .elapsed()
                    .map(|d| d.as_secs())
                    .unwrap_or(0);
                ui.label(format!(
                    "{name} has an autosave from {} newer than its saved labels.",
                    format_age(age)
                ));
                ui.horizontal(|ui| {
                    if ui.button("Recover").clicked() {
                        choice = Some(true);
                    }
                    if ui.button("Discard autosave").clicked() {
                        choice = Some(false);
                    }
                });
            });
            match choice {
                Some(true) => {
                    self.recovery = None;
                    self.recover(index, &recovery);
                }
                Some(false) => {
                    self.recovery = None;
                    if let Err(e) = super::document::discard_recovery(&recovery) {
                        self.error(format!("{}: {e}", recovery.path.display()));
                    }
                }
                None => {}
            }
        }
        #[cfg(target_arch = "wasm32")]
        let _ = ctx;
    }
}

/// Whether `path` names a scene set: a folder, or its `scenes.toml`.
#[cfg(not(target_arch = "wasm32"))]
fn is_scene_set(path: &Path) -> bool {
    path.is_dir()
        || path
            .file_name()
            .is_some_and(|n| n == travlab_core::sceneset::SCENES_TOML)
}

/// The scene set (`scenes.toml`) in a folder above `scene`, if any.
#[cfg(not(target_arch = "wasm32"))]
fn enclosing_set(scene: &Path) -> Option<PathBuf> {
    let abs = scene.canonicalize().ok()?;
    abs.ancestors()
        .skip(1)
        .take(3)
        .map(|d| d.join(travlab_core::sceneset::SCENES_TOML))
        .find(|p| p.is_file())
}

#[cfg(not(target_arch = "wasm32"))]
fn format_age(secs: u64) -> String {
    match secs {
        0..=59 => format!("{secs} s ago"),
        60..=3599 => format!("{} min ago", secs / 60),
        _ => format!("{} h ago", secs / 3600),
    }
}

/// Bounds of all but the outermost 0.5 % of points on each axis: a few
/// stray returns far away should not shrink the scene to a dot.
fn framing_bounds(positions: &[[f32; 3]]) -> Option<([f32; 3], [f32; 3])> {
    if positions.is_empty() {
        return None;
    }
    let step = (positions.len() / 100_000).max(1);
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for a in 0..3 {
        let mut v: Vec<f32> = positions.iter().step_by(step).map(|p| p[a]).collect();
        let n = v.len();
        let (l, h) = (n / 200, (n - 1) - n / 200);
        lo[a] = *v.select_nth_unstable_by(l, f32::total_cmp).1;
        hi[a] = *v.select_nth_unstable_by(h, f32::total_cmp).1;
    }
    Some((lo, hi))
}

/// Milliseconds from an arbitrary start, for timing a selection.
fn now_ms() -> f64 {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use std::sync::OnceLock;
        static START: OnceLock<std::time::Instant> = OnceLock::new();
        START
            .get_or_init(std::time::Instant::now)
            .elapsed()
            .as_secs_f64()
            * 1000.0
    }
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()
            .and_then(|w| w.performance())
            .map(|p| p.now())
            .unwrap_or(0.0)
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl TravlabApp {
    /// Opens a scene file, a scene set folder or its `scenes.toml`.
    pub fn open_path(&mut self, path: &Path, ctx: &egui::Context) {
        if is_scene_set(path) {
            self.open_set(path, ctx);
        } else {
            let role = self.scene_list.as_ref().and_then(|l| l.role_of(path));
            self.open_scene(path, role);
        }
    }

    /// Opens `path` at the first frame (the context is not there before).
    /// A scene inside a scene set's folder brings its set along.
    pub fn open_later(&mut self, path: PathBuf) {
        if is_scene_set(&path) {
            self.pending_set = Some(path);
        } else {
            self.pending_set = enclosing_set(&path);
            self.open_scene(&path, None);
        }
    }

    pub fn open_set(&mut self, path: &Path, ctx: &egui::Context) {
        match travlab_core::sceneset::SceneSet::open(path) {
            Ok(set) => {
                self.info(format!("scene set {}", set.path.display()));
                let list = SceneList::new(set, ctx);
                for doc in &mut self.docs {
                    doc.role = doc.role.or_else(|| list.role_of(&doc.source));
                }
                self.scene_list = Some(list);
            }
            Err(e) => self.error(e.to_string()),
        }
    }

    pub fn open_scene(&mut self, path: &Path, role: Option<Role>) {
        if let Some(i) = self.docs.iter().position(|d| d.source == path) {
            self.activate(i, false);
            return;
        }
        let set = self.scene_list.as_ref().map(|l| &l.set);
        match super::document::open(path, set, role) {
            Ok(opened) => {
                let index = self.add_document(opened.document);
                for note in opened.notes {
                    self.info(note);
                }
                self.info(format!("opened {}", path.display()));
                if let Some(r) = opened.recovery {
                    self.recovery = Some((index, r));
                }
            }
            Err(e) => self.error(e.to_string()),
        }
    }

    fn recover(&mut self, index: usize, recovery: &super::document::Recovery) {
        let result = super::document::read_recovery(&self.docs[index], recovery)
            .and_then(|labels| self.docs[index].take_labels(&labels));
        match result {
            Ok(n) => {
                self.info(format!("recovered {n} changed labels (Ctrl+Z undoes it)"));
                if self.active == Some(index) {
                    self.recolor_all();
                }
                self.refresh_counts();
            }
            Err(e) => self.error(format!("not recovered: {e}")),
        }
    }

    /// The model folder "Run model" uses (default: `sample_scenes/model` when
    /// the app runs from the repository).
    pub fn set_model_dir(&mut self, dir: PathBuf) {
        self.model.dir = Some(dir);
    }

    /// Whether a prediction is being computed.
    pub fn model_running(&self) -> bool {
        self.model.running()
    }

    /// The offered recovery, if any (for tests).
    pub fn pending_recovery(&self) -> Option<&Path> {
        self.recovery.as_ref().map(|(_, r)| r.path.as_path())
    }

    /// Adds the active scene's saved support file to the scene set's support list.
    pub fn add_to_set(&mut self) {
        let (Some(doc), Some(list)) = (self.document(), self.scene_list.as_ref()) else {
            return;
        };
        let support = doc.support_path();
        let mut file = list.set.file.clone();
        let dir = list.set.dir().to_path_buf();
        file.support
            .push(super::scene_list::relative_to(&support, &dir));
        let result = file
            .write(&dir)
            .and_then(|p| travlab_core::sceneset::SceneSet::open(&p));
        match result {
            Ok(set) => {
                let ctx = self.ctx.clone().unwrap_or_default();
                self.info(format!(
                    "{} is a support scene of {}",
                    support.display(),
                    set.path.display()
                ));
                self.scene_list = Some(SceneList::new(set, &ctx));
            }
            Err(e) => self.error(format!("scene set not changed: {e}")),
        }
    }
}
