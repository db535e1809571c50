//! Scene files: PLY, SemanticKITTI, PCD and LAS/LAZ, read from bytes or
//! paths, written atomically.
//!
//! Readers validate before they allocate and never panic on bad input: every
//! problem is an [`IoError`] whose one-line message names the file.

pub mod decode_guard;
pub mod kitti;
pub mod las;
pub mod pcd;
pub mod ply;
pub mod ply_write;
mod property;

use std::fmt;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::scene::Scene;

/// What is wrong with the contents of a file (no path: parsers see bytes);
/// [`IoError`] adds the path.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct FormatError(pub String);

impl From<crate::scene::LengthMismatch> for FormatError {
    fn from(e: crate::scene::LengthMismatch) -> FormatError {
        FormatError(e.to_string())
    }
}

impl FormatError {
    pub fn new(message: impl Into<String>) -> FormatError {
        FormatError(message.into())
    }

    fn io(e: std::io::Error) -> FormatError {
        FormatError(e.to_string())
    }
}

/// Collapses a multi-line message (ply-rs's, toml's) into one line.
pub fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A failure to read or write a file, naming the file: the error type of
/// everything that touches files.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    // The OS error is part of the message, not a `source`: a chain of
    // causes would print it twice.
    #[error("{}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Format { path: PathBuf, message: String },
}

impl IoError {
    pub fn format(path: &Path, message: impl fmt::Display) -> IoError {
        IoError::Format {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }

    pub fn io(path: &Path, error: std::io::Error) -> IoError {
        IoError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
}

/// The on-disk format of a scene file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Format {
    /// PLY with its encoding (`ascii`, `binary_little_endian`, ...).
    Ply {
        encoding: &'static str,
        fast_path: bool,
    },
    /// SemanticKITTI `velodyne/NNNNNN.bin`, with its `.label` file if found.
    SemanticKitti { label_path: Option<PathBuf> },
    /// PCD with its encoding; `dropped_nan` points had a NaN coordinate.
    Pcd {
        encoding: &'static str,
        dropped_nan: usize,
        labels_as_classes: bool,
    },
    /// LAS or LAZ.
    Las(las::LasInfo),
}

/// The kinds of scene file, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Ply,
    Kitti,
    Pcd,
    Las,
    Laz,
}

/// Every extension a scene file may have, for file pickers.
pub const SCENE_EXTENSIONS: [&str; 5] = ["ply", "bin", "pcd", "las", "laz"];

impl Kind {
    /// The kind `path`'s extension names, if any.
    pub fn of(path: &Path) -> Option<Kind> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "ply" => Kind::Ply,
            "bin" => Kind::Kitti,
            "pcd" => Kind::Pcd,
            "las" => Kind::Las,
            "laz" => Kind::Laz,
            _ => return None,
        })
    }

    /// Whether the format can hold the `pred_*` fields of a prediction.
    pub fn holds_predictions(self) -> bool {
        matches!(self, Kind::Ply | Kind::Pcd)
    }
}

impl SceneFile {
    /// The class map for this file's class ids when a scene set names
    /// none: the ASPRS classes for LAS and LAZ, the paper's SemanticKITTI
    /// map for the rest.
    pub fn default_class_map(&self) -> crate::classmap::ClassMap {
        match self.format {
            Format::Las(_) => las::asprs_class_map(),
            _ => crate::classmap::ClassMap::default(),
        }
    }
}

/// A scene as read from a file, with what the file held.
#[derive(Clone, Debug)]
pub struct SceneFile {
    pub path: PathBuf,
    pub scene: Scene,
    pub format: Format,
    /// Vertex properties and their types as stored.
    pub properties: Vec<(String, String)>,
    /// Whether labels came from the file (`label` property) rather than
    /// from class ids through a class map.
    pub labels_from_file: bool,
}

/// Whether `path` names a SemanticKITTI scan (`.bin`).
pub fn is_kitti_path(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("bin"))
}

/// Whether `path` names a scene file travlab reads.
pub fn is_scene_path(path: &Path) -> bool {
    Kind::of(path).is_some()
}

/// Reads a scene as stored: a scan's class ids are kept, whatever their
/// dataset, not turned into labels (a scene set does that, by its class
/// map; [`crate::sceneset::read_labelled`] for a scene on its own, which
/// takes them as SemanticKITTI's).
pub fn read_scene(path: &Path) -> Result<SceneFile, IoError> {
    if Kind::of(path).is_none() {
        return Err(IoError::format(path, UNKNOWN_FORMAT));
    }
    let bytes = read_file(path).map_err(|e| IoError::io(path, e))?;
    let mut file = scene_from_bytes(path, bytes).map_err(|e| IoError::format(path, e))?;
    if let Format::SemanticKitti { label_path } = &mut file.format {
        *label_path = kitti::label_path_for(path);
        if let Some(lp) = label_path {
            let label_bytes = fs::read(&lp).map_err(|e| IoError::io(lp, e))?;
            let ids = kitti::read_label_ids(&label_bytes, file.scene.len())
                .map_err(|e| IoError::format(lp, e))?;
            file.scene.class_ids = Some(ids);
            file.properties
                .push(("label (.label file)".to_string(), "uint".to_string()));
        }
    }
    Ok(file)
}

