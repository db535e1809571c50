//! Point spacing: RandLA-Net's 16-neighbourhoods are not scale-free, so a
//! model records the spacing it was trained at and every scene is brought
//! to it, by thinning (a seeded random share of the points) or by a coarser
//! grid (DESIGN decision 10; app/docs/TRAINING.md says which and why).
//!
//! The spacing of a cloud is the median distance from a point to its 16th
//! nearest neighbour, over an evenly strided sample of its points.

use serde::{Deserialize, Serialize};

use crate::spatial::{K, dist2, grid_subsample, knn, tree};

/// How a scene denser than a model's spacing is brought to it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResampleBy {
    /// Keep a seeded random share of the points: a scan keeps its own
    /// pattern (rings, density falling with range), only sparser.
    #[default]
    Thin,
    /// A coarser sub-sampling grid: even density, the pattern lost.
    Grid,
}

/// Points whose neighbour distance is measured (evenly strided).
const SAMPLE: usize = 4096;
/// A scene is brought to a spacing when its own is below this share of it.
pub const DENSER: f32 = 0.8;
/// The cell search stops within this share of the target.
const TOLERANCE: f32 = 0.02;

/// The median distance from a point to its 16th nearest neighbour, in
/// metres (0 for fewer than 17 points).
pub fn point_spacing_m(positions: &[[f32; 3]]) -> f32 {
    if positions.len() <= K {
        return 0.0;
    }
    let t = tree(positions);
    let stride = positions.len().div_ceil(SAMPLE);
    let sample: Vec<[f32; 3]> = positions.iter().step_by(stride).copied().collect();
    // The point itself is its nearest neighbour: K + 1 to reach the K-th other.
    let nn = knn(&t, &sample, K + 1);
    let mut d: Vec<f32> = sample
        .iter()
        .zip(nn.chunks_exact(K + 1))
        .map(|(p, row)| dist2(*p, positions[row[K] as usize]).sqrt())
        .collect();
    let mid = d.len() / 2;
    *d.select_nth_unstable_by(mid, f32::total_cmp).1
}

/// How a scene is sub-sampled for a model: the grid cell, the share of the
/// grid's points thinning kept, and the spacing they give.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Resampling {
    pub cell_m: f32,
    /// 1 unless the scene was thinned.
    pub share: f32,
    pub spacing_m: f32,
    /// Whether the scene was denser than the model's spacing and brought
    /// to it (a coarser cell, or a share below 1).
    pub coarsened: bool,
}

impl Default for Resampling {
    fn default() -> Resampling {
        Resampling::at_grid(0.0, 0.0)
    }
}

impl Resampling {
    /// The model's own grid, nothing more.
    pub fn at_grid(cell_m: f32, spacing_m: f32) -> Resampling {
        Resampling {
            cell_m,
            share: 1.0,
            spacing_m,
            coarsened: false,
        }
    }

    /// What was done to a scene brought to a spacing, in words (`None`
    /// where it kept the model's grid).
    pub fn how(&self) -> Option<String> {
        if !self.coarsened {
            None
        } else if self.share < 1.0 {
            Some(format!(
                "thinned to {:.1} % of its points",
                100.0 * self.share
            ))
        } else {
            Some(format!("sub-sampled at {:.3} m", self.cell_m))
        }
    }
}

/// Whether point `i` survives thinning to `share`: a fixed hash of its
/// index, so a smaller share keeps a subset of a larger one and a scene
/// thins the same way every time.
fn survives(i: u32, share: f32) -> bool {
    let mut z = u64::from(i).wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    ((z >> 40) as f32) < share * (1u64 << 24) as f32
}

/// How `positions` are sub-sampled for a model, and the indices of the
/// points kept (`None`: every point, for a cell of 0): at `grid_m`, and
/// where that leaves the scene denser than [`DENSER`] of `target_m`,
/// brought to about `target_m` `by` thinning or a coarser cell. A target
/// of 0 (a model that recorded none) keeps `grid_m` and measures nothing
/// (`spacing_m` 0).
pub fn subsample_for(
    positions: &[[f32; 3]],
    grid_m: f32,
    target_m: f32,
    by: ResampleBy,
) -> (Resampling, Option<Vec<u32>>) {
    let kept = (grid_m > 0.0).then(|| grid_subsample(positions, grid_m));
    if target_m <= 0.0 {
        return (Resampling::at_grid(grid_m, 0.0), kept);
    }
    let own = spacing_of(positions, kept.as_deref());
    let best = (Resampling::at_grid(grid_m, own), kept);
    if own <= 0.0 || own >= DENSER * target_m {
        return best;
    }
    match by {
        ResampleBy::Thin => thinned(positions, best, target_m),
        ResampleBy::Grid => coarser_grid(positions, best, target_m),
    }
}

fn spacing_of(positions: &[[f32; 3]], kept: Option<&[u32]>) -> f32 {
    match kept {
        Some(k) => {
            let sub: Vec<[f32; 3]> = k.iter().map(|&i| positions[i as usize]).collect();
            point_spacing_m(&sub)
        }
        None => point_spacing_m(positions),
    }
}

type Subsample = (Resampling, Option<Vec<u32>>);

