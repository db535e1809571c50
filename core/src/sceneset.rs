//! Scene sets: a folder whose `scenes.toml` names query, support and eval
//! scenes.
//!
//! ```toml
//! # paths relative to this file; globs allowed; .ply, .pcd, .las, .laz or SemanticKITTI .bin
//! query   = ["query/*.ply"]
//! support = ["support/*.ply"]
//! eval    = ["eval/*.ply"]
//!
//! [class_map]      # optional, for scans whose labels are dataset class ids
//!                  # (default: SemanticKITTI's as the paper maps them; ASPRS for LAS/LAZ)
//! positive       = [40, 44, 48, 49, 60, 72]
//! ignore         = [0, 1]
//! query_positive = [40, 60]
//! ```

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::classmap::ClassMap;
use crate::io::{self, IoError, SceneFile, one_line};
pub use crate::scene::Role;

/// `scenes.toml` as written.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSetFile {
    #[serde(default)]
    pub query: Vec<String>,
    #[serde(default)]
    pub support: Vec<String>,
    #[serde(default)]
    pub eval: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class_map: Option<ClassMap>,
}

/// A scene set with its patterns resolved to files.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSet {
    /// The `scenes.toml` file.
    pub path: PathBuf,
    pub file: SceneSetFile,
    pub query: Vec<PathBuf>,
    pub support: Vec<PathBuf>,
    pub eval: Vec<PathBuf>,
    /// The map `scenes.toml` names, for every file's class ids; `None`:
    /// each file's format's own ([`SceneFile::default_class_map`]).
    pub class_map: Option<ClassMap>,
}

/// The name of a scene set's description file.
pub const SCENES_TOML: &str = "scenes.toml";

impl SceneSet {
    /// Opens a scene set from its folder or its `scenes.toml`.
    pub fn open(path: &Path) -> Result<SceneSet, IoError> {
        let toml_path = if path.is_dir() {
            path.join(SCENES_TOML)
        } else {
            path.to_path_buf()
        };
        let text = fs::read_to_string(&toml_path).map_err(|e| IoError::io(&toml_path, e))?;
        SceneSet::resolve(toml_path, &text, expand)
    }

    /// A scene set from its `scenes.toml` text, its patterns matched
    /// against `files` (a browser's folder, read as a list of paths, not
    /// through a filesystem).
    pub fn from_listing(
        toml_path: &Path,
        text: &str,
        files: &[PathBuf],
    ) -> Result<SceneSet, IoError> {
        SceneSet::resolve(toml_path.to_path_buf(), text, |base, pattern| {
            let full = base.join(pattern);
            let pattern = glob::Pattern::new(&full.to_string_lossy())
                .map_err(|e| format!("bad pattern '{pattern}': {e}"))?;
            let options = glob::MatchOptions {
                require_literal_separator: true,
                ..glob::MatchOptions::new()
            };
            let mut out: Vec<PathBuf> = files
                .iter()
                .filter(|p| io::is_scene_path(p) && pattern.matches_path_with(p, options))
                .cloned()
                .collect();
            out.sort();
            Ok(out)
        })
    }

    /// The set `text` describes, each pattern expanded (relative to the
    /// folder of `toml_path`) by `expand`.
    fn resolve(
        toml_path: PathBuf,
        text: &str,
        expand: impl Fn(&Path, &str) -> Result<Vec<PathBuf>, String>,
    ) -> Result<SceneSet, IoError> {
        let file: SceneSetFile = toml::from_str(text)
            .map_err(|e| IoError::format(&toml_path, one_line(&e.to_string())))?;
        let base = toml_path.parent().unwrap_or(Path::new("")).to_path_buf();
        let resolve = |patterns: &[String], role: Role| -> Result<Vec<PathBuf>, IoError> {
            let mut out = Vec::new();
            for pattern in patterns {
                let mut found =
                    expand(&base, pattern).map_err(|m| IoError::format(&toml_path, m))?;
                if found.is_empty() {
                    return Err(IoError::format(
                        &toml_path,
                        format!("'{pattern}' matches no scene file"),
                    ));
                }
                // Labels saved by the app are support scenes: a glob of query
                // or eval scenes does not take them (naming one does).
                if role != Role::Support && is_glob(pattern) {
                    found.retain(|p| !is_support_file(p));
                }
                out.extend(found);
            }
            if role == Role::Support {
                // Saved labels supersede the scan they were brushed on.
                let all = out.clone();
                out.retain(|p| is_support_file(p) || !all.contains(&support_file_for(p)));
            }
            out.dedup();
            Ok(out)
        };
        Ok(SceneSet {
            query: resolve(&file.query, Role::Query)?,
            support: resolve(&file.support, Role::Support)?,
            eval: resolve(&file.eval, Role::Eval)?,
            class_map: file.class_map.clone(),
            path: toml_path,
            file,
        })
    }

