//! The scene set panel: query, support and eval scenes with label counts.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use eframe::egui;
use travlab_core::sceneset::{Role, SceneSet};

/// A scene's label counts (unlabelled, positive, negative), or why it
/// cannot be read.
pub type Counts = Result<[usize; 3], travlab_core::IoError>;

pub struct SceneList {
    pub set: SceneSet,
    /// Each scene's path made absolute once, to compare with open files
    /// without a syscall per scene per frame.
    canonical: HashMap<PathBuf, PathBuf>,
    counts: HashMap<PathBuf, Counts>,
    /// Scenes in the set, whose counts are awaited.
    expected: usize,
}

impl SceneList {
    /// Lists `set`; its scenes' counts come by [`Self::take_counts`] (from
    /// the shell's counting job, or as a browser's page reads the files).
    pub fn new(set: SceneSet) -> SceneList {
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
        }
    }

    /// How many of the set's scenes have their counts (or their error).
    pub fn counted(&self) -> usize {
        self.counts.len()
    }

    /// Whether label counts are still coming in.
    pub fn is_loading(&self) -> bool {
        self.counts.len() < self.expected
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
        self.take_counts(path, Ok(counts));
    }

    /// The counts of listed scene `path` as read from its file, or why it
    /// cannot be read.
    pub fn take_counts(&mut self, path: &Path, counts: Counts) {
        if let Some(listed) = self.canonical.get(&canonical(path)).cloned() {
            self.counts.insert(listed, counts);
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
