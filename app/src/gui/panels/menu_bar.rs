//! The menu bar: file actions, undo, the model, Rerun, the view. Its
//! buttons give the same actions the shortcuts give.

use eframe::egui;

use super::context::PanelCtx;
use crate::gui::command::{Command, Commands};
use crate::gui::platform::{CAPS, RerunLink};
use crate::gui::shortcuts::Action;

pub struct MenuBar {
    /// The viewer to connect to.
    pub rerun_url: String,
}

impl Default for MenuBar {
    fn default() -> MenuBar {
        MenuBar {
            rerun_url: RerunLink::default_url(),
        }
    }
}

impl MenuBar {
    pub fn show(&mut self, ui: &mut egui::Ui, cx: &PanelCtx<'_>, out: &mut Commands) {
        let action = |out: &mut Commands, a| out.push(Command::Action(a));
        ui.horizontal(|ui| {
            ui.strong("travlab");
            ui.separator();
            let doc = cx.workspace.active_doc();
            let has_doc = doc.is_some();
            let can_undo = doc.is_some_and(|d| d.history.can_undo());
            let can_redo = doc.is_some_and(|d| d.history.can_redo());
            for (enabled, text, a) in [
                (true, "Open… (Ctrl+O)", Action::Open),
                (true, "Open folder… (Ctrl+Shift+O)", Action::OpenFolder),
                (has_doc, "Save (Ctrl+S)", Action::Save),
                (has_doc, "Save as…", Action::SaveAs),
                (can_undo, "Undo", Action::Undo),
                (can_redo, "Redo", Action::Redo),
            ] {
                if ui.add_enabled(enabled, egui::Button::new(text)).clicked() {
                    action(out, a);
                }
            }
            ui.separator();
            let running = cx.model.running();
            let text = if running {
                "Running model…"
            } else {
                "Run model (Ctrl+R)"
            };
            if ui
                .add_enabled(has_doc && !running, egui::Button::new(text))
                .clicked()
            {
                action(out, Action::RunModel);
            }
            if CAPS.rerun {
                self.rerun_ui(ui, cx, out);
            }
            ui.menu_button("Model", |ui| {
                let choose = if CAPS.file_paths {
                    "Choose a model folder…"
                } else {
                    "Open a model (model.json and model.safetensors)…"
                };
                if ui
                    .button(choose)
                    .on_hover_text(cx.model.dir_text())
                    .clicked()
                {
                    out.push(Command::ChooseModelDir);
                }
                ui.label(egui::RichText::new(cx.model.dir_text()).small().weak());
                ui.separator();
                if ui.button("Train / fine-tune… (Ctrl+T)").clicked() {
                    action(out, Action::ShowTraining);
                }
                if ui.button("Proxy inspector (Ctrl+P)").clicked() {
                    action(out, Action::ShowProxies);
                }
                if ui.button("Where to label next (Ctrl+L)").clicked() {
                    action(out, Action::ShowLabelNext);
                }
            });
            ui.separator();
            let mut size = cx.point_size_px;
            if ui
                .add(egui::Slider::new(&mut size, 1.0..=12.0).text("point size"))
                .changed()
            {
                out.push(Command::SetPointSize(size));
            }
            for (text, a) in [
                ("Top", Action::TopView),
                ("Side", Action::SideView),
                ("Reset view", Action::ResetView),
                ("Help (F1)", Action::Help),
            ] {
                if ui.button(text).clicked() {
                    action(out, a);
                }
            }
        });
    }

    /// The "Rerun" menu: spawn a viewer or connect to one, or stop.
    fn rerun_ui(&mut self, ui: &mut egui::Ui, cx: &PanelCtx<'_>, out: &mut Commands) {
        let live = cx.rerun_live;
        ui.menu_button(if live { "Rerun ●" } else { "Rerun" }, |ui| {
            let has_doc = cx.workspace.active().is_some();
            if live {
                if ui.button("Stop sending to Rerun").clicked() {
                    out.push(Command::StopRerun);
                }
                return;
            }
            if ui
                .add_enabled(has_doc, egui::Button::new("Send to Rerun (spawn a viewer)"))
                .clicked()
            {
                out.push(Command::SendToRerun { url: None });
            }
            ui.horizontal(|ui| {
                ui.add(egui::TextEdit::singleline(&mut self.rerun_url).desired_width(260.0));
                if ui
                    .add_enabled(has_doc, egui::Button::new("Connect"))
                    .clicked()
                {
                    out.push(Command::SendToRerun {
                        url: Some(self.rerun_url.clone()),
                    });
                }
            });
        });
    }
}
