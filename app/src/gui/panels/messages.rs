//! Messages: a few fading toasts over the viewport, and the message log
//! (the status bar's "Messages" button).

use eframe::egui;

use super::context::PanelCtx;
use crate::gui::command::{Command, Commands};
use crate::gui::messages::FADE_SECS;

/// The toasts, bottom left of the viewport, growing upwards.
#[derive(Default)]
pub struct Toasts {
    /// The messages shown as toasts this frame (the shell starts their time).
    pub shown: Vec<usize>,
    /// The viewport's corner they grow from.
    pub corner: egui::Pos2,
}

impl Toasts {
    pub fn show(&mut self, ctx: &egui::Context, cx: &PanelCtx<'_>, out: &mut Commands) {
        if self.shown.is_empty() {
            return;
        }
        let now = ctx.input(|i| i.time);
        egui::Area::new(egui::Id::unique("travlab toasts"))
            .fixed_pos(self.corner + egui::vec2(8.0, -8.0))
            .pivot(egui::Align2::LEFT_BOTTOM)
            .interactable(true)
            .show(ctx, |ui| {
                for &i in &self.shown {
                    let Some(m) = cx.messages.get(i) else {
                        continue;
                    };
                    let left = m.toast_until_s().unwrap_or(now) - now;
                    ui.set_opacity((left / FADE_SECS).clamp(0.0, 1.0) as f32);
                    egui::Frame::popup(ui.style()).show(ui, |ui| {
                        ui.horizontal(|ui| {
                            ui.colored_label(m.color(ui), &m.text);
                            if ui.small_button("x").clicked() {
                                // Out of the toasts, still in the log.
                                out.push(Command::DismissToast(i));
                            }
                        });
                    });
                }
            });
        ctx.request_repaint_after(std::time::Duration::from_millis(100));
    }
}

/// The message log window, newest first.
#[derive(Default)]
pub struct MessageLog {
    pub open: bool,
}

impl MessageLog {
    pub fn show(&mut self, ctx: &egui::Context, cx: &PanelCtx<'_>, out: &mut Commands) {
        let mut open = self.open;
        egui::Window::new("Messages")
            .open(&mut open)
            .resizable(true)
            .default_width(480.0)
            .show(ctx, |ui| {
                if ui.button("Clear").clicked() {
                    out.push(Command::ClearMessages);
                }
                ui.separator();
                egui::ScrollArea::vertical()
                    .max_height(400.0)
                    .show(ui, |ui| {
                        for m in cx.messages.iter().rev() {
                            ui.colored_label(m.color(ui), &m.text);
                        }
                    });
            });
        self.open = open;
    }
}
