//! One open scene: its points, the labels being brushed, their history, and
//! where they are saved.
//!
//! Labels are never written over the source scan: they go to
//! `NAME.support.ply` beside it (the whole scene with the new labels, so it
//! can join a scene set as a support scene), atomically. Unsaved work is
//! autosaved to a hidden `.NAME.support.ply.autosave` that no `*.ply` glob
//! of a scene set picks up.

use std::path::{Path, PathBuf};

use travlab_core::infer::Prediction;
use travlab_core::io::FormatError;
use travlab_core::scene::{Label, Scene};
use travlab_core::sceneset::Role;

use crate::gui::workspace::history::{History, Stroke};

/// Where the labels brushed on `source` are saved.
pub fn support_path(source: &Path) -> PathBuf {
    travlab_core::sceneset::support_file_for(source)
}

/// Where unsaved labels of `source` are autosaved.
pub fn autosave_path(source: &Path) -> PathBuf {
    let support = support_path(source);
    support.with_file_name(format!(".{}.autosave", file_name(&support)))
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

pub struct Document {
    /// The file opened (on the web: its name).
    pub source: PathBuf,
    pub scene: Scene,
    /// Its role in the open scene set, if it belongs to one.
    pub role: Option<Role>,
    pub history: History,
    pub prediction: Option<Prediction>,
    /// Bumped by every new prediction (what a viewer was sent is compared with it).
    pub prediction_rev: u64,
    /// Bumped by every change of labels; compared with the saved value.
    label_rev: u64,
    saved_label_rev: u64,
    autosaved_label_rev: u64,
}

impl Document {
    pub fn new(source: PathBuf, scene: Scene, role: Option<Role>) -> Document {
        Document {
            source,
            scene,
            role,
            history: History::default(),
            prediction: None,
            prediction_rev: 0,
            label_rev: 0,
            saved_label_rev: 0,
            autosaved_label_rev: 0,
        }
    }

    pub fn name(&self) -> String {
        file_name(&self.source)
    }

    pub fn support_path(&self) -> PathBuf {
        support_path(&self.source)
    }

    /// Changes of labels so far (any stroke, undo, redo).
    pub fn label_rev(&self) -> u64 {
        self.label_rev
    }

    pub fn is_dirty(&self) -> bool {
        self.label_rev != self.saved_label_rev
    }

    /// Records a finished stroke (its labels are already applied).
    pub fn commit(&mut self, stroke: Stroke) {
        if !stroke.is_empty() {
            self.history.push(stroke);
            self.label_rev += 1;
        }
    }

    /// The indices the undo touched, for the renderer to recolour.
    pub fn undo(&mut self) -> Option<Vec<u32>> {
        let touched = self.history.undo(&mut self.scene.labels)?.indices.clone();
        self.label_rev += 1;
        Some(touched)
    }

    pub fn redo(&mut self) -> Option<Vec<u32>> {
        let touched = self.history.redo(&mut self.scene.labels)?.indices.clone();
        self.label_rev += 1;
        Some(touched)
    }

    /// Takes `labels` (e.g. recovered from an autosave) as one undoable stroke.
    pub fn take_labels(&mut self, labels: &[Label]) -> Result<usize, FormatError> {
        if labels.len() != self.scene.len() {
            return Err(FormatError(format!(
                "{} labels for a scene of {} points",
                labels.len(),
                self.scene.len()
            )));
        }
        let mut stroke = Stroke::default();
        for (i, &l) in labels.iter().enumerate() {
            let old = self.scene.labels[i];
            if old != l {
                stroke.indices.push(i as u32);
                stroke.before.push(old);
                stroke.after.push(l);
                self.scene.labels[i] = l;
            }
        }
        let changed = stroke.len();
        self.commit(stroke);
        Ok(changed)
    }

    /// The support scene as binary PLY (what a save writes).
    pub fn support_bytes(&self) -> Result<Vec<u8>, String> {
        let mut bytes = Vec::new();
        travlab_core::io::ply_write::write_ply(&self.scene, &[], &mut bytes)
            .map_err(|e| e.to_string())?;
        Ok(bytes)
    }

    pub fn mark_saved(&mut self) {
        self.saved_label_rev = self.label_rev;
        self.autosaved_label_rev = self.label_rev;
    }

    /// The labels as they are now are in the autosave file.
    pub fn mark_autosaved(&mut self) {
        self.autosaved_label_rev = self.label_rev;
    }

    /// The last autosave was refused (a browser's storage, full): the
    /// labels need one again.
    pub fn mark_autosave_refused(&mut self) {
        self.autosaved_label_rev = self.label_rev.wrapping_sub(1);
    }

    /// Whether there is unsaved work the last autosave does not hold.
    pub fn needs_autosave(&self) -> bool {
        self.is_dirty() && self.label_rev != self.autosaved_label_rev
    }
}

/// Labels to take from a saved or autosaved support scene of the same points.
pub fn labels_of(saved: &Scene, scene: &Scene) -> Result<Vec<Label>, FormatError> {
    if saved.len() != scene.len() {
        return Err(FormatError(format!(
            "it has {} points, the scan {}",
            saved.len(),
            scene.len()
        )));
    }
    if saved.positions_m != scene.positions_m || saved.origin_m != scene.origin_m {
        return Err(FormatError::new("its points are not the scan's"));
    }
    Ok(saved.labels.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn support_and_autosave_names() {
        assert_eq!(
            support_path(Path::new("/d/scan_0.ply")),
            Path::new("/d/scan_0.support.ply")
        );
        assert_eq!(
            autosave_path(Path::new("/d/scan_0.ply")),
            Path::new("/d/.scan_0.support.ply.autosave")
        );
    }

    #[test]
    fn dirty_follows_edits_and_saves() {
        let scene = Scene::from_positions(vec![[0.0; 3], [1.0, 0.0, 0.0]]);
        let mut doc = Document::new("a.ply".into(), scene, None);
        assert!(!doc.is_dirty());
        assert_eq!(doc.take_labels(&[Label::Positive, Label::Unlabeled]), Ok(1));
        assert!(doc.is_dirty() && doc.needs_autosave());
        doc.mark_saved();
        assert!(!doc.is_dirty());
        doc.undo().unwrap();
        assert!(doc.is_dirty());
        assert_eq!(doc.scene.labels, vec![Label::Unlabeled; 2]);
        assert!(doc.take_labels(&[Label::Positive]).is_err());
    }
}
