//! The scans a simulation brushes, with their ground truth: a scene set's
//! eval scenes, a folder's scans in name order, or one scan.

use std::path::Path;

use anyhow::{Context, Result, bail};
use travlab_core::sceneset::read_labelled;
use travlab_core::sequence::scans_in;
use travlab_core::{Role, Scene, SceneSet};

use crate::training::data::named_scenes;

/// A scan and the name it is recorded by.
pub struct TruthScan {
    pub name: String,
    /// Its labels are the ground truth.
    pub scene: Scene,
}

pub fn load(path: &Path) -> Result<Vec<TruthScan>> {
    let is_set = path.is_file() && path.extension().is_some_and(|e| e == "toml")
        || path.join("scenes.toml").is_file();
    let scans: Vec<TruthScan> = if is_set {
        let set = SceneSet::open(path)?;
        if set.eval.is_empty() {
            bail!(
                "{}: the scene set has no eval scenes (the simulation brushes and scores scans with ground truth)",
                path.display()
            );
        }
        set.eval
            .iter()
            .map(|p| {
                Ok(TruthScan {
                    name: name_of(p),
                    scene: set.load(p, Role::Eval)?.scene,
                })
            })
            .collect::<Result<_>>()?
    } else if path.is_dir() {
        scans_in(path)?
            .iter()
            .map(|p| {
                Ok(TruthScan {
                    name: name_of(p),
                    scene: read_labelled(p)?.scene,
                })
            })
            .collect::<Result<_>>()?
    } else {
        vec![TruthScan {
            name: name_of(path),
            scene: read_labelled(path)
                .with_context(|| format!("{}: cannot read", path.display()))?
                .scene,
        }]
    };
    for s in &scans {
        let [_, pos, neg] = s.scene.label_counts();
        if pos == 0 || neg == 0 {
            bail!(
                "{}: no ground truth of both classes ({pos} traversable, {neg} not); the simulation needs scans labelled throughout",
                s.name
            );
        }
    }
    Ok(scans)
}

fn name_of(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// A scene set's query and support scenes, learnt from beside the strokes.
#[derive(Default)]
pub struct Replay {
    pub query: Vec<(String, Scene)>,
    pub support: Vec<(String, Scene)>,
}

pub fn training_scenes(path: &Path) -> Result<Replay> {
    let set = SceneSet::open(path)?;
    let load = |role: Role| named_scenes(&set, role, &|_| None);
    Ok(Replay {
        query: load(Role::Query)?,
        support: load(Role::Support)?,
    })
}
