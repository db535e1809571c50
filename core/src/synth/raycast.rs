//! One LiDAR ray against the world: objects by a 2D grid walk, terrain and
//! tall grass by marching a height field with a step that cannot overshoot.

use super::noise::unit;
use super::shapes::{Material, normalize};
use super::world::{MAX_GRADIENT, World};

/// Where a ray stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    pub t_m: f32,
    pub material: Material,
    pub normal: [f32; 3],
}

/// Free path through a medium of extinction `density_per_m`, drawn from `key`.
fn free_path(density_per_m: f32, key: u64) -> f32 {
    -(1.0 - unit(key)).max(1e-7).ln() / density_per_m
}

/// Casts the ray `o + t d` (`d` unit length) out to `max_t_m`.
/// `ray_key` seeds the ray's draws through foliage and grass.
pub fn cast(world: &World, o: [f32; 3], d: [f32; 3], max_t_m: f32, ray_key: u64) -> Option<RayHit> {
    let mut best = objects_hit(world, o, d, max_t_m, ray_key);
    let limit = best.map_or(max_t_m, |h| h.t_m);
    if let Some(h) = ground_hit(world, o, d, limit, ray_key) {
        best = Some(h);
    }
    best
}

fn objects_hit(
    world: &World,
    o: [f32; 3],
    d: [f32; 3],
    max_t: f32,
    ray_key: u64,
) -> Option<RayHit> {
    let g = &world.object_grid;
    let mut best_t = max_t;
    let mut best: Option<(f32, u32, bool)> = None;
    let mut test_cell = |ix: usize, iy: usize, best_t: &mut f32| {
        for &k in &g.cells[iy * g.nx + ix] {
            let obj = &world.objects[k as usize];
            let Some((t0, t1)) = obj.shape.span(o, d) else {
                continue;
            };
            if t1 <= 1e-3 {
                continue;
            }
            let t = match obj.density_per_m {
                None if t0 > 1e-3 => t0,
                None => continue,
                Some(rho) => {
                    let t = t0.max(0.0)
                        + free_path(
                            rho,
                            ray_key ^ (k as u64 + 1).wrapping_mul(0x2545_f491_4f6c_dd1d),
                        );
                    if t > t1 {
                        continue;
                    }
                    t
                }
            };
            if t < *best_t {
                *best_t = t;
                best = Some((t, k, obj.density_per_m.is_some()));
            }
        }
    };
    // Amanatides-Woo walk over the xy cells the ray crosses.
    let fx = (o[0] - g.min_xy[0]) / g.cell_m;
    let fy = (o[1] - g.min_xy[1]) / g.cell_m;
    if fx < 0.0 || fy < 0.0 || fx >= g.nx as f32 || fy >= g.ny as f32 {
        return None;
    }
    let (mut ix, mut iy) = (fx as i64, fy as i64);
    let step_x: i64 = if d[0] >= 0.0 { 1 } else { -1 };
    let step_y: i64 = if d[1] >= 0.0 { 1 } else { -1 };
    let inv = |v: f32| {
        if v.abs() < 1e-12 {
            f32::INFINITY
        } else {
            1.0 / v.abs()
        }
    };
    let (dtx, dty) = (inv(d[0]) * g.cell_m, inv(d[1]) * g.cell_m);
    let next = |f: f32, i: i64, s: i64| {
        if s > 0 {
            (i + 1) as f32 - f
        } else {
            f - i as f32
        }
    };
    let mut tx = next(fx, ix, step_x) * inv(d[0]) * g.cell_m;
    let mut ty = next(fy, iy, step_y) * inv(d[1]) * g.cell_m;
    let mut t_enter = 0.0f32;
    loop {
        test_cell(ix as usize, iy as usize, &mut best_t);
        if t_enter > best_t {
            break;
        }
        if tx < ty {
            t_enter = tx;
            tx += dtx;
            ix += step_x;
        } else {
            t_enter = ty;
            ty += dty;
            iy += step_y;
        }
        if t_enter > best_t || ix < 0 || iy < 0 || ix >= g.nx as i64 || iy >= g.ny as i64 {
            break;
        }
    }
    best.map(|(t, k, porous)| {
        let obj = &world.objects[k as usize];
        let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
        let normal = if porous {
            // Leaves face every way: a normal drawn at random.
            let r = |s: u64| unit(ray_key ^ s) * 2.0 - 1.0;
            normalize([r(11), r(12), r(13)])
        } else {
            obj.shape.normal(p)
        };
        RayHit {
            t_m: t,
            material: obj.material,
            normal,
        }
    })
}

