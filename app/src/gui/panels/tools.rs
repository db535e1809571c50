//! The right panel: the labelling tools, the grow brush's settings and the
//! colour modes.

use eframe::egui;
use travlab_core::accept::{default_threshold, max_abs_margin};

use super::context::PanelCtx;
use crate::gui::command::{Command, Commands};
use crate::gui::shortcuts::Action;
use crate::gui::view::colors::ColorMode;
use crate::gui::view::tools::Tool;
use crate::gui::workspace::document::Document;

#[derive(Default)]
pub struct ToolsPanel;

impl ToolsPanel {
    pub fn show(&mut self, ui: &mut egui::Ui, cx: &PanelCtx<'_>, out: &mut Commands) {
        let doc = cx.workspace.active_doc();
        let z = doc
            .and_then(|d| d.scene.bounds_m())
            .map(|(lo, hi)| (lo[2], hi[2]))
            .unwrap_or((-1.0, 3.0));
        let mut tools = cx.tools.clone();
        tools.ui(ui, z);
        if tools != *cx.tools {
            out.push(Command::SetTools(Box::new(tools)));
        }
        if cx.tools.tool == Tool::Grow {
            grow_ui(ui, cx, out);
        }
        if let Some(doc) = doc.filter(|d| d.prediction.is_some()) {
            ui.separator();
            accept_ui(ui, cx, doc, out);
        }
        ui.separator();
        ui.label("Colour by");
        for mode in ColorMode::ALL {
            let enabled = doc.is_some_and(|d| mode.available(d));
            let text = format!("{} ({:?})", mode.name(), mode.key());
            if ui
                .add_enabled(
                    enabled,
                    egui::Button::selectable(cx.color_mode == mode, text),
                )
                .clicked()
            {
                out.push(Command::Action(Action::Color(mode)));
            }
        }
    }
}

/// Paint the open preview (Enter) or drop it (Esc): the grow brush's and
/// the accepted predictions' alike.
fn preview_buttons(ui: &mut egui::Ui, apply: &str, open: bool, out: &mut Commands) {
    if ui.add_enabled(open, egui::Button::new(apply)).clicked() {
        out.push(Command::Action(Action::ApplyPreview));
    }
    if ui
        .add_enabled(open, egui::Button::new("Cancel (Esc)"))
        .clicked()
    {
        out.push(Command::Action(Action::CancelPreview));
    }
}

/// The grow brush's settings, under the tools.
fn grow_ui(ui: &mut egui::Ui, cx: &PanelCtx<'_>, out: &mut Commands) {
    ui.label("Grow: brush seeds; connected points with embeddings like theirs are previewed.");
    let mut c = cx.grow.min_cosine;
    if ui
        .add(egui::Slider::new(&mut c, 0.5..=1.0).text("similarity at least (cosine)"))
        .changed()
    {
        out.push(Command::SetGrowThreshold(c));
    }
    let count = cx.grow.preview.as_ref().map(|p| p.indices.len());
    ui.horizontal(|ui| preview_buttons(ui, "Apply (Enter)", count.is_some(), out));
    if let Some(n) = count {
        ui.label(format!("{n} points in the preview"));
    }
}

/// Accepting the model's predictions: the threshold, the preview's
/// counts, and accept or cancel.
fn accept_ui(ui: &mut egui::Ui, cx: &PanelCtx<'_>, doc: &Document, out: &mut Commands) {
    let Some(pred) = doc.prediction.as_ref() else {
        return;
    };
    ui.strong("Accept predictions");
    ui.label("Points the model is sure of become labels; the rest is left to brush.");
    let top = max_abs_margin(&pred.margin).max(1e-3);
    let mut t = cx
        .accept
        .threshold
        .or_else(|| default_threshold(&pred.margin))
        .unwrap_or(0.0)
        .min(top);
    let mut overwrite = cx.accept.overwrite;
    let moved = ui
        .add(egui::Slider::new(&mut t, 0.0..=top).text("|margin| above"))
        .changed();
    let ticked = ui
        .checkbox(&mut overwrite, "Overwrite labelled points")
        .changed();
    if moved || ticked {
        out.push(Command::SetAccept {
            threshold: t,
            overwrite,
        });
    }
    let preview = cx
        .workspace
        .active()
        .and_then(|id| cx.accept.preview_of(id));
    ui.horizontal(|ui| {
        if ui.button("Preview (A)").clicked() {
            out.push(Command::Action(Action::AcceptPredictions));
        }
        preview_buttons(ui, "Accept (Enter)", preview.is_some(), out);
    });
    if let Some(p) = preview {
        let c = &p.confident;
        ui.label(format!(
            "{} points: {} traversable, {} not{}",
            c.len(),
            c.positive.len(),
            c.negative.len(),
            if cx.accept.overwrite {
                " (overwriting labels)"
            } else {
                " (labelled points kept)"
            }
        ));
    }
}
