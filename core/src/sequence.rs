//! A sequence: the scans of one folder in name order (a SemanticKITTI
//! `velodyne/` folder, or PLY, PCD or LAS files), as a robot recorded
//! them. Saved labels (`NAME.support.ply`) and hidden files are not scans.

use std::fs;
use std::path::{Path, PathBuf};

use crate::io::{IoError, SCENE_EXTENSIONS};
use crate::sceneset::is_support_file;

/// The scans in `dir`, sorted by file name.
pub fn scans_in(dir: &Path) -> Result<Vec<PathBuf>, IoError> {
    let entries = fs::read_dir(dir).map_err(|e| IoError::io(dir, e))?;
    let mut scans = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| IoError::io(dir, e))?.path();
        if is_scan(&path) {
            scans.push(path);
        }
    }
    scans.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
    if scans.is_empty() {
        return Err(IoError::format(
            dir,
            format!(
                "no scans in this folder (files ending in .{})",
                SCENE_EXTENSIONS.join(", .")
            ),
        ));
    }
    Ok(scans)
}

fn is_scan(path: &Path) -> bool {
    let hidden = path
        .file_name()
        .is_some_and(|n| n.to_string_lossy().starts_with('.'));
    let known = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| SCENE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()));
    path.is_file() && known && !hidden && !is_support_file(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scans_come_in_name_order_without_labels_or_hidden_files() {
        let dir = tempfile::tempdir().unwrap();
        for name in [
            "000002.bin",
            "000000.bin",
            "000001.BIN",
            "000000.support.ply",
            ".000001.support.ply.autosave",
            "notes.txt",
        ] {
            fs::write(dir.path().join(name), b"x").unwrap();
        }
        fs::create_dir(dir.path().join("sub.ply")).unwrap();
        let names: Vec<String> = scans_in(dir.path())
            .unwrap()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["000000.bin", "000001.BIN", "000002.bin"]);
    }

    #[test]
    fn a_folder_without_scans_says_so() {
        let dir = tempfile::tempdir().unwrap();
        let e = scans_in(dir.path()).unwrap_err().to_string();
        assert!(e.contains("no scans in this folder"), "{e}");
        assert!(scans_in(&dir.path().join("missing")).is_err());
    }
}
