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
        match scans_in(dir) {
            Ok(scans) => self.start_sequence(Sequence::new(dir.to_path_buf(), scans)),
            Err(e) => self.error(e.to_string()),
        }
    }

    /// Walks `sequence` from its first scan.
    pub(crate) fn start_sequence(&mut self, sequence: Sequence) {
        self.info(format!(
            "sequence {}: {} scans (PageDown and PageUp step through them)",
            sequence.dir.display(),
            sequence.scans.len()
        ));
        self.workspace.sequence = Some(sequence);
        self.open_sequence_scan(false);
    }

    /// Opens the sequence's current scan; `suggest`: runs the model on it
    /// and shows its sure points as suggestions. A browser's scan opens
    /// when its bytes arrive.
    fn open_sequence_scan(&mut self, suggest: bool) {
        let Some(path) = self
            .workspace
            .sequence
            .as_ref()
            .map(|s| s.current().to_path_buf())
        else {
            return;
        };
        if !CAPS.file_paths {
            return self.read_to_open(&path, None, suggest);
        }
        self.open_scene(&path, None);
        if suggest && let Some(opened) = self.workspace.find_source(&path) {
            self.suggest_for(opened);
        }
    }

    /// A folder (a sequence of scans, or a scene set) from the platform's
    /// picker; it opens when the folder arrives.
    pub(crate) fn open_folder_dialog(&mut self) {
        let ctx = self.host.ctx.clone().unwrap_or_default();
        platform::pick_folder_to(&self.host.inbox, &ctx, "Folder of scans, or a scene set");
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
            match platform::keep_scan_labels(&mut self.workspace[id]) {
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
        if let Some(seq) = self.workspace.sequence.as_mut() {
            seq.at = next;
        }
        self.open_sequence_scan(true);
        true
    }

    /// Runs the model on just-reached scan `doc`, whose prediction then
    /// shows as suggestions.
    pub(crate) fn suggest_for(&mut self, doc: crate::gui::workspace::DocId) {
        if self.jobs.model.source().is_some() {
            self.run_model();
            self.view.accept.suggest_for = Some(doc);
        }
    }

    /// A prediction of `doc` arrived: a scan just reached shows it as
    /// suggestions (written only when accepted).
    pub(crate) fn suggest_on_arrival(&mut self, doc: DocId) {
        if self.view.accept.suggest_for != Some(doc) {
            return;
        }
        self.view.accept.suggest_for = None;
        if self.workspace.active() == Some(doc) {
            self.set_color_mode(ColorMode::Label);
            self.preview_accept();
        }
    }
}