    /// The folder holding `scenes.toml`.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new(""))
    }

    pub fn scenes(&self, role: Role) -> &[PathBuf] {
        match role {
            Role::Query => &self.query,
            Role::Support => &self.support,
            Role::Eval => &self.eval,
        }
    }

    /// Reads one scene of the set, labelled for its role.
    pub fn load(&self, path: &Path, role: Role) -> Result<SceneFile, IoError> {
        read_mapped(path, self.class_map.as_ref(), role)
    }
}

/// Reads a scene on its own, outside any set: class ids without labels of
/// the file's own are labelled by its format's class map as an eval scene.
pub fn read_labelled(path: &Path) -> Result<SceneFile, IoError> {
    read_mapped(path, None, Role::Eval)
}

/// Reads a scene; labels from class ids by `map` (else the format's own)
/// unless the file has labels of its own.
fn read_mapped(path: &Path, map: Option<&ClassMap>, role: Role) -> Result<SceneFile, IoError> {
    let mut file = io::read_scene(path)?;
    // A scan's ids are SemanticKITTI's unless a map says what they are.
    if map.is_none()
        && let io::Format::SemanticKitti {
            label_path: Some(lp),
        } = &file.format
        && let Some(ids) = &file.scene.class_ids
    {
        io::kitti::check_semantic_kitti(ids).map_err(|e| IoError::format(lp, e))?;
    }
    if !file.labels_from_file {
        let map = map.cloned().unwrap_or_else(|| file.default_class_map());
        map.label_scene(&mut file.scene, role);
    }
    Ok(file)
}

impl SceneSetFile {
    /// Writes `scenes.toml` into `dir`, atomically.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, IoError> {
        let path = dir.join(SCENES_TOML);
        let body = toml::to_string(self).map_err(|e| IoError::format(&path, e))?;
        let text = format!(
            "# paths relative to this file; globs allowed; .ply, .pcd, .las, .laz or SemanticKITTI .bin\n{body}"
        );
        io::write_atomic(&path, |w| {
            w.write_all(text.as_bytes())
                .map_err(|e| io::FormatError::new(e.to_string()))
        })?;
        Ok(path)
    }
}

/// The ending of the files the app saves brushed labels to.
pub const SUPPORT_SUFFIX: &str = ".support.ply";

/// Whether `path` is a file of labels saved by the app (`NAME.support.ply`).
pub fn is_support_file(path: &Path) -> bool {
    path.file_name()
        .is_some_and(|n| n.to_string_lossy().ends_with(SUPPORT_SUFFIX))
}

/// `NAME.support.ply` beside `NAME.ply` (or `NAME.bin`): where the app saves
/// the labels brushed on a scan; a support file is its own.
pub fn support_file_for(scan: &Path) -> PathBuf {
    if is_support_file(scan) {
        return scan.to_path_buf();
    }
    let stem = scan
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    scan.with_file_name(format!("{stem}{SUPPORT_SUFFIX}"))
}

fn is_glob(pattern: &str) -> bool {
    pattern.contains(['*', '?', '['])
}

