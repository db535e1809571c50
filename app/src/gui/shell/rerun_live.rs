//! Sending the open scene to Rerun: a link opened on the menu's word and,
//! while it is live, what changed each frame ([`RerunLink`]).

use crate::gui::platform::RerunLink;
use crate::gui::shell::TravlabApp;

impl TravlabApp {
    pub(crate) fn send_to_rerun(&mut self, url: Option<&str>) {
        let Some(doc) = self.document() else { return };
        match RerunLink::open(url, doc) {
            Ok(link) => {
                self.host.rerun = Some(link);
                self.info("sending the scene to Rerun");
                self.sync_rerun();
            }
            Err(e) => self.error(format!("{e:#}")),
        }
    }

    /// Each frame: what changed goes to the viewer.
    pub(crate) fn sync_rerun(&mut self) {
        let Some(link) = &mut self.host.rerun else {
            return;
        };
        let Some(doc) = self.workspace.active().and_then(|a| self.workspace.get(a)) else {
            return;
        };
        if let Err(e) = link.sync(doc, self.jobs.model.bank.as_ref()) {
            self.host.rerun = None;
            self.error(format!("rerun: {e:#}; stopped sending"));
        }
    }
}
