//! The offer to recover an autosave newer than the saved labels.

use std::path::Path;

use eframe::egui;

use super::app::{PendingRecovery, TravlabApp};
use super::document::Document;
use super::workspace::DocId;

impl TravlabApp {
    pub(super) fn recovery_ui(&mut self, ctx: &egui::Context) {
        {
            let Some(PendingRecovery {
                doc: index,
                recovery,
            }) = self.recovery.clone()
            else {
                return;
            };
            let mut choice = None;
            egui::Modal::new(egui::Id::unique("travlab recovery")).show(ctx, |ui| {
                ui.heading("Recover unsaved labels?");
                let name = self
                    .workspace
                    .get(index)
                    .map(Document::name)
                    .unwrap_or_default();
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
                    if let Err(e) = super::document_io::discard_recovery(&recovery) {
                        self.error(format!("{}: {e}", recovery.path.display()));
                    }
                }
                None => {}
            }
        }
    }
}

impl TravlabApp {
    pub(super) fn recover(&mut self, index: DocId, recovery: &super::document_io::Recovery) {
        let result = super::document_io::read_recovery(&self.workspace[index], recovery)
            .map_err(anyhow::Error::from)
            .and_then(|labels| Ok(self.workspace[index].take_labels(&labels)?));
        match result {
            Ok(n) => {
                self.info(format!("recovered {n} changed labels (Ctrl+Z undoes it)"));
                if self.workspace.active() == Some(index) {
                    self.recolor_all();
                }
                self.refresh_counts();
            }
            Err(e) => self.error(format!("not recovered: {e:#}")),
        }
    }

    /// The offered recovery, if any (for tests).
    pub fn pending_recovery(&self) -> Option<&Path> {
        self.recovery.as_ref().map(|r| r.recovery.path.as_path())
    }
}

pub(super) fn format_age(secs: u64) -> String {
    match secs {
        0..=59 => format!("{secs} s ago"),
        60..=3599 => format!("{} min ago", secs / 60),
        _ => format!("{} h ago", secs / 3600),
    }
}