/// Scene files matching `pattern` (relative to `base`), sorted.
fn expand(base: &Path, pattern: &str) -> Result<Vec<PathBuf>, String> {
    let full = base.join(pattern);
    let full = full.to_string_lossy();
    let paths = glob::glob(&full).map_err(|e| format!("bad pattern '{pattern}': {e}"))?;
    let mut out: Vec<PathBuf> = paths
        .filter_map(Result::ok)
        .filter(|p| p.is_file() && io::is_scene_path(p))
        .collect();
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Label;

    #[test]
    fn parses_the_documented_schema() {
        let text = r#"
            query   = ["query/*.ply"]
            support = ["support/*.ply"]
            eval    = ["eval/*.ply"]
            [class_map]
            positive       = [40, 44, 48, 49, 60, 72]
            ignore         = [0, 1]
            query_positive = [40, 60]
        "#;
        let f: SceneSetFile = toml::from_str(text).unwrap();
        assert_eq!(f.query, vec!["query/*.ply"]);
        assert_eq!(f.class_map, Some(ClassMap::default()));
    }

    #[test]
    fn refuses_unknown_keys() {
        let err = toml::from_str::<SceneSetFile>("queries = []").unwrap_err();
        assert!(err.to_string().contains("unknown field"));
    }

    #[test]
    fn resolves_globs_relative_to_the_file() {
        let dir = tempfile::tempdir().unwrap();
        fs::create_dir_all(dir.path().join("q")).unwrap();
        fs::write(dir.path().join("q/b.ply"), "x").unwrap();
        fs::write(dir.path().join("q/a.ply"), "x").unwrap();
        fs::write(dir.path().join("q/notes.txt"), "x").unwrap();
        fs::write(dir.path().join("scenes.toml"), "query = [\"q/*\"]").unwrap();
        let set = SceneSet::open(dir.path()).unwrap();
        assert_eq!(
            set.query,
            vec![dir.path().join("q/a.ply"), dir.path().join("q/b.ply")]
        );
        fs::write(dir.path().join("scenes.toml"), "eval = [\"none/*.ply\"]").unwrap();
        let err = SceneSet::open(dir.path()).unwrap_err().to_string();
        assert!(err.contains("matches no scene file"), "{err}");
    }

    #[test]
    fn a_listing_resolves_as_the_folder_does() {
        let dir = tempfile::tempdir().unwrap();
        let names = [
            "q/a.ply",
            "q/b.ply",
            "q/deep/c.ply",
            "q/notes.txt",
            "s/a.ply",
            "s/a.support.ply",
            "e/000001.bin",
        ];
        for name in names {
            fs::create_dir_all(dir.path().join(name).parent().unwrap()).unwrap();
            fs::write(dir.path().join(name), "x").unwrap();
        }
        let text = "query = [\"q/*\"]\nsupport = [\"s/*.ply\"]\neval = [\"e/*.bin\"]";
        fs::write(dir.path().join("scenes.toml"), text).unwrap();
        let on_disk = SceneSet::open(dir.path()).unwrap();
        let listing: Vec<PathBuf> = names.iter().map(|n| dir.path().join(n)).collect();
        let listed =
            SceneSet::from_listing(&dir.path().join("scenes.toml"), text, &listing).unwrap();
        assert_eq!(listed, on_disk);
        assert_eq!(listed.query.len(), 2, "a * stays in its folder");
        let err = SceneSet::from_listing(Path::new("web/scenes.toml"), "eval = [\"x/*\"]", &[])
            .unwrap_err()
            .to_string();
        assert!(err.contains("matches no scene file"), "{err}");
    }

    #[test]
    fn a_set_s_class_map_reads_a_scan_of_another_dataset_s_ids() {
        let dir = tempfile::tempdir().unwrap();
        fs::create_dir_all(dir.path().join("velodyne")).unwrap();
        fs::create_dir_all(dir.path().join("labels")).unwrap();
        let scene = crate::Scene::from_positions(vec![[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]);
        let scan = dir.path().join("velodyne/000001.bin");
        let mut bytes = Vec::new();
        io::kitti::write_scan(&scene, &mut bytes).unwrap();
        fs::write(&scan, bytes).unwrap();
        // RELLIS-3D's concrete (23) and tree (4): 23 is no SemanticKITTI id.
        let mut labels = Vec::new();
        io::kitti::write_labels(&[23, 4], &mut labels).unwrap();
        fs::write(dir.path().join("labels/000001.label"), labels).unwrap();
        let e = read_labelled(&scan).unwrap_err().to_string();
        assert!(
            e.contains("unknown SemanticKITTI class id 23") && e.contains("000001.label"),
            "{e}"
        );
        fs::write(
            dir.path().join("scenes.toml"),
            "eval = [\"velodyne/*.bin\"]\n[class_map]\npositive = [23]\nignore = [0]\n",
        )
        .unwrap();
        let set = SceneSet::open(dir.path()).unwrap();
        let read = set.load(&set.eval[0], Role::Eval).unwrap();
        assert_eq!(read.scene.labels, vec![Label::Positive, Label::Negative]);
    }

    #[test]
    fn saved_labels_are_support_scenes() {
        let dir = tempfile::tempdir().unwrap();
        fs::create_dir_all(dir.path().join("s")).unwrap();
        for name in ["s/a.ply", "s/a.support.ply", "s/b.ply"] {
            fs::write(dir.path().join(name), "x").unwrap();
        }
        fs::write(
            dir.path().join("scenes.toml"),
            "query = [\"s/*.ply\"]\nsupport = [\"s/*.ply\"]\neval = [\"s/a.support.ply\"]",
        )
        .unwrap();
        let set = SceneSet::open(dir.path()).unwrap();
        let at = |n: &str| dir.path().join(n);
        assert_eq!(set.query, vec![at("s/a.ply"), at("s/b.ply")]);
        assert_eq!(set.support, vec![at("s/a.support.ply"), at("s/b.ply")]);
        assert_eq!(set.eval, vec![at("s/a.support.ply")]);
        assert_eq!(support_file_for(&at("s/a.ply")), at("s/a.support.ply"));
        assert_eq!(
            support_file_for(&at("x/000001.bin")),
            at("x/000001.support.ply")
        );
        assert_eq!(
            support_file_for(&at("s/a.support.ply")),
            at("s/a.support.ply")
        );
    }
}
