//! Messages: a few fading toasts over the viewport, every message in the
//! message log (the status bar's "Messages" button).

use eframe::egui;

use super::app::TravlabApp;

/// How long a toast stays, from the first frame that shows it.
pub const TOAST_SECS: f64 = 6.0;
/// At most this many toasts at once; older messages are in the log only.
pub const MAX_TOASTS: usize = 3;
/// A toast fades out over its last second.
const FADE_SECS: f64 = 1.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub text: String,
    pub error: bool,
    /// When its toast goes (set the first frame it is shown).
    pub(super) toast_until_s: Option<f64>,
}

impl Message {
    fn color(&self, ui: &egui::Ui) -> egui::Color32 {
        if self.error {
            egui::Color32::LIGHT_RED
        } else {
            ui.visuals().text_color()
        }
    }
}

/// The messages shown as toasts at `now_s`, oldest first: the newest
/// [`MAX_TOASTS`] whose time is not up. A message seen for the first time
/// starts its time now.
pub fn toasts(messages: &mut [Message], now_s: f64) -> Vec<usize> {
    let first = messages.len().saturating_sub(MAX_TOASTS);
    (first..messages.len())
        .filter(|&i| {
            let until = *messages[i].toast_until_s.get_or_insert(now_s + TOAST_SECS);
            now_s < until
        })
        .collect()
}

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
        let mut open = self.show_messages;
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
        self.show_messages = open;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(text: &str) -> Message {
        Message {
            text: text.into(),
            error: false,
            toast_until_s: None,
        }
    }

    #[test]
    fn toasts_are_few_and_go_after_their_time() {
        let mut m: Vec<Message> = (0..5).map(|i| message(&format!("m{i}"))).collect();
        assert_eq!(toasts(&mut m, 10.0), vec![2, 3, 4], "the newest three");
        assert_eq!(toasts(&mut m, 10.0 + TOAST_SECS - 0.1), vec![2, 3, 4]);
        m.push(message("late"));
        assert_eq!(
            toasts(&mut m, 10.0 + TOAST_SECS + 0.1),
            vec![5],
            "the others' time is up"
        );
        assert_eq!(toasts(&mut m, 100.0), Vec::<usize>::new());
        assert_eq!(m.len(), 6, "the log keeps every message");
    }
}
