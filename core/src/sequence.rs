//! A sequence: the scans of one folder in name order (a SemanticKITTI
//! `velodyne/` folder, or PLY, PCD or LAS files), as a robot recorded
//! them. Saved labels (`NAME.support.ply`) and hidden files are not scans.

use std::fs;
use std::path::{Path, PathBuf};

use crate::io::{IoError, SCENE_EXTENSIONS};
use crate::sceneset::is_support_file;

/// The scans in `dir`, sorted by file name; a SemanticKITTI sequence's
/// folder gives its `velodyne/` scans.
pub fn scans_in(dir: &Path) -> Result<Vec<PathBuf>, IoError> {
    let mut files = list_files(dir)?;
    if !files.iter().any(|p| is_scan(p)) && dir.join(VELODYNE).is_dir() {
        files = list_files(&dir.join(VELODYNE))?;
    }
    scans_among(dir, &files)
}

/// [`scans_in`] for a folder known by the paths of its files (a browser's
/// picked or dropped folder): the scans directly in `dir`, else in its
/// `velodyne/`.
pub fn scans_among(dir: &Path, files: &[PathBuf]) -> Result<Vec<PathBuf>, IoError> {
    let within = |d: &Path| -> Vec<PathBuf> {
        let mut scans: Vec<PathBuf> = files
            .iter()
            .filter(|p| p.parent() == Some(d) && is_scan(p))
            .cloned()
            .collect();
        scans.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
        scans
    };
    let mut scans = within(dir);
    if scans.is_empty() {
        scans = within(&dir.join(VELODYNE));
    }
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

/// A SemanticKITTI sequence keeps its scans here.
const VELODYNE: &str = "velodyne";

fn list_files(dir: &Path) -> Result<Vec<PathBuf>, IoError> {
    let mut files = Vec::new();
    for entry in fs::read_dir(dir).map_err(|e| IoError::io(dir, e))? {
        let path = entry.map_err(|e| IoError::io(dir, e))?.path();
        if path.is_file() {
            files.push(path);
        }
    }
    Ok(files)
}

/// Whether file `path` is a scan, by its name.
fn is_scan(path: &Path) -> bool {
    let hidden = path
        .file_name()
        .is_some_and(|n| n.to_string_lossy().starts_with('.'));
    let known = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| SCENE_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()));
    known && !hidden && !is_support_file(path)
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
    fn a_semantickitti_sequence_gives_its_velodyne_scans() {
        let dir = tempfile::tempdir().unwrap();
        for name in [
            "velodyne/000001.bin",
            "velodyne/000000.bin",
            "labels/000000.label",
        ] {
            fs::create_dir_all(dir.path().join(name).parent().unwrap()).unwrap();
            fs::write(dir.path().join(name), b"x").unwrap();
        }
        fs::write(dir.path().join("calib.txt"), b"x").unwrap();
        let want = vec![
            dir.path().join("velodyne/000000.bin"),
            dir.path().join("velodyne/000001.bin"),
        ];
        assert_eq!(scans_in(dir.path()).unwrap(), want);
        let listing: Vec<PathBuf> = [
            "labels/000000.label",
            "velodyne/000001.bin",
            "velodyne/000000.bin",
            "calib.txt",
        ]
        .iter()
        .map(|n| dir.path().join(n))
        .collect();
        assert_eq!(scans_among(dir.path(), &listing).unwrap(), want);
        let flat = [
            PathBuf::from("seq/b.ply"),
            PathBuf::from("seq/a.ply"),
            PathBuf::from("seq/sub/c.ply"),
        ];
        assert_eq!(
            scans_among(Path::new("seq"), &flat).unwrap(),
            [PathBuf::from("seq/a.ply"), PathBuf::from("seq/b.ply")]
        );
    }

    #[test]
    fn a_folder_without_scans_says_so() {
        let dir = tempfile::tempdir().unwrap();
        let e = scans_in(dir.path()).unwrap_err().to_string();
        assert!(e.contains("no scans in this folder"), "{e}");
        assert!(scans_in(&dir.path().join("missing")).is_err());
    }
}
