//! Ground truth from the robot's limits, and support labels brushed the way
//! a person brushes them: only evident regions, away from class boundaries.

use std::collections::HashMap;

use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use super::robot::RobotLimits;
use super::shapes::Material;
use super::world::World;
use crate::scene::Label;

/// Whether the robot can drive over a point of `material` at `p`.
pub fn ground_truth(world: &World, limits: &RobotLimits, material: Material, p: [f32; 3]) -> Label {
    match material {
        Material::Terrain | Material::Trail | Material::Grass | Material::Pebble => {
            let steep = world.slope_deg(p[0], p[1]) > limits.max_slope_deg;
            if steep || blocked_overhead(world, limits, p[0], p[1]) {
                Label::Negative
            } else {
                Label::Positive
            }
        }
        Material::Rock | Material::Trunk | Material::Canopy | Material::Bush | Material::Log => {
            Label::Negative
        }
    }
}

/// Whether something other than a pebble fills the space between the
/// robot's clearance and its height above the ground at `(x, y)`.
fn blocked_overhead(world: &World, limits: &RobotLimits, x: f32, y: f32) -> bool {
    let g = world.height.sample(x, y);
    let (lo_band, hi_band) = (g + limits.clearance_m, g + limits.height_m);
    world.object_grid.at(x, y).iter().any(|&k| {
        let o = &world.objects[k as usize];
        o.material != Material::Pebble
            && o.shape
                .vertical_span(x, y)
                .is_some_and(|(lo, hi)| lo < hi_band && hi > lo_band)
    })
}

/// Cell size of the boundary test, and how many cells away the other class
/// must be for a point to count as evident.
const EVIDENT_CELL_M: f32 = 0.4;
const EVIDENT_CELLS: i32 = 2;

/// Points whose neighbourhood (about 0.8 m) holds only their own class.
pub fn evident(positions: &[[f32; 3]], truth: &[Label]) -> Vec<bool> {
    let Some((lo, hi)) = crate::scene::bounds(positions) else {
        return Vec::new();
    };
    // A dense grid of class masks; cells grow if the scene is huge.
    let mut cell = EVIDENT_CELL_M;
    let dims = |cell: f32| [0, 1, 2].map(|a| ((hi[a] - lo[a]) / cell) as usize + 1);
    while dims(cell).iter().product::<usize>() > 1 << 26 {
        cell *= 2.0;
    }
    let n = dims(cell);
    let index = |p: &[f32; 3]| {
        let c = [0, 1, 2].map(|a| (((p[a] - lo[a]) / cell) as usize).min(n[a] - 1));
        (c[2] * n[1] + c[1]) * n[0] + c[0]
    };
    let mut mask = vec![0u8; n[0] * n[1] * n[2]];
    for (p, l) in positions.iter().zip(truth) {
        mask[index(p)] |= 1 << (*l as u8);
    }
    // Separable dilation: along x, then y, then z.
    let strides = [1, n[0], n[0] * n[1]];
    for axis in 0..3 {
        let src = mask.clone();
        let (stride, len) = (strides[axis], n[axis] as i64);
        for (i, m) in mask.iter_mut().enumerate() {
            let c = ((i / stride) % n[axis]) as i64;
            for d in -(EVIDENT_CELLS as i64)..=EVIDENT_CELLS as i64 {
                if d != 0 && (0..len).contains(&(c + d)) {
                    *m |= src[(i as i64 + d * stride as i64) as usize];
                }
            }
        }
    }
    positions
        .iter()
        .zip(truth)
        .map(|(p, l)| {
            let other = match l {
                Label::Positive => Label::Negative,
                Label::Negative => Label::Positive,
                Label::Unlabeled => return false,
            };
            mask[index(p)] & (1 << other as u8) == 0
        })
        .collect()
}

/// Support labels: brush strokes (spheres of 1.5 to 4 m) centred on evident
/// points, alternately of each class; inside a stroke only evident points
/// take their true label.
pub fn brush_support(positions: &[[f32; 3]], truth: &[Label], rng: &mut ChaCha8Rng) -> Vec<Label> {
    brush_support_where(positions, truth, &vec![true; positions.len()], rng)
}

/// [`brush_support`] where only points with `brushable` set may be brushed
/// (and strokes are centred on them).
pub fn brush_support_where(
    positions: &[[f32; 3]],
    truth: &[Label],
    brushable: &[bool],
    rng: &mut ChaCha8Rng,
) -> Vec<Label> {
    let evident: Vec<bool> = evident(positions, truth)
        .into_iter()
        .zip(brushable)
        .map(|(e, &b)| e && b)
        .collect();
    let mut by_class: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
    for (i, (&e, &l)) in evident.iter().zip(truth).enumerate() {
        match (e, l) {
            (true, Label::Positive) => by_class[0].push(i),
            (true, Label::Negative) => by_class[1].push(i),
            _ => {}
        }
    }
    let mut strokes: Vec<([f32; 3], f32)> = Vec::new();
    for class in &mut by_class {
        class.shuffle(rng);
        for &i in class.iter().take(30) {
            strokes.push((positions[i], rng.random_range(1.5..4.0)));
        }
    }
    let cell = 4.0f32;
    let key = |x: f32, y: f32| ((x / cell).floor() as i32, (y / cell).floor() as i32);
    let mut grid: HashMap<(i32, i32), Vec<usize>> = HashMap::new();
    for (s, (c, _)) in strokes.iter().enumerate() {
        let (kx, ky) = key(c[0], c[1]);
        for dy in -1..=1 {
            for dx in -1..=1 {
                grid.entry((kx + dx, ky + dy)).or_default().push(s);
            }
        }
    }
    positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if !evident[i] {
                return Label::Unlabeled;
            }
            let inside = grid.get(&key(p[0], p[1])).is_some_and(|ss| {
                ss.iter().any(|&s| {
                    let (c, r) = strokes[s];
                    (0..3).map(|a| (p[a] - c[a]).powi(2)).sum::<f32>() <= r * r
                })
            });
            if inside { truth[i] } else { Label::Unlabeled }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn boundary_points_are_not_evident() {
        // A row of positives meeting a row of negatives at x = 5.
        let positions: Vec<[f32; 3]> = (0..100)
            .map(|i| [i as f32 * 0.1 + 0.05, 0.0, 0.0])
            .collect();
        let truth: Vec<Label> = positions
            .iter()
            .map(|p| {
                if p[0] < 5.0 {
                    Label::Positive
                } else {
                    Label::Negative
                }
            })
            .collect();
        let e = evident(&positions, &truth);
        assert!(e[0] && e[99], "far points are evident");
        assert!(!e[49] && !e[50], "points at the boundary are not");
        let labels = brush_support(&positions, &truth, &mut ChaCha8Rng::seed_from_u64(1));
        for i in 0..100 {
            assert!(labels[i] == Label::Unlabeled || (e[i] && labels[i] == truth[i]));
        }
        assert!(labels.contains(&Label::Positive) && labels.contains(&Label::Negative));
    }
}
