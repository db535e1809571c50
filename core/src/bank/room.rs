//! How many distinct proxies a class's embeddings have room for.
//!
//! A proxy that some point takes lies near that point's embedding, so a
//! class can keep no more proxies both occupied and distinct (pairwise
//! under cosine 0.9, [`NEAR_COSINE`]) than its points' embeddings can hold
//! pairwise under 0.9. That count, the packing number, is bracketed by two
//! greedy passes over the points in the order given:
//!
//! - `lower`: keep a point when it is under cosine 0.9 to every point kept
//!   (a packing, so the packing number is at least this);
//! - `upper`: keep a point when no point kept lies within half that angle
//!   (a cover by caps of half the angle; two points of a packing cannot
//!   share a cap, so the packing number is at most this).
//!
//! ```
//! use travlab_core::bank::room::room;
//! // Four points at right angles in the plane, and one 5 degrees from the first.
//! let d = 5f32.to_radians();
//! let rows = [1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0, d.cos(), d.sin()];
//! let r = room(&rows, 2);
//! assert_eq!((r.lower, r.upper), (4, 4));
//! ```

use serde::{Deserialize, Serialize};

use super::health::NEAR_COSINE;

/// Bounds on the number of proxies a class's points have room for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Room {
    /// The points whose embeddings were packed.
    pub points: usize,
    pub lower: usize,
    pub upper: usize,
}

/// [`Room`] of the rows of `dim` values in `rows` (normalised here).
pub fn room(rows: &[f32], dim: usize) -> Room {
    let unit: Vec<Vec<f32>> = rows
        .chunks_exact(dim.max(1))
        .filter_map(|row| {
            let norm = row.iter().map(|x| x * x).sum::<f32>().sqrt();
            (norm > 0.0).then(|| row.iter().map(|x| x / norm).collect())
        })
        .collect();
    // cos(a / 2) from cos(a).
    let half = ((1.0 + NEAR_COSINE) / 2.0).sqrt() as f32;
    Room {
        points: unit.len(),
        lower: greedy(&unit, |c| c < NEAR_COSINE as f32),
        upper: greedy(&unit, |c| c < half),
    }
}

/// Keeps each row whose cosine to every row kept passes `apart`.
fn greedy(unit: &[Vec<f32>], apart: impl Fn(f32) -> bool) -> usize {
    let mut kept: Vec<&[f32]> = Vec::new();
    for row in unit {
        let dot = |k: &&[f32]| k.iter().zip(row).map(|(a, b)| a * b).sum::<f32>();
        if kept.iter().all(|k| apart(dot(k))) {
            kept.push(row);
        }
    }
    kept.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(step_deg: usize) -> Vec<f32> {
        (0..360)
            .step_by(step_deg)
            .flat_map(|d| {
                let r = (d as f32).to_radians();
                [r.cos(), r.sin()]
            })
            .collect()
    }

    #[test]
    fn a_circle_of_points_has_room_for_thirteen() {
        // Pairwise under cos 0.9 means more than 25.84 degrees apart: the
        // packing keeps 0, 26, ..., 312 (338 lies 22 degrees from 0), as
        // many as 360 / 25.84 allows. The cover's caps are 12.92 degrees:
        // it keeps 0, 13, ..., 338, and 351 lies 9 degrees from 0.
        let r = room(&circle(1), 2);
        assert_eq!(r.points, 360);
        assert_eq!(r.lower, 13);
        assert_eq!(r.upper, 27);
    }

    #[test]
    fn one_spot_has_room_for_one_whatever_the_scale() {
        let rows = [2.0, 0.0, 0.0, 0.5, 0.01, 0.0, 9.0, 0.1, 0.0, 0.0, 0.0, 0.0];
        let r = room(&rows, 3);
        assert_eq!(r.points, 3, "the zero row is no direction");
        assert_eq!((r.lower, r.upper), (1, 1));
    }

    #[test]
    fn the_bounds_bracket_any_packing() {
        // Axes and their opposites in 4-d: 8 points pairwise at cosine 0
        // or -1, all kept by both passes.
        let mut rows = vec![0.0f32; 8 * 4];
        for i in 0..8 {
            rows[i * 4 + i / 2] = if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        let r = room(&rows, 4);
        assert_eq!((r.lower, r.upper), (8, 8));
        assert_eq!(room(&[], 4), Room::default());
    }
}
