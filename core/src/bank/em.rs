//! EM for a mixture of von Mises-Fisher components on the unit sphere
//! (shared concentration): the cluster centres that re-initialisation
//! ([`crate::bank::reinit`]) draws empty proxies from. Plain slices: the trainer
//! copies embeddings out of candle.

use rand::Rng;
use rayon::prelude::*;

use crate::product::product;

/// A mixture fit: `centres` holds `m` unit rows of `dim` values.
#[derive(Clone, Debug, PartialEq)]
pub struct Mixture {
    pub dim: usize,
    pub centres: Vec<f32>,
    pub weights: Vec<f32>,
}

impl Mixture {
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    pub fn centre(&self, m: usize) -> &[f32] {
        &self.centres[m * self.dim..(m + 1) * self.dim]
    }
}

/// Eight running sums, so the compiler keeps them in one vector register
/// (a single sum is a chain of dependent adds): EM's E-step is these dots.
pub(crate) fn dot(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut lanes = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..8 {
            lanes[l] += x[l] * y[l];
        }
    }
    lanes.iter().sum::<f32>() + tail
}

pub(crate) fn normalize(v: &mut [f32]) {
    let n = dot(v, v).sqrt();
    if n > 1e-12 {
        v.iter_mut().for_each(|x| *x /= n);
    }
}

/// Fits `m` components to the unit rows `x` (`n * dim`) by EM with
/// concentration `kappa`, from a farthest-first start. Fewer rows than
/// components: each row is a centre, repeated as needed.
pub fn fit(
    x: &[f32],
    dim: usize,
    m: usize,
    iterations: usize,
    kappa: f32,
    rng: &mut impl Rng,
) -> Mixture {
    let n = x.len() / dim;
    let row = |i: usize| &x[i * dim..(i + 1) * dim];
    if n == 0 || m == 0 {
        return Mixture {
            dim,
            centres: Vec::new(),
            weights: Vec::new(),
        };
    }
    // Farthest-first start: a random row, then each next the row least
    // similar to its nearest chosen centre.
    let mut chosen = vec![rng.random_range(0..n)];
    let mut best_sim: Vec<f32> = (0..n).map(|i| dot(row(i), row(chosen[0]))).collect();
    while chosen.len() < m.min(n) {
        let next = (0..n)
            .min_by(|&a, &b| best_sim[a].total_cmp(&best_sim[b]))
            .expect("n > 0");
        chosen.push(next);
        for (i, s) in best_sim.iter_mut().enumerate() {
            *s = s.max(dot(row(i), row(next)));
        }
    }
    let mut centres: Vec<f32> = (0..m)
        .flat_map(|c| row(chosen[c % chosen.len()]).to_vec())
        .collect();
    let mut weights = vec![1.0 / m as f32; m];
    for _ in 0..iterations {
        let (sums, mass) = expected_sums(x, dim, &centres, &weights, kappa);
        // M-step: mean directions and weights.
        for c in 0..m {
            if mass[c] > 1e-6 {
                let mut mu = sums[c * dim..(c + 1) * dim].to_vec();
                normalize(&mut mu);
                centres[c * dim..(c + 1) * dim].copy_from_slice(&mu);
            }
            weights[c] = mass[c] / n as f32;
        }
    }
    Mixture {
        dim,
        centres,
        weights,
    }
}

/// Rows a worker takes at once.
const CHUNK_ROWS: usize = 1024;

/// The E-step: `r_m = pi_m e^(kappa mu_m . x) / sum over m'` for every
/// row, `n * m` row-major. The dots are one product (`x C^T`), the
/// normalisation a row at a time.
fn e_step(x: &[f32], dim: usize, centres: &[f32], weights: &[f32], kappa: f32) -> Vec<f32> {
    let (n, m) = (x.len() / dim.max(1), weights.len());
    if n == 0 || m == 0 {
        return vec![0.0; n * m];
    }
    let mut resp = product((n, m, dim), x, (dim, 1), centres, (1, dim))
        .expect("x holds n rows and centres m, of dim values each");
    let log_weights: Vec<f32> = weights.iter().map(|w| w.max(1e-12).ln()).collect();
    resp.par_chunks_mut(CHUNK_ROWS * m).for_each(|rows| {
        for r in rows.chunks_exact_mut(m) {
            for (v, lw) in r.iter_mut().zip(&log_weights) {
                *v = lw + kappa * *v;
            }
            let top = r.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            let mut total = 0.0;
            for v in r.iter_mut() {
                *v = (*v - top).exp();
                total += *v;
            }
            r.iter_mut().for_each(|v| *v /= total);
        }
    });
    resp
}

