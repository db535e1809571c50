//! MPTI's label propagation (Zhou et al., NeurIPS 2003, as Zhao et al.
//! use it): a kNN graph over prototypes and query embeddings, Gaussian
//! affinities `A = G + G^T`, `S = D^-1/2 A D^-1/2`, and
//! `Z = (I - alpha S)^-1 Y`, solved by conjugate gradients (`I - alpha S`
//! is symmetric positive definite for `alpha < 1`), one class at a time.
//!
//! Training differentiates through the solve without unrolling it: for a
//! loss `L(Z)` with `G = dL/dZ`, `dL/dS_ij = alpha U_i . Z_j` where
//! `U = (I - alpha S)^-1 G` (the implicit function theorem), so a second
//! solve and a surrogate `alpha sum_ij S_ij(x) U_i . Z_j` give the exact
//! gradient with respect to the node features.

use candle_core::{D, Result, Tensor};
use serde::{Deserialize, Serialize};

/// The graph and the solve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PropagationConfig {
    /// Neighbours of each node in the kNN graph (MPTI: 200, on 2,048-point
    /// blocks; fewer here, on patches of several thousand points).
    pub neighbours: usize,
    /// Width of the Gaussian affinity `exp(-|x_i - x_j|^2 / (2 sigma^2))`.
    pub sigma: f32,
    /// `alpha`: how far labels spread (MPTI: 0.99).
    pub alpha: f32,
    /// Conjugate-gradient iterations at most, per class.
    pub max_iterations: usize,
    /// The solve stops when the residual is this share of the right side.
    pub tolerance: f32,
}

impl Default for PropagationConfig {
    fn default() -> PropagationConfig {
        PropagationConfig {
            neighbours: 32,
            sigma: 1.0,
            alpha: 0.99,
            max_iterations: 300,
            tolerance: 1e-5,
        }
    }
}

/// The kNN graph of `n` nodes: each node's `k` nearest others (directed
/// edges `src -> dst`) and the symmetric normalised matrix `S` they make.
#[derive(Clone, Debug)]
pub struct Graph {
    pub n: usize,
    pub src: Vec<u32>,
    pub dst: Vec<u32>,
    /// `S` in compressed rows: row `i`'s entries at `offsets[i]..offsets[i + 1]`.
    offsets: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<f32>,
}

/// Rows of `dim` values per block of the brute-force search.
const BLOCK: usize = 512;

impl Graph {
    /// The graph of `nodes` (`dim` values each): brute-force nearest
    /// neighbours by a matrix product a block of rows at a time.
    pub fn knn(nodes: &[f32], dim: usize, config: &PropagationConfig) -> Result<Graph> {
        let n = nodes.len() / dim.max(1);
        let k = config.neighbours.min(n.saturating_sub(1));
        let all = Tensor::from_slice(nodes, (n, dim), &candle_core::Device::Cpu)?;
        let norms: Vec<f32> = nodes
            .chunks_exact(dim)
            .map(|r| r.iter().map(|v| v * v).sum())
            .collect();
        let (mut src, mut dst) = (Vec::with_capacity(n * k), Vec::with_capacity(n * k));
        let mut row: Vec<(f32, u32)> = Vec::with_capacity(n);
        for start in (0..n).step_by(BLOCK) {
            let b = BLOCK.min(n - start);
            let dots = all
                .narrow(0, start, b)?
                .matmul(&all.t()?)?
                .to_vec2::<f32>()?;
            for (r, dots) in dots.iter().enumerate() {
                let i = start + r;
                row.clear();
                row.extend(
                    dots.iter()
                        .enumerate()
                        .filter(|&(j, _)| j != i)
                        .map(|(j, &d)| ((norms[i] + norms[j] - 2.0 * d).max(0.0), j as u32)),
                );
                if k == 0 {
                    continue;
                }
                row.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                for &(_, j) in &row[..k] {
                    src.push(i as u32);
                    dst.push(j);
                }
            }
        }
        let weight = gaussian(nodes, dim, &src, &dst, config.sigma);
        Ok(Graph::from_edges(n, src, dst, &weight))
    }

