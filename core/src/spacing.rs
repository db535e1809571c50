//! Point spacing: RandLA-Net's 16-neighbourhoods are not scale-free, so a
//! model records the spacing it was trained at and every scene is brought
//! to it by grid sub-sampling (DESIGN decision 10).
//!
//! The spacing of a cloud is the median distance from a point to its 16th
//! nearest neighbour, over an evenly strided sample of its points.

use crate::spatial::{K, grid_subsample, knn, tree};

/// Points whose neighbour distance is measured (evenly strided).
const SAMPLE: usize = 4096;
/// A scene is brought to a spacing when its own is below this share of it.
pub const DENSER: f32 = 0.8;
/// The cell search stops within this share of the target.
const TOLERANCE: f32 = 0.05;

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
        .map(|(p, row)| {
            let q = positions[row[K] as usize];
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .collect();
    let mid = d.len() / 2;
    *d.select_nth_unstable_by(mid, f32::total_cmp).1
}

/// How a scene is sub-sampled for a model: the grid cell and the spacing
/// it gives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Resampling {
    pub cell_m: f32,
    pub spacing_m: f32,
    /// Whether the cell is coarser than the model's own grid (the scene was
    /// denser than the model's spacing).
    pub coarsened: bool,
}

/// The grid cell for `positions`: `grid_m`, or, where that leaves the scene
/// denser than [`DENSER`] of `target_m`, the coarser cell that brings its
/// spacing to about `target_m`. A target of 0 (a model that recorded
/// none) keeps `grid_m` and measures nothing (`spacing_m` 0).
pub fn resampling_for(positions: &[[f32; 3]], grid_m: f32, target_m: f32) -> Resampling {
    subsample_for(positions, grid_m, target_m).0
}

/// [`resampling_for`], with the indices of the points it keeps (`None`:
/// every point, for a cell of 0), so the sub-sampling is not done again.
pub fn subsample_for(
    positions: &[[f32; 3]],
    grid_m: f32,
    target_m: f32,
) -> (Resampling, Option<Vec<u32>>) {
    let kept_at = |cell: f32| (cell > 0.0).then(|| grid_subsample(positions, cell));
    let spacing_of = |kept: &Option<Vec<u32>>| match kept {
        Some(k) => {
            let sub: Vec<[f32; 3]> = k.iter().map(|&i| positions[i as usize]).collect();
            point_spacing_m(&sub)
        }
        None => point_spacing_m(positions),
    };
    let kept = kept_at(grid_m);
    if target_m <= 0.0 {
        let r = Resampling {
            cell_m: grid_m,
            spacing_m: 0.0,
            coarsened: false,
        };
        return (r, kept);
    }
    let own = spacing_of(&kept);
    let mut best = (
        Resampling {
            cell_m: grid_m,
            spacing_m: own,
            coarsened: false,
        },
        kept,
    );
    if own <= 0.0 || own >= DENSER * target_m {
        return best;
    }
    // The spacing grows about linearly with the cell once the cell is
    // coarser than the points: a few secant steps find it.
    let mut cell = grid_m.max(own / 4.0) * target_m / own;
    for _ in 0..8 {
        let kept = kept_at(cell);
        let s = spacing_of(&kept);
        if (s - target_m).abs() < (best.0.spacing_m - target_m).abs() {
            let r = Resampling {
                cell_m: cell,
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
        let r = resampling_for(&dense, 0.0, 0.2);
        assert!(r.coarsened, "{own} is far below 0.2");
        assert!((r.spacing_m / 0.2 - 1.0).abs() < 0.15, "{r:?}");
        // A scene already as sparse keeps its grid.
        let sparse = plane(100, 0.1);
        let r = resampling_for(&sparse, 0.06, 0.2);
        assert_eq!((r.cell_m, r.coarsened), (0.06, false));
        // A model without a recorded spacing keeps its grid.
        assert_eq!(resampling_for(&dense, 0.06, 0.0).cell_m, 0.06);
    }
}
