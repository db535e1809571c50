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
    let load = |role: Role| -> Result<Vec<Scene>> {
        set.scenes(role)
            .iter()
            .map(|p| {
                let scene = match on_screen(p).filter(|_| role == Role::Support) {
                    Some(scene) => scene,
                    None => set.load(p, role)?.scene,
                };
                if config.backbone.input_channels == 4 && scene.intensity.is_none() {
                    bail!(
                        "{}: no intensity, and the configuration's backbone takes it (backbone.input_channels = 4; use 3 for xyz only)",
                        p.display()
                    );
                }
                Ok(grid_scene(&scene, config.grid_m))
            })
            .collect()
    };
    let (data, spacing) = TrainData::at_one_spacing(
        load(Role::Query)?,
        load(Role::Support)?,
        config.point_spacing_m,
        config.resample_by,
    );
    let coarsened = spacing.scenes.iter().filter(|r| r.coarsened).count();
    config.point_spacing_m = spacing.spacing_m;
    if data.query.is_empty() {
        bail!("{}: the scene set has no query scenes", set.path.display());
    }
    if data.support.is_empty() {
        bail!(
            "{}: the scene set has no support scenes",
            set.path.display()
        );
    }
    Ok((data, coarsened))
}
