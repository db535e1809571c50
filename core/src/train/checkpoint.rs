//! Checkpoints: everything a trainer needs to go on exactly where it
//! stopped. A checkpoint folder holds the model (`model.safetensors`,
//! `model.json`), Adam's moments (`optimizer.safetensors`) and the
//! schedule and random state (`trainer.json`). A new checkpoint is written
//! beside the old one and swapped in, so a crash mid-write keeps the last.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::data::TrainData;
use super::model::Model;
use super::trainer::{Trainer, check_data};
use crate::io::IoError;

/// Version of `trainer.json` and `optimizer.safetensors`.
pub const CHECKPOINT_VERSION: u32 = 1;

/// `trainer.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct TrainerState {
    checkpoint_version: u32,
    epoch: usize,
    step: usize,
    position: usize,
    learning_rate: f64,
    network_steps: u64,
    bank_steps: u64,
    /// The bank optimiser's update count at each restarted row's restart
    /// (absent in checkpoints from before rows restarted on their own).
    #[serde(default, skip_serializing_if = "HashMap::is_empty")]
    bank_restarts: HashMap<String, Vec<u64>>,
    order: Vec<usize>,
    /// The current turn's query scenes not yet taken.
    #[serde(default)]
    turn: Vec<usize>,
    counts: Vec<u64>,
    /// ChaCha8's seed (hex), stream and word position (decimal: u128).
    rng_seed: String,
    rng_stream: u64,
    rng_word_pos: String,
    /// Points per query and per support scene: a resume on other data is refused.
    query_points: Vec<usize>,
    support_points: Vec<usize>,
}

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
        let mut tensors: HashMap<String, candle_core::Tensor> = self.adam_network.state("network");
        if let Some(bank) = &self.adam_bank {
            tensors.extend(bank.state("bank"));
        }
        let optimizer = new.join("optimizer.safetensors");
        candle_core::safetensors::save(&tensors, &optimizer)
            .map_err(|e| IoError::format(&optimizer, e))?;
        let (query_points, support_points) = scene_sizes(&self.data);
        let state = TrainerState {
            checkpoint_version: CHECKPOINT_VERSION,
            epoch: self.epoch,
            step: self.step,
            position: self.position,
            learning_rate: self.learning_rate,
            network_steps: self.adam_network.steps,
            bank_steps: self.adam_bank.as_ref().map_or(0, |a| a.steps),
            bank_restarts: self
                .adam_bank
                .as_ref()
                .map_or_else(HashMap::new, |a| a.restarts()),
            order: self.order.clone(),
            turn: self.turn.clone(),
            counts: self.counts.clone(),
            rng_seed: self
                .rng
                .get_seed()
                .iter()
                .map(|b| format!("{b:02x}"))
                .collect(),
            rng_stream: self.rng.get_stream(),
            rng_word_pos: self.rng.get_word_pos().to_string(),
            query_points,
            support_points,
        };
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
        let state: TrainerState = serde_json::from_str(&text).map_err(|e| bad(&e))?;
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
        let seed =
            parse_seed(&state.rng_seed).ok_or_else(|| bad(&"rng_seed is not 64 hex digits"))?;
        let word_pos: u128 = state
            .rng_word_pos
            .parse()
            .map_err(|_| bad(&"rng_word_pos is not a number"))?;
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(state.rng_stream);
        rng.set_word_pos(word_pos);
        if state.order.len() != model.config.epoch_steps(data.query.len())
            || state.order.iter().any(|&i| i >= data.query.len())
            || state.turn.iter().any(|&i| i >= data.query.len())
            || state.position > state.order.len()
            || state.counts.len() != 2 * model.config.proxy.per_class
        {
            return Err(bad(&"the schedule does not fit the scenes or the bank"));
        }
        let mut t =
            Trainer::assemble(model, data, rng, state.order, state.turn).map_err(|e| bad(&e))?;
        let optimizer = folder.join("optimizer.safetensors");
        let bytes = fs::read(&optimizer).map_err(|e| IoError::io(&optimizer, e))?;
        let tensors = candle_core::safetensors::load_buffer(&bytes, &t.device)
            .map_err(|e| IoError::format(&optimizer, e))?;
        t.adam_network
            .load_state(&tensors, "network", state.network_steps)
            .map_err(|e| IoError::format(&optimizer, e))?;
        if let Some(bank) = &mut t.adam_bank {
            bank.load_state(&tensors, "bank", state.bank_steps)
                .map_err(|e| IoError::format(&optimizer, e))?;
            bank.load_restarts(&state.bank_restarts)
                .map_err(|e| bad(&e))?;
            bank.learning_rate = state.learning_rate * t.config.proxy_learning_rate_factor;
        }
        t.adam_network.learning_rate = state.learning_rate;
        t.epoch = state.epoch;
        t.step = state.step;
        t.position = state.position;
        t.learning_rate = state.learning_rate;
        t.counts = state.counts;
        Ok(t)
    }
}

fn parse_seed(hex: &str) -> Option<[u8; 32]> {
    if hex.len() != 64 || !hex.is_ascii() {
        return None;
    }
    let mut seed = [0u8; 32];
    for (i, b) in seed.iter_mut().enumerate() {
        *b = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).ok()?;
    }
    Some(seed)
}
