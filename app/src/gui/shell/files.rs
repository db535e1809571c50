//! Everything that reads or writes files: open (dialog, path, drop, the
//! inbox), save, save as, autosave, closing a scene and adding saved
//! labels to the scene set. How each is done here or in a browser is the
//! platform's.

use std::path::{Path, PathBuf};

use eframe::egui;
use travlab_core::sceneset::Role;

use crate::gui::jobs::decode_queue::Then;
use crate::gui::jobs::decode_work::DecodeWork;
use crate::gui::jobs::label_counts;
use crate::gui::panels::news::PanelNews;
use crate::gui::platform::{self, AUTOSAVE_SECS, CAPS, Incoming};
use crate::gui::shell::TravlabApp;
use crate::gui::workspace::DocId;
use crate::gui::workspace::document::Document;
use crate::gui::workspace::document_io::PendingRecovery;
use crate::gui::workspace::scene_list::SceneList;

impl TravlabApp {
    /// Opens a scene from bytes (the web's file picker, dropped files).
    pub fn open_bytes(&mut self, name: &str, bytes: &[u8]) {
        self.open_bytes_with(name, bytes.to_vec(), None);
    }

    /// Files that came as bytes together (dropped, or picked in a
    /// browser), opened at the next frame.
    pub fn open_dropped(&mut self, files: Vec<(String, Vec<u8>)>) {
        for (name, bytes) in files {
            self.host.inbox.push(Incoming::Bytes {
                name,
                bytes: Ok(bytes),
            });
        }
    }

    /// [`Self::open_bytes`], with a SemanticKITTI scan's `.label` bytes:
    /// a worker reads them, and the scene opens when it is read.
    fn open_bytes_with(&mut self, name: &str, bytes: Vec<u8>, kitti_labels: Option<Vec<u8>>) {
        // Class ids (LAS classification, a .label) become labels as a lone
        // scene's do on the desktop.
        let work = DecodeWork {
            path: PathBuf::from(name),
            bytes,
            kitti_labels: kitti_labels.map(serde_bytes::ByteBuf::from),
            class_map: None,
            role: None,
        };
        self.decode_then(work, Then::Open);
    }

    /// Opens a scene that came as bytes, offering its autosave back if the
    /// page kept one.
    pub(crate) fn add_opened(
        &mut self,
        source: PathBuf,
        scene: travlab_core::Scene,
        role: Option<Role>,
    ) -> DocId {
        let name = source.display().to_string();
        let id = self.add_document(Document::new(source, scene, role));
        self.info(format!("opened {name}"));
        if let Some(recovery) = platform::find_autosave(&self.workspace[id]) {
            self.panels
                .hear(PanelNews::RecoveryOffered(PendingRecovery {
                    doc: id,
                    recovery,
                }));
        }
        id
    }

    /// Opens what was picked or dropped since the last frame; a
    /// SemanticKITTI `.label` goes with the `.bin` of its name that came
    /// with it.
    pub(crate) fn take_inbox(&mut self, ctx: &egui::Context) {
        let mut incoming = self.host.inbox.take();
        let mut labels = Vec::new();
        incoming.retain_mut(|i| match i {
            Incoming::Bytes { name, bytes: Ok(b) } if name.ends_with(".label") => {
                labels.push((std::mem::take(name), std::mem::take(b)));
                false
            }
            _ => true,
        });
        for incoming in incoming {
            match incoming {
                Incoming::Bytes { name, bytes: Ok(b) } if name.ends_with(".bin") => {
                    let stem = name.trim_end_matches(".bin");
                    let label = labels
                        .iter()
                        .position(|(l, _)| l.trim_end_matches(".label") == stem)
                        .map(|i| labels.swap_remove(i).1);
                    self.open_bytes_with(&name, b, label);
                }
                Incoming::Path(path) if is_model_file(&path.to_string_lossy()) => {
                    if let Some(dir) = path.parent() {
                        self.set_model_dir(dir.to_path_buf());
                        self.info(format!("model: {}", dir.display()));
                    }
                }
                Incoming::Path(path) => self.open_path(&path, ctx),
                Incoming::Bytes { name, bytes: Ok(b) } if is_model_file(&name) => {
                    self.take_model_file(&name, b)
                }
                Incoming::Bytes { name, bytes: Ok(b) } => self.open_bytes_with(&name, b, None),
                Incoming::Folder { root, files, texts } => self.open_folder(&root, &files, &texts),
                Incoming::Listed {
                    path,
                    bytes,
                    labels,
                } => self.take_listed(&path, bytes, labels),
                Incoming::SampleQuery { scenes, train_toml } => {
                    let mut query = Vec::new();
                    for (name, bytes) in scenes {
                        match travlab_core::io::scene_from_bytes(Path::new(&name), bytes) {
                            Ok(f) => query.push((name, f.scene)),
                            Err(e) => self.error(format!("{name}: {e}")),
                        }
                    }
                    self.panels.hear(PanelNews::SampleQuery {
                        query,
                        train_toml: &train_toml,
                    });
                }
                Incoming::Bytes {
                    name,
                    bytes: Err(e),
                } => self.error(format!("{name}: {e}")),
            }
        }
        for (name, _) in labels {
            self.error(format!("{name}: open it together with its .bin scan"));
        }
    }

