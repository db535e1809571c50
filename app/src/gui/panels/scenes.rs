//! The left panel: the open scenes and the scene set.

use std::path::PathBuf;

use eframe::egui;

use super::context::PanelCtx;
use crate::gui::command::{Command, Commands};
use crate::gui::platform::CAPS;
use crate::gui::shortcuts::Action;

#[derive(Default)]
pub struct ScenesPanel;

impl ScenesPanel {
    pub fn show(&mut self, ui: &mut egui::Ui, cx: &PanelCtx<'_>, out: &mut Commands) {
        ui.heading("Open scenes");
        for (id, doc) in cx.workspace.iter() {
            ui.horizontal(|ui| {
                let dirty = if doc.is_dirty() { " *" } else { "" };
                let role = doc
                    .role
                    .map(|r| format!(" [{}]", r.name()))
                    .unwrap_or_default();
                if ui
                    .selectable_label(
                        cx.workspace.active() == Some(id),
                        format!("{}{role}{dirty}", doc.name()),
                    )
                    .clicked()
                {
                    out.push(Command::Activate(id));
                }
                if ui
                    .small_button("x")
                    .on_hover_text("close (unsaved labels are autosaved first)")
                    .clicked()
                {
                    out.push(Command::Close(id));
                }
            });
        }
        if CAPS.file_paths
            && let Some(doc) = cx.workspace.active_doc()
            && !doc.is_dirty()
            && doc.support_path().is_file()
            && let Some(list) = cx.scene_list
            && !list.set.support.iter().any(|p| p == &doc.support_path())
            && ui
                .button("Add saved labels to the scene set")
                .on_hover_text("adds NAME.support.ply to scenes.toml as a support scene")
                .clicked()
        {
            out.push(Command::AddToSet);
        }
        if let Some(seq) = &cx.workspace.sequence {
            ui.separator();
            ui.heading("Sequence");
            ui.label(seq.position_text());
            ui.horizontal(|ui| {
                for (text, action, enabled) in [
                    (
                        "< Previous (PageUp)",
                        Action::PreviousScene,
                        seq.step(false).is_some(),
                    ),
                    (
                        "Next (PageDown) >",
                        Action::NextScene,
                        seq.step(true).is_some(),
                    ),
                ] {
                    if ui.add_enabled(enabled, egui::Button::new(text)).clicked() {
                        out.push(Command::Action(action));
                    }
                }
            });
            ui.label(if CAPS.file_paths {
                "Moving on saves this scan's labels; the model's sure points wait as suggestions (Enter accepts)."
            } else {
                "Moving on keeps this scan's labels in the page (Save downloads them); the model's sure points wait as suggestions (Enter accepts)."
            });
        }
        ui.separator();
        ui.heading("Scene set");
        let open: Vec<PathBuf> = cx.workspace.iter().map(|(_, d)| d.source.clone()).collect();
        let clicked = match cx.scene_list {
            Some(list) => list.ui(ui, &open),
            None => {
                ui.label("none open (open a folder with scenes.toml)");
                None
            }
        };
        if let Some((path, role)) = clicked {
            out.push(match cx.workspace.find_source(&path) {
                Some(id) => Command::Activate(id),
                None => Command::OpenListed { path, role },
            });
        }
    }
}
