//! EM for a mixture of von Mises-Fisher components on the unit sphere
//! (shared concentration), and the re-initialisation of empty proxies from
//! its centres. Plain slices: the trainer copies embeddings out of candle.

use rand::Rng;
use rand::seq::{IndexedRandom, SliceRandom};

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

fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn normalize(v: &mut [f32]) {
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
    let mut resp = vec![0.0f32; m];
    for _ in 0..iterations {
        let mut sums = vec![0.0f32; m * dim];
        let mut mass = vec![0.0f32; m];
        for i in 0..n {
            let xi = row(i);
            // E-step: log r_im = log pi_m + kappa mu_m . x_i, normalised.
            for (c, r) in resp.iter_mut().enumerate() {
                *r = weights[c].max(1e-12).ln() + kappa * dot(&centres[c * dim..(c + 1) * dim], xi);
            }
            let top = resp.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            let total: f32 = resp.iter().map(|r| (r - top).exp()).sum();
            for (c, r) in resp.iter().enumerate() {
                let w = (r - top).exp() / total;
                mass[c] += w;
                for (s, v) in sums[c * dim..(c + 1) * dim].iter_mut().zip(xi) {
                    *s += w * v;
                }
            }
        }
        // M-step: mean directions and weights.
        for c in 0..m {
            if mass[c] > 1e-6 {
                let mu = &mut sums[c * dim..(c + 1) * dim];
                normalize(mu);
                centres[c * dim..(c + 1) * dim].copy_from_slice(mu);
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

/// How empty proxies are re-initialised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reinit {
    /// Standard deviation of the Gaussian perturbation of a centre.
    pub sigma: f32,
    /// Empty proxies of a class take the centres in a random order, each
    /// centre once before any twice; else each draws one at random.
    pub share_centres: bool,
    /// A new proxy gets the mean norm of its class's proxies that stay,
    /// else norm 1.
    pub bank_scale: bool,
}

/// Re-initialises every proxy whose count is zero to a centre of its
/// class plus a small Gaussian perturbation (`reinit.sigma`), normalised,
/// then scaled as `reinit` says. `proxies` is `2K * dim`, positive first;
/// `centres[c]` the class-`c` mixture. Returns the ids changed.
pub fn reinit_empty(
    proxies: &mut [f32],
    counts: &[u64],
    centres: [&Mixture; 2],
    reinit: &Reinit,
    rng: &mut impl Rng,
) -> Vec<usize> {
    let per_class = counts.len() / 2;
    let dim = proxies.len() / counts.len();
    let mut changed = Vec::new();
    for (class, mixture) in centres.iter().enumerate() {
        let ids = class * per_class..(class + 1) * per_class;
        let empty: Vec<usize> = ids.clone().filter(|&id| counts[id] == 0).collect();
        if empty.is_empty() || mixture.is_empty() {
            continue;
        }
        let scale = if reinit.bank_scale {
            let kept: Vec<f32> = ids
                .filter(|&id| counts[id] > 0)
                .map(|id| {
                    dot(
                        &proxies[id * dim..(id + 1) * dim],
                        &proxies[id * dim..(id + 1) * dim],
                    )
                    .sqrt()
                })
                .collect();
            if kept.is_empty() {
                1.0
            } else {
                kept.iter().sum::<f32>() / kept.len() as f32
            }
        } else {
            1.0
        };
        let mut order: Vec<usize> = Vec::new();
        for id in empty {
            let m = if reinit.share_centres {
                if order.is_empty() {
                    order = (0..mixture.len()).collect();
                    order.shuffle(rng);
                }
                order.pop().expect("refilled")
            } else {
                let components: Vec<usize> = (0..mixture.len()).collect();
                *components.choose(rng).expect("non-empty mixture")
            };
            let p = &mut proxies[id * dim..(id + 1) * dim];
            for (v, c) in p.iter_mut().zip(mixture.centre(m)) {
                // Box-Muller for the perturbation.
                let (u1, u2): (f32, f32) = (rng.random_range(1e-7..1.0), rng.random());
                *v =
                    c + reinit.sigma * (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos();
            }
            normalize(p);
            if scale != 1.0 {
                p.iter_mut().for_each(|v| *v *= scale);
            }
            changed.push(id);
        }
    }
    changed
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

    #[test]
    fn reinit_fills_exactly_the_empty_proxies() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let dim = 4;
        // K = 3 per class: proxies 1 (positive) and 4, 5 (negative) are empty.
        let counts = [5, 0, 2, 7, 0, 0];
        let original: Vec<f32> = (0..6 * dim).map(|i| i as f32).collect();
        let mut proxies = original.clone();
        let pos = Mixture {
            dim,
            centres: vec![1.0, 0.0, 0.0, 0.0],
            weights: vec![1.0],
        };
        let neg = Mixture {
            dim,
            centres: vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0],
            weights: vec![0.5, 0.5],
        };
        let reinit = Reinit {
            sigma: 0.01,
            share_centres: false,
            bank_scale: false,
        };
        let changed = reinit_empty(&mut proxies, &counts, [&pos, &neg], &reinit, &mut rng);
        assert_eq!(changed, vec![1, 4, 5]);
        for id in [0, 2, 3] {
            assert_eq!(
                &proxies[id * dim..(id + 1) * dim],
                &original[id * dim..(id + 1) * dim],
                "proxy {id} kept"
            );
        }
        let p1 = &proxies[dim..2 * dim];
        assert!(
            dot(p1, pos.centre(0)) > 0.99,
            "positive proxy near the positive centre: {p1:?}"
        );
        for id in [4, 5] {
            let p = &proxies[id * dim..(id + 1) * dim];
            let best = (0..2)
                .map(|m| dot(p, neg.centre(m)))
                .fold(f32::MIN, f32::max);
            assert!(
                best > 0.99 && (dot(p, p) - 1.0).abs() < 1e-5,
                "negative proxy {id}: {p:?}"
            );
        }
    }

    /// `m` centres along the first `m` axes of `dim`.
    fn axes(m: usize, dim: usize) -> Mixture {
        let mut centres = vec![0.0; m * dim];
        for c in 0..m {
            centres[c * dim + c] = 1.0;
        }
        Mixture {
            dim,
            centres,
            weights: vec![1.0 / m as f32; m],
        }
    }

    /// The centre each proxy lies nearest.
    fn nearest_centre(p: &[f32], mixture: &Mixture) -> usize {
        (0..mixture.len())
            .max_by(|&a, &b| dot(p, mixture.centre(a)).total_cmp(&dot(p, mixture.centre(b))))
            .unwrap()
    }

    #[test]
    fn shared_centres_are_each_taken_once_before_any_twice() {
        let (dim, k) = (8, 12);
        let mixture = axes(5, dim);
        let reinit = Reinit {
            sigma: 0.001,
            share_centres: true,
            bank_scale: false,
        };
        for seed in 0..20 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            // Positive proxies 0..12: 0 and 6 are occupied, the other ten empty.
            let mut counts = vec![0u64; 2 * k];
            counts[0] = 3;
            counts[6] = 1;
            counts[k..].iter_mut().for_each(|c| *c = 1);
            let mut proxies = vec![0.5f32; 2 * k * dim];
            let changed = reinit_empty(
                &mut proxies,
                &counts,
                [&mixture, &mixture],
                &reinit,
                &mut rng,
            );
            assert_eq!(changed.len(), 10);
            let taken: Vec<usize> = changed
                .iter()
                .map(|&id| nearest_centre(&proxies[id * dim..(id + 1) * dim], &mixture))
                .collect();
            // Ten proxies, five centres: the first five and the next five
            // each cover every centre once.
            for round in taken.chunks(5) {
                let mut r = round.to_vec();
                r.sort();
                assert_eq!(r, vec![0, 1, 2, 3, 4], "seed {seed}: {taken:?}");
            }
        }
    }

    #[test]
    fn bank_scale_gives_new_proxies_the_norm_of_the_rest() {
        let dim = 4;
        let mixture = axes(2, dim);
        let reinit = Reinit {
            sigma: 0.0,
            share_centres: true,
            bank_scale: true,
        };
        // Positive: proxy 0 (norm 6) stays, proxy 1 is empty; negative: both stay.
        let mut proxies = vec![
            6.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0,
        ];
        let changed = reinit_empty(
            &mut proxies,
            &[2, 0, 1, 1],
            [&mixture, &mixture],
            &reinit,
            &mut ChaCha8Rng::seed_from_u64(1),
        );
        assert_eq!(changed, vec![1]);
        let p = &proxies[dim..2 * dim];
        assert!((dot(p, p).sqrt() - 6.0).abs() < 1e-5, "{p:?}");
        assert_eq!(&proxies[8..], &[0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0]);
    }
}
