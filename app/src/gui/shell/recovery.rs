//! Recovering an autosave into its document's labels.

use std::path::Path;

use crate::gui::shell::TravlabApp;
use crate::gui::workspace::DocId;

impl TravlabApp {
    pub(crate) fn recover(
        &mut self,
        index: DocId,
        recovery: &crate::gui::workspace::document_io::Recovery,
    ) {
        let result = crate::gui::platform::read_autosave(&self.workspace[index], recovery)
            .map_err(|e| anyhow::anyhow!(e))
            .and_then(|labels| Ok(self.workspace[index].take_labels(&labels)?));
        match result {
            Ok(n) => {
                self.info(format!("recovered {n} changed labels (Ctrl+Z undoes it)"));
                if self.workspace.active() == Some(index) {
                    self.recolor_all();
                }
                self.refresh_counts();
            }
            Err(e) => self.error(format!("not recovered: {e:#}")),
        }
    }

    /// The offered recovery, if any (for tests).
    pub fn pending_recovery(&self) -> Option<&Path> {
        self.panels
            .recovery
            .pending
            .as_ref()
            .map(|r| r.recovery.path.as_path())
    }
}
