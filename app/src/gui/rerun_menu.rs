//! The "Rerun" menu: spawn a viewer or connect to one, or stop; while a
//! link is live, each frame sends what changed ([`RerunLink`]).

use eframe::egui;

use super::app::TravlabApp;
use super::platform::RerunLink;

impl TravlabApp {
    /// The "Rerun" menu: spawn a viewer or connect to one, or stop.
    pub(super) fn rerun_menu_ui(&mut self, ui: &mut egui::Ui) {
        let live = self.rerun.link.is_some();
        ui.menu_button(if live { "Rerun ●" } else { "Rerun" }, |ui| {
            let has_doc = self.workspace.active().is_some();
            if live {
                if ui.button("Stop sending to Rerun").clicked() {
                    self.rerun.link = None;
                    self.info("stopped sending to Rerun");
                }
                return;
            }
            if ui
                .add_enabled(has_doc, egui::Button::new("Send to Rerun (spawn a viewer)"))
                .clicked()
            {
                self.send_to_rerun(None);
            }
            ui.horizontal(|ui| {
                ui.add(egui::TextEdit::singleline(&mut self.rerun.url).desired_width(260.0));
                if ui
                    .add_enabled(has_doc, egui::Button::new("Connect"))
                    .clicked()
                {
                    let url = self.rerun.url.clone();
                    self.send_to_rerun(Some(&url));
                }
            });
        });
    }

    pub(super) fn send_to_rerun(&mut self, url: Option<&str>) {
        let Some(doc) = self.document() else { return };
        match RerunLink::open(url, doc) {
            Ok(link) => {
                self.rerun.link = Some(link);
                self.info("sending the scene to Rerun");
                self.sync_rerun();
            }
            Err(e) => self.error(format!("{e:#}")),
        }
    }

    /// Each frame: what changed goes to the viewer.
    pub(super) fn sync_rerun(&mut self) {
        let Some(link) = &mut self.rerun.link else {
            return;
        };
        let Some(doc) = self.workspace.active().and_then(|a| self.workspace.get(a)) else {
            return;
        };
        if let Err(e) = link.sync(doc, self.model.bank.as_ref()) {
            self.rerun.link = None;
            self.error(format!("rerun: {e:#}; stopped sending"));
        }
    }
}
