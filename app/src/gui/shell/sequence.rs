//! Walking a sequence of scans: one scan on screen at a time, its labels
//! saved before the next opens; the next runs through the current model,
//! whose confident predictions wait as suggestions until accepted.

use std::path::Path;

use travlab_core::sequence::scans_in;

use crate::gui::platform::{self, CAPS};
use crate::gui::shell::TravlabApp;
use crate::gui::view::colors::ColorMode;
use crate::gui::workspace::DocId;
use crate::gui::workspace::sequence::Sequence;

impl TravlabApp {
    /// Opens the scans of folder `dir` as a sequence, at its first scan.
    pub fn open_sequence(&mut self, dir: &Path) {
        let scans = match scans_in(dir) {
            Ok(s) => s,
            Err(e) => return self.error(e.to_string()),
        };
        let sequence = Sequence::new(dir.to_path_buf(), scans);
        let first = sequence.current().to_path_buf();
        self.info(format!(
            "sequence {}: {} scans (PageDown and PageUp step through them)",
            dir.display(),
            sequence.scans.len()
        ));
        self.workspace.sequence = Some(sequence);
        self.open_scene(&first, None);
    }

    pub(crate) fn open_sequence_dialog(&mut self) {
        if !CAPS.file_paths {
            return self.info("a sequence opens from a folder: drop its scans instead");
        }
        if let Some(dir) = platform::pick_folder("Folder of scans") {
            self.open_sequence(&dir);
        }
    }

    /// The open scan of the sequence, when it is the active scene.
    fn sequence_doc(&self) -> Option<DocId> {
        let seq = self.workspace.sequence.as_ref()?;
        let id = self.workspace.find_source(seq.current())?;
        (self.workspace.active() == Some(id)).then_some(id)
    }

    /// Moves to the sequence's next (or previous) scan when the active
    /// scene is its scan: saves this scan's labels, closes it, opens the
    /// other and runs the model on it. Returns whether it was the
    /// sequence's step to take.
    pub fn step_sequence(&mut self, forward: bool) -> bool {
        let Some(id) = self.sequence_doc() else {
            return false;
        };
        let Some(next) = self
            .workspace
            .sequence
            .as_ref()
            .and_then(|s| s.step(forward))
        else {
            self.info(if forward {
                "the last scan of the sequence"
            } else {
                "the first scan of the sequence"
            });
            return true;
        };
        self.finish_stroke();
        if self.workspace[id].is_dirty() {
            match platform::save_labels(&mut self.workspace[id]) {
                Ok(Some(said)) => self.info(said),
                Ok(None) => {}
                // Staying put keeps the labels on screen.
                Err(e) => {
                    self.error(e);
                    return true;
                }
            }
        }
        self.close(id);
        if self.workspace.contains(id) {
            return true;
        }
        let path = {
            let seq = self.workspace.sequence.as_mut().expect("checked above");
            seq.at = next;
            seq.current().to_path_buf()
        };
        self.open_scene(&path, None);
        let Some(opened) = self.workspace.find_source(&path) else {
            return true;
        };
        if self.model.source().is_some() {
            self.run_model();
            self.accept.suggest_for = Some(opened);
        }
        true
    }

    /// A prediction of `doc` arrived: a scan just reached shows it as
    /// suggestions (written only when accepted).
    pub(crate) fn suggest_on_arrival(&mut self, doc: DocId) {
        if self.accept.suggest_for != Some(doc) {
            return;
        }
        self.accept.suggest_for = None;
        if self.workspace.active() == Some(doc) {
            self.set_color_mode(ColorMode::Label);
            self.preview_accept();
        }
    }
}
