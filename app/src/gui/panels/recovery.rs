//! The offer to recover an autosave newer than the saved labels.

use eframe::egui;

use super::context::PanelCtx;
use crate::gui::command::{Command, Commands};
use crate::gui::workspace::document::Document;
use crate::gui::workspace::document_io::PendingRecovery;

#[derive(Default)]
pub struct RecoveryPanel {
    /// The autosave on offer, until the user chooses.
    pub pending: Option<PendingRecovery>,
}

impl RecoveryPanel {
    pub fn show(&mut self, ctx: &egui::Context, cx: &PanelCtx<'_>, out: &mut Commands) {
        let Some(pending) = &self.pending else {
            return;
        };
        let mut choice = None;
        egui::Modal::new(egui::Id::unique("travlab recovery")).show(ctx, |ui| {
            ui.heading("Recover unsaved labels?");
            let name = cx
                .workspace
                .get(pending.doc)
                .map(Document::name)
                .unwrap_or_default();
            let age =
                (crate::gui::platform::unix_now_s() - pending.recovery.modified_s).max(0.0) as u64;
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
        if let Some(recover) = choice
            && let Some(pending) = self.pending.take()
        {
            out.push(if recover {
                Command::Recover(pending)
            } else {
                Command::DiscardRecovery(pending)
            });
        }
    }
}

fn format_age(secs: u64) -> String {
    match secs {
        0..=59 => format!("{secs} s ago"),
        60..=3599 => format!("{} min ago", secs / 60),
        _ => format!("{} h ago", secs / 3600),
    }
}
