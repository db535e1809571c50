//! A synthetic stretch of mountain trail: terrain, trail, ditches, steep
//! banks, tall grass and objects, generated from a seed.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::noise::{fbm, value};
use super::shapes::{Material, Object, Shape};

/// A regular 2D grid of values sampled bilinearly.
#[derive(Clone, Debug)]
pub struct Grid2 {
    pub min_xy: [f32; 2],
    pub cell_m: f32,
    pub nx: usize,
    pub ny: usize,
    pub data: Vec<f32>,
}

impl Grid2 {
    fn from_fn(
        min_xy: [f32; 2],
        max_xy: [f32; 2],
        cell_m: f32,
        f: impl Fn(f32, f32) -> f32 + Sync,
    ) -> Grid2 {
        use rayon::prelude::*;
        let nx = ((max_xy[0] - min_xy[0]) / cell_m).ceil() as usize + 1;
        let ny = ((max_xy[1] - min_xy[1]) / cell_m).ceil() as usize + 1;
        let data = (0..nx * ny)
            .into_par_iter()
            .map(|i| {
                f(
                    min_xy[0] + (i % nx) as f32 * cell_m,
                    min_xy[1] + (i / nx) as f32 * cell_m,
                )
            })
            .collect();
        Grid2 {
            min_xy,
            cell_m,
            nx,
            ny,
            data,
        }
    }

    /// Bilinear value at `(x, y)`, clamped to the grid's edge.
    #[inline]
    pub fn sample(&self, x: f32, y: f32) -> f32 {
        let fx = ((x - self.min_xy[0]) / self.cell_m).clamp(0.0, (self.nx - 1) as f32);
        let fy = ((y - self.min_xy[1]) / self.cell_m).clamp(0.0, (self.ny - 1) as f32);
        let (ix, iy) = (
            (fx as usize).min(self.nx - 2),
            (fy as usize).min(self.ny - 2),
        );
        let (tx, ty) = (fx - ix as f32, fy - iy as f32);
        let i = iy * self.nx + ix;
        let a = self.data[i];
        let b = self.data[i + 1];
        let c = self.data[i + self.nx];
        let d = self.data[i + self.nx + 1];
        let top = a + (b - a) * tx;
        top + (c + (d - c) * tx - top) * ty
    }
}

/// The trail's centre line `y = c(x)`, a sum of sines, and its width.
#[derive(Clone, Debug)]
pub struct Trail {
    pub y0_m: f32,
    /// (amplitude, wavelength, phase) of each sine.
    pub waves: [(f32, f32, f32); 2],
    pub half_width_m: f32,
}

impl Trail {
    pub fn center_y(&self, x: f32) -> f32 {
        self.y0_m
            + self
                .waves
                .iter()
                .map(|(a, l, p)| a * (x * std::f32::consts::TAU / l + p).sin())
                .sum::<f32>()
    }

    pub fn slope(&self, x: f32) -> f32 {
        self.waves
            .iter()
            .map(|(a, l, p)| {
                a * std::f32::consts::TAU / l * (x * std::f32::consts::TAU / l + p).cos()
            })
            .sum()
    }

    /// Signed distance from the centre line (positive to the left, +y).
    pub fn lateral_m(&self, x: f32, y: f32) -> f32 {
        (y - self.center_y(x)) / (1.0 + self.slope(x).powi(2)).sqrt()
    }
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Objects bucketed by the xy cells they cover.
#[derive(Clone, Debug)]
pub struct ObjectGrid {
    pub min_xy: [f32; 2],
    pub cell_m: f32,
    pub nx: usize,
    pub ny: usize,
    pub cells: Vec<Vec<u32>>,
}

impl ObjectGrid {
    fn new(objects: &[Object], min_xy: [f32; 2], max_xy: [f32; 2], cell_m: f32) -> ObjectGrid {
        let nx = ((max_xy[0] - min_xy[0]) / cell_m).ceil() as usize;
        let ny = ((max_xy[1] - min_xy[1]) / cell_m).ceil() as usize;
        let mut cells = vec![Vec::new(); nx * ny];
        for (k, o) in objects.iter().enumerate() {
            let (lo, hi) = o.shape.bounds_xy();
            let (x0, y0) = (
                cell_index(lo[0], min_xy[0], cell_m, nx),
                cell_index(lo[1], min_xy[1], cell_m, ny),
            );
            let (x1, y1) = (
                cell_index(hi[0], min_xy[0], cell_m, nx),
                cell_index(hi[1], min_xy[1], cell_m, ny),
            );
            for y in y0..=y1 {
                for x in x0..=x1 {
                    cells[y * nx + x].push(k as u32);
                }
            }
        }
        ObjectGrid {
            min_xy,
            cell_m,
            nx,
            ny,
            cells,
        }
    }

