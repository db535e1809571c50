//! The robot drives the trail: its body rides on the highest points under
//! its tracks, and the vertical acceleration it feels becomes the
//! traversability `a` of the points under its footprint.

use serde::{Deserialize, Serialize};

use super::noise::value;
use super::world::World;

/// The robot's size and limits: they decide ground truth and `a`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotLimits {
    /// Steepest slope the robot drives.
    pub max_slope_deg: f32,
    /// Highest obstacle the tracks climb over.
    pub clearance_m: f32,
    /// Height of the robot: anything lower overhead blocks it.
    pub height_m: f32,
    pub width_m: f32,
    pub length_m: f32,
    pub speed_mps: f32,
    /// Vertical acceleration that maps to `a = 0`.
    pub max_accel_mps2: f32,
}

impl Default for RobotLimits {
    fn default() -> RobotLimits {
        RobotLimits {
            max_slope_deg: 25.0,
            clearance_m: 0.2,
            height_m: 1.3,
            width_m: 0.9,
            length_m: 1.1,
            speed_mps: 1.2,
            max_accel_mps2: 2.5,
        }
    }
}

/// One sample of the drive, every [`Drive::STEP_M`] along the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveSample {
    pub xy: [f32; 2],
    pub yaw_rad: f32,
    pub pitch_rad: f32,
    pub roll_rad: f32,
    /// Height of the body's reference point (between the tracks, on the ground).
    pub z_m: f32,
    /// Vertical acceleration felt, m/s^2.
    pub accel_z_mps2: f32,
    /// Traversability `a`: 1 - |accel| / max, clamped to [0, 1].
    pub traversability: f32,
}

/// The robot's drive along the trail, with a grid to find the sample under a point.
#[derive(Clone, Debug)]
pub struct Drive {
    pub samples: Vec<DriveSample>,
    grid_min: [f32; 2],
    grid_n: [usize; 2],
    grid: Vec<Vec<u32>>,
}

const GRID_CELL_M: f32 = 1.0;

impl Drive {
    pub const STEP_M: f32 = 0.05;

    /// Drives the trail from one end of the world to the other, weaving a
    /// little inside it.
    pub fn along_trail(world: &World, limits: &RobotLimits, seed: u64) -> Drive {
        let x0 = world.min_xy[0] + 10.0;
        let x1 = world.max_xy[0] - 10.0;
        let weave = |x: f32| 0.3 * world.trail.half_width_m * value(x / 6.0, 0.5, seed);
        // Path points at equal arc length.
        let mut xy = vec![[x0, world.trail.center_y(x0) + weave(x0)]];
        let mut x = x0;
        while x < x1 {
            let last = *xy.last().expect("non-empty");
            // Step x so the arc length is about STEP_M.
            let slope = world.trail.slope(x);
            x += Drive::STEP_M / (1.0 + slope * slope).sqrt();
            let p = [x, world.trail.center_y(x) + weave(x)];
            let d = ((p[0] - last[0]).powi(2) + (p[1] - last[1]).powi(2)).sqrt();
            if d > 0.0 {
                xy.push(p);
            }
        }
        let n = xy.len();
        let half_gauge = limits.width_m / 2.0 - 0.12;
        let mut samples: Vec<DriveSample> = (0..n)
            .map(|i| {
                let (a, b) = (xy[i.saturating_sub(1)], xy[(i + 1).min(n - 1)]);
                let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
                let (s, c) = yaw.sin_cos();
                // Each track rests on the highest of the points under it.
                let track = |side: f32, from: f32, to: f32| {
                    (0..=4)
                        .map(|k| {
                            let along =
                                limits.length_m * (from + (to - from) * k as f32 / 4.0 - 0.5);
                            let lx = xy[i][0] + c * along - s * side * half_gauge;
                            let ly = xy[i][1] + s * along + c * side * half_gauge;
                            world.drive_surface(lx, ly)
                        })
                        .fold(f32::MIN, f32::max)
                };
                let (left, right) = (track(1.0, 0.0, 1.0), track(-1.0, 0.0, 1.0));
                let front = track(1.0, 0.5, 1.0).max(track(-1.0, 0.5, 1.0));
                let back = track(1.0, 0.0, 0.5).max(track(-1.0, 0.0, 0.5));
                DriveSample {
                    xy: xy[i],
                    yaw_rad: yaw,
                    pitch_rad: -((front - back) / (limits.length_m / 2.0)).atan(),
                    roll_rad: ((left - right) / (2.0 * half_gauge)).atan(),
                    z_m: 0.5 * (left + right),
                    accel_z_mps2: 0.0,
                    traversability: 1.0,
                }
            })
            .collect();
        // a_z = v^2 z''(s), smoothed over 0.25 m as an IMU sees it.
        let v2 = limits.speed_mps * limits.speed_mps;
        let ds = Drive::STEP_M;
        let raw: Vec<f32> = (0..n)
            .map(|i| {
                if i == 0 || i + 1 == n {
                    return 0.0;
                }
                v2 * (samples[i + 1].z_m - 2.0 * samples[i].z_m + samples[i - 1].z_m) / (ds * ds)
            })
            .collect();
        let half = 2;
        for (i, sample) in samples.iter_mut().enumerate() {
            let (lo, hi) = (i.saturating_sub(half), (i + half).min(n - 1));
            let acc = raw[lo..=hi].iter().sum::<f32>() / (hi - lo + 1) as f32;
            sample.accel_z_mps2 = acc;
            sample.traversability = (1.0 - acc.abs() / limits.max_accel_mps2).clamp(0.0, 1.0);
        }

        let grid_min = [world.min_xy[0], world.min_xy[1]];
        let grid_n = [
            ((world.max_xy[0] - world.min_xy[0]) / GRID_CELL_M) as usize + 1,
            ((world.max_xy[1] - world.min_xy[1]) / GRID_CELL_M) as usize + 1,
        ];
        let mut grid = vec![Vec::new(); grid_n[0] * grid_n[1]];
        for (k, s) in samples.iter().enumerate() {
            if let Some(c) = cell(grid_min, grid_n, s.xy[0], s.xy[1]) {
                grid[c].push(k as u32);
            }
        }
        Drive {
            samples,
            grid_min,
            grid_n,
            grid,
        }
    }

