//! The status bar: points shown, label counts, unsaved changes, undo
//! depth, frame and brush time, the last message.

use eframe::egui;

use super::app::{CountsKey, ShownCounts, TravlabApp};
use super::history::Stroke;

impl TravlabApp {
    pub(super) fn status_ui(&mut self, ui: &mut egui::Ui) {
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
            self.jobs_status_ui(ui);
            ui.label(format!("frame {dt_ms:.1} ms"));
            if self.last_select_ms > 0.0 {
                ui.label(format!("brush {:.2} ms", self.last_select_ms));
            }
            ui.separator();
            let log = format!("Messages ({})", self.messages.len());
            if ui
                .selectable_label(self.show_messages, log)
                .on_hover_text("every message since the app opened")
                .clicked()
            {
                self.show_messages = !self.show_messages;
            }
            if let Some(m) = self.messages.last() {
                let color = if m.error {
                    egui::Color32::LIGHT_RED
                } else {
                    ui.visuals().text_color()
                };
                ui.colored_label(color, &m.text);
            }
        });
    }

    /// The model's run on the scene (with Cancel) and the training run.
    fn jobs_status_ui(&mut self, ui: &mut egui::Ui) {
        if let Some((done, total)) = self.model.progress() {
            let share = if total > 0 {
                done as f32 / total as f32
            } else {
                0.0
            };
            ui.add(
                egui::ProgressBar::new(share)
                    .desired_width(160.0)
                    .text(format!("model: {done}/{total} patches")),
            );
            if ui.button("Cancel model (Ctrl+.)").clicked() {
                self.cancel_model();
            }
            ui.separator();
        }
        if let Some(run) = self.training_run().filter(|r| r.running()) {
            let text = format!("training: {}", run.progress_text());
            if ui
                .link(text)
                .on_hover_text("the training panel (Ctrl+T)")
                .clicked()
            {
                self.training.open = true;
            }
            ui.separator();
        }
        if let Some(h) = self.highlighted() {
            ui.label(format!(
                "highlighted: {} ({} points)",
                h.what,
                h.indices.len()
            ));
            ui.separator();
        }
    }

    pub(super) fn stats(&mut self) -> Option<(usize, [usize; 3])> {
        let id = self.workspace.active()?;
        let doc = &self.workspace[id];
        let band = self.tools.band();
        let key = CountsKey {
            doc: id,
            label_rev: doc.label_rev(),
            stroke_len: self.stroke.as_ref().map_or(0, Stroke::len),
            band,
        };
        if let Some(s) = self.stats
            && s.key == key
        {
            return Some((s.shown, s.counts));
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
        self.stats = Some(ShownCounts { key, shown, counts });
        Some((shown, counts))
    }
}