    /// Objects whose box covers the cell of `(x, y)`.
    pub fn at(&self, x: f32, y: f32) -> &[u32] {
        let ix = cell_index(x, self.min_xy[0], self.cell_m, self.nx);
        let iy = cell_index(y, self.min_xy[1], self.cell_m, self.ny);
        &self.cells[iy * self.nx + ix]
    }
}

fn cell_index(v: f32, min: f32, cell: f32, n: usize) -> usize {
    (((v - min) / cell).floor().max(0.0) as usize).min(n - 1)
}

/// Everything a ray can hit.
#[derive(Clone, Debug)]
pub struct World {
    pub min_xy: [f32; 2],
    pub max_xy: [f32; 2],
    /// Ground height.
    pub height: Grid2,
    /// Height of tall grass above the ground (0 where there is none).
    pub grass: Grid2,
    pub trail: Trail,
    pub objects: Vec<Object>,
    pub object_grid: ObjectGrid,
    /// Highest z of anything in the world.
    pub max_z: f32,
}

/// Steepest ground slope (rise over run) the generator makes, with margin:
/// the ray marcher's safe step depends on it.
pub const MAX_GRADIENT: f32 = 3.0;

/// Highest a pebble may stand above the ground (below robot clearance).
pub const PEBBLE_MAX_M: f32 = 0.15;

impl World {
    /// No tall grass anywhere (the hard regime's support worlds).
    pub fn clear_grass(&mut self) {
        self.grass.data.fill(0.0);
    }