/// The E-step over every row: per component the responsibility-weighted
/// sum of the rows (`m * dim`, the product `R^T x`) and the
/// responsibility mass (`m`).
fn expected_sums(
    x: &[f32],
    dim: usize,
    centres: &[f32],
    weights: &[f32],
    kappa: f32,
) -> (Vec<f32>, Vec<f32>) {
    let (n, m) = (x.len() / dim.max(1), weights.len());
    let resp = e_step(x, dim, centres, weights, kappa);
    let sums = product((m, dim, n), &resp, (1, m), x, (dim, 1))
        .expect("resp holds n rows of m, x n rows of dim");
    let mut mass = vec![0.0f32; m];
    for r in resp.chunks_exact(m.max(1)) {
        mass.iter_mut().zip(r).for_each(|(a, b)| *a += b);
    }
    (sums, mass)
}

/// Each row's responsibilities under `mixture` at concentration `kappa`,
/// `n * m` row-major.
pub fn responsibilities(x: &[f32], mixture: &Mixture, kappa: f32) -> Vec<f32> {
    e_step(x, mixture.dim, &mixture.centres, &mixture.weights, kappa)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Unit rows around the first `clusters` axes of `dim`.
    fn planted(
        clusters: usize,
        per: usize,
        dim: usize,
        noise: f32,
        rng: &mut ChaCha8Rng,
    ) -> Vec<f32> {
        let mut x = Vec::new();
        for c in 0..clusters {
            for _ in 0..per {
                let mut v: Vec<f32> = (0..dim).map(|_| rng.random_range(-noise..noise)).collect();
                v[c] += 1.0;
                normalize(&mut v);
                x.extend(v);
            }
        }
        x
    }

    #[test]
    fn the_laned_dot_is_the_plain_sum_within_rounding() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for n in [0, 1, 7, 8, 9, 32, 35, 130] {
            let a: Vec<f32> = (0..n).map(|_| rng.random::<f32>() - 0.5).collect();
            let b: Vec<f32> = (0..n).map(|_| rng.random::<f32>() - 0.5).collect();
            let plain: f64 = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (*x as f64) * (*y as f64))
                .sum();
            assert!((dot(&a, &b) as f64 - plain).abs() < 1e-5, "n {n}");
        }
        assert_eq!(dot(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0, 7.0]), 32.0);
    }

    #[test]
    fn the_e_step_is_each_rows_softmax_of_weighted_dots() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (n, m, dim, kappa) = (2500, 7, 5, 20.0);
        let unit = |rng: &mut ChaCha8Rng, rows: usize| {
            let mut v: Vec<f32> = (0..rows * dim).map(|_| rng.random::<f32>() - 0.5).collect();
            v.chunks_mut(dim).for_each(normalize);
            v
        };
        let (x, centres) = (unit(&mut rng, n), unit(&mut rng, m));
        let weights = [0.3, 0.2, 0.1, 0.1, 0.1, 0.15, 0.05];
        let resp = e_step(&x, dim, &centres, &weights, kappa);
        let (sums, mass) = expected_sums(&x, dim, &centres, &weights, kappa);
        let mut want_sums = vec![0.0f64; m * dim];
        let mut want_mass = vec![0.0f64; m];
        for (i, xi) in x.chunks(dim).enumerate() {
            let e: Vec<f64> = (0..m)
                .map(|c| {
                    let d: f64 = (0..dim)
                        .map(|j| xi[j] as f64 * centres[c * dim + j] as f64)
                        .sum();
                    weights[c] as f64 * (kappa as f64 * d).exp()
                })
                .collect();
            let total: f64 = e.iter().sum();
            for c in 0..m {
                let r = e[c] / total;
                assert!((resp[i * m + c] as f64 - r).abs() < 1e-5);
                want_mass[c] += r;
                for j in 0..dim {
                    want_sums[c * dim + j] += r * xi[j] as f64;
                }
            }
        }
        for c in 0..m {
            assert!((mass[c] as f64 - want_mass[c]).abs() < 1e-2 * want_mass[c].max(1.0));
        }
        for (a, b) in sums.iter().zip(&want_sums) {
            assert!((*a as f64 - b).abs() < 1e-2);
        }
    }

    #[test]
    fn em_recovers_planted_clusters() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let x = planted(3, 200, 8, 0.15, &mut rng);
        let mix = fit(&x, 8, 3, 20, 20.0, &mut rng);
        assert_eq!(mix.len(), 3);
        let mut found = [false; 3];
        for m in 0..3 {
            let c = mix.centre(m);
            assert!((dot(c, c) - 1.0).abs() < 1e-4, "unit centres");
            let (axis, &v) = c
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .unwrap();
            assert!(v > 0.99, "centre {m} sits on an axis: {c:?}");
            found[axis] = true;
        }
        assert_eq!(found, [true; 3], "every planted cluster has a centre");
        for w in &mix.weights {
            assert!((w - 1.0 / 3.0).abs() < 0.02, "weights {:?}", mix.weights);
        }
    }

    #[test]
    fn few_rows_become_the_centres() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let x = [1.0, 0.0, 0.0, 1.0];
        let mix = fit(&x, 2, 3, 5, 10.0, &mut rng);
        assert_eq!(mix.len(), 3);
        assert!(fit(&[], 2, 3, 5, 10.0, &mut rng).is_empty());
    }
}
