//! The left panel: the open scenes and the scene set.

use std::path::PathBuf;

use eframe::egui;

use super::app::TravlabApp;
use super::platform::CAPS;

impl TravlabApp {
    pub(super) fn scenes_ui(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) {
        ui.heading("Open scenes");
        let mut activate = None;
        let mut close = None;
        for (i, doc) in self.workspace.iter() {
            ui.horizontal(|ui| {
                let dirty = if doc.is_dirty() { " *" } else { "" };
                let role = doc
                    .role
                    .map(|r| format!(" [{}]", r.name()))
                    .unwrap_or_default();
                if ui
                    .selectable_label(
                        self.workspace.active() == Some(i),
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
        if CAPS.file_paths
            && let Some(doc) = self.document()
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
        let open: Vec<PathBuf> = self
            .workspace
            .iter()
            .map(|(_, d)| d.source.clone())
            .collect();
        let clicked = match &mut self.scene_list {
            Some(list) => list.ui(ui, &open),
            None => {
                ui.label("none open (open a folder with scenes.toml)");
                None
            }
        };
        let _ = ctx;
        if let Some((path, role)) = clicked {
            match self.workspace.find_source(&path) {
                Some(i) => self.activate(i, false),
                None => self.open_scene(&path, Some(role)),
            }
        }
    }
}
