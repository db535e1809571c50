//! EM for a mixture of von Mises-Fisher components on the unit sphere
//! (shared concentration): the cluster centres that re-initialisation
//! ([`crate::bank::reinit`]) draws empty proxies from. Plain slices: the trainer
//! copies embeddings out of candle.

use rand::Rng;
use rayon::prelude::*;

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

pub(crate) fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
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

/// Rows a worker takes at once; fixed, so the sums (added in chunk order)
/// are the same on any number of threads.
const CHUNK_ROWS: usize = 1024;

/// The E-step's responsibilities of the components for row `xi`, written
/// into `resp`: `r_m = pi_m e^(kappa mu_m . x) / sum over m'`.
fn responsibility(xi: &[f32], centres: &[f32], weights: &[f32], kappa: f32, resp: &mut [f32]) {
    let dim = xi.len();
    for (c, r) in resp.iter_mut().enumerate() {
        *r = weights[c].max(1e-12).ln() + kappa * dot(&centres[c * dim..(c + 1) * dim], xi);
    }
    let top = resp.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut total = 0.0;
    for r in resp.iter_mut() {
        *r = (*r - top).exp();
        total += *r;
    }
    resp.iter_mut().for_each(|r| *r /= total);
}

/// The E-step over every row: per component the responsibility-weighted
/// sum of the rows (`m * dim`) and the responsibility mass (`m`).
fn expected_sums(
    x: &[f32],
    dim: usize,
    centres: &[f32],
    weights: &[f32],
    kappa: f32,
) -> (Vec<f32>, Vec<f32>) {
    let m = weights.len();
    let partial: Vec<(Vec<f32>, Vec<f32>)> = x
        .par_chunks(CHUNK_ROWS * dim)
        .map(|rows| {
            let mut sums = vec![0.0f32; m * dim];
            let mut mass = vec![0.0f32; m];
            let mut resp = vec![0.0f32; m];
            for xi in rows.chunks_exact(dim) {
                responsibility(xi, centres, weights, kappa, &mut resp);
                for (c, &w) in resp.iter().enumerate() {
                    mass[c] += w;
                    for (s, v) in sums[c * dim..(c + 1) * dim].iter_mut().zip(xi) {
                        *s += w * v;
                    }
                }
            }
            (sums, mass)
        })
        .collect();
    let mut sums = vec![0.0f32; m * dim];
    let mut mass = vec![0.0f32; m];
    for (s, w) in partial {
        sums.iter_mut().zip(s).for_each(|(a, b)| *a += b);
        mass.iter_mut().zip(w).for_each(|(a, b)| *a += b);
    }
    (sums, mass)
}

/// Each row's responsibilities under `mixture` at concentration `kappa`,
/// `n * m` row-major.
pub fn responsibilities(x: &[f32], mixture: &Mixture, kappa: f32) -> Vec<f32> {
    let (dim, m) = (mixture.dim, mixture.len());
    let mut out = vec![0.0f32; x.len() / dim.max(1) * m];
    if m == 0 {
        return out;
    }
    out.par_chunks_mut(CHUNK_ROWS * m)
        .zip(x.par_chunks(CHUNK_ROWS * dim))
        .for_each(|(resp, rows)| {
            for (r, xi) in resp.chunks_exact_mut(m).zip(rows.chunks_exact(dim)) {
                responsibility(xi, &mixture.centres, &mixture.weights, kappa, r);
            }
        });
    out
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
