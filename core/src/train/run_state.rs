//! Where a run stands, apart from its model and its scenes: the random
//! state, the epoch's order of query scenes, the schedule, the bank's
//! membership counts and both optimisers. A checkpoint saves it whole
//! (`trainer.json` and `optimizer.safetensors`) and a resume loads it whole.

use std::collections::HashMap;

use candle_core::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::adam::Adam;
use super::epoch_support::EpochSupport;

/// Version of `trainer.json` and `optimizer.safetensors`.
pub const CHECKPOINT_VERSION: u32 = 1;

/// A run's moving parts between two steps.
pub struct RunState {
    pub rng: ChaCha8Rng,
    /// The query scene of each step of this epoch.
    pub order: Vec<usize>,
    /// The query scenes of the current turn not yet taken: an epoch shorter
    /// than a turn leaves the rest to the next, so a pass over the query
    /// scenes takes each once.
    pub turn: Vec<usize>,
    /// Steps done this epoch.
    pub position: usize,
    pub epoch: usize,
    /// Steps done in all.
    pub step: usize,
    /// The network's rate now (the bank's is `proxy_learning_rate_factor` times it).
    pub learning_rate: f64,
    /// Points that took each proxy this span.
    pub counts: Vec<u64>,
    pub adam_network: Adam,
    /// Adam over the bank, for the objectives that learn it.
    pub adam_bank: Option<Adam>,
    /// This epoch's steps' labelled support embeddings, for EM at its end.
    pub epoch_support: EpochSupport,
}

/// `trainer.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct SavedRun {
    pub checkpoint_version: u32,
    pub epoch: usize,
    pub step: usize,
    pub position: usize,
    pub learning_rate: f64,
    pub network_steps: u64,
    pub bank_steps: u64,
    /// The bank optimiser's update count at each restarted row's restart
    /// (absent in checkpoints from before rows restarted on their own).
    #[serde(default, skip_serializing_if = "HashMap::is_empty")]
    pub bank_restarts: HashMap<String, Vec<u64>>,
    pub order: Vec<usize>,
    /// The current turn's query scenes not yet taken.
    #[serde(default)]
    pub turn: Vec<usize>,
    pub counts: Vec<u64>,
    /// ChaCha8's seed (hex), stream and word position (decimal: u128).
    pub rng_seed: String,
    pub rng_stream: u64,
    pub rng_word_pos: String,
    /// Points per query and per support scene: a resume on other data is refused.
    pub query_points: Vec<usize>,
    pub support_points: Vec<usize>,
    /// Rows offered to the epoch's support sample per class (its rows are
    /// `epoch_support.C` in `optimizer.safetensors`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub epoch_support_offered: [u64; 2],
}

fn is_zero(v: &[u64; 2]) -> bool {
    *v == [0, 0]
}

fn support_key(c: usize) -> String {
    format!("epoch_support.{c}")
}

impl RunState {
    /// `trainer.json`'s record (with the scenes' sizes) and the optimisers'
    /// moments by name.
    pub(super) fn saved(
        &self,
        scene_sizes: (Vec<usize>, Vec<usize>),
    ) -> (SavedRun, HashMap<String, Tensor>) {
        let mut tensors = self.adam_network.state("network");
        if let Some(bank) = &self.adam_bank {
            tensors.extend(bank.state("bank"));
        }
        for (c, rows) in self.epoch_support.rows.iter().enumerate() {
            if !rows.is_empty() {
                let t = Tensor::from_slice(rows, rows.len(), &Device::Cpu)
                    .expect("a vector is a 1-D tensor of its own length");
                tensors.insert(support_key(c), t);
            }
        }
        let (query_points, support_points) = scene_sizes;
        let saved = SavedRun {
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
            epoch_support_offered: self.epoch_support.offered,
        };
        (saved, tensors)
    }

    /// The random state `saved` records.
    pub(super) fn rng_of(saved: &SavedRun) -> Result<ChaCha8Rng, String> {
        let seed = parse_seed(&saved.rng_seed).ok_or("rng_seed is not 64 hex digits")?;
        let word_pos: u128 = saved
            .rng_word_pos
            .parse()
            .map_err(|_| "rng_word_pos is not a number")?;
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(saved.rng_stream);
        rng.set_word_pos(word_pos);
        Ok(rng)
    }

    /// Takes the schedule, the counts and the optimisers' moments `saved`
    /// (and `optimizer`, loaded on `device`) records; the rng and order are
    /// the caller's (they shape the trainer). `bank_factor`: the bank's rate
    /// over the network's.
    pub(super) fn restore(
        &mut self,
        saved: SavedRun,
        optimizer: &[u8],
        device: &Device,
        bank_factor: f64,
    ) -> Result<(), String> {
        let tensors =
            candle_core::safetensors::load_buffer(optimizer, device).map_err(|e| e.to_string())?;
        self.adam_network
            .load_state(&tensors, "network", saved.network_steps)
            .map_err(|e| e.to_string())?;
        if let Some(bank) = &mut self.adam_bank {
            bank.load_state(&tensors, "bank", saved.bank_steps)
                .map_err(|e| e.to_string())?;
            bank.load_restarts(&saved.bank_restarts)
                .map_err(|e| e.to_string())?;
            bank.learning_rate = saved.learning_rate * bank_factor;
        }
        self.adam_network.learning_rate = saved.learning_rate;
        self.epoch = saved.epoch;
        self.step = saved.step;
        self.position = saved.position;
        self.learning_rate = saved.learning_rate;
        self.counts = saved.counts;
        for c in 0..2 {
            self.epoch_support.rows[c] = match tensors.get(&support_key(c)) {
                Some(t) => t.to_vec1::<f32>().map_err(|e| e.to_string())?,
                None => Vec::new(),
            };
        }
        self.epoch_support.offered = saved.epoch_support_offered;
        Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn the_random_state_round_trips_mid_stream() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        rng.set_stream(3);
        let _: [u64; 7] = std::array::from_fn(|_| rng.random());
        let run = RunState {
            rng: rng.clone(),
            order: vec![1, 0],
            turn: vec![2],
            position: 1,
            epoch: 4,
            step: 9,
            learning_rate: 0.5,
            counts: vec![3, 0],
            adam_network: Adam::new(Vec::new(), 0.5).unwrap(),
            adam_bank: None,
            epoch_support: EpochSupport {
                rows: [vec![1.0, 2.0], Vec::new()],
                offered: [3, 0],
            },
        };
        let (saved, _) = run.saved((vec![10], vec![20]));
        let text = serde_json::to_string(&saved).unwrap();
        let back: SavedRun = serde_json::from_str(&text).unwrap();
        assert_eq!(back, saved);
        let mut again = RunState::rng_of(&back).unwrap();
        assert_eq!(again.random::<u64>(), rng.random::<u64>());
        let mut bad = back.clone();
        bad.rng_seed = "zz".into();
        assert!(RunState::rng_of(&bad).is_err());
    }
}
