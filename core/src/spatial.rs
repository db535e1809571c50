//! Neighbourhoods for the backbone, computed outside autograd: k nearest
//! neighbours (kiddo), random down-sampling, nearest up-sampling, patches
//! (the N nearest points of a seed) and grid sub-sampling.

use std::num::NonZeroUsize;
use std::sync::atomic::{AtomicU32, Ordering};

use kiddo::SquaredEuclidean;
use rand::Rng;
use rand::seq::SliceRandom;
use rayon::prelude::*;

/// The k-d tree travlab uses everywhere: f32 points, u32 indices.
pub type Tree = kiddo::ImmutableKdTree<f32, 3>;

/// Neighbours per point at every layer (RandLA-Net's k).
pub const K: usize = 16;

/// A k-d tree over `points` (indices are positions in `points`).
pub fn tree(points: &[[f32; 3]]) -> Tree {
    Tree::new_from_slice(points).expect("scenes hold fewer than 2^32 points")
}

/// The `k` nearest points of `tree` to each query, nearest first, as a flat
/// row-major `queries.len() * k` table. A tree with fewer than `k` points
/// repeats its farthest neighbour. Queries run in parallel.
pub fn knn(tree: &Tree, queries: &[[f32; 3]], k: usize) -> Vec<u32> {
    let k = k.max(1);
    let out: Vec<AtomicU32> = (0..queries.len() * k).map(|_| AtomicU32::new(0)).collect();
    tree.query_batch(queries)
        .nearest_n::<SquaredEuclidean<f32>>(NonZeroUsize::new(k).expect("k >= 1"))
        .for_each(|i, found| {
            let row = &out[i * k..(i + 1) * k];
            let last = found.last().map_or(0, |r| r.item);
            for (j, slot) in row.iter().enumerate() {
                slot.store(found.get(j).map_or(last, |r| r.item), Ordering::Relaxed);
            }
        });
    out.into_iter().map(AtomicU32::into_inner).collect()
}

/// The nearest point of `tree` to each query (nearest up-sampling).
pub fn nearest(tree: &Tree, queries: &[[f32; 3]]) -> Vec<u32> {
    // kiddo's nearest-one search keeps no result collection: several times
    // faster than `knn(.., 1)` for the millions of points inference maps back.
    let out: Vec<AtomicU32> = (0..queries.len()).map(|_| AtomicU32::new(0)).collect();
    tree.query_batch(queries)
        .nearest_one::<SquaredEuclidean<f32>>()
        .for_each(|i, found| out[i].store(found.item, Ordering::Relaxed));
    out.into_iter().map(AtomicU32::into_inner).collect()
}

/// Queries per parallel task of [`nearest_coherent`]: fixed, so the result
/// does not depend on the number of threads.
const COHERENT_CHUNK: usize = 8192;

/// A point and its 16 nearest others: the row [`nearest_coherent`] tries
/// (8 others left 20 % of a scan's queries to the tree, 16 about 5 %).
const COHERENT_ROW: usize = K + 1;

/// Each point of a cloud with its 16 nearest others, nearest first (the
/// point itself first): for [`nearest_coherent`] and [`patch_neighbours`].
pub struct SceneRows(Vec<u32>);

impl SceneRows {
    pub fn new(tree: &Tree, points: &[[f32; 3]]) -> SceneRows {
        SceneRows(knn(tree, points, COHERENT_ROW))
    }

    fn len(&self) -> usize {
        self.0.len() / COHERENT_ROW
    }
}