const UNKNOWN_FORMAT: &str =
    "unknown scene format: expected .ply, .pcd, .las, .laz or a SemanticKITTI .bin scan";

/// Parses a scene file's bytes by the format `path`'s extension names (a
/// SemanticKITTI scan without its `.label`, which [`read_scene`] finds):
/// what the app does with a dropped or picked file.
pub fn scene_from_bytes(path: &Path, bytes: Vec<u8>) -> Result<SceneFile, FormatError> {
    let file = |scene, format, properties, labels_from_file| SceneFile {
        path: path.to_path_buf(),
        scene,
        format,
        properties,
        labels_from_file,
    };
    Ok(match Kind::of(path) {
        None => return Err(FormatError::new(UNKNOWN_FORMAT)),
        Some(Kind::Pcd) => {
            let (scene, info) = pcd::read_pcd(&bytes)?;
            let format = Format::Pcd {
                encoding: info.encoding,
                dropped_nan: info.dropped_nan,
                labels_as_classes: info.labels_as_classes,
            };
            file(scene, format, info.properties, info.has_labels)
        }
        Some(Kind::Las | Kind::Laz) => {
            let (scene, info) = las::read_las(bytes)?;
            let properties = ["x", "y", "z", "intensity", "classification"]
                .map(|p| (p.to_string(), "las".to_string()))
                .to_vec();
            file(scene, Format::Las(info), properties, false)
        }
        Some(Kind::Kitti) => {
            let scene = kitti::read_scan(&bytes)?;
            let properties = ["x", "y", "z", "remission"]
                .map(|p| (p.to_string(), "float".to_string()))
                .to_vec();
            let format = Format::SemanticKitti { label_path: None };
            file(scene, format, properties, false)
        }
        Some(Kind::Ply) => {
            let (scene, info) = ply::read_ply(&bytes)?;
            let format = Format::Ply {
                encoding: info.encoding,
                fast_path: info.fast_path,
            };
            file(scene, format, info.properties, info.has_labels)
        }
    })
}

/// Reads a whole file. On unix, large files are read by all cores at once
/// (each `pread`s its own part): copying out of the page cache and faulting
/// in the fresh buffer is what a read of a warm file costs.
pub fn read_file(path: &Path) -> std::io::Result<Vec<u8>> {
    #[cfg(unix)]
    {
        use rayon::prelude::*;
        use std::os::unix::fs::FileExt;
        const PART: usize = 8 << 20;
        let file = fs::File::open(path)?;
        let len = file.metadata()?.len() as usize;
        if len > 2 * PART {
            let mut buf = vec![0u8; len];
            buf.par_chunks_mut(PART)
                .enumerate()
                .try_for_each(|(k, part)| file.read_exact_at(part, (k * PART) as u64))?;
            return Ok(buf);
        }
    }
    fs::read(path)
}

/// Writes `path` atomically: into a temporary file in the same folder, then
/// renamed over the target, so a failed or interrupted write never leaves a
/// half-written file where a good one was.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<(), FormatError>,
) -> Result<(), IoError> {
    write_atomic_file(path, |file| {
        let mut w = BufWriter::with_capacity(1 << 20, file);
        write(&mut w)?;
        w.flush().map_err(FormatError::io)
    })
}

