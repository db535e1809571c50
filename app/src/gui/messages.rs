//! A message to the user, and which messages show as toasts.

use eframe::egui;

/// How long a toast stays, from the first frame that shows it.
pub const TOAST_SECS: f64 = 6.0;
/// At most this many toasts at once; older messages are in the log only.
pub const MAX_TOASTS: usize = 3;
/// A toast fades out over its last second.
pub const FADE_SECS: f64 = 1.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub text: String,
    pub error: bool,
    /// When its toast goes (set the first frame it is shown).
    pub(crate) toast_until_s: Option<f64>,
}

impl Message {
    pub fn info(text: impl Into<String>) -> Message {
        Message {
            text: text.into(),
            error: false,
            toast_until_s: None,
        }
    }

    pub fn error(text: impl Into<String>) -> Message {
        Message {
            error: true,
            ..Message::info(text)
        }
    }

    /// When its toast goes, once it has been shown.
    pub fn toast_until_s(&self) -> Option<f64> {
        self.toast_until_s
    }

    /// Takes it out of the toasts (it stays in the log).
    pub fn dismiss(&mut self, now_s: f64) {
        self.toast_until_s = Some(now_s);
    }

    pub fn color(&self, ui: &egui::Ui) -> egui::Color32 {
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
