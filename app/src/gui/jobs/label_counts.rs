//! Counting the labels of a scene set's scenes in the background, for the
//! scene list (every scene is read once).

use std::path::PathBuf;

use eframe::egui;
use travlab_core::sceneset::{Role, SceneSet};

use super::{Job, Reporter};
use crate::gui::workspace::scene_list::Counts;

/// Reads each of `set`'s scenes and sends its counts.
pub fn count(set: &SceneSet, ctx: &egui::Context) -> Job<(PathBuf, Counts)> {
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
}