/// The `K` nearest neighbours within a patch of each of its points, as
/// [`knn`] over the patch finds them: `members[j]` is point `j`'s index in
/// the cloud of `rows`, `points[j]` its position. A point whose `K` nearest
/// in the cloud all lie in the patch keeps them (they are its nearest in
/// any part of the cloud that holds them); the patch's own tree is asked
/// only for the rest, the points near its edge.
pub fn patch_neighbours(rows: &SceneRows, members: &[u32], points: &[[f32; 3]]) -> Vec<u32> {
    let mut local = vec![u32::MAX; rows.len()];
    for (j, &m) in members.iter().enumerate() {
        local[m as usize] = j as u32;
    }
    let mut out = vec![0u32; members.len() * K];
    let mut edge = Vec::new();
    for (j, (&m, row)) in members.iter().zip(out.chunks_exact_mut(K)).enumerate() {
        let scene = &rows.0[m as usize * COHERENT_ROW..][..K];
        for (slot, &n) in row.iter_mut().zip(scene) {
            *slot = local[n as usize];
        }
        if row.contains(&u32::MAX) {
            edge.push(j);
        }
    }
    if !edge.is_empty() {
        let t = tree(points);
        let at: Vec<[f32; 3]> = edge.iter().map(|&j| points[j]).collect();
        let found = knn(&t, &at, K);
        for (&j, nb) in edge.iter().zip(found.chunks_exact(K)) {
            out[j * K..(j + 1) * K].copy_from_slice(nb);
        }
    }
    out
}

/// The squared distance between two points.
pub(crate) fn dist2(a: [f32; 3], b: [f32; 3]) -> f32 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

/// Hops at most this often from a point to a nearer one of its row.
const COHERENT_HOPS: usize = 4;

/// The nearest of `points` to `q`, where a few hops from `p` to the nearest
/// of its row certify it (`None` where they do not).
fn walk(q: [f32; 3], mut p: u32, points: &[[f32; 3]], rows: &[u32], reach: &[f32]) -> Option<u32> {
    for _ in 0..COHERENT_HOPS {
        let i = p as usize;
        let (mut best, mut best_d2) = (p, dist2(q, points[i]));
        let from_p = best_d2.sqrt();
        for &j in &rows[i * COHERENT_ROW + 1..(i + 1) * COHERENT_ROW] {
            let d2 = dist2(q, points[j as usize]);
            if d2 < best_d2 {
                (best, best_d2) = (j, d2);
            }
        }
        // A hair of slack for the rounding of the three distances.
        if best_d2.sqrt() + from_p <= reach[i] * (1.0 - 1e-5) {
            return Some(best);
        }
        if best == p {
            return None;
        }
        p = best;
    }
    None
}

/// [`nearest`] for queries in a spatially coherent order (a scan's own
/// order, millions of points mapped back to a sub-sample of them): each
/// query first tries the previous query's answer `p` and its 16 nearest
/// others. No point outside that row lies nearer to `p` than `r`, the
/// farthest of them, so none lies nearer to the query than `r - |q - p|`;
/// where the best of the row is at least that near, it is the nearest.
/// Otherwise the query hops to that best and tries its row, and the tree is
/// asked only where a few hops certify nothing (about 5 % of a scan's
/// points; 2x faster than asking the tree for every point).
pub fn nearest_coherent(
    tree: &Tree,
    points: &[[f32; 3]],
    rows: &SceneRows,
    queries: &[[f32; 3]],
) -> Vec<u32> {
    let rows = &rows.0;
    let reach: Vec<f32> = points
        .iter()
        .zip(rows.chunks_exact(COHERENT_ROW))
        .map(|(&p, row)| dist2(p, points[row[COHERENT_ROW - 1] as usize]).sqrt())
        .collect();
    let mut out = vec![0u32; queries.len()];
    out.par_chunks_mut(COHERENT_CHUNK)
        .zip(queries.par_chunks(COHERENT_CHUNK))
        .for_each(|(out, queries)| {
            let mut last: Option<u32> = None;
            for (slot, &q) in out.iter_mut().zip(queries) {
                let certified = last.and_then(|p| walk(q, p, points, rows, &reach));
                *slot = certified.unwrap_or_else(|| {
                    tree.query(&q)
                        .nearest_one::<SquaredEuclidean<f32>>()
                        .execute()
                        .item
                });
                last = Some(*slot);
            }
        });
    out
}

/// The indices of the `n` points nearest to `seed` (a training patch),
/// nearest first.
pub fn patch(tree: &Tree, seed: [f32; 3], n: usize) -> Vec<u32> {
    let Some(n) = NonZeroUsize::new(n) else {
        return Vec::new();
    };
    tree.query(&seed)
        .nearest_n::<SquaredEuclidean<f32>>(n)
        .execute()
        .into_iter()
        .map(|r| r.item)
        .collect()
}

