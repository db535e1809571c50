//! Seeded value noise and fractal sums of it, for terrain and patches.

/// A 32-bit hash of a lattice point and a seed (integer avalanche).
pub fn hash3(x: i32, y: i32, seed: u64) -> u32 {
    let mut h = (x as u32 as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
        ^ (y as u32 as u64).wrapping_mul(0xc2b2_ae3d_27d4_eb4f)
        ^ seed.wrapping_mul(0x1656_67b1_9e37_79f9);
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    h ^= h >> 33;
    h as u32
}

/// A uniform value in [0, 1) from a 64-bit key.
pub fn unit(key: u64) -> f32 {
    let mut h = key.wrapping_add(0x9e37_79b9_7f4a_7c15);
    h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^= h >> 31;
    (h >> 40) as f32 / (1u64 << 24) as f32
}

fn lattice(x: i32, y: i32, seed: u64) -> f32 {
    hash3(x, y, seed) as f32 / u32::MAX as f32 * 2.0 - 1.0
}

fn smooth(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Value noise in [-1, 1] with features about `1 / frequency` apart.
pub fn value(x: f32, y: f32, seed: u64) -> f32 {
    let (xf, yf) = (x.floor(), y.floor());
    let (xi, yi) = (xf as i32, yf as i32);
    let (tx, ty) = (smooth(x - xf), smooth(y - yf));
    let a = lattice(xi, yi, seed);
    let b = lattice(xi + 1, yi, seed);
    let c = lattice(xi, yi + 1, seed);
    let d = lattice(xi + 1, yi + 1, seed);
    let top = a + (b - a) * tx;
    let bottom = c + (d - c) * tx;
    top + (bottom - top) * ty
}

/// A fractal sum of `octaves` value noises starting at `wavelength_m`, each
/// octave half the wavelength and `gain` the amplitude of the one before.
/// Roughly in [-1, 1].
pub fn fbm(x: f32, y: f32, wavelength_m: f32, octaves: u32, gain: f32, seed: u64) -> f32 {
    let mut sum = 0.0;
    let mut norm = 0.0;
    let mut amp = 1.0;
    let mut freq = 1.0 / wavelength_m;
    for o in 0..octaves {
        sum += amp * value(x * freq, y * freq, seed.wrapping_add(o as u64 * 7919));
        norm += amp;
        amp *= gain;
        freq *= 2.0;
    }
    sum / norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_bounded_continuous_and_seeded() {
        let mut max: f32 = 0.0;
        for i in 0..2000 {
            let x = i as f32 * 0.137;
            let v = value(x, x * 0.5, 3);
            assert!((-1.0..=1.0).contains(&v));
            max = max.max(v.abs());
            let step = (value(x + 1e-3, x * 0.5, 3) - v).abs();
            assert!(step < 0.01, "jump {step} at {x}");
        }
        assert!(max > 0.5, "noise too flat: {max}");
        assert_ne!(value(0.5, 0.5, 1), value(0.5, 0.5, 2));
        assert_eq!(
            fbm(1.3, 2.7, 10.0, 4, 0.5, 9),
            fbm(1.3, 2.7, 10.0, 4, 0.5, 9)
        );
    }

    #[test]
    fn unit_is_in_range_and_spread() {
        let vals: Vec<f32> = (0..10_000).map(unit).collect();
        assert!(vals.iter().all(|v| (0.0..1.0).contains(v)));
        let mean = vals.iter().sum::<f32>() / vals.len() as f32;
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
    }
}
