//! The raw geometry of a neighbourhood's pairs, which the local spatial
//! encoding encodes: for training's layers and the fused network alike.

use super::Encoding;
use crate::spatial::K;

/// The raw geometry of every pair (point `i`, its neighbour `j`),
/// row-major: `[dist, xyz_i - xyz_j]` (4 a pair) or with `xyz_i, xyz_j`
/// appended (10 a pair).
pub(crate) fn geometry_values(
    encoding: Encoding,
    xyz: &[[f32; 3]],
    neighbours: &[u32],
) -> Vec<f32> {
    let width = encoding.channels();
    let mut g = vec![0.0; neighbours.len() * width];
    for (row, (&j, out)) in neighbours.iter().zip(g.chunks_exact_mut(width)).enumerate() {
        pair_geometry(encoding, xyz[row / K], xyz[j as usize], out);
    }
    g
}

/// One pair's raw geometry into `g` (its first `encoding.channels()`
/// values), for [`geometry`] and the fused network alike.
#[inline(always)]
pub(crate) fn pair_geometry(encoding: Encoding, centre: [f32; 3], other: [f32; 3], g: &mut [f32]) {
    let rel = [0, 1, 2].map(|a| centre[a] - other[a]);
    g[0] = (rel[0] * rel[0] + rel[1] * rel[1] + rel[2] * rel[2]).sqrt();
    g[1..4].copy_from_slice(&rel);
    if encoding == Encoding::WithGlobal {
        g[4..7].copy_from_slice(&centre);
        g[7..10].copy_from_slice(&other);
    }
}
