//! The app's messages: info and errors pushed by any part of the shell
//! (shown by `panels/messages.rs`).

use crate::gui::messages::Message;
use crate::gui::shell::TravlabApp;

impl TravlabApp {
    pub fn info(&mut self, text: impl Into<String>) {
        self.push_message(text.into(), false);
    }

    pub fn error(&mut self, text: impl Into<String>) {
        self.push_message(text.into(), true);
    }

    fn push_message(&mut self, text: String, error: bool) {
        self.messages.push(if error {
            Message::error(text)
        } else {
            Message::info(text)
        });
    }
}
