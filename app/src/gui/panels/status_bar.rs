//! The status bar: points shown, label counts, unsaved changes, undo
//! depth, the jobs in flight, frame and brush time, the last message.

use eframe::egui;

use super::context::PanelCtx;
use crate::gui::command::{Command, Commands};
use crate::gui::shortcuts::Action;
use crate::gui::workspace::DocId;

/// What the counts were taken of: a document at a label revision,
/// mid-stroke or not, under a height band.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CountsKey {
    doc: DocId,
    label_rev: u64,
    stroke_len: usize,
    band: Option<(f32, f32)>,
}

/// The points shown and the label counts (unlabelled, positive, negative).
#[derive(Clone, Copy, Debug)]
struct ShownCounts {
    key: CountsKey,
    shown: usize,
    counts: [usize; 3],
}

/// The status bar keeps its counts until labels or the band change:
/// counting 4M points every frame would cost the frame.
#[derive(Default)]
pub struct StatusBar {
    counts: Option<ShownCounts>,
}

impl StatusBar {
    pub fn show(&mut self, ui: &mut egui::Ui, cx: &PanelCtx<'_>, out: &mut Commands) {
        let dt_ms = ui.input(|i| i.unstable_dt) * 1000.0;
        ui.horizontal(|ui| {
            let counts = self.counts(cx);
            match cx.workspace.active_doc() {
                Some(doc) => {
                    let (shown, [u, p, n]) = counts.unwrap_or_default();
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
            jobs_ui(ui, cx, out);
            if let Some(note) = crate::gui::platform::threads_note() {
                ui.label(note);
                ui.separator();
            }
            ui.label(format!("frame {dt_ms:.1} ms"));
            if cx.last_select_ms > 0.0 {
                ui.label(format!("brush {:.2} ms", cx.last_select_ms));
            }
            ui.separator();
            let log = format!("Messages ({})", cx.messages.len());
            if ui
                .selectable_label(cx.message_log_open, log)
                .on_hover_text("every message since the app opened")
                .clicked()
            {
                out.push(Command::ToggleMessageLog);
            }
            if let Some(m) = cx.messages.last() {
                ui.colored_label(m.color(ui), &m.text);
            }
        });
    }

    /// Points shown and label counts of the active scene, counted again
    /// only when what they depend on changed.
    fn counts(&mut self, cx: &PanelCtx<'_>) -> Option<(usize, [usize; 3])> {
        let id = cx.workspace.active()?;
        let doc = &cx.workspace[id];
        let band = cx.tools.band();
        let key = CountsKey {
            doc: id,
            label_rev: doc.label_rev(),
            stroke_len: cx.stroke_len,
            band,
        };
        if let Some(s) = self.counts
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
        self.counts = Some(ShownCounts { key, shown, counts });
        Some((shown, counts))
    }
}

/// The model's run on the scene (with Cancel), the training run, the
/// highlight.
fn jobs_ui(ui: &mut egui::Ui, cx: &PanelCtx<'_>, out: &mut Commands) {
    if let Some((done, total)) = cx.model.progress() {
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
            out.push(Command::Action(Action::CancelModel));
        }
        ui.separator();
    }
    if let Some(run) = cx.training_run.filter(|r| r.running()) {
        let text = format!("training: {}", run.progress_text());
        if ui
            .link(text)
            .on_hover_text("the training panel (Ctrl+T)")
            .clicked()
        {
            out.push(Command::OpenTraining);
        }
        ui.separator();
    }
    if let Some(h) = cx.highlight {
        ui.label(format!(
            "highlighted: {} ({} points)",
            h.what,
            h.indices.len()
        ));
        ui.separator();
    }
}
