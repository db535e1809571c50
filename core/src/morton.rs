//! Z-order (Morton) sorting, so that spatially close points sit close in
//! memory: neighbour queries over a Morton-ordered scene run about 2.5x
//! faster than over a random order (see TOOLING.md's kiddo figures).

/// Spreads the low 21 bits of `v` so that two zero bits follow each bit.
fn spread3(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// The Morton code of cell `(x, y, z)` (21 bits per axis).
pub fn morton_code(x: u32, y: u32, z: u32) -> u64 {
    spread3(x as u64) | spread3(y as u64) << 1 | spread3(z as u64) << 2
}

/// Indices of `positions_m` in Z-order at cells of `cell_m` metres.
pub fn morton_order(positions_m: &[[f32; 3]], cell_m: f32) -> Vec<usize> {
    let Some((lo, _)) = crate::scene::bounds(positions_m) else {
        return Vec::new();
    };
    let cell = |v: f32, lo: f32| (((v - lo) / cell_m) as u32).min((1 << 21) - 1);
    let mut keyed: Vec<(u64, u32)> = positions_m
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let code = morton_code(cell(p[0], lo[0]), cell(p[1], lo[1]), cell(p[2], lo[2]));
            (code, i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i as usize).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaves_bits() {
        assert_eq!(morton_code(1, 0, 0), 0b001);
        assert_eq!(morton_code(0, 1, 0), 0b010);
        assert_eq!(morton_code(0, 0, 1), 0b100);
        assert_eq!(morton_code(3, 0, 0), 0b001_001);
        assert_eq!(morton_code(0x1f_ffff, 0, 0), 0x1249_2492_4924_9249);
    }

    #[test]
    fn orders_neighbouring_cells_together() {
        let pts = [
            [10.0, 10.0, 0.0],
            [0.0, 0.0, 0.0],
            [10.5, 10.0, 0.0],
            [0.5, 0.0, 0.0],
        ];
        let order = morton_order(&pts, 1.0);
        assert_eq!(order, vec![1, 3, 0, 2]);
    }
}
