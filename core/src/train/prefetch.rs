//! The next episode drawn beside this step's backward pass. Its patches'
//! neighbour searches (a tenth of a step) fill the cores that candle's
//! serial ops leave idle. It is drawn from a copy of the run's generator
//! and taken only where the next step finds the generator as that copy
//! was, so a run trains the same with or without it.

use candle_core::{Device, Result};
use rand_chacha::ChaCha8Rng;

use super::config::TrainConfig;
use super::data::TrainData;
use super::prepared::Prepared;

/// The two patches of one episode, augmented, as the network sees them.
pub(super) struct Sampled {
    pub query: Prepared,
    pub support: Prepared,
}

/// An episode drawn ahead: the generator it was drawn from, the query
/// scene, and the draw with the generator after it.
pub(super) struct Prefetched {
    from: ChaCha8Rng,
    scene: usize,
    drawn: Result<(Sampled, ChaCha8Rng)>,
}

impl Prefetched {
    /// Draws from `scene` with a copy of `rng`.
    pub fn draw(
        data: &TrainData,
        config: &TrainConfig,
        device: &Device,
        scene: usize,
        rng: &ChaCha8Rng,
    ) -> Prefetched {
        let mut after = rng.clone();
        let drawn = draw(data, config, device, scene, &mut after).map(|s| (s, after));
        Prefetched {
            from: rng.clone(),
            scene,
            drawn,
        }
    }

    /// The episode, if it is the one `rng` draws from `scene`; `rng` then
    /// moves on as the draw moved it.
    pub fn take(self, scene: usize, rng: &mut ChaCha8Rng) -> Option<Sampled> {
        if scene != self.scene || *rng != self.from {
            return None;
        }
        let (sampled, after) = self.drawn.ok()?;
        *rng = after;
        Some(sampled)
    }
}

/// The query patch of `scene` (at random in it) and a support patch
/// balanced between the classes, each augmented, as the network sees them.
pub(super) fn draw(
    data: &TrainData,
    config: &TrainConfig,
    device: &Device,
    scene: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Sampled> {
    let n = config.patch_points;
    let mut query = data.query[scene].random_patch(n, rng);
    let support_index = rand::Rng::random_range(rng, 0..data.support.len());
    let mut support = data.support[support_index].balanced_patch(n, rng);
    config.augment.apply(&mut query, rng);
    config.augment.apply(&mut support, rng);
    let backbone = &config.backbone;
    Ok(Sampled {
        query: Prepared::new(&query, backbone, rng, device)?,
        support: Prepared::new(&support, backbone, rng, device)?,
    })
}