    /// One of a model's two files, as bytes; with both, the model runs.
    fn take_model_file(&mut self, name: &str, bytes: Vec<u8>) {
        let files = &mut self.host.pending_model;
        if name.ends_with(".json") {
            files.json = bytes;
        } else {
            files.weights = bytes;
        }
        if files.json.is_empty() || files.weights.is_empty() {
            return;
        }
        let files = std::mem::take(files);
        let label = name
            .rsplit_once('/')
            .map_or("the opened model", |(dir, _)| dir);
        // Its weights are checked where it runs (the worker).
        match serde_json::from_slice::<travlab_core::train::ModelInfo>(&files.json) {
            Ok(_) => {
                self.jobs.model.files = Some((label.to_string(), files));
                self.info(format!("model: {label}"));
            }
            Err(e) => self.error(format!("model not taken: {e}")),
        }
    }

    pub(crate) fn open_dialog(&mut self, ctx: &egui::Context) {
        platform::pick_scenes(&self.host.inbox, ctx);
    }

    /// Closes open scene `id`, autosaving its unsaved labels first.
    pub fn close(&mut self, id: DocId) {
        self.finish_stroke();
        let Some(doc) = self.workspace.get_mut(id) else {
            return;
        };
        if let Err(e) = platform::autosave(doc) {
            // Keep it open: closing now would lose the labels.
            self.error(format!("not closed, autosave failed: {e}"));
            return;
        }
        let was_active = self.workspace.active() == Some(id);
        self.workspace.remove(id);
        match self.workspace.active() {
            Some(next) if was_active => self.activate(next, false),
            Some(_) => {}
            None => self.view.coloring = None,
        }
    }

    /// Autosaves every document with unsaved work not yet autosaved.
    pub fn autosave_all(&mut self) {
        self.finish_stroke();
        let mut errors = Vec::new();
        for doc in self.workspace.iter_mut() {
            if let Err(e) = platform::autosave(doc) {
                errors.push(format!("autosave failed: {e}"));
            }
        }
        for e in errors {
            self.error(e);
        }
    }

    /// What the page's storage said since the last frame: autosaves found
    /// for open scenes are offered back; a refused one leaves its scene
    /// needing one, and says so once, with what keeps the labels.
    pub(crate) fn take_storage_news(&mut self) {
        for (source, recovery) in platform::take_found_autosaves() {
            if let Some(doc) = self.workspace.find_source(&source) {
                self.panels
                    .hear(PanelNews::RecoveryFound(PendingRecovery { doc, recovery }));
            }
        }
        for (source, said) in platform::take_refused_autosaves() {
            if let Some(id) = self.workspace.find_source(&source) {
                self.workspace[id].mark_autosave_refused();
            }
            if let Some(e) = said {
                self.error(format!(
                    "{}: labels not kept in the browser ({e}); they stay on screen: Save (Ctrl+S) downloads them",
                    source.display()
                ));
            }
        }
    }

    pub(crate) fn autosave_tick(&mut self, ctx: &egui::Context) {
        let now = ctx.input(|i| i.time);
        let last = *self.host.last_autosave_s.get_or_insert(now);
        if now - last >= AUTOSAVE_SECS {
            self.host.last_autosave_s = Some(now);
            if self.view.stroke.is_none() {
                self.autosave_all();
            }
        }
        if self.workspace.iter().any(|(_, d)| d.needs_autosave()) {
            ctx.request_repaint_after(std::time::Duration::from_secs_f64(
                (AUTOSAVE_SECS - (now - last)).max(1.0),
            ));
        }
    }

    pub fn save_active(&mut self) {
        self.save_with(platform::save_labels);
    }

    pub(crate) fn save_as_dialog(&mut self) {
        self.save_with(platform::save_labels_as);
    }

