//! The Rerun menu's state: the URL to connect to, and the live link.

use super::platform::RerunLink;

/// The menu's Rerun state: the URL to connect to and the live link.
pub struct RerunPanel {
    pub url: String,
    pub link: Option<RerunLink>,
}

impl Default for RerunPanel {
    fn default() -> RerunPanel {
        RerunPanel {
            url: RerunLink::default_url(),
            link: None,
        }
    }
}