/// One point per occupied cell of `cell_m` (the first in input order), as
/// indices into `positions`, in input order.
pub fn grid_subsample(positions: &[[f32; 3]], cell_m: f32) -> Vec<u32> {
    let cell = |p: &[f32; 3]| {
        p.map(|v| ((v / cell_m).floor() as i64 + (1 << 20)).clamp(0, (1 << 21) - 1) as u64)
    };
    let (lo, hi) = positions
        .par_iter()
        .map(|p| {
            let c = cell(p);
            (c, c)
        })
        .reduce(
            || ([u64::MAX; 3], [0; 3]),
            |(lo, hi), (l, h)| {
                (
                    std::array::from_fn(|a| lo[a].min(l[a])),
                    std::array::from_fn(|a| hi[a].max(h[a])),
                )
            },
        );
    let span: [u64; 3] = std::array::from_fn(|a| (hi[a] + 1).saturating_sub(lo[a]));
    let bits = |v: u64| u64::BITS - v.leading_zeros();
    let index_bits = bits(positions.len() as u64);
    let cells = span[0]
        .checked_mul(span[1])
        .and_then(|v| v.checked_mul(span[2]));
    let mut kept: Vec<u32> = match cells {
        // A scene's cells and indices fit one u64: one key to sort, the
        // index in its low bits, so the first of a cell sorts first.
        Some(cells) if bits(cells) + index_bits <= u64::BITS => {
            let mut keys: Vec<u64> = positions
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let c = cell(p);
                    let code =
                        ((c[0] - lo[0]) * span[1] + (c[1] - lo[1])) * span[2] + (c[2] - lo[2]);
                    code << index_bits | i as u64
                })
                .collect();
            keys.par_sort_unstable();
            keys.dedup_by_key(|k| *k >> index_bits);
            let mask = (1u64 << index_bits) - 1;
            keys.into_iter().map(|k| (k & mask) as u32).collect()
        }
        _ => {
            let mut keyed: Vec<(u64, u32)> = positions
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let c = cell(p).map(|v| v as u32);
                    (crate::morton::morton_code(c[0], c[1], c[2]), i as u32)
                })
                .collect();
            // The pairs are distinct, so the order (and the first of each
            // cell) is the same however the sort splits the work.
            keyed.par_sort_unstable();
            keyed.dedup_by_key(|(code, _)| *code);
            keyed.into_iter().map(|(_, i)| i).collect()
        }
    };
    kept.par_sort_unstable();
    kept
}

/// The points of one layer of the backbone and the indices that connect it
/// to the next: RandLA-Net's `neigh_idx`, `sub_idx` and `interp_idx`.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    pub points: Vec<[f32; 3]>,
    /// `points.len() * K`: neighbours of each point within this layer.
    pub neighbours: Vec<u32>,
    /// `next.len() * K`: neighbours in this layer of each point of the next
    /// (the pooling neighbourhood).
    pub pool: Vec<u32>,
    /// `points.len()`: nearest point of the next layer (up-sampling).
    pub up: Vec<u32>,
}

/// The nearest point of the next layer (the first `next_len` points) to
/// each point of this one. The nearest of a point's own neighbours that
/// survives is that point (any nearer survivor would be a nearer
/// neighbour), so the tree is asked only when none of the `K` survives:
/// (1 - 1 / ratio)^K of the points, 1 % at ratio 4.
fn up_sample(
    points: &[[f32; 3]],
    neighbours: &[u32],
    next_len: usize,
    next_tree: &Tree,
) -> Vec<u32> {
    let mut up = vec![u32::MAX; points.len()];
    let mut missing = Vec::new();
    for (i, row) in neighbours.chunks_exact(K).enumerate() {
        match row.iter().find(|&&j| (j as usize) < next_len) {
            Some(&j) => up[i] = j,
            None => missing.push(points[i]),
        }
    }
    if !missing.is_empty() {
        let found = nearest(next_tree, &missing);
        for (slot, j) in up.iter_mut().filter(|u| **u == u32::MAX).zip(found) {
            *slot = j;
        }
    }
    up
}

/// Points of the layer after one of `len` points at `ratio`.
fn next_layer_len(len: usize, ratio: usize) -> usize {
    (len / ratio.max(1)).max(1).min(len)
}