    fn save_with(&mut self, save: fn(&mut Document) -> Result<Option<String>, String>) {
        self.finish_stroke();
        let Some(doc) = self.document_mut() else {
            return;
        };
        match save(doc) {
            Ok(Some(said)) => self.info(said),
            Ok(None) => {}
            Err(e) => self.error(e),
        }
    }
}

impl TravlabApp {
    /// Opens a scene file, a scene set folder or its `scenes.toml`.
    pub fn open_path(&mut self, path: &Path, ctx: &egui::Context) {
        if is_scene_set(path) {
            self.open_set(path, ctx);
        } else if path.is_dir() {
            self.open_sequence(path);
        } else {
            let role = self.sets.scene_list.as_ref().and_then(|l| l.role_of(path));
            self.open_scene(path, role);
        }
    }

    /// Opens `path` at the first frame (the context is not there before).
    /// A scene inside a scene set's folder brings its set along.
    pub fn open_later(&mut self, path: PathBuf) {
        if is_scene_set(&path) {
            self.sets.pending_set = Some(path);
        } else if path.is_dir() {
            self.open_sequence(&path);
        } else {
            self.sets.pending_set = enclosing_set(&path);
            self.open_scene(&path, None);
        }
    }

    pub fn open_set(&mut self, path: &Path, ctx: &egui::Context) {
        match travlab_core::sceneset::SceneSet::open(path) {
            Ok(set) => {
                self.info(format!("scene set {}", set.path.display()));
                self.jobs.counting = Some(label_counts::count(&set, ctx));
                let list = SceneList::new(set);
                for doc in self.workspace.iter_mut() {
                    doc.role = doc.role.or_else(|| list.role_of(&doc.source));
                }
                self.sets.scene_list = Some(list);
            }
            Err(e) => self.error(e.to_string()),
        }
    }

    pub fn open_scene(&mut self, path: &Path, role: Option<Role>) {
        if let Some(id) = self.workspace.find_source(path) {
            self.activate(id, false);
            return;
        }
        if !CAPS.file_paths {
            // A browser's scenes are files of a folder it was given.
            return self.read_to_open(path, role, false);
        }
        let set = self.sets.scene_list.as_ref().map(|l| &l.set);
        match crate::gui::workspace::document_io::open(path, set, role) {
            Ok(opened) => {
                let id = self.add_document(opened.document);
                for note in opened.notes {
                    self.info(note);
                }
                self.info(format!("opened {}", path.display()));
                if let Some(r) = opened.recovery {
                    self.panels
                        .hear(PanelNews::RecoveryOffered(PendingRecovery {
                            doc: id,
                            recovery: r,
                        }));
                }
            }
            Err(e) => self.error(e.to_string()),
        }
    }

    /// Adds the active scene's saved support file to the scene set's support list.
    pub fn add_to_set(&mut self) {
        let (Some(doc), Some(list)) = (self.document(), self.sets.scene_list.as_ref()) else {
            return;
        };
        let support = doc.support_path();
        let mut file = list.set.file.clone();
        let dir = list.set.dir().to_path_buf();
        file.support
            .push(crate::gui::workspace::scene_list::relative_to(
                &support, &dir,
            ));
        let result = file
            .write(&dir)
            .and_then(|p| travlab_core::sceneset::SceneSet::open(&p));
        match result {
            Ok(set) => {
                let ctx = self.host.ctx.clone().unwrap_or_default();
                self.info(format!(
                    "{} is a support scene of {}",
                    support.display(),
                    set.path.display()
                ));
                self.jobs.counting = Some(label_counts::count(&set, &ctx));
                self.sets.scene_list = Some(SceneList::new(set));
            }
            Err(e) => self.error(format!("scene set not changed: {e}")),
        }
    }
}

/// Whether `name` is one of a model folder's two files.
fn is_model_file(name: &str) -> bool {
    name.ends_with("model.json") || name.ends_with(".safetensors")
}

/// Whether `path` names a scene set: a folder, or its `scenes.toml`.
/// A `scenes.toml`, or a folder holding one (any other folder is a
/// sequence of scans).
pub(crate) fn is_scene_set(path: &Path) -> bool {
    path.is_dir() && path.join(travlab_core::sceneset::SCENES_TOML).is_file()
        || path
            .file_name()
            .is_some_and(|n| n == travlab_core::sceneset::SCENES_TOML)
}

/// The scene set (`scenes.toml`) in a folder above `scene`, if any.
pub(crate) fn enclosing_set(scene: &Path) -> Option<PathBuf> {
    let abs = scene.canonicalize().ok()?;
    abs.ancestors()
        .skip(1)
        .take(3)
        .map(|d| d.join(travlab_core::sceneset::SCENES_TOML))
        .find(|p| p.is_file())
}
