//! Scene files: PLY and SemanticKITTI, read from bytes or paths, written
//! atomically.
//!
//! Readers validate before they allocate and never panic on bad input: every
//! problem is an [`IoError`] whose one-line message names the file.

pub mod kitti;
pub mod ply;
pub mod ply_write;

use std::fmt;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::classmap::ClassMap;
use crate::scene::Scene;
use crate::sceneset::Role;

/// What is wrong with the contents of a file (no path: parsers see bytes).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FormatError(pub String);

impl FormatError {
    pub fn new(message: impl Into<String>) -> FormatError {
        FormatError(message.into())
    }

    fn io(e: std::io::Error) -> FormatError {
        FormatError(e.to_string())
    }
}

impl fmt::Display for FormatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FormatError {}

/// Collapses a multi-line message (ply-rs's, toml's) into one line.
pub fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A failure to read or write a scene file, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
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

    pub fn io(path: &Path, source: std::io::Error) -> IoError {
        IoError::Io {
            path: path.to_path_buf(),
            source,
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

impl SceneFile {
    /// Re-derives labels from class ids for a scene of `role`, when the file
    /// had class ids but no labels of its own.
    pub fn apply_class_map(&mut self, map: &ClassMap, role: Role) {
        if self.labels_from_file {
            return;
        }
        if let Some(ids) = &self.scene.class_ids {
            self.scene.labels = map.labels(ids, role);
        }
    }
}

/// Whether `path` names a SemanticKITTI scan (`.bin`).
pub fn is_kitti_path(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("bin"))
}

/// Whether `path` names a scene file travlab reads.
pub fn is_scene_path(path: &Path) -> bool {
    is_kitti_path(path)
        || path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("ply"))
}

/// Reads a PLY or SemanticKITTI scene. Class ids without file labels are
/// mapped with the default class map as a fully labelled (eval) scene.
pub fn read_scene(path: &Path) -> Result<SceneFile, IoError> {
    read_scene_with(path, &ClassMap::default(), Role::Eval)
}

/// Reads a scene, mapping class ids to labels for a scene of `role`.
pub fn read_scene_with(path: &Path, map: &ClassMap, role: Role) -> Result<SceneFile, IoError> {
    if !is_scene_path(path) {
        return Err(IoError::format(
            path,
            "unknown scene format: expected a .ply file or a SemanticKITTI .bin scan",
        ));
    }
    let bytes = read_file(path).map_err(|e| IoError::io(path, e))?;
    let mut file = if is_kitti_path(path) {
        let mut scene = kitti::read_scan(&bytes).map_err(|e| IoError::format(path, e))?;
        let label_path = kitti::label_path_for(path);
        if let Some(lp) = &label_path {
            let label_bytes = fs::read(lp).map_err(|e| IoError::io(lp, e))?;
            let ids = kitti::read_labels(&label_bytes, scene.len())
                .map_err(|e| IoError::format(lp, e))?;
            scene.class_ids = Some(ids);
        }
        let mut properties = vec![
            ("x".to_string(), "float".to_string()),
            ("y".to_string(), "float".to_string()),
            ("z".to_string(), "float".to_string()),
            ("remission".to_string(), "float".to_string()),
        ];
        if label_path.is_some() {
            properties.push(("label (.label file)".to_string(), "uint".to_string()));
        }
        SceneFile {
            path: path.to_path_buf(),
            scene,
            format: Format::SemanticKitti { label_path },
            properties,
            labels_from_file: false,
        }
    } else {
        let (scene, info) = ply::read_ply(&bytes).map_err(|e| IoError::format(path, e))?;
        SceneFile {
            path: path.to_path_buf(),
            scene,
            format: Format::Ply {
                encoding: info.encoding,
                fast_path: info.fast_path,
            },
            properties: info.properties,
            labels_from_file: info.has_labels,
        }
    };
    file.apply_class_map(map, role);
    Ok(file)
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
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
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

/// Writes a scene by the extension of `path`: `.ply` as binary PLY, `.bin`
/// as a SemanticKITTI scan (plus its `.label` file when the scene has class
/// ids). Returns the paths written.
pub fn write_scene(path: &Path, scene: &Scene) -> Result<Vec<PathBuf>, IoError> {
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
            "unknown output format: use .ply or .bin",
        ))
    }
}

#[cfg(test)]
mod ply_tests;
