//! Folders a browser hands over, known by their files' paths: a folder with
//! `scenes.toml` opens as a scene set, any other as a sequence of scans;
//! their files are read one at a time as the app needs them, and arrive
//! here to be opened, counted or learnt from.

use std::path::{Path, PathBuf};

use travlab_core::sceneset::{Role, SCENES_TOML};
use travlab_core::{Scene, SceneSet};

use crate::gui::jobs::decode_queue::Then;
use crate::gui::jobs::decode_work::DecodeWork;
use crate::gui::panels::news::PanelNews;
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
        self.panels.hear(PanelNews::PageSet {
            set: set.clone(),
            train_toml: train,
        });
        let ctx = self.host.ctx.clone().unwrap_or_default();
        for role in Role::ALL {
            for path in set.scenes(role) {
                self.workspace.reads.ask(path, Purpose::SetScene(role));
                platform::read_listed(path, &self.host.inbox, &ctx);
            }
        }
        self.jobs.counting = None;
        self.sets.scene_list = Some(list);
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
        let ctx = self.host.ctx.clone().unwrap_or_default();
        platform::read_listed(path, &self.host.inbox, &ctx);
    }

    /// A file of a browser's folder arrived: a worker reads it (it stays
    /// asked for until then, so a click meanwhile still opens it).
    pub(crate) fn take_listed(
        &mut self,
        path: &Path,
        bytes: Result<Vec<u8>, String>,
        labels: Option<Vec<u8>>,
    ) {
        let Some(purpose) = self.workspace.reads.purpose_of(path) else {
            return;
        };
        let bytes = match bytes {
            Ok(b) => b,
            Err(e) => return self.take_listed_scene(path, Err(e)),
        };
        let work = DecodeWork {
            path: path.to_path_buf(),
            bytes,
            kitti_labels: labels.map(serde_bytes::ByteBuf::from),
            class_map: self
                .sets
                .scene_list
                .as_ref()
                .and_then(|l| l.set.class_map.clone()),
            role: purpose.role(),
        };
        self.decode_then(work, Then::Listed);
    }

    /// A folder's file, read: opened, or counted and learnt from, as it
    /// was asked for.
    pub(crate) fn take_listed_scene(&mut self, path: &Path, scene: Result<Scene, String>) {
        let Some(purpose) = self.workspace.reads.arrived(path) else {
            return;
        };
        let role = purpose.role();
        let name = path.display().to_string();
        let scene = match scene {
            Ok(s) => s,
            Err(e) => {
                if let Some(list) = &mut self.sets.scene_list {
                    let why = travlab_core::IoError::format(path, e.to_string());
                    list.take_counts(path, Err(why));
                }
                return self.error(format!("{name}: {e}"));
            }
        };
        if let Some(list) = &mut self.sets.scene_list {
            list.set_counts(path, scene.label_counts());
        }
        // A set's query or support scene trains in the page, however it
        // was read (an open asked before the set's own read supersedes it).
        let learnt = role.filter(|&r| self.panels.training.wants_page_scene(r, &name));
        match purpose {
            Purpose::SetScene(_) => {
                if let Some(role) = learnt {
                    self.panels.hear(PanelNews::PageScene { role, name, scene });
                }
            }
            Purpose::Open { role, suggest } => {
                if let Some(role) = learnt {
                    self.panels.hear(PanelNews::PageScene {
                        role,
                        name,
                        scene: scene.clone(),
                    });
                }
                let id = self.add_opened(path.to_path_buf(), scene, role);
                if suggest {
                    self.suggest_for(id);
                }
            }
        }
    }
}