    pub fn generate(rng: &mut ChaCha8Rng) -> World {
        let half = [45.0f32, 30.0];
        let (min_xy, max_xy) = ([-half[0], -half[1]], half);
        let seed: u64 = rng.random();
        let trail = Trail {
            y0_m: rng.random_range(-3.0..3.0),
            waves: [
                (
                    rng.random_range(2.0..6.0),
                    rng.random_range(50.0..90.0),
                    rng.random_range(0.0..6.3),
                ),
                (
                    rng.random_range(0.5..2.0),
                    rng.random_range(15.0..30.0),
                    rng.random_range(0.0..6.3),
                ),
            ],
            half_width_m: rng.random_range(1.0..1.5),
        };
        let tilt = [
            rng.random_range(-0.12..0.12f32),
            rng.random_range(-0.15..0.15f32),
        ];
        let hills = rng.random_range(2.0..4.5f32);
        let ditch_side: f32 = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let ditch_depth = rng.random_range(0.45..0.75f32);
        let bank_offset = trail.half_width_m + rng.random_range(4.0..9.0f32);
        let bank_height = rng.random_range(2.5..5.0f32);
        let bank_width = rng.random_range(2.5..4.0f32);
        let hw = trail.half_width_m;

        let low =
            move |x: f32, y: f32| tilt[0] * x + tilt[1] * y + hills * fbm(x, y, 45.0, 2, 0.5, seed);
        let trail_ref = trail.clone();
        let height = Grid2::from_fn(min_xy, max_xy, 0.1, move |x, y| {
            let lat = trail_ref.lateral_m(x, y);
            let detail =
                0.5 * fbm(x, y, 9.0, 3, 0.5, seed ^ 1) + 0.04 * fbm(x, y, 1.2, 3, 0.6, seed ^ 2);
            let rough_patch = smoothstep(0.15, 0.45, fbm(x, y, 14.0, 2, 0.5, seed ^ 3));
            let rough = 0.10 * rough_patch * fbm(x, y, 0.5, 2, 0.6, seed ^ 4);
            let natural = low(x, y) + detail + rough;
            // The trail: the hill's height at the centre line, cut flat
            // across, with ruts and stretches of bumps along it.
            let cx = trail_ref.center_y(x);
            let w = 1.0 - smoothstep(hw, hw + 1.6, lat.abs());
            let bumpy = smoothstep(-0.2, 0.5, value(x / 8.0, 0.5, seed ^ 5));
            let bumps = bumpy * 0.12 * fbm(x, y, 0.6, 2, 0.5, seed ^ 6);
            let ruts = -0.05 * (-((lat.abs() - 0.55) / 0.18).powi(2)).exp();
            let trail_h = low(x, cx) + 0.3 * detail + bumps + ruts;
            let mut h = natural + (trail_h - natural) * w;
            // A ditch along one side, in stretches.
            let gate = smoothstep(-0.1, 0.3, value(x / 18.0, 2.5, seed ^ 7));
            h -= ditch_depth * gate * (-((lat * ditch_side - (hw + 1.3)) / 0.42).powi(2)).exp();
            // A steep bank on the other side.
            h += bank_height * smoothstep(bank_offset, bank_offset + bank_width, -lat * ditch_side);
            h
        });
        let trail_ref = trail.clone();
        let grass = Grid2::from_fn(min_xy, max_xy, 0.1, move |x, y| {
            let lat = trail_ref.lateral_m(x, y).abs();
            let patch = fbm(x, y, 7.0, 3, 0.5, seed ^ 8);
            let off_trail = smoothstep(hw - 0.3, hw + 0.4, lat);
            let g = smoothstep(0.05, 0.35, patch) * off_trail;
            if g > 0.02 {
                0.25 + 0.55 * g * (0.7 + 0.3 * value(x / 0.8, y / 0.8, seed ^ 9))
            } else {
                0.0
            }
        });

        let mut objects = Vec::new();
        let area = (max_xy[0] - min_xy[0]) * (max_xy[1] - min_xy[1]);
        let place = |rng: &mut ChaCha8Rng, min_lat: f32| loop {
            let x = rng.random_range(min_xy[0]..max_xy[0]);
            let y = rng.random_range(min_xy[1]..max_xy[1]);
            if trail.lateral_m(x, y).abs() >= min_lat {
                return (x, y);
            }
        };
        let ground = |x: f32, y: f32| height.sample(x, y);

        // Trees, a few of them leaning their canopy over the trail.
        let trees = (area / 70.0) as usize;
        for k in 0..trees {
            let overhang = k < 6;
            let (x, y) = if overhang {
                let x = rng.random_range(min_xy[0] + 10.0..max_xy[0] - 10.0);
                let side = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                (
                    x,
                    trail.center_y(x) + side * (hw + rng.random_range(1.4..2.6)),
                )
            } else {
                place(rng, hw + 1.8)
            };
            let r_trunk = rng.random_range(0.12..0.35f32);
            let base = ground(x, y) - 0.2;
            let crown_base = base
                + if overhang {
                    rng.random_range(2.6..4.0)
                } else {
                    rng.random_range(0.9..3.5)
                };
            let crown_r = if overhang {
                rng.random_range(2.6..3.8)
            } else {
                rng.random_range(1.2..3.2)
            };
            let crown_h = rng.random_range(1.5..3.5f32);
            let lean = if overhang {
                (y - trail.center_y(x)).signum() * -0.8
            } else {
                0.0
            };
            objects.push(Object {
                shape: Shape::Cylinder {
                    center_xy: [x, y],
                    radius: r_trunk,
                    z0: base,
                    z1: crown_base + crown_h,
                },
                material: Material::Trunk,
                density_per_m: None,
            });
            objects.push(Object {
                shape: Shape::Ellipsoid {
                    center: [x, y + lean, crown_base + crown_h],
                    radii: [crown_r, crown_r, crown_h],
                },
                material: Material::Canopy,
                density_per_m: Some(1.6),
            });
        }
        // Bushes.
        for _ in 0..(area / 45.0) as usize {
            let (x, y) = place(rng, hw + 0.6);
            let r = rng.random_range(0.4..1.2f32);
            let rz = rng.random_range(0.35..0.8f32);
            objects.push(Object {
                shape: Shape::Ellipsoid {
                    center: [x, y, ground(x, y) + rz * 0.6],
                    radii: [r, r * rng.random_range(0.7..1.3), rz],
                },
                material: Material::Bush,
                density_per_m: Some(5.0),
            });
        }
        // Rocks of all sizes: many pebbles (some on the trail), fewer boulders.
        let rock = |rng: &mut ChaCha8Rng, r: f32, objects: &mut Vec<Object>| {
            let rz = r * rng.random_range(0.45..0.85);
            let sink = rz * rng.random_range(0.25..0.5);
            let pebble = rz - sink <= PEBBLE_MAX_M;
            let (x, y) = if pebble {
                place(rng, 0.0)
            } else {
                place(rng, hw + 0.4 + r)
            };
            objects.push(Object {
                shape: Shape::Ellipsoid {
                    center: [x, y, ground(x, y) - sink],
                    radii: [r, r * rng.random_range(0.6..1.0), rz],
                },
                material: if pebble {
                    Material::Pebble
                } else {
                    Material::Rock
                },
                density_per_m: None,
            });
        };
        for _ in 0..(area / 5.0) as usize {
            let r = rng.random_range(0.04..0.25f32);
            rock(rng, r, &mut objects);
        }
        for _ in 0..(area / 50.0) as usize {
            let u: f32 = rng.random_range(0.0..1.0);
            rock(rng, 0.3 + 1.1 * u * u, &mut objects);
        }
        // Fallen logs.
        for _ in 0..(area / 350.0) as usize {
            let r = rng.random_range(0.15..0.35f32);
            let len = rng.random_range(3.0..8.0f32);
            let (x, y) = place(rng, hw + 1.5 + len / 2.0);
            let a = rng.random_range(0.0..std::f32::consts::TAU);
            let (dx, dy) = (a.cos() * len / 2.0, a.sin() * len / 2.0);
            let (p, q) = ([x - dx, y - dy], [x + dx, y + dy]);
            objects.push(Object {
                shape: Shape::Capsule {
                    a: [p[0], p[1], ground(p[0], p[1]) + r * 0.75],
                    b: [q[0], q[1], ground(q[0], q[1]) + r * 0.75],
                    radius: r,
                },
                material: Material::Log,
                density_per_m: None,
            });
        }

        let object_grid = ObjectGrid::new(&objects, min_xy, max_xy, 2.0);
        let ground_max = height.data.iter().copied().fold(f32::MIN, f32::max);
        let object_max = objects
            .iter()
            .map(|o| match &o.shape {
                Shape::Ellipsoid { center, radii } => center[2] + radii[2],
                Shape::Cylinder { z1, .. } => *z1,
                Shape::Capsule { a, b, radius } => a[2].max(b[2]) + radius,
            })
            .fold(f32::MIN, f32::max);
        World {
            min_xy,
            max_xy,
            height,
            grass,
            trail,
            objects,
            object_grid,
            max_z: ground_max.max(object_max) + 1.0,
        }
    }

