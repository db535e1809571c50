//! Labels on screen: painting a stroke, undo and redo, and the colours they
//! change.

use eframe::egui;
use travlab_core::scene::Label;

use crate::colormap::label_color;
use crate::gui::platform::now_ms;
use crate::gui::shell::TravlabApp;
use crate::gui::view::accept::with_preview;
use crate::gui::view::colors::{ColorMode, coloring, labelled_done, rgba};
use crate::gui::view::highlight::dimmed;
use crate::gui::view::select::ScreenRegion;
use crate::gui::view::tools::Tool;
use crate::gui::workspace::document::Document;
use crate::gui::workspace::history::Stroke;

impl TravlabApp {
    pub fn set_color_mode(&mut self, mode: ColorMode) {
        let Some(doc) = self.document() else {
            self.view.color_mode = mode;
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
        self.view.color_mode = mode;
        self.recolor_all();
    }

    pub(crate) fn recolor_all(&mut self) {
        let Some(doc) = self.document() else { return };
        let c = coloring(doc, self.view.color_mode);
        let mut colors = c.colors.clone();
        if let Some(p) = self
            .workspace
            .active()
            .and_then(|d| self.view.accept.preview_of(d))
        {
            with_preview(&mut colors, p);
        }
        let shown = match self.highlighted() {
            Some(h) => dimmed(&colors, &h.indices),
            None => colors,
        };
        self.view.viewport.with_gpu(|g| g.set_colors(shown));
        self.view.coloring = Some(c);
    }

    /// Recolours the points a stroke, undo or redo touched.
    pub(crate) fn recolor(&mut self, touched: &[u32]) {
        if touched.is_empty() {
            return;
        }
        let color = match self.view.color_mode {
            ColorMode::Label => |l: Label| Some(rgba(label_color(l))),
            // An erased point's doubt needs the whole colouring again.
            ColorMode::LabelNext => |l: Label| (l != Label::Unlabeled).then(|| labelled_done(l)),
            _ => return,
        };
        let (Some(index), Some(c)) = (self.workspace.active(), self.view.coloring.as_mut()) else {
            return;
        };
        let labels = &self.workspace[index].scene.labels;
        let (mut lo, mut hi) = (usize::MAX, 0);
        if touched.iter().any(|&i| color(labels[i as usize]).is_none()) {
            self.recolor_all();
            return;
        }
        for &i in touched {
            let i = i as usize;
            c.colors[i] = color(labels[i]).expect("checked above");
            lo = lo.min(i);
            hi = hi.max(i);
        }
        let mut span = c.colors[lo..=hi].to_vec();
        if let Some(h) = self.view.highlighted.as_ref().filter(|h| h.doc == index) {
            span = dimmed(&span, &[]);
            for &i in h
                .indices
                .iter()
                .filter(|&&i| (lo..=hi).contains(&(i as usize)))
            {
                span[i as usize - lo] = c.colors[i as usize];
            }
        }
        self.view.viewport.with_gpu(|g| g.update_colors(lo, span));
    }

    /// The points of the active scene under `region`, as the brush takes them.
    pub(crate) fn pick(&mut self, region: &ScreenRegion) -> Vec<u32> {
        let Some(index) = self.workspace.active() else {
            return Vec::new();
        };
        let filter = self.view.tools.filter(self.view.viewport.point_size_px);
        let projector = self.view.viewport.projector();
        let start = now_ms();
        let positions = &self.workspace[index].scene.positions_m;
        let picked = self
            .view
            .viewport
            .screen
            .index(index, positions, &projector, &filter)
            .select_unsorted(region, filter.visible_only);
        self.view.last_select_ms = (now_ms() - start) as f32;
        picked
    }

    /// Paints `region` into the current stroke (with the grow tool: adds
    /// its points to the seeds). Returns the points changed.
    pub fn paint(&mut self, region: &ScreenRegion) -> usize {
        let Some(index) = self.workspace.active() else {
            return 0;
        };
        let picked = self.pick(region);
        if self.view.tools.tool == Tool::Grow {
            self.view.grow.seeds.extend(picked);
            return 0;
        }
        let doc = &mut self.workspace[index];
        let tools = self.view.tools.clone();
        let stroke = self.view.stroke.get_or_insert_with(Stroke::default);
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
    pub(crate) fn prepare_brush(&mut self, ui: &egui::Ui) {
        let still = self.view.last_camera == Some(self.view.viewport.camera);
        self.view.last_camera = Some(self.view.viewport.camera);
        if !still || self.view.tools.tool == Tool::Navigate || self.view.stroke.is_some() {
            return;
        }
        let Some(index) = self.workspace.active() else {
            return;
        };
        if !ui.rect_contains_pointer(self.view.viewport.rect) {
            return;
        }
        let filter = self.view.tools.filter(self.view.viewport.point_size_px);
        let projector = self.view.viewport.projector();
        let positions = &self.workspace[index].scene.positions_m;
        self.view
            .viewport
            .screen
            .index(index, positions, &projector, &filter);
    }

    /// Commits the stroke in progress as one undo step.
    pub fn finish_stroke(&mut self) {
        if !self.view.grow.seeds.is_empty() {
            self.preview_grow();
        }
        let Some(stroke) = self.view.stroke.take() else {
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

    pub(crate) fn refresh_counts(&mut self) {
        let Some(doc) = self.document() else { return };
        let (path, counts) = (doc.source.clone(), doc.scene.label_counts());
        if let Some(list) = &mut self.sets.scene_list {
            list.set_counts(&path, counts);
        }
    }
}