    /// The drive sample nearest to `(x, y)` within `radius_m` (at most 1 m).
    pub fn nearest(&self, x: f32, y: f32, radius_m: f32) -> Option<(usize, f32)> {
        let cx = ((x - self.grid_min[0]) / GRID_CELL_M).floor() as i64;
        let cy = ((y - self.grid_min[1]) / GRID_CELL_M).floor() as i64;
        let mut best: Option<(usize, f32)> = None;
        for gy in cy - 1..=cy + 1 {
            for gx in cx - 1..=cx + 1 {
                if gx < 0 || gy < 0 || gx >= self.grid_n[0] as i64 || gy >= self.grid_n[1] as i64 {
                    continue;
                }
                for &k in &self.grid[gy as usize * self.grid_n[0] + gx as usize] {
                    let s = &self.samples[k as usize];
                    let d = ((s.xy[0] - x).powi(2) + (s.xy[1] - y).powi(2)).sqrt();
                    if d <= radius_m && best.is_none_or(|(_, bd)| d < bd) {
                        best = Some((k as usize, d));
                    }
                }
            }
        }
        best
    }
}

fn cell(min: [f32; 2], n: [usize; 2], x: f32, y: f32) -> Option<usize> {
    let gx = ((x - min[0]) / GRID_CELL_M).floor();
    let gy = ((y - min[1]) / GRID_CELL_M).floor();
    (gx >= 0.0 && gy >= 0.0 && (gx as usize) < n[0] && (gy as usize) < n[1])
        .then(|| gy as usize * n[0] + gx as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn drive_follows_the_trail_and_feels_its_bumps() {
        let w = World::generate(&mut ChaCha8Rng::seed_from_u64(4));
        let limits = RobotLimits::default();
        let drive = Drive::along_trail(&w, &limits, 1);
        assert!(drive.samples.len() > 1000);
        for s in &drive.samples {
            assert!(w.trail.lateral_m(s.xy[0], s.xy[1]).abs() < w.trail.half_width_m);
            assert!((0.0..=1.0).contains(&s.traversability));
        }
        let a: Vec<f32> = drive.samples.iter().map(|s| s.traversability).collect();
        let min = a.iter().copied().fold(1.0, f32::min);
        let max = a.iter().copied().fold(0.0, f32::max);
        assert!(
            max - min > 0.3,
            "traversability barely varies: {min}..{max}"
        );
        let s = drive.samples[500];
        let (k, d) = drive.nearest(s.xy[0] + 0.2, s.xy[1], 0.5).unwrap();
        assert!(d < 0.21 && (k as i64 - 500).abs() < 10);
        assert!(drive.nearest(s.xy[0], s.xy[1] + 5.0, 0.5).is_none());
    }
}
