//! A run's trainer, new or a fine-tune, for the command line and the app
//! alike: the scenes loaded as the run's configuration says, the trainer
//! built on them.

use std::path::Path;

use anyhow::Result;
use travlab_core::train::{Model, TrainConfig, TrainData, Trainer};
use travlab_core::{Scene, SceneSet};

use super::data::load_data_with;

/// What `on_screen` gives: the scene of a support path as an app holds it.
pub type OnScreen<'a> = &'a dyn Fn(&Path) -> Option<Scene>;

/// A new run of `config` on `set`, with how many scenes were denser and
/// sub-sampled to the run's spacing.
pub fn fresh(
    config: TrainConfig,
    set: &SceneSet,
    on_screen: OnScreen<'_>,
) -> Result<(Trainer, usize)> {
    fresh_from(config, &|config| load_data_with(set, config, on_screen))
}

/// A new run of `config` on what `load` gives (it brings the scenes to
/// the configuration's spacing, as [`load_data_with`] does).
pub fn fresh_from(mut config: TrainConfig, load: Loader<'_>) -> Result<(Trainer, usize)> {
    config.validate()?;
    let (data, coarsened) = load(&mut config)?;
    Ok((Trainer::new(config, data)?, coarsened))
}

/// What loads a run's scenes at a configuration's spacing.
pub type Loader<'a> = &'a dyn Fn(&mut TrainConfig) -> Result<(TrainData, usize)>;

/// A fine-tune of `model` on `set` for `epochs` from `learning_rate`; the
/// scenes are taken at the model's own grid and spacing, so the support it
/// learns from looks like what it was trained on.
pub fn fine_tune(
    model: Model,
    epochs: usize,
    learning_rate: f64,
    set: &SceneSet,
    on_screen: OnScreen<'_>,
) -> Result<(Trainer, usize)> {
    fine_tune_from(model, epochs, learning_rate, &|config| {
        load_data_with(set, config, on_screen)
    })
}

/// [`fine_tune`] on what `load` gives.
pub fn fine_tune_from(
    model: Model,
    epochs: usize,
    learning_rate: f64,
    load: Loader<'_>,
) -> Result<(Trainer, usize)> {
    anyhow::ensure!(
        epochs > 0 && learning_rate > 0.0 && learning_rate.is_finite(),
        "a fine-tune needs at least 1 epoch and a positive learning rate"
    );
    let mut config = model.config.clone();
    let (data, coarsened) = load(&mut config)?;
    Ok((
        Trainer::fine_tune(model, epochs, learning_rate, data)?,
        coarsened,
    ))
}