/// Thins the grid's points until their spacing is about `target_m`.
fn thinned(positions: &[[f32; 3]], grid: Subsample, target_m: f32) -> Subsample {
    let base: Vec<u32> = match &grid.1 {
        Some(k) => k.clone(),
        None => (0..positions.len() as u32).collect(),
    };
    let own = grid.0.spacing_m;
    let mut best = grid;
    // Scans are surfaces: the spacing goes as the inverse square root of
    // the density, so the share goes as the square of the spacing ratio.
    let mut share = (own / target_m).powi(2);
    for _ in 0..8 {
        let kept: Vec<u32> = base
            .iter()
            .copied()
            .filter(|&i| survives(i, share))
            .collect();
        let s = spacing_of(positions, Some(&kept));
        if (s - target_m).abs() < (best.0.spacing_m - target_m).abs() {
            let r = Resampling {
                share,
                spacing_m: s,
                coarsened: true,
                ..best.0
            };
            best = (r, Some(kept));
        }
        if s <= 0.0 || (s / target_m - 1.0).abs() < TOLERANCE {
            break;
        }
        share = (share * (s / target_m).powi(2).clamp(0.25, 4.0)).min(1.0);
    }
    best
}

/// Coarsens the grid until the spacing is about `target_m`.
fn coarser_grid(positions: &[[f32; 3]], grid: Subsample, target_m: f32) -> Subsample {
    let own = grid.0.spacing_m;
    let grid_m = grid.0.cell_m;
    let mut best = grid;
    // The spacing grows about linearly with the cell once the cell is
    // coarser than the points: a few secant steps find it.
    let mut cell = grid_m.max(own / 4.0) * target_m / own;
    for _ in 0..8 {
        let kept = Some(grid_subsample(positions, cell));
        let s = spacing_of(positions, kept.as_deref());
        if (s - target_m).abs() < (best.0.spacing_m - target_m).abs() {
            let r = Resampling {
                cell_m: cell,
                share: 1.0,
                spacing_m: s,
                coarsened: true,
            };
            best = (r, kept);
        }
        if s <= 0.0 || (s / target_m - 1.0).abs() < TOLERANCE {
            break;
        }
        cell *= (target_m / s).clamp(0.5, 2.0);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square grid of `n x n` points `step` apart on the ground.
    fn plane(n: usize, step: f32) -> Vec<[f32; 3]> {
        (0..n * n)
            .map(|i| [(i % n) as f32 * step, (i / n) as f32 * step, 0.0])
            .collect()
    }

    #[test]
    fn spacing_of_a_grid_by_hand() {
        // On a square grid the neighbours lie 4 at 1 step, 4 at sqrt 2,
        // 4 at 2, then 8 at sqrt 5: the 16th at sqrt 5 steps.
        let s = point_spacing_m(&plane(100, 0.1));
        assert!((s - 0.1 * 5f32.sqrt()).abs() < 1e-4, "{s}");
        assert_eq!(point_spacing_m(&plane(4, 1.0)[..10]), 0.0);
    }

    #[test]
    fn a_denser_scene_is_brought_to_the_target_spacing() {
        let dense = plane(300, 0.02);
        let own = point_spacing_m(&dense);
        for by in [ResampleBy::Thin, ResampleBy::Grid] {
            let (r, kept) = subsample_for(&dense, 0.0, 0.2, by);
            assert!(r.coarsened, "{own} is far below 0.2");
            assert!((r.spacing_m / 0.2 - 1.0).abs() < 0.15, "{by:?} {r:?}");
            let kept = kept.unwrap();
            match by {
                // About (own / 0.2)^2 of the points, as a surface thins.
                ResampleBy::Thin => {
                    assert_eq!(r.cell_m, 0.0);
                    let expect = (own / 0.2).powi(2);
                    assert!((r.share / expect - 1.0).abs() < 0.5, "{r:?} {expect}");
                    let got = kept.len() as f32 / dense.len() as f32;
                    assert!((got / r.share - 1.0).abs() < 0.05, "{got} {r:?}");
                }
                ResampleBy::Grid => assert!(r.cell_m > 0.02 && r.share == 1.0, "{r:?}"),
            }
            // A scene already as sparse keeps its grid.
            let sparse = plane(100, 0.1);
            let r = subsample_for(&sparse, 0.06, 0.2, by).0;
            assert_eq!((r.cell_m, r.share, r.coarsened), (0.06, 1.0, false));
            // A model without a recorded spacing keeps its grid.
            assert_eq!(subsample_for(&dense, 0.06, 0.0, by).0.cell_m, 0.06);
        }
    }

    #[test]
    fn thinning_is_nested_and_keeps_its_share() {
        let n = 100_000u32;
        let at = |share: f32| (0..n).filter(|&i| survives(i, share)).collect::<Vec<_>>();
        let (half, tenth) = (at(0.5), at(0.1));
        assert!((half.len() as f32 / n as f32 - 0.5).abs() < 0.01);
        assert!((tenth.len() as f32 / n as f32 - 0.1).abs() < 0.01);
        assert!(tenth.iter().all(|i| half.binary_search(i).is_ok()));
        assert_eq!(at(1.0).len(), n as usize);
        assert!(at(0.0).is_empty());
    }
}