/// `0..n` in random order: the shuffle a [`Pyramid`] of `n` points takes.
pub fn shuffled(n: usize, rng: &mut impl Rng) -> Vec<u32> {
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.shuffle(rng);
    order
}

/// `order` (as [`shuffled`] draws it) with the points each layer adds to
/// the next (the bottom layer, then each layer's points beyond the next
/// one's prefix) put in Z-order among themselves: every layer holds the
/// same points, so each point has the same neighbours, but neighbours lie
/// near each other in memory. The network's gathers run faster on it.
pub fn local_order(points: &[[f32; 3]], ratios: &[usize], order: Vec<u32>) -> Vec<u32> {
    let mut ends = vec![order.len()];
    for &ratio in ratios {
        let last = *ends.last().expect("not empty");
        ends.push(next_layer_len(last, ratio));
    }
    ends.push(0);
    let mut out = Vec::with_capacity(order.len());
    for run in ends.windows(2).rev() {
        let part = &order[run[1]..run[0]];
        let at: Vec<[f32; 3]> = part.iter().map(|&i| points[i as usize]).collect();
        out.extend(
            crate::morton::morton_order(&at, 0.01)
                .into_iter()
                .map(|j| part[j]),
        );
    }
    out
}

/// Neighbourhoods of a patch at every layer: the points are shuffled once,
/// so each layer is a random subset (a prefix) of the one before.
#[derive(Clone, Debug, PartialEq)]
pub struct Pyramid {
    /// The patch's points in shuffled order; `order[j]` is the input index
    /// of shuffled point `j`.
    pub order: Vec<u32>,
    pub layers: Vec<Layer>,
    /// The coarsest points, with their neighbours.
    pub bottom: Vec<[f32; 3]>,
    pub bottom_neighbours: Vec<u32>,
}

impl Pyramid {
    /// `ratios[l]` divides the points from layer `l` to `l + 1`.
    pub fn new(points: &[[f32; 3]], ratios: &[usize], rng: &mut impl Rng) -> Pyramid {
        Pyramid::with_order(points, ratios, shuffled(points.len(), rng))
    }

    /// The pyramid of the points in `order` (a permutation of their indices,
    /// as [`shuffled`] draws it).
    pub fn with_order(points: &[[f32; 3]], ratios: &[usize], order: Vec<u32>) -> Pyramid {
        let current: Vec<[f32; 3]> = order.iter().map(|&i| points[i as usize]).collect();
        let neighbours = knn(&tree(&current), &current, K);
        Pyramid::with_first_neighbours(current, ratios, order, neighbours)
    }

    /// [`Pyramid::with_order`] from the `K` nearest of each point in input
    /// order (`neighbours[i * K..]`, indices into `points`, as
    /// [`patch_neighbours`] finds them), renumbered rather than searched.
    pub fn with_input_neighbours(
        points: &[[f32; 3]],
        ratios: &[usize],
        order: Vec<u32>,
        neighbours: &[u32],
    ) -> Pyramid {
        let mut at = vec![0u32; order.len()];
        for (j, &i) in order.iter().enumerate() {
            at[i as usize] = j as u32;
        }
        let first = order.iter().map(|&i| points[i as usize]).collect();
        let renumbered = order
            .iter()
            .flat_map(|&i| {
                neighbours[i as usize * K..][..K]
                    .iter()
                    .map(|&n| at[n as usize])
            })
            .collect();
        Pyramid::with_first_neighbours(first, ratios, order, renumbered)
    }

