//! The scene set panel: query, support and eval scenes with label counts.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use eframe::egui;
use travlab_core::sceneset::{Role, SceneSet};

use crate::gui::jobs::{Job, Reporter};

type Counts = Result<[usize; 3], travlab_core::IoError>;

pub struct SceneList {
    pub set: SceneSet,
    /// Each scene's path made absolute once, to compare with open files
    /// without a syscall per scene per frame.
    canonical: HashMap<PathBuf, PathBuf>,
    counts: HashMap<PathBuf, Counts>,
    /// Count messages expected from the background job, and received.
    expected: usize,
    received: usize,
    /// The counting job; a browser's set is counted as its files arrive.
    incoming: Option<Job<(PathBuf, Counts)>>,
}

impl SceneList {
    /// Lists `set`; label counts arrive from a background job.
    pub fn new(set: SceneSet, ctx: &egui::Context) -> SceneList {
        let incoming = {
            let set = set.clone();
            Job::spawn(ctx, move |r: Reporter<(PathBuf, Counts)>| {
                for role in Role::ALL {
                    for path in set.scenes(role) {
                        if r.control().is_cancelled() {
                            return;
                        }
                        let counts = set.load(path, role).map(|f| f.scene.label_counts());
                        r.send((path.clone(), counts));
                    }
                }
            })
        };
        SceneList {
            incoming: Some(incoming),
            ..SceneList::without_counts(set)
        }
    }

    /// Lists `set` without counting its scenes: their counts come by
    /// [`Self::set_counts`] (a browser's set, whose files the page reads).
    pub fn without_counts(set: SceneSet) -> SceneList {
        let canonical = Role::ALL
            .iter()
            .flat_map(|&r| set.scenes(r))
            .map(|p| (canonical(p), p.clone()))
            .collect();
        let expected = Role::ALL.iter().map(|&r| set.scenes(r).len()).sum();
        SceneList {
            set,
            canonical,
            counts: HashMap::new(),
            expected,
            received: 0,
            incoming: None,
        }
    }

    /// How many of the set's scenes have their counts (or their error).
    pub fn counted(&self) -> usize {
        self.counts.len()
    }

    /// Whether label counts are still coming in.
    pub fn is_loading(&self) -> bool {
        self.received < self.expected
    }

    /// The role of `path` in the set, if it is one of its scenes.
    pub fn role_of(&self, path: &Path) -> Option<Role> {
        let listed = self.canonical.get(&canonical(path))?;
        Role::ALL
            .into_iter()
            .find(|&r| self.set.scenes(r).contains(listed))
    }

    /// The set's own path of `path`, if it is one of its scenes.
    pub fn listed(&self, path: &Path) -> Option<&PathBuf> {
        self.canonical.get(&canonical(path))
    }

    /// Counts of a scene whose labels changed in the app.
    pub fn set_counts(&mut self, path: &Path, counts: [usize; 3]) {
        self.set_listed(path, Ok(counts));
    }

    /// A listed scene that cannot be read, and why.
    pub fn set_unreadable(&mut self, path: &Path, why: String) {
        self.set_listed(path, Err(travlab_core::IoError::format(path, why)));
    }

    fn set_listed(&mut self, path: &Path, counts: Counts) {
        if let Some(listed) = self.canonical.get(&canonical(path)).cloned() {
            let first = self.counts.insert(listed, counts).is_none();
            if first && self.incoming.is_none() {
                self.received += 1;
            }
        }
    }

    /// Takes the label counts counted since the last frame.
    pub fn poll(&mut self) {
        let Some(incoming) = &mut self.incoming else {
            return;
        };
        for (path, counts) in incoming.poll() {
            self.counts.insert(path, counts);
            self.received += 1;
        }
    }

    /// The list; returns the scene clicked, with its role.
    pub fn ui(&self, ui: &mut egui::Ui, open: &[PathBuf]) -> Option<(PathBuf, Role)> {
        let open: Vec<&PathBuf> = open
            .iter()
            .filter_map(|p| self.canonical.get(&canonical(p)))
            .collect();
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
                        let is_open = open.contains(&path);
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

/// `path` absolute and without `..`, or as given where it cannot be resolved.
fn canonical(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

/// `path` relative to `dir` when it lies inside it, else as it is.
pub fn relative_to(path: &Path, dir: &Path) -> String {
    let path_abs = canonical(path);
    path_abs
        .strip_prefix(canonical(dir))
        .map(|p| p.to_path_buf())
        .unwrap_or(path_abs)
        .to_string_lossy()
        .replace('\\', "/")
}
