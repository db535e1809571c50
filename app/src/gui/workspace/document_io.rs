//! A document's files: opening a scan with its saved labels, saving them,
//! autosaving, and recovering an autosave.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use travlab_core::io::{self, IoError};
use travlab_core::scene::Label;
use travlab_core::sceneset::{Role, SceneSet};

use crate::gui::workspace::DocId;
use crate::gui::workspace::document::{Document, autosave_path, labels_of};

/// A document just opened, with what the user should hear about it.
pub struct OpenedDocument {
    pub document: Document,
    pub notes: Vec<String>,
    /// An autosave newer than the saved labels: offer to recover it.
    pub recovery: Option<Recovery>,
}

#[derive(Clone, Debug)]
pub struct Recovery {
    /// The autosave file (in a browser, its key in the page's storage).
    pub path: PathBuf,
    /// When it was written, in seconds since 1970.
    pub modified_s: f64,
}

/// An autosave of document `doc` newer than its saved labels, on offer.
#[derive(Clone, Debug)]
pub struct PendingRecovery {
    pub doc: DocId,
    pub recovery: Recovery,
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
    let recovery = newer_autosave(&document);
    Ok(OpenedDocument {
        document,
        notes,
        recovery,
    })
}

/// The autosave of `document` when it is newer than its saved labels.
pub fn newer_autosave(document: &Document) -> Option<Recovery> {
    let autosave = autosave_path(&document.source);
    let when = modified(&autosave)?;
    let saved = modified(&document.support_path()).unwrap_or(SystemTime::UNIX_EPOCH);
    (when > saved).then(|| Recovery {
        path: autosave.clone(),
        modified_s: when
            .duration_since(SystemTime::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64()),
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
    document.mark_autosaved();
    Ok(Some(path))
}
