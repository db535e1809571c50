//! Augmentation of training patches: a random turn about the vertical and a
//! random mirror (what is traversable does not depend on heading or
//! handedness), and the paper's small perturbation along z of some positive
//! points.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::data::Patch;
use crate::scene::Label;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AugmentConfig {
    /// Turn each patch about z (through its seed) by a uniform random angle.
    pub rotate: bool,
    /// Mirror each patch across its xz plane with probability 1/2.
    pub mirror: bool,
    /// Share of positive points whose z is perturbed (the paper: "some").
    pub positive_fraction: f32,
    /// Their perturbation: uniform in `-positive_z_m..positive_z_m` metres.
    pub positive_z_m: f32,
}

impl Default for AugmentConfig {
    /// None: the paper names its perturbation but not its amounts, so it
    /// is off unless a config sets `positive_fraction` (0.1 of positives
    /// at 2 cm is a starting point).
    fn default() -> AugmentConfig {
        AugmentConfig {
            rotate: false,
            mirror: false,
            positive_fraction: 0.0,
            positive_z_m: 0.02,
        }
    }
}

impl AugmentConfig {
    /// Augments `patch` in place (its points are relative to its seed).
    pub fn apply(&self, patch: &mut Patch, rng: &mut impl Rng) {
        if self.rotate {
            let (s, c) = rng.random_range(0.0..std::f32::consts::TAU).sin_cos();
            for p in &mut patch.points {
                *p = [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
            }
        }
        if self.mirror && rng.random_bool(0.5) {
            patch.points.iter_mut().for_each(|p| p[1] = -p[1]);
        }
        if self.positive_fraction > 0.0 && self.positive_z_m > 0.0 {
            let (fraction, a) = (self.positive_fraction.min(1.0) as f64, self.positive_z_m);
            for (p, &l) in patch.points.iter_mut().zip(&patch.labels) {
                if l == Label::Positive && rng.random_bool(fraction) {
                    p[2] += rng.random_range(-a..a);
                }
            }
            // The perturbed points' distances changed: their lists are
            // searched afresh.
            patch.neighbours = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn patch() -> Patch {
        let points: Vec<[f32; 3]> = (0..200)
            .map(|i| {
                [
                    (i % 20) as f32 * 0.1 - 1.0,
                    (i / 20) as f32 * 0.1,
                    0.05 * i as f32,
                ]
            })
            .collect();
        Patch {
            labels: (0..200)
                .map(|i| {
                    if i % 2 == 0 {
                        Label::Positive
                    } else {
                        Label::Negative
                    }
                })
                .collect(),
            traversability: vec![f32::NAN; 200],
            intensity: None,
            indices: (0..200).collect(),
            neighbours: Some(vec![0; 200 * crate::spatial::K]),
            points,
        }
    }

    #[test]
    fn turning_and_mirroring_keep_distances_to_the_seed_and_heights() {
        let before = patch();
        let mut after = before.clone();
        let config = AugmentConfig {
            rotate: true,
            mirror: true,
            positive_fraction: 0.0,
            positive_z_m: 0.0,
        };
        config.apply(&mut after, &mut ChaCha8Rng::seed_from_u64(1));
        assert_ne!(before.points, after.points);
        for (a, b) in before.points.iter().zip(&after.points) {
            let r = |p: &[f32; 3]| (p[0] * p[0] + p[1] * p[1]).sqrt();
            assert!((r(a) - r(b)).abs() < 1e-5);
            assert_eq!(a[2], b[2]);
        }
        assert_eq!(before.labels, after.labels);
        assert_eq!(before.neighbours, after.neighbours, "turns keep the lists");
    }

    #[test]
    fn only_some_positive_points_move_and_only_in_z_within_bounds() {
        let before = patch();
        let mut after = before.clone();
        let config = AugmentConfig {
            positive_fraction: 0.5,
            ..AugmentConfig::default()
        };
        config.apply(&mut after, &mut ChaCha8Rng::seed_from_u64(2));
        let mut moved = 0;
        for ((a, b), l) in before.points.iter().zip(&after.points).zip(&before.labels) {
            assert_eq!((a[0], a[1]), (b[0], b[1]));
            let dz = (a[2] - b[2]).abs();
            assert!(dz <= 0.02 + 1e-6);
            if dz > 0.0 {
                assert_eq!(*l, Label::Positive, "negatives stay");
                moved += 1;
            }
        }
        // 100 positives at 1/2: far from none and from all.
        assert!((25..75).contains(&moved), "{moved} moved");
        assert_eq!(after.neighbours, None, "moved points are searched afresh");
    }
}
