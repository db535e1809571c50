//! The app's messages: info and errors pushed by any part of the shell,
//! shown as fading toasts over the viewport and in the message log.

use eframe::egui;

use super::app::TravlabApp;
use super::messages::{FADE_SECS, Message, toasts};

impl TravlabApp {
    pub fn info(&mut self, text: impl Into<String>) {
        self.push_message(text.into(), false);
    }

    pub fn error(&mut self, text: impl Into<String>) {
        self.push_message(text.into(), true);
    }

    fn push_message(&mut self, text: String, error: bool) {
        self.messages.push(Message {
            text,
            error,
            toast_until_s: None,
        });
    }

    /// The toasts, bottom left of the viewport, growing upwards.
    pub(super) fn messages_ui(&mut self, ui: &mut egui::Ui) {
        let now = ui.input(|i| i.time);
        let shown = toasts(&mut self.messages, now);
        if shown.is_empty() {
            return;
        }
        let corner = self.viewport.rect.left_bottom() + egui::vec2(8.0, -8.0);
        let mut dismiss = None;
        egui::Area::new(egui::Id::unique("travlab toasts"))
            .fixed_pos(corner)
            .pivot(egui::Align2::LEFT_BOTTOM)
            .interactable(true)
            .show(ui.ctx(), |ui| {
                for &i in &shown {
                    let m = &self.messages[i];
                    let left = m.toast_until_s.unwrap_or(now) - now;
                    ui.set_opacity((left / FADE_SECS).clamp(0.0, 1.0) as f32);
                    egui::Frame::popup(ui.style()).show(ui, |ui| {
                        ui.horizontal(|ui| {
                            ui.colored_label(m.color(ui), &m.text);
                            if ui.small_button("x").clicked() {
                                dismiss = Some(i);
                            }
                        });
                    });
                }
            });
        if let Some(i) = dismiss {
            // Out of the toasts, still in the log.
            self.messages[i].toast_until_s = Some(now);
        }
        ui.ctx()
            .request_repaint_after(std::time::Duration::from_millis(100));
    }

    /// The message log window, newest first.
    pub(super) fn message_log_ui(&mut self, ctx: &egui::Context) {
        let mut open = self.status_bar.log_open;
        let mut clear = false;
        egui::Window::new("Messages")
            .open(&mut open)
            .resizable(true)
            .default_width(480.0)
            .show(ctx, |ui| {
                if ui.button("Clear").clicked() {
                    clear = true;
                }
                ui.separator();
                egui::ScrollArea::vertical()
                    .max_height(400.0)
                    .show(ui, |ui| {
                        for m in self.messages.iter().rev() {
                            ui.colored_label(m.color(ui), &m.text);
                        }
                    });
            });
        if clear {
            self.messages.clear();
        }
        self.status_bar.log_open = open;
    }
}
