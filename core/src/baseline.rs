//! The geometric heuristic: the floor a learned model has to beat.
//!
//! A point is traversable when it lies within the robot's clearance of the
//! local ground (the lowest points of a 0.5 m grid) and the ground there is
//! no steeper than the robot climbs. Its traversability falls linearly with
//! the slope. It knows nothing of tall grass (too high: negative) or of what
//! hides under a flat canopy.

use crate::synth::RobotLimits;

/// Per-point output of a predictor: the segmentation `s` and the
/// traversability `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    pub positive: Vec<bool>,
    pub traversability: Vec<f32>,
}

/// Cell size of the ground grid.
pub const GROUND_CELL_M: f32 = 0.5;

/// The ground under a scene: the lowest z per cell, holes filled from
/// their neighbours.
pub struct GroundGrid {
    min_xy: [f32; 2],
    cell_m: f32,
    nx: usize,
    ny: usize,
    z: Vec<f32>,
}

impl GroundGrid {
    pub fn new(positions: &[[f32; 3]], cell_m: f32) -> Option<GroundGrid> {
        let (lo, hi) = crate::scene::bounds(positions)?;
        let mut cell_m = cell_m;
        let dims = |c: f32| {
            (
                ((hi[0] - lo[0]) / c) as usize + 1,
                ((hi[1] - lo[1]) / c) as usize + 1,
            )
        };
        while dims(cell_m).0 * dims(cell_m).1 > 1 << 24 {
            cell_m *= 2.0;
        }
        let (nx, ny) = dims(cell_m);
        let mut z = vec![f32::INFINITY; nx * ny];
        let mut grid = GroundGrid {
            min_xy: [lo[0], lo[1]],
            cell_m,
            nx,
            ny,
            z: Vec::new(),
        };
        for p in positions {
            let c = grid.cell(p[0], p[1]);
            z[c] = z[c].min(p[2]);
        }
        // Fill empty cells from filled neighbours, a ring at a time.
        for _ in 0..8 {
            let src = z.clone();
            let mut changed = false;
            for iy in 0..ny {
                for ix in 0..nx {
                    if src[iy * nx + ix].is_finite() {
                        continue;
                    }
                    let (mut sum, mut count) = (0.0, 0);
                    for (dx, dy) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                        let (x, y) = (ix as i64 + dx, iy as i64 + dy);
                        if x >= 0 && y >= 0 && (x as usize) < nx && (y as usize) < ny {
                            let v = src[y as usize * nx + x as usize];
                            if v.is_finite() {
                                sum += v;
                                count += 1;
                            }
                        }
                    }
                    if count > 0 {
                        z[iy * nx + ix] = sum / count as f32;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        grid.z = z;
        Some(grid)
    }

    fn cell(&self, x: f32, y: f32) -> usize {
        let ix = (((x - self.min_xy[0]) / self.cell_m) as usize).min(self.nx - 1);
        let iy = (((y - self.min_xy[1]) / self.cell_m) as usize).min(self.ny - 1);
        iy * self.nx + ix
    }

    fn at(&self, ix: i64, iy: i64) -> f32 {
        let ix = ix.clamp(0, self.nx as i64 - 1) as usize;
        let iy = iy.clamp(0, self.ny as i64 - 1) as usize;
        self.z[iy * self.nx + ix]
    }

    /// Ground height and slope (degrees) under `(x, y)`.
    pub fn ground_and_slope(&self, x: f32, y: f32) -> (f32, f32) {
        let c = self.cell(x, y);
        let (ix, iy) = ((c % self.nx) as i64, (c / self.nx) as i64);
        let g = self.at(ix, iy);
        let gx = (self.at(ix + 1, iy) - self.at(ix - 1, iy)) / (2.0 * self.cell_m);
        let gy = (self.at(ix, iy + 1) - self.at(ix, iy - 1)) / (2.0 * self.cell_m);
        let slope = (gx * gx + gy * gy).sqrt().atan().to_degrees();
        (g, if slope.is_finite() { slope } else { 90.0 })
    }
}

/// Predicts every point of a scene by height above ground and slope.
pub fn heuristic(positions: &[[f32; 3]], limits: &RobotLimits) -> Prediction {
    let Some(ground) = GroundGrid::new(positions, GROUND_CELL_M) else {
        return Prediction {
            positive: Vec::new(),
            traversability: Vec::new(),
        };
    };
    let (positive, traversability) = positions
        .iter()
        .map(|p| {
            let (g, slope) = ground.ground_and_slope(p[0], p[1]);
            let low = p[2] - g <= limits.clearance_m;
            let flat = slope <= limits.max_slope_deg;
            (
                low && flat,
                (1.0 - slope / limits.max_slope_deg).clamp(0.0, 1.0),
            )
        })
        .unzip();
    Prediction {
        positive,
        traversability,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_ground_is_traversable_and_a_post_is_not() {
        let mut pts: Vec<[f32; 3]> = (0..400)
            .map(|i| [(i % 20) as f32 * 0.25, (i / 20) as f32 * 0.25, 0.0])
            .collect();
        // A post at (2.5, 2.5), 1 m high.
        pts.extend((1..10).map(|k| [2.5, 2.5, k as f32 * 0.1]));
        let pred = heuristic(&pts, &RobotLimits::default());
        assert!(pred.positive[..400].iter().all(|&p| p), "flat ground");
        assert!(
            pred.traversability[..400]
                .iter()
                .all(|&t| (t - 1.0).abs() < 1e-6)
        );
        assert!(pred.positive[400], "the post's foot is at ground level");
        assert!(
            !pred.positive[402..].iter().any(|&p| p),
            "the post above the clearance"
        );
    }

    #[test]
    fn a_steep_slope_is_not() {
        // 45 degrees: z = x.
        let pts: Vec<[f32; 3]> = (0..400)
            .map(|i| {
                let (x, y) = ((i % 20) as f32 * 0.25, (i / 20) as f32 * 0.25);
                [x, y, x]
            })
            .collect();
        let pred = heuristic(&pts, &RobotLimits::default());
        let inner = pts
            .iter()
            .zip(&pred.positive)
            .filter(|(p, _)| p[0] > 1.0 && p[0] < 4.0);
        assert!(inner.clone().count() > 100);
        for (_, &pos) in inner {
            assert!(!pos);
        }
    }
}