    /// [`Pyramid::with_order`] from the first layer's points (the patch's
    /// points in `order`) and their neighbours, found already.
    pub fn with_first_neighbours(
        first: Vec<[f32; 3]>,
        ratios: &[usize],
        order: Vec<u32>,
        neighbours: Vec<u32>,
    ) -> Pyramid {
        let mut current = first;
        let mut current_neighbours = neighbours;
        let mut layers = Vec::with_capacity(ratios.len());
        for &ratio in ratios {
            let next_len = next_layer_len(current.len(), ratio);
            let next: Vec<[f32; 3]> = current[..next_len].to_vec();
            let next_tree = tree(&next);
            // The next layer is a prefix: its pooling neighbourhoods are the
            // first rows of this layer's table.
            let pool = current_neighbours[..next_len * K].to_vec();
            let up = up_sample(&current, &current_neighbours, next_len, &next_tree);
            let next_neighbours = knn(&next_tree, &next, K);
            layers.push(Layer {
                points: std::mem::replace(&mut current, next),
                neighbours: std::mem::replace(&mut current_neighbours, next_neighbours),
                pool,
                up,
            });
        }
        Pyramid {
            order,
            layers,
            bottom: current,
            bottom_neighbours: current_neighbours,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn grid_points(n: usize) -> Vec<[f32; 3]> {
        (0..n * n)
            .map(|i| [(i % n) as f32, (i / n) as f32, 0.0])
            .collect()
    }

    /// `n` random points in the unit square, `z` up to `height`.
    fn random_points(seed: u64, n: usize, height: f32) -> Vec<[f32; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| [rng.random(), rng.random(), rng.random::<f32>() * height])
            .collect()
    }

    /// Brute force, for checking.
    fn brute_knn(points: &[[f32; 3]], q: [f32; 3], k: usize) -> Vec<f32> {
        let mut d: Vec<f32> = points
            .iter()
            .map(|p| (0..3).map(|a| (p[a] - q[a]).powi(2)).sum())
            .collect();
        d.sort_by(f32::total_cmp);
        d.truncate(k);
        d
    }

    #[test]
    fn knn_matches_brute_force() {
        let pts = random_points(1, 2000, 0.2);
        let t = tree(&pts);
        let nn = knn(&t, &pts, K);
        assert_eq!(nn.len(), pts.len() * K);
        for i in [0, 17, 1999] {
            assert_eq!(nn[i * K], i as u32, "a point is its own nearest neighbour");
            let got: Vec<f32> = nn[i * K..(i + 1) * K]
                .iter()
                .map(|&j| {
                    (0..3)
                        .map(|a| (pts[j as usize][a] - pts[i][a]).powi(2))
                        .sum()
                })
                .collect();
            let want = brute_knn(&pts, pts[i], K);
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() < 1e-6, "{got:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn up_sampling_finds_the_nearest_survivor() {
        let pts = random_points(5, 3000, 0.1);
        let neighbours = knn(&tree(&pts), &pts, K);
        // Ratio 4 leaves some points with no surviving neighbour; ratio 40
        // leaves most.
        for next_len in [750, 75] {
            let up = up_sample(&pts, &neighbours, next_len, &tree(&pts[..next_len]));
            let d2 = |a: [f32; 3], b: [f32; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>();
            for (i, &u) in up.iter().enumerate() {
                let best = pts[..next_len]
                    .iter()
                    .map(|&q| d2(pts[i], q))
                    .fold(f32::INFINITY, f32::min);
                assert!((u as usize) < next_len);
                assert_eq!(d2(pts[i], pts[u as usize]), best, "point {i}");
            }
        }
    }

    #[test]
    fn local_order_keeps_every_layer_and_its_neighbourhoods() {
        let pts = random_points(8, 2000, 0.3);
        let order = shuffled(pts.len(), &mut ChaCha8Rng::seed_from_u64(9));
        let local = local_order(&pts, &[4, 4], order.clone());
        let (a, b) = (
            Pyramid::with_order(&pts, &[4, 4], order),
            Pyramid::with_order(&pts, &[4, 4], local),
        );
        // The same points at every layer, each with the same neighbours
        // (as input indices), and the same up-sampling.
        let ids = |p: &Pyramid, table: &[u32], row: usize| -> Vec<u32> {
            table[row * K..(row + 1) * K]
                .iter()
                .map(|&j| p.order[j as usize])
                .collect()
        };
        for l in 0..2 {
            let len = a.layers[l].points.len();
            assert_eq!(len, b.layers[l].points.len());
            let mut sa: Vec<u32> = a.order[..len].to_vec();
            let mut sb: Vec<u32> = b.order[..len].to_vec();
            sa.sort();
            sb.sort();
            assert_eq!(sa, sb, "layer {l} holds other points");
            let row_of = |p: &Pyramid, id: u32| p.order.iter().position(|&o| o == id).unwrap();
            for &id in &a.order[..len.min(50)] {
                let (ra, rb) = (row_of(&a, id), row_of(&b, id));
                assert_eq!(
                    ids(&a, &a.layers[l].neighbours, ra),
                    ids(&b, &b.layers[l].neighbours, rb)
                );
                assert_eq!(
                    a.order[a.layers[l].up[ra] as usize],
                    b.order[b.layers[l].up[rb] as usize]
                );
            }
        }
        // And nearer in memory: more neighbours lie within 64 rows.
        let near = |p: &Pyramid| -> f64 {
            let nb = &p.layers[0].neighbours;
            let close = nb
                .iter()
                .enumerate()
                .filter(|&(r, &j)| ((r / K) as i64 - j as i64).abs() < 64)
                .count();
            close as f64 / nb.len() as f64
        };
        assert!(near(&b) > 2.0 * near(&a), "{} vs {}", near(&b), near(&a));
    }

    #[test]
    fn coherent_nearest_is_the_nearest() {
        // A scan-like order (rows of a grid, a jump between them) and a few
        // queries far from every point.
        let points = random_points(4, 3000, 0.2);
        let t = tree(&points);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut queries: Vec<[f32; 3]> = (0..20_000)
            .map(|i| {
                let (x, y) = ((i % 200) as f32 / 200.0, (i / 200) as f32 / 100.0);
                [x, y, rng.random::<f32>() * 0.3]
            })
            .collect();
        queries.extend([[5.0, 5.0, 5.0], [-3.0, 0.5, 0.0], [0.5, 0.5, 0.1]]);
        let found = nearest_coherent(&t, &points, &SceneRows::new(&t, &points), &queries);
        let exact = nearest(&t, &queries);
        for ((q, &a), &b) in queries.iter().zip(&found).zip(&exact) {
            assert_eq!(dist2(*q, points[a as usize]), dist2(*q, points[b as usize]));
        }
        // Fewer points than a row holds.
        let few = random_points(6, 5, 0.1);
        let few_tree = tree(&few);
        let found = nearest_coherent(
            &few_tree,
            &few,
            &SceneRows::new(&few_tree, &few),
            &queries[..300],
        );
        let exact = nearest(&tree(&few), &queries[..300]);
        assert_eq!(found, exact);
    }

    /// A random cloud of `n` points, its rows, and the `size` points
    /// nearest to its point `centre`.
    fn cloud_patch(
        seed: u64,
        n: usize,
        centre: usize,
        size: usize,
    ) -> (Vec<[f32; 3]>, SceneRows, Vec<u32>) {
        let points = random_points(seed, n, 0.1);
        let t = tree(&points);
        let rows = SceneRows::new(&t, &points);
        let members = patch(&t, points[centre], size);
        (points, rows, members)
    }

    #[test]
    fn patch_neighbours_are_the_patch_knn() {
        let (points, rows, members) = cloud_patch(8, 4000, 10, 900);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let order = shuffled(members.len(), &mut rng);
        let members: Vec<u32> = order.iter().map(|&j| members[j as usize]).collect();
        let at: Vec<[f32; 3]> = members.iter().map(|&m| points[m as usize]).collect();
        let found = patch_neighbours(&rows, &members, &at);
        let exact = knn(&tree(&at), &at, K);
        let d = |j: usize, n: u32| dist2(at[j], at[n as usize]);
        let mut kept = 0;
        for (j, (a, b)) in found.chunks_exact(K).zip(exact.chunks_exact(K)).enumerate() {
            let (da, db): (Vec<f32>, Vec<f32>) =
                a.iter().zip(b).map(|(&x, &y)| (d(j, x), d(j, y))).unzip();
            assert_eq!(da, db, "point {j}");
            kept += usize::from(a.iter().all(|&n| {
                rows.0[members[j] as usize * COHERENT_ROW..][..K].contains(&members[n as usize])
            }));
        }
        // Most rows come from the cloud's table, not the patch's tree.
        assert!(kept > members.len() / 2, "{kept}");
    }

    #[test]
    fn a_patch_pyramid_from_the_clouds_rows_is_the_searched_one() {
        let (points, rows, members) = cloud_patch(9, 5000, 3, 1200);
        let at: Vec<[f32; 3]> = members.iter().map(|&m| points[m as usize]).collect();
        let order = shuffled(at.len(), &mut ChaCha8Rng::seed_from_u64(4));
        let found = patch_neighbours(&rows, &members, &at);
        let from_rows = Pyramid::with_input_neighbours(&at, &[4, 4], order.clone(), &found);
        assert_eq!(from_rows, Pyramid::with_order(&at, &[4, 4], order));
    }

    #[test]
    fn fewer_points_than_k_repeat_the_farthest() {
        let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
        let nn = knn(&tree(&pts), &pts[..1], 5);
        assert_eq!(nn, vec![0, 1, 2, 2, 2]);
    }

    #[test]
    fn patches_are_the_nearest_points() {
        let pts = grid_points(50);
        let p = patch(&tree(&pts), [10.2, 10.1, 0.0], 9);
        let mut xy: Vec<(i32, i32)> = p
            .iter()
            .map(|&i| (pts[i as usize][0] as i32, pts[i as usize][1] as i32))
            .collect();
        xy.sort();
        let want: Vec<(i32, i32)> = (9..=11)
            .flat_map(|x| (9..=11).map(move |y| (x, y)))
            .collect();
        assert_eq!(xy, want);
    }

    #[test]
    fn grid_subsample_keeps_one_point_per_cell() {
        let pts = vec![
            [0.01, 0.01, 0.0],
            [0.02, 0.03, 0.0],
            [0.5, 0.0, 0.0],
            [-0.01, 0.0, 0.0],
        ];
        assert_eq!(grid_subsample(&pts, 0.1), vec![0, 2, 3]);
    }

    #[test]
    fn grid_subsample_keeps_the_first_of_each_cell() {
        // A compact scene (one packed key) and one spread over the whole
        // cell range (the pairs' path), a NaN point in both.
        let compact = random_points(7, 5000, 0.3);
        let mut spread: Vec<[f32; 3]> =
            compact.iter().map(|p| p.map(|v| (v - 0.5) * 4e5)).collect();
        spread.extend_from_within(..);
        for (mut pts, cell_m) in [(compact, 0.05f32), (spread, 1.0)] {
            pts[17] = [f32::NAN, 0.0, 0.0];
            let mut first = std::collections::HashMap::new();
            for (i, p) in pts.iter().enumerate() {
                let c =
                    p.map(|v| ((v / cell_m).floor() as i64 + (1 << 20)).clamp(0, (1 << 21) - 1));
                first.entry(c).or_insert(i as u32);
            }
            let mut expect: Vec<u32> = first.into_values().collect();
            expect.sort_unstable();
            assert!(expect.len() > 100 && expect.len() < pts.len());
            assert_eq!(grid_subsample(&pts, cell_m), expect);
        }
    }

    #[test]
    fn pyramid_layers_shrink_by_their_ratio_and_link_up() {
        let pts = grid_points(64);
        let p = Pyramid::new(&pts, &[4, 4], &mut ChaCha8Rng::seed_from_u64(3));
        assert_eq!(p.layers.len(), 2);
        assert_eq!(p.layers[0].points.len(), 4096);
        assert_eq!(p.layers[1].points.len(), 1024);
        assert_eq!(p.bottom.len(), 256);
        for (l, layer) in p.layers.iter().enumerate() {
            let next_len = if l + 1 < p.layers.len() {
                p.layers[l + 1].points.len()
            } else {
                p.bottom.len()
            };
            assert_eq!(layer.neighbours.len(), layer.points.len() * K);
            assert_eq!(layer.pool.len(), next_len * K);
            assert_eq!(layer.up.len(), layer.points.len());
            assert!(layer.up.iter().all(|&u| (u as usize) < next_len));
            // The next layer's points are this layer's first points.
            let next = if l + 1 < p.layers.len() {
                &p.layers[l + 1].points
            } else {
                &p.bottom
            };
            assert_eq!(&layer.points[..next_len], &next[..]);
            // A point that survives up-samples to itself.
            assert_eq!(layer.up[0], 0);
        }
        // The order is a permutation of the input.
        let mut o = p.order.clone();
        o.sort();
        assert_eq!(o, (0..4096).collect::<Vec<u32>>());
        assert_eq!(p.layers[0].points[5], pts[p.order[5] as usize]);
    }
}
