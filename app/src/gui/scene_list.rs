//! The scene set panel: query, support and eval scenes with label counts.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use eframe::egui;
use travlab_core::sceneset::{Role, SceneSet};

type Counts = Result<[usize; 3], String>;

pub struct SceneList {
    pub set: SceneSet,
    counts: HashMap<PathBuf, Counts>,
    #[cfg(not(target_arch = "wasm32"))]
    incoming: Option<std::sync::mpsc::Receiver<(PathBuf, Counts)>>,
}

impl SceneList {
    /// Lists `set`; label counts arrive from a background thread natively.
    pub fn new(set: SceneSet, ctx: &egui::Context) -> SceneList {
        #[cfg(not(target_arch = "wasm32"))]
        let incoming = {
            let (tx, rx) = std::sync::mpsc::channel();
            let set = set.clone();
            let ctx = ctx.clone();
            std::thread::spawn(move || {
                for role in Role::ALL {
                    for path in set.scenes(role) {
                        let counts = set
                            .load(path, role)
                            .map(|f| f.scene.label_counts())
                            .map_err(|e| e.to_string());
                        if tx.send((path.clone(), counts)).is_err() {
                            return;
                        }
                        ctx.request_repaint();
                    }
                }
            });
            Some(rx)
        };
        #[cfg(target_arch = "wasm32")]
        let _ = ctx;
        SceneList {
            set,
            counts: HashMap::new(),
            #[cfg(not(target_arch = "wasm32"))]
            incoming,
        }
    }

    /// The role of `path` in the set, if it is one of its scenes.
    pub fn role_of(&self, path: &Path) -> Option<Role> {
        Role::ALL
            .into_iter()
            .find(|&r| self.set.scenes(r).iter().any(|p| same_file(p, path)))
    }

    /// Counts of a scene whose labels changed in the app.
    pub fn set_counts(&mut self, path: &Path, counts: [usize; 3]) {
        if let Some(key) = self.counts.keys().find(|p| same_file(p, path)).cloned() {
            self.counts.insert(key, Ok(counts));
        }
    }

    /// The list; returns the scene clicked, with its role.
    pub fn ui(&mut self, ui: &mut egui::Ui, open: &[PathBuf]) -> Option<(PathBuf, Role)> {
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(rx) = &self.incoming {
            while let Ok((path, counts)) = rx.try_recv() {
                self.counts.insert(path, counts);
            }
        }
        let mut clicked = None;
        ui.label(egui::RichText::new(self.set.path.display().to_string()).small());
        for role in Role::ALL {
            let scenes = self.set.scenes(role);
            egui::CollapsingHeader::new(format!("{} ({})", role.name(), scenes.len()))
                .id_salt(role.name())
                .default_open(true)
                .show(ui, |ui| {
                    for path in scenes {
                        let name = path
                            .strip_prefix(self.set.dir())
                            .unwrap_or(path)
                            .display()
                            .to_string();
                        let is_open = open.iter().any(|p| same_file(p, path));
                        let response = ui.selectable_label(is_open, &name);
                        let counts = match self.counts.get(path) {
                            Some(Ok([u, p, n])) => format!("+{p}  -{n}  ?{u}"),
                            Some(Err(e)) => format!("cannot read: {e}"),
                            None => "...".to_string(),
                        };
                        ui.label(egui::RichText::new(counts).small().weak());
                        if response.clicked() {
                            clicked = Some((path.clone(), role));
                        }
                    }
                });
        }
        clicked
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    a == b
        || match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        }
}

/// `path` relative to `dir` when it lies inside it, else as it is.
pub fn relative_to(path: &Path, dir: &Path) -> String {
    let path_abs = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    let dir_abs = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    path_abs
        .strip_prefix(&dir_abs)
        .map(|p| p.to_path_buf())
        .unwrap_or(path_abs)
        .to_string_lossy()
        .replace('\\', "/")
}