fn ground_hit(world: &World, o: [f32; 3], d: [f32; 3], max_t: f32, ray_key: u64) -> Option<RayHit> {
    let dxy = (d[0] * d[0] + d[1] * d[1]).sqrt();
    // The ground-plus-grass surface is a height field whose slope stays
    // under MAX_GRADIENT + 1: a step of gap / rate cannot pass through it.
    let rate = (MAX_GRADIENT + 1.0) * dxy + d[2].abs();
    let mut t = 0.0f32;
    let mut grass_left = free_path(6.0, ray_key ^ 0x51ed_2701);
    let mut prev_t = 0.0;
    while t < max_t {
        let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
        if !world.contains_xy(p[0], p[1]) || (d[2] >= 0.0 && p[2] > world.max_z) {
            return None;
        }
        let h = world.height.sample(p[0], p[1]);
        let gap = p[2] - h;
        if gap <= 0.0 {
            // Bisect between the last point above ground and this one.
            let (mut lo, mut hi) = (prev_t, t);
            for _ in 0..10 {
                let mid = 0.5 * (lo + hi);
                let z = o[2] + mid * d[2];
                if z > world.height.sample(o[0] + mid * d[0], o[1] + mid * d[1]) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let t_hit = 0.5 * (lo + hi);
            let (x, y) = (o[0] + t_hit * d[0], o[1] + t_hit * d[1]);
            let material = if world.trail.lateral_m(x, y).abs() <= world.trail.half_width_m {
                Material::Trail
            } else {
                Material::Terrain
            };
            return Some(RayHit {
                t_m: t_hit,
                material,
                normal: world.ground_normal(x, y),
            });
        }
        let g = world.grass.sample(p[0], p[1]);
        prev_t = t;
        if g > 0.0 && gap < g {
            // Inside tall grass: walk in short steps and spend the free path.
            let step = 0.04;
            grass_left -= step;
            if grass_left <= 0.0 {
                let r = |s: u64| unit(ray_key ^ s) * 2.0 - 1.0;
                let normal = normalize([r(21), r(22), r(23).abs() + 0.5]);
                return Some(RayHit {
                    t_m: t,
                    material: Material::Grass,
                    normal,
                });
            }
            t += step;
        } else {
            t += ((gap - g) / rate).max(0.015);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn a_ray_straight_down_lands_on_the_ground() {
        let w = World::generate(&mut ChaCha8Rng::seed_from_u64(2));
        // Find a spot with nothing on it.
        let (x, y) = (0..400)
            .map(|i| (-20.0 + (i % 20) as f32 * 2.1, -15.0 + (i / 20) as f32 * 1.5))
            .find(|&(x, y)| w.object_grid.at(x, y).is_empty() && w.grass.sample(x, y) == 0.0)
            .expect("an empty spot");
        let top = w.height.sample(x, y) + 5.0;
        let hit = cast(&w, [x, y, top], [0.0, 0.0, -1.0], 20.0, 1).unwrap();
        assert!((hit.t_m - 5.0).abs() < 0.01, "t = {}", hit.t_m);
        assert!(matches!(hit.material, Material::Terrain | Material::Trail));
        // Straight up sees the sky unless a canopy is overhead.
        let up = cast(&w, [x, y, top], [0.0, 0.0, 1.0], 20.0, 1);
        assert!(up.is_none_or(|h| h.material == Material::Canopy));
    }

    #[test]
    fn grazing_rays_hit_the_ground_not_through_it() {
        let w = World::generate(&mut ChaCha8Rng::seed_from_u64(3));
        let x = 0.0;
        let y = w.trail.center_y(x);
        let o = [x, y, w.height.sample(x, y) + 1.0];
        for k in 0..64 {
            let a = k as f32 / 64.0 * std::f32::consts::TAU;
            let d = normalize([a.cos(), a.sin(), -0.08]);
            if let Some(h) = cast(&w, o, d, 40.0, k) {
                let p = [
                    o[0] + h.t_m * d[0],
                    o[1] + h.t_m * d[1],
                    o[2] + h.t_m * d[2],
                ];
                let ground = w.height.sample(p[0], p[1]);
                assert!(p[2] > ground - 0.02, "hit {:?} below ground {ground}", p);
            }
        }
    }
}