/// [`write_atomic`] for writers that want the file itself (positioned writes).
pub fn write_atomic_file(
    path: &Path,
    write: impl FnOnce(&fs::File) -> Result<(), FormatError>,
) -> Result<(), IoError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| IoError::format(path, "not a file path"))?
        .to_string_lossy();
    remove_stale_temporaries(&dir, &name);
    let tmp = dir.join(temporary_name(&name, std::process::id()));
    let result = (|| {
        let file = fs::File::create(&tmp).map_err(|e| IoError::io(path, e))?;
        write(&file).map_err(|e| IoError::format(path, e))?;
        file.sync_all().map_err(|e| IoError::io(path, e))?;
        fs::rename(&tmp, path).map_err(|e| IoError::io(path, e))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// The temporary file that process `pid` writes `name` into, beside it.
pub fn temporary_name(name: &str, pid: u32) -> String {
    format!(".{name}.{pid}.tmp")
}

/// Removes the temporaries of `name` in `dir` left by processes that no
/// longer run (a write killed before its rename). Best effort: a
/// temporary that cannot be removed stays.
pub fn remove_stale_temporaries(dir: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(pid) = file
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .and_then(|f| f.strip_suffix(".tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !process_runs(pid) {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// Whether process `pid` runs (Linux: it has a `/proc` entry). Elsewhere
/// every process counts as running, so nothing is removed.
fn process_runs(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// How [`write_scene_with`] writes what a format asks about.
#[derive(Clone, Debug, Default)]
pub struct WriteOptions {
    /// Lines for the header's comments (PCD).
    pub comments: Vec<String>,
    /// The classification of negative points in LAS and LAZ
    /// ([`las::NEGATIVE_CLASS`] when `None`).
    pub las_negative_class: Option<u8>,
    /// Whether the scene's class ids are ASPRS codes (read from LAS).
    pub asprs_class_ids: bool,
}

/// Writes a scene by the extension of `path`: `.ply` as binary PLY, `.bin`
/// as a SemanticKITTI scan (plus its `.label` file when the scene has class
/// ids), `.pcd` as binary PCD, `.las` and `.laz` as LAS 1.4. Returns the
/// paths written.
pub fn write_scene(path: &Path, scene: &Scene) -> Result<Vec<PathBuf>, IoError> {
    write_scene_with(path, scene, &WriteOptions::default())
}

/// [`write_scene`] with the options some formats take.
pub fn write_scene_with(
    path: &Path,
    scene: &Scene,
    options: &WriteOptions,
) -> Result<Vec<PathBuf>, IoError> {
    let kind = Kind::of(path);
    if let Some(k @ (Kind::Las | Kind::Laz)) = kind {
        let las = las::LasOptions {
            negative_class: options.las_negative_class.unwrap_or(las::NEGATIVE_CLASS),
            compressed: k == Kind::Laz,
            asprs_class_ids: options.asprs_class_ids,
        };
        let bytes = las::write_las(scene, &las).map_err(|e| IoError::format(path, e))?;
        write_atomic(path, |w| w.write_all(&bytes).map_err(FormatError::io))?;
        return Ok(vec![path.to_path_buf()]);
    }
    if kind == Some(Kind::Pcd) {
        write_atomic(path, |w| pcd::write_pcd(scene, &[], &options.comments, w))?;
        return Ok(vec![path.to_path_buf()]);
    }
    if is_kitti_path(path) {
        write_atomic(path, |w| kitti::write_scan(scene, w))?;
        let mut written = vec![path.to_path_buf()];
        if let Some(ids) = &scene.class_ids {
            let lp = kitti::label_path_for_output(path);
            if let Some(parent) = lp.parent() {
                fs::create_dir_all(parent).map_err(|e| IoError::io(parent, e))?;
            }
            write_atomic(&lp, |w| kitti::write_labels(ids, w))?;
            written.push(lp);
        }
        Ok(written)
    } else if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"))
    {
        write_atomic_file(path, |f| ply::write_ply_file(scene, &[], f))?;
        Ok(vec![path.to_path_buf()])
    } else {
        Err(IoError::format(
            path,
            "unknown output format: use .ply, .pcd, .las, .laz or .bin",
        ))
    }
}

#[cfg(test)]
mod ply_tests;

#[cfg(test)]
mod atomic_tests {
    use super::*;

    #[test]
    fn a_write_removes_temporaries_of_dead_processes_only() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("scene.support.ply");
        // No process has an id this large; process 1 always runs.
        let dead = dir
            .path()
            .join(temporary_name("scene.support.ply", 999_999_999));
        let alive = dir.path().join(temporary_name("scene.support.ply", 1));
        let other = dir.path().join(temporary_name("other.ply", 999_999_999));
        for p in [&dead, &alive, &other] {
            fs::write(p, b"half a file").unwrap();
        }
        write_atomic(&target, |w| {
            w.write_all(b"ply")
                .map_err(|e| FormatError::new(e.to_string()))
        })
        .unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"ply");
        assert!(!dead.exists(), "a dead writer's temporary is removed");
        assert!(alive.exists(), "a running writer's temporary stays");
        assert!(other.exists(), "another file's temporary stays");
    }

    #[test]
    fn a_missing_file_names_the_os_error_once() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_scene(&dir.path().join("missing.ply")).unwrap_err();
        let chain = anyhow_like(&e);
        assert_eq!(chain.matches("os error 2").count(), 1, "{chain}");
        assert!(std::error::Error::source(&e).is_none());
    }

    /// The message with its causes, as the CLI prints them.
    fn anyhow_like(e: &dyn std::error::Error) -> String {
        let mut text = e.to_string();
        let mut cause = e.source();
        while let Some(c) = cause {
            text += &format!(": {c}");
            cause = c.source();
        }
        text
    }
}
