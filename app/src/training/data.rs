//! A scene set's query and support scenes, loaded for training.

use std::path::Path;

use anyhow::{Result, bail};
use travlab_core::train::TrainConfig;
use travlab_core::train::TrainData;
use travlab_core::train::data::grid_scene;
use travlab_core::{Role, Scene, SceneSet};

/// The query and support scenes of `set`, grid sub-sampled as `config`
/// says and brought to one point spacing, which `config` records; with
/// how many scenes were denser and sub-sampled to it.
pub fn load_data(set: &SceneSet, config: &mut TrainConfig) -> Result<(TrainData, usize)> {
    load_data_with(set, config, &|_| None)
}

/// [`load_data`], where `on_screen` gives the scene of a support path as
/// the app holds it (labels not yet saved), instead of the file's.
pub fn load_data_with(
    set: &SceneSet,
    config: &mut TrainConfig,
    on_screen: &dyn Fn(&Path) -> Option<Scene>,
) -> Result<(TrainData, usize)> {
    let load = |role: Role| named_scenes(set, role, on_screen);
    let name = set.path.display().to_string();
    data_from_scenes(load(Role::Query)?, load(Role::Support)?, config, &name)
}

/// The scenes of `role` in `set`, each named by its path; a support path
/// that `on_screen` knows is taken as the app holds it.
pub fn named_scenes(
    set: &SceneSet,
    role: Role,
    on_screen: &dyn Fn(&Path) -> Option<Scene>,
) -> Result<Vec<(String, Scene)>> {
    set.scenes(role)
        .iter()
        .map(|p| {
            let scene = match on_screen(p).filter(|_| role == Role::Support) {
                Some(scene) => scene,
                None => set.load(p, role)?.scene,
            };
            Ok((p.display().to_string(), scene))
        })
        .collect()
}

/// Named query and support scenes, grid sub-sampled as `config` says and
/// brought to one point spacing, which `config` records; with how many
/// were denser and sub-sampled to it. `set` names them in errors.
pub fn data_from_scenes(
    query: Vec<(String, Scene)>,
    support: Vec<(String, Scene)>,
    config: &mut TrainConfig,
    set: &str,
) -> Result<(TrainData, usize)> {
    let prepare = |scenes: Vec<(String, Scene)>| -> Result<Vec<Scene>> {
        scenes
            .into_iter()
            .map(|(name, scene)| {
                if config.backbone.input_channels == 4 && scene.intensity.is_none() {
                    bail!(
                        "{name}: no intensity, and the configuration's backbone takes it (backbone.input_channels = 4; use 3 for xyz only)"
                    );
                }
                Ok(grid_scene(&scene, config.grid_m))
            })
            .collect()
    };
    let (data, spacing) = TrainData::at_one_spacing(
        prepare(query)?,
        prepare(support)?,
        config.point_spacing_m,
        config.resample_by,
    );
    let coarsened = spacing.scenes.iter().filter(|r| r.coarsened).count();
    config.point_spacing_m = spacing.spacing_m;
    if data.query.is_empty() {
        bail!("{set}: the scene set has no query scenes");
    }
    if data.support.is_empty() {
        bail!("{set}: the scene set has no support scenes");
    }
    Ok((data, coarsened))
}
