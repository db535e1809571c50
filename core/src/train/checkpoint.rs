//! Checkpoints: everything a trainer needs to go on exactly where it
//! stopped. A checkpoint folder holds the model (`model.safetensors`,
//! `model.json`), Adam's moments (`optimizer.safetensors`) and the
//! schedule and random state (`trainer.json`). A new checkpoint is written
//! beside the old one and swapped in, so a crash mid-write keeps the last.

use std::fs;
use std::path::{Path, PathBuf};

use super::data::TrainData;
use super::model::Model;
use super::run_state::{RunState, SavedRun};
use super::trainer::{Trainer, check_data};
use crate::io::IoError;

pub use super::run_state::CHECKPOINT_VERSION;

fn scene_sizes(data: &TrainData) -> (Vec<usize>, Vec<usize>) {
    (
        data.query.iter().map(|s| s.len()).collect(),
        data.support.iter().map(|s| s.len()).collect(),
    )
}

/// The folder a run keeps its checkpoint in, and the one being replaced.
fn slots(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    (
        dir.join("checkpoint"),
        dir.join("checkpoint.new"),
        dir.join("checkpoint.old"),
    )
}

/// The checkpoint in model folder `dir`, if a run left one.
pub fn find_checkpoint(dir: &Path) -> Option<PathBuf> {
    let (current, _, old) = slots(dir);
    [current, old]
        .into_iter()
        .find(|d| d.join("trainer.json").is_file())
}

impl Trainer {
    /// Writes the checkpoint of this run into `dir/checkpoint/`.
    pub fn save_checkpoint(&self, dir: &Path) -> Result<PathBuf, IoError> {
        let (current, new, old) = slots(dir);
        if new.exists() {
            fs::remove_dir_all(&new).map_err(|e| IoError::io(&new, e))?;
        }
        self.model.save(&new)?;
        let (state, tensors) = self.run.saved(scene_sizes(&self.data));
        let optimizer = new.join("optimizer.safetensors");
        candle_core::safetensors::save(&tensors, &optimizer)
            .map_err(|e| IoError::format(&optimizer, e))?;
        let json_path = new.join("trainer.json");
        let json =
            serde_json::to_string_pretty(&state).map_err(|e| IoError::format(&json_path, e))?;
        fs::write(&json_path, json).map_err(|e| IoError::io(&json_path, e))?;
        // Swap: the old checkpoint stays on disk until the new one is in place.
        if current.exists() {
            if old.exists() {
                fs::remove_dir_all(&old).map_err(|e| IoError::io(&old, e))?;
            }
            fs::rename(&current, &old).map_err(|e| IoError::io(&current, e))?;
        }
        fs::rename(&new, &current).map_err(|e| IoError::io(&current, e))?;
        if old.exists() {
            fs::remove_dir_all(&old).map_err(|e| IoError::io(&old, e))?;
        }
        Ok(current)
    }

    /// Goes on with the run checkpointed in model folder `dir`, on `data`
    /// (the same scenes it was started on). `epochs`, when given, replaces
    /// the run's length.
    pub fn resume(dir: &Path, data: TrainData, epochs: Option<usize>) -> Result<Trainer, IoError> {
        let Some(folder) = find_checkpoint(dir) else {
            return Err(IoError::format(
                dir,
                "no checkpoint to resume (train without --resume to start a run here)",
            ));
        };
        let json_path = folder.join("trainer.json");
        let bad = |e: &dyn std::fmt::Display| IoError::format(&json_path, e);
        let text = fs::read_to_string(&json_path).map_err(|e| IoError::io(&json_path, e))?;
        let state: SavedRun = serde_json::from_str(&text).map_err(|e| bad(&e))?;
        if state.checkpoint_version != CHECKPOINT_VERSION {
            return Err(bad(&format!(
                "checkpoint version {} is not this travlab's ({CHECKPOINT_VERSION})",
                state.checkpoint_version
            )));
        }
        let (query_points, support_points) = scene_sizes(&data);
        if (query_points, support_points)
            != (state.query_points.clone(), state.support_points.clone())
        {
            return Err(bad(
                &"the scene set is not the one this run was started on (its scenes' sizes differ)",
            ));
        }
        check_data(&data).map_err(|e| bad(&e))?;
        let mut model = Model::load(&folder)?;
        if let Some(epochs) = epochs {
            model.config.epochs = epochs;
        }
        let rng = RunState::rng_of(&state).map_err(|e| bad(&e))?;
        if state.order.len() != model.config.epoch_steps(data.query.len())
            || state.order.iter().any(|&i| i >= data.query.len())
            || state.turn.iter().any(|&i| i >= data.query.len())
            || state.position > state.order.len()
            || state.counts.len() != 2 * model.config.proxy.per_class
        {
            return Err(bad(&"the schedule does not fit the scenes or the bank"));
        }
        let mut t = Trainer::assemble(model, data, rng, state.order.clone(), state.turn.clone())
            .map_err(|e| bad(&e))?;
        let optimizer = folder.join("optimizer.safetensors");
        let bytes = fs::read(&optimizer).map_err(|e| IoError::io(&optimizer, e))?;
        let factor = t.config.proxy_learning_rate_factor;
        t.run
            .restore(state, &bytes, &t.device, factor)
            .map_err(|e| IoError::format(&optimizer, e))?;
        Ok(t)
    }
}