    /// `S` from directed edges and their affinities: each edge adds its
    /// weight to `A_ij` and to `A_ji`.
    fn from_edges(n: usize, src: Vec<u32>, dst: Vec<u32>, weight: &[f32]) -> Graph {
        let mut degree = vec![0.0f32; n];
        let mut count = vec![0usize; n + 1];
        for (e, (&i, &j)) in src.iter().zip(&dst).enumerate() {
            degree[i as usize] += weight[e];
            degree[j as usize] += weight[e];
            count[i as usize + 1] += 1;
            count[j as usize + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let offsets = count.clone();
        let isd: Vec<f32> = degree
            .iter()
            .map(|d| 1.0 / (d + f32::EPSILON).sqrt())
            .collect();
        let mut cols = vec![0u32; offsets[n]];
        let mut vals = vec![0.0f32; offsets[n]];
        let mut fill = count;
        for (e, (&i, &j)) in src.iter().zip(&dst).enumerate() {
            let s = weight[e] * isd[i as usize] * isd[j as usize];
            for (a, b) in [(i, j), (j, i)] {
                let at = fill[a as usize];
                cols[at] = b;
                vals[at] = s;
                fill[a as usize] += 1;
            }
        }
        Graph {
            n,
            src,
            dst,
            offsets,
            cols,
            vals,
        }
    }

    /// `out = x - alpha S x` for one column `x`.
    fn apply(&self, alpha: f32, x: &[f32], out: &mut [f32]) {
        for i in 0..self.n {
            let range = self.offsets[i]..self.offsets[i + 1];
            let sx: f32 = self.cols[range.clone()]
                .iter()
                .zip(&self.vals[range])
                .map(|(&j, &s)| s * x[j as usize])
                .sum();
            out[i] = x[i] - alpha * sx;
        }
    }

    /// `(I - alpha S)^-1 y` for `y` of `n` rows of `classes` values.
    pub fn solve(&self, y: &[f32], classes: usize, config: &PropagationConfig) -> Vec<f32> {
        let n = self.n;
        let mut z = vec![0.0f32; n * classes];
        let (mut b, mut x, mut r, mut p, mut ap) = (
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
            vec![0.0; n],
        );
        let dot = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f32>();
        for c in 0..classes {
            for i in 0..n {
                b[i] = y[i * classes + c];
            }
            let stop = config.tolerance * dot(&b, &b).sqrt();
            // From x = b: the first term of the Neumann series.
            x.copy_from_slice(&b);
            self.apply(config.alpha, &x, &mut ap);
            for i in 0..n {
                r[i] = b[i] - ap[i];
            }
            p.copy_from_slice(&r);
            let mut rr = dot(&r, &r);
            for _ in 0..config.max_iterations {
                if rr.sqrt() <= stop {
                    break;
                }
                self.apply(config.alpha, &p, &mut ap);
                let step = rr / dot(&p, &ap).max(f32::MIN_POSITIVE);
                for i in 0..n {
                    x[i] += step * p[i];
                    r[i] -= step * ap[i];
                }
                let next = dot(&r, &r);
                let beta = next / rr;
                rr = next;
                for i in 0..n {
                    p[i] = r[i] + beta * p[i];
                }
            }
            for i in 0..n {
                z[i * classes + c] = x[i];
            }
        }
        z
    }
}

/// `exp(-|x_i - x_j|^2 / (2 sigma^2))` of each edge.
fn gaussian(nodes: &[f32], dim: usize, src: &[u32], dst: &[u32], sigma: f32) -> Vec<f32> {
    let row = |i: u32| &nodes[i as usize * dim..(i as usize + 1) * dim];
    src.iter()
        .zip(dst)
        .map(|(&i, &j)| (-super::prototypes::dist2(row(i), row(j)) / (2.0 * sigma * sigma)).exp())
        .collect()
}

/// Propagated scores `Z` (`n` rows of `classes`) of `nodes` whose first
/// rows carry the labels `y` (one-hot rows; the rest start at zero).
pub fn propagate(
    nodes: &[f32],
    dim: usize,
    y: &[f32],
    classes: usize,
    config: &PropagationConfig,
) -> Result<Vec<f32>> {
    let graph = Graph::knn(nodes, dim, config)?;
    let n = graph.n;
    let mut full = vec![0.0f32; n * classes];
    full[..y.len().min(n * classes)].copy_from_slice(&y[..y.len().min(n * classes)]);
    Ok(graph.solve(&full, classes, config))
}

/// MPTI's loss, the mean cross-entropy of `softmax(Z_i)` against the
/// class of each target node, as a tensor whose value is the loss and
/// whose gradient with respect to `nodes` (`(n, dim)`, on the graph) is
/// exact. `y`: one-hot rows of the labelled nodes, first. Returns the
/// tensor and `Z`.
pub fn propagation_loss(
    nodes: &Tensor,
    y: &[f32],
    classes: usize,
    targets: &[(u32, usize)],
    config: &PropagationConfig,
) -> Result<(Tensor, Vec<f32>)> {
    let (n, dim) = nodes.dims2()?;
    let values = nodes.detach().flatten_all()?.to_vec1::<f32>()?;
    let graph = Graph::knn(&values, dim, config)?;
    let mut full = vec![0.0f32; n * classes];
    full[..y.len()].copy_from_slice(y);
    let z = graph.solve(&full, classes, config);
    let zero = Tensor::zeros((), nodes.dtype(), nodes.device())?;
    if targets.is_empty() {
        return Ok((zero, z));
    }
    // G = dL/dZ: (softmax - one-hot) / m on the target rows.
    let m = targets.len() as f32;
    let mut g = vec![0.0f32; n * classes];
    let mut loss = 0.0f64;
    for &(i, class) in targets {
        let row = &z[i as usize * classes..(i as usize + 1) * classes];
        let top = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let sum: f32 = row.iter().map(|v| (v - top).exp()).sum();
        loss -= f64::from(row[class] - top - sum.ln());
        for (c, v) in row.iter().enumerate() {
            let p = (v - top).exp() / sum;
            g[i as usize * classes + c] += (p - (c == class) as u8 as f32) / m;
        }
    }
    loss /= f64::from(m);
    let u = graph.solve(&g, classes, config);
    // The surrogate over the directed edges: each adds S_e to S_ij and S_ji.
    let device = nodes.device();
    let weights: Vec<f32> = graph
        .src
        .iter()
        .zip(&graph.dst)
        .map(|(&i, &j)| {
            let (i, j) = (i as usize * classes, j as usize * classes);
            (0..classes)
                .map(|c| u[i + c] * z[j + c] + u[j + c] * z[i + c])
                .sum::<f32>()
                * config.alpha
        })
        .collect();
    let e = graph.src.len();
    let src = Tensor::from_slice(&graph.src, e, device)?;
    let dst = Tensor::from_slice(&graph.dst, e, device)?;
    let diff = (nodes.index_select(&src, 0)? - nodes.index_select(&dst, 0)?)?;
    let sigma2 = 2.0 * f64::from(config.sigma) * f64::from(config.sigma);
    let affinity = (diff.sqr()?.sum(D::Minus1)? / -sigma2)?.exp()?;
    let degree = Tensor::zeros(n, nodes.dtype(), device)?
        .index_add(&src, &affinity, 0)?
        .index_add(&dst, &affinity, 0)?;
    let norm = (degree.index_select(&src, 0)? * degree.index_select(&dst, 0)?)?
        .affine(1.0, f64::from(f32::EPSILON))?
        .sqrt()?;
    let s = (affinity / norm)?;
    let surrogate = (s * Tensor::from_vec(weights, e, device)?)?.sum_all()?;
    let value = Tensor::new(loss as f32, device)?;
    Ok((((surrogate.clone() - surrogate.detach())? + value)?, z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{Device, Var};

    /// `(I - alpha S)^-1 y` by Gaussian elimination on the dense matrix.
    fn dense_solve(graph: &Graph, y: &[f32], classes: usize, alpha: f64) -> Vec<f64> {
        let n = graph.n;
        let mut m = vec![vec![0.0f64; n + classes]; n];
        for i in 0..n {
            m[i][i] = 1.0;
            for at in graph.offsets[i]..graph.offsets[i + 1] {
                m[i][graph.cols[at] as usize] -= alpha * f64::from(graph.vals[at]);
            }
            for c in 0..classes {
                m[i][n + c] = f64::from(y[i * classes + c]);
            }
        }
        for col in 0..n {
            let pivot = (col..n)
                .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
                .unwrap();
            m.swap(col, pivot);
            for r in 0..n {
                if r != col {
                    let f = m[r][col] / m[col][col];
                    let pivot_row = m[col].clone();
                    for (x, p) in m[r].iter_mut().zip(&pivot_row).skip(col) {
                        *x -= f * p;
                    }
                }
            }
        }
        (0..n * classes)
            .map(|k| m[k / classes][n + k % classes] / m[k / classes][k / classes])
            .collect()
    }

    fn nodes(n: usize, dim: usize) -> Vec<f32> {
        // Seeded uniform points: no two distances tie, so small steps keep
        // the kNN graph.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        (0..n * dim).map(|_| rng.random_range(-1.0..1.0)).collect()
    }

    #[test]
    fn the_graph_links_each_node_to_its_nearest_others_symmetrically() {
        // Four points on a line: 0, 1, 3, 7.
        let xs = [0.0, 1.0, 3.0, 7.0];
        let config = PropagationConfig {
            neighbours: 1,
            ..PropagationConfig::default()
        };
        let g = Graph::knn(&xs, 1, &config).unwrap();
        assert_eq!(g.src, vec![0, 1, 2, 3]);
        assert_eq!(g.dst, vec![1, 0, 1, 2]);
        // A = G + G^T: A_01 = 2 g(1); S is symmetric.
        let s = |i: usize, j: u32| -> f32 {
            (g.offsets[i]..g.offsets[i + 1])
                .filter(|&a| g.cols[a] == j)
                .map(|a| g.vals[a])
                .sum()
        };
        let w = |d: f32| (-d * d / 2.0).exp();
        let deg = [2.0 * w(1.0), 2.0 * w(1.0) + w(2.0), w(2.0) + w(4.0), w(4.0)];
        assert!((s(0, 1) - 2.0 * w(1.0) / (deg[0] * deg[1]).sqrt()).abs() < 1e-6);
        for i in 0..4 {
            for j in 0..4u32 {
                assert!((s(i, j) - s(j as usize, i as u32)).abs() < 1e-7);
            }
        }
    }

    #[test]
    fn conjugate_gradients_match_a_dense_solve() {
        let (n, dim, classes) = (40, 3, 2);
        let x = nodes(n, dim);
        let config = PropagationConfig {
            neighbours: 5,
            tolerance: 1e-7,
            max_iterations: 1000,
            ..PropagationConfig::default()
        };
        let graph = Graph::knn(&x, dim, &config).unwrap();
        let mut y = vec![0.0f32; n * classes];
        y[0] = 1.0;
        y[classes + 1] = 1.0;
        let z = graph.solve(&y, classes, &config);
        let dense = dense_solve(&graph, &y, classes, f64::from(config.alpha));
        let scale = dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in z.iter().zip(&dense) {
            assert!((f64::from(*a) - b).abs() < 1e-3 * scale, "{a} against {b}");
        }
        // Labels spread: the labelled nodes' classes win near them.
        assert!(z[0] > z[1] && z[classes + 1] > z[classes]);
    }

    /// The loss through the dense solve, in f64, for finite differences.
    fn dense_loss(
        x: &[f32],
        dim: usize,
        y: &[f32],
        targets: &[(u32, usize)],
        config: &PropagationConfig,
    ) -> f64 {
        let graph = Graph::knn(x, dim, config).unwrap();
        let classes = 2;
        let mut full = vec![0.0f32; graph.n * classes];
        full[..y.len()].copy_from_slice(y);
        let z = dense_solve(&graph, &full, classes, f64::from(config.alpha));
        let mut loss = 0.0;
        for &(i, c) in targets {
            let row = &z[i as usize * classes..(i as usize + 1) * classes];
            let lse = (row[0].exp() + row[1].exp()).ln();
            loss += lse - row[c];
        }
        loss / targets.len() as f64
    }

    #[test]
    fn the_gradient_through_the_solve_matches_finite_differences() {
        let (n, dim) = (12, 3);
        let x = nodes(n, dim);
        let config = PropagationConfig {
            neighbours: 4,
            sigma: 0.7,
            alpha: 0.9,
            tolerance: 1e-7,
            max_iterations: 1000,
        };
        let y = [1.0, 0.0, 0.0, 1.0];
        let targets = [(5u32, 0usize), (8, 1), (11, 0)];
        let var = Var::from_slice(&x, (n, dim), &Device::Cpu).unwrap();
        let (loss, _) = propagation_loss(var.as_tensor(), &y, 2, &targets, &config).unwrap();
        let value = f64::from(loss.to_scalar::<f32>().unwrap());
        assert!((value - dense_loss(&x, dim, &y, &targets, &config)).abs() < 1e-4);
        let grad = loss.backward().unwrap();
        let grad = grad
            .get(var.as_tensor())
            .unwrap()
            .flatten_all()
            .unwrap()
            .to_vec1::<f32>()
            .unwrap();
        // Small steps keep the kNN graph as it is.
        let h = 1e-3f32;
        let mut checked = 0;
        for k in 0..n * dim {
            let (mut up, mut down) = (x.clone(), x.clone());
            up[k] += h;
            down[k] -= h;
            if neighbour_sets(&up, dim, &config) != neighbour_sets(&down, dim, &config) {
                continue; // a near tie: the step changes the graph
            }
            checked += 1;
            let fd = (dense_loss(&up, dim, &y, &targets, &config)
                - dense_loss(&down, dim, &y, &targets, &config))
                / (2.0 * f64::from(h));
            assert!(
                (f64::from(grad[k]) - fd).abs() < 2e-3 * (1.0 + fd.abs()),
                "coordinate {k}: {} against {fd}",
                grad[k]
            );
        }
        assert!(checked >= n * dim * 3 / 4, "{checked} coordinates checked");
    }

    fn neighbour_sets(x: &[f32], dim: usize, config: &PropagationConfig) -> Vec<Vec<u32>> {
        let g = Graph::knn(x, dim, config).unwrap();
        g.dst
            .chunks(config.neighbours)
            .map(|c| {
                let mut c = c.to_vec();
                c.sort_unstable();
                c
            })
            .collect()
    }
}