    pub fn contains_xy(&self, x: f32, y: f32) -> bool {
        x >= self.min_xy[0] && x <= self.max_xy[0] && y >= self.min_xy[1] && y <= self.max_xy[1]
    }

    /// Ground height plus the tops of pebbles: what a track rests on.
    pub fn drive_surface(&self, x: f32, y: f32) -> f32 {
        let mut h = self.height.sample(x, y);
        for &k in self.object_grid.at(x, y) {
            let o = &self.objects[k as usize];
            if o.material == Material::Pebble
                && let Some((_, top)) = o.shape.vertical_span(x, y)
            {
                h = h.max(top);
            }
        }
        h
    }

    /// Ground slope in degrees at the scale of a robot (over +-0.3 m).
    pub fn slope_deg(&self, x: f32, y: f32) -> f32 {
        let d = 0.3;
        let gx = (self.height.sample(x + d, y) - self.height.sample(x - d, y)) / (2.0 * d);
        let gy = (self.height.sample(x, y + d) - self.height.sample(x, y - d)) / (2.0 * d);
        (gx * gx + gy * gy).sqrt().atan().to_degrees()
    }

    /// Surface normal of the ground.
    pub fn ground_normal(&self, x: f32, y: f32) -> [f32; 3] {
        let d = 0.1;
        let gx = (self.height.sample(x + d, y) - self.height.sample(x - d, y)) / (2.0 * d);
        let gy = (self.height.sample(x, y + d) - self.height.sample(x, y - d)) / (2.0 * d);
        super::shapes::normalize([-gx, -gy, 1.0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn grid_samples_bilinearly() {
        let g = Grid2::from_fn([0.0, 0.0], [2.0, 2.0], 1.0, |x, y| x + 10.0 * y);
        assert!((g.sample(0.5, 0.5) - 5.5).abs() < 1e-5);
        assert!((g.sample(1.25, 1.0) - 11.25).abs() < 1e-5);
    }

    #[test]
    fn world_has_what_a_trail_needs() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let w = World::generate(&mut rng);
        let count = |m: Material| w.objects.iter().filter(|o| o.material == m).count();
        for m in [
            Material::Trunk,
            Material::Canopy,
            Material::Bush,
            Material::Pebble,
            Material::Rock,
            Material::Log,
        ] {
            assert!(count(m) > 0, "no {}", m.name());
        }
        // The trail is smoother than the land around it and drivable.
        for x in [-20.0f32, 0.0, 20.0] {
            let y = w.trail.center_y(x);
            assert!(w.slope_deg(x, y) < 25.0, "trail too steep at x = {x}");
        }
        // Somewhere is too steep to drive (the bank or the ditch walls).
        let steep = (0..2000).any(|i| {
            let x = -40.0 + (i % 40) as f32 * 2.0;
            let y = -29.0 + (i / 40) as f32 * 1.16;
            w.slope_deg(x, y) > 35.0
        });
        assert!(steep);
    }
}
