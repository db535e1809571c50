//! The menu bar: file actions, undo, the model, the view.

use eframe::egui;

use super::app::TravlabApp;
use super::command::Command;
use super::platform::{self, CAPS};
use super::shortcuts::Action;

impl TravlabApp {
    pub(super) fn menu_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        ui.horizontal(|ui| {
            ui.strong("travlab");
            ui.separator();
            let has_doc = self.workspace.active().is_some();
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
            if CAPS.threads {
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
            }
            if CAPS.rerun {
                self.rerun_menu_ui(ui);
            }
            ui.menu_button("Model", |ui| {
                if CAPS.threads {
                    if ui
                        .button("Choose a model folder…")
                        .on_hover_text(self.model.dir_text())
                        .clicked()
                        && let Some(dir) = platform::pick_folder("Model folder")
                    {
                        self.model.dir = Some(dir);
                    }
                    ui.label(egui::RichText::new(self.model.dir_text()).small().weak());
                    ui.separator();
                    if ui.button("Train / fine-tune… (Ctrl+T)").clicked() {
                        self.commands.push(Command::Action(Action::ShowTraining));
                    }
                    if ui.button("Proxy inspector (Ctrl+P)").clicked() {
                        self.commands.push(Command::Action(Action::ShowProxies));
                    }
                }
                if ui.button("Where to label next (Ctrl+L)").clicked() {
                    self.commands.push(Command::Action(Action::ShowLabelNext));
                }
            });
            ui.separator();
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
}
