//! Folders a browser hands over, known by their files' paths: a folder with
//! `scenes.toml` opens as a scene set, any other as a sequence of scans;
//! their files are read one at a time as the app needs them, and arrive
//! here to be opened, counted or learnt from.

use std::path::{Path, PathBuf};

use travlab_core::io::FormatError;
use travlab_core::sceneset::{Role, SCENES_TOML};
use travlab_core::{Scene, SceneSet};

use crate::gui::panels::training::TRAIN_TOML;
use crate::gui::platform;
use crate::gui::shell::TravlabApp;
use crate::gui::workspace::folder::{Purpose, text_of};
use crate::gui::workspace::scene_list::SceneList;
use crate::gui::workspace::sequence::Sequence;

impl TravlabApp {
    /// A folder the browser read: a scene set when its top has
    /// `scenes.toml`, else a sequence of its scans.
    pub fn open_folder(&mut self, root: &Path, files: &[PathBuf], texts: &[(PathBuf, String)]) {
        match text_of(texts, root, SCENES_TOML) {
            Some(text) => self.open_listed_set(root, text, files, text_of(texts, root, TRAIN_TOML)),
            None => match travlab_core::sequence::scans_among(root, files) {
                Ok(scans) => self.start_sequence(Sequence::new(root.to_path_buf(), scans)),
                Err(e) => self.error(e.to_string()),
            },
        }
    }

    /// Opens a browser's scene set: it lists its scenes, reads each for its
    /// label counts, and trains on its query and support scenes (with its
    /// `train.toml`) in place of the sample's.
    fn open_listed_set(&mut self, root: &Path, text: &str, files: &[PathBuf], train: Option<&str>) {
        let set = match SceneSet::from_listing(&root.join(SCENES_TOML), text, files) {
            Ok(s) => s,
            Err(e) => return self.error(e.to_string()),
        };
        let n: usize = Role::ALL.iter().map(|&r| set.scenes(r).len()).sum();
        self.info(format!("scene set {}: {n} scenes", set.path.display()));
        let list = SceneList::new(set.clone());
        for doc in self.workspace.iter_mut() {
            doc.role = doc.role.or_else(|| list.role_of(&doc.source));
        }
        self.training.take_page_set(set.clone(), train);
        let ctx = self.ctx.clone().unwrap_or_default();
        for role in Role::ALL {
            for path in set.scenes(role) {
                self.workspace.reads.ask(path, Purpose::SetScene(role));
                platform::read_listed(path, &self.inbox, &ctx);
            }
        }
        self.counting = None;
        self.scene_list = Some(list);
    }

    /// Asks for file `path` of a browser's folder, to open as a document.
    pub(crate) fn read_to_open(&mut self, path: &Path, role: Option<Role>, suggest: bool) {
        // A file already being read (for the scene set's counts) opens when
        // it arrives.
        let reading = self.workspace.reads.is_asked(path);
        self.workspace
            .reads
            .ask(path, Purpose::Open { role, suggest });
        if reading {
            return;
        }
        let ctx = self.ctx.clone().unwrap_or_default();
        platform::read_listed(path, &self.inbox, &ctx);
    }

    /// A file of a browser's folder arrived: it is opened, or counted and
    /// learnt from, as it was asked for.
    pub(crate) fn take_listed(
        &mut self,
        path: &Path,
        bytes: Result<Vec<u8>, String>,
        labels: Option<Vec<u8>>,
    ) {
        let Some(purpose) = self.workspace.reads.arrived(path) else {
            return;
        };
        let role = match purpose {
            Purpose::Open { role, .. } => role,
            Purpose::SetScene(role) => Some(role),
        };
        let set = self.scene_list.as_ref().map(|l| &l.set);
        let scene = bytes
            .map_err(FormatError::new)
            .and_then(|b| decode(path, b, labels.as_deref(), set, role));
        let name = path.display().to_string();
        let scene = match scene {
            Ok(s) => s,
            Err(e) => {
                if let Some(list) = &mut self.scene_list {
                    let why = travlab_core::IoError::format(path, e.to_string());
                    list.take_counts(path, Err(why));
                }
                return self.error(format!("{name}: {e}"));
            }
        };
        if let Some(list) = &mut self.scene_list {
            list.set_counts(path, scene.label_counts());
        }
        // A set's query or support scene trains in the page, however it
        // was read (an open asked before the set's own read supersedes it).
        let learnt = match role {
            Some(Role::Query) => Some(&mut self.training.page_query),
            Some(Role::Support) => Some(&mut self.training.page_support),
            _ => None,
        };
        let learnt = learnt.filter(|scenes| !scenes.iter().any(|(n, _)| *n == name));
        match purpose {
            Purpose::SetScene(_) => {
                if let Some(scenes) = learnt {
                    scenes.push((name, scene));
                }
            }
            Purpose::Open { role, suggest } => {
                if let Some(scenes) = learnt {
                    scenes.push((name, scene.clone()));
                }
                let id = self.add_opened(path.to_path_buf(), scene, role);
                if suggest {
                    self.suggest_for(id);
                }
            }
        }
    }
}

/// A scene from a file's bytes, labelled from its class ids by the set's
/// map for its role (a lone scan's by its format's, as an eval scene).
pub(crate) fn decode(
    path: &Path,
    bytes: Vec<u8>,
    kitti_labels: Option<&[u8]>,
    set: Option<&SceneSet>,
    role: Option<Role>,
) -> Result<Scene, FormatError> {
    use travlab_core::io::kitti;
    let mut f = travlab_core::io::scene_from_bytes(path, bytes)?;
    let set_map = set.and_then(|s| s.class_map.clone());
    if let Some(labels) = kitti_labels {
        // A scan's ids are SemanticKITTI's unless the set's map says what they are.
        f.scene.class_ids = Some(match set_map {
            Some(_) => kitti::read_label_ids(labels, f.scene.len())?,
            None => kitti::read_labels(labels, f.scene.len())?,
        });
    }
    if !f.labels_from_file {
        let map = set_map.unwrap_or_else(|| f.default_class_map());
        map.label_scene(&mut f.scene, role.unwrap_or(Role::Eval));
    }
    if f.scene.is_empty() {
        return Err(FormatError::new("the scene has no points"));
    }
    Ok(f.scene)
}
