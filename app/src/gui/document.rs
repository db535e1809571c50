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

use super::camera::Projector;
use super::history::{History, Stroke};
use super::select::{Filter, ScreenIndex};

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
    /// The points as the brush sees them from the current view.
    screen: Option<ScreenIndex>,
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
            screen: None,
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

    /// The brush's index for this view, rebuilt when the view, the height
    /// band or the point size changed.
    pub fn screen_index(&mut self, projector: &Projector, filter: &Filter) -> &ScreenIndex {
        let fresh = self.screen.take().filter(|s| s.is_for(projector, filter));
        self.screen.insert(
            fresh.unwrap_or_else(|| ScreenIndex::new(&self.scene.positions_m, projector, filter)),
        )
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

#[cfg(not(target_arch = "wasm32"))]
pub use native::*;

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use std::fs;
    use std::path::{Path, PathBuf};
    use std::time::SystemTime;

    use travlab_core::io::{self, IoError};
    use travlab_core::scene::Label;
    use travlab_core::sceneset::{Role, SceneSet};

    use super::{Document, autosave_path, labels_of};

    /// A document just opened, with what the user should hear about it.
    pub struct OpenedDocument {
        pub document: Document,
        pub notes: Vec<String>,
        /// An autosave newer than the saved labels: offer to recover it.
        pub recovery: Option<Recovery>,
    }

    #[derive(Clone, Debug)]
    pub struct Recovery {
        pub path: PathBuf,
        pub modified: SystemTime,
    }

    fn modified(path: &Path) -> Option<SystemTime> {
        fs::metadata(path).and_then(|m| m.modified()).ok()
    }

    /// Opens `path`, with the labels of its `NAME.support.ply` when one was saved.
    pub fn open(
        path: &Path,
        set: Option<&SceneSet>,
        role: Option<Role>,
    ) -> Result<OpenedDocument, IoError> {
        let file = match (set, role) {
            (Some(set), Some(role)) => set.load(path, role)?,
            _ => travlab_core::sceneset::read_labelled(path)?,
        };
        let mut document = Document::new(path.to_path_buf(), file.scene, role);
        let mut notes = Vec::new();
        let support = document.support_path();
        if support != path && support.is_file() {
            match io::read_scene(&support).and_then(|saved| {
                labels_of(&saved.scene, &document.scene).map_err(|e| IoError::format(&support, e))
            }) {
                Ok(labels) => {
                    document.scene.labels = labels;
                    notes.push(format!("labels from {}", support.display()));
                }
                Err(e) => notes.push(format!("saved labels not loaded: {e}")),
            }
        }
        let autosave = autosave_path(path);
        let recovery = modified(&autosave).and_then(|when| {
            let saved = modified(&support).unwrap_or(SystemTime::UNIX_EPOCH);
            (when > saved).then(|| Recovery {
                path: autosave.clone(),
                modified: when,
            })
        });
        Ok(OpenedDocument {
            document,
            notes,
            recovery,
        })
    }

    /// Reads the labels of an autosave for `document`.
    pub fn read_recovery(document: &Document, recovery: &Recovery) -> Result<Vec<Label>, IoError> {
        let path = &recovery.path;
        let bytes = fs::read(path).map_err(|e| IoError::io(path, e))?;
        let (saved, _) = io::ply::read_ply(&bytes).map_err(|e| IoError::format(path, e))?;
        labels_of(&saved, &document.scene).map_err(|e| IoError::format(path, e))
    }

    /// Saves the labels to `NAME.support.ply`, atomically; removes the
    /// autosave it supersedes.
    pub fn save(document: &mut Document) -> Result<PathBuf, IoError> {
        let path = document.support_path();
        io::write_scene(&path, &document.scene)?;
        document.mark_saved();
        let _ = fs::remove_file(autosave_path(&document.source));
        Ok(path)
    }

    /// Writes unsaved labels to the autosave file, atomically.
    pub fn autosave(document: &mut Document) -> Result<Option<PathBuf>, IoError> {
        if !document.needs_autosave() {
            return Ok(None);
        }
        let path = autosave_path(&document.source);
        io::write_atomic_file(&path, |f| {
            io::ply_write::write_ply_file(&document.scene, &[], f)
        })?;
        document.autosaved_label_rev = document.label_rev;
        Ok(Some(path))
    }

    /// Drops an autosave the user chose not to recover.
    pub fn discard_recovery(recovery: &Recovery) -> std::io::Result<()> {
        fs::remove_file(&recovery.path)
    }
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
