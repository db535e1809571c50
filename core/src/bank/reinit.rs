//! Re-initialisation of empty proxies (the paper's Algorithm 1, last
//! lines): each empty proxy moves to a randomly chosen EM centre of its
//! class, or to a support embedding drawn by a centre's responsibility,
//! with a perturbation.
//!
//! Every proxy it places starts *distinct* from every other proxy of its
//! class (cosine under [`NEAR_COSINE`]): two proxies on one spot have equal
//! logits and equal gradients, so they move in lockstep and never part
//! (DESIGN decision 6). A draw too close to a proxy already there is drawn
//! again, with a perturbation that grows every few tries.

use rand::Rng;
use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};

use super::em::{Mixture, dot, normalize, responsibilities};
use super::health::NEAR_COSINE;
use crate::gauss::gaussian;

/// What an empty proxy is drawn from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReinitFrom {
    /// An EM centre of its class.
    Centres,
    /// A support embedding of its class: a component drawn by its weight,
    /// then one of the rows by that component's responsibility for it.
    Members,
}

/// How empty proxies are re-initialised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reinit {
    /// Standard deviation of the Gaussian perturbation, per coordinate, of
    /// the first tries; it doubles every [`TRIES_PER_SIGMA`] tries.
    pub sigma: f32,
    pub from: ReinitFrom,
    /// With [`ReinitFrom::Centres`]: the class's empty proxies take its
    /// centres in a random order, each once before any twice; else each
    /// draws one at random.
    pub share_centres: bool,
    /// A new proxy gets the mean norm of its class's proxies that stay,
    /// else norm 1.
    pub bank_scale: bool,
}

/// Tries at one perturbation before it doubles.
pub const TRIES_PER_SIGMA: usize = 8;
/// Doublings of the perturbation before a draw is a random direction.
const DOUBLINGS: usize = 6;
/// Random directions tried last; the least close one is kept.
const RANDOM_TRIES: usize = 256;

/// One class's support data for re-initialisation: its mixture and the
/// unit embeddings it was fitted on (`n * dim`), at concentration `kappa`.
#[derive(Clone, Copy, Debug)]
pub struct ClassSupport<'a> {
    pub mixture: &'a Mixture,
    pub embeddings: &'a [f32],
    pub kappa: f32,
}

/// What a re-initialisation did to one class.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClassReinit {
    /// The proxy ids moved.
    pub moved: Vec<usize>,
    /// Of those, the ones whose first draw lay within cosine 0.9 of another
    /// proxy (of the class, or of the other) and were drawn again.
    pub redrawn: usize,
    /// Placed as a random direction after every draw from the data was too
    /// close (the data's spot is taken).
    pub random: usize,
}

/// Re-initialises every proxy whose count is zero as `reinit` says.
/// `proxies` is `2K * dim`, positive first; `support[c]` the class-`c`
/// data. A class without support data keeps its proxies.
pub fn reinit_empty(
    proxies: &mut [f32],
    counts: &[u64],
    support: [ClassSupport; 2],
    reinit: &Reinit,
    rng: &mut impl Rng,
) -> [ClassReinit; 2] {
    let per_class = counts.len() / 2;
    let dim = proxies.len() / counts.len().max(1);
    let mut out = [ClassReinit::default(), ClassReinit::default()];
    for (class, data) in support.iter().enumerate() {
        let ids = class * per_class..(class + 1) * per_class;
        let empty: Vec<usize> = ids.clone().filter(|&id| counts[id] == 0).collect();
        if empty.is_empty() || data.mixture.is_empty() {
            continue;
        }
        let row = |id: usize| &proxies[id * dim..(id + 1) * dim];
        let unit = |id: usize| {
            let mut u = row(id).to_vec();
            normalize(&mut u);
            u
        };
        // The unit directions a new proxy must keep away from: the class's
        // proxies that stay, then each one placed; and the other class's
        // (those that stay, or were placed already), so that a new proxy
        // does not start on the other class's spot either.
        let mut taken: Vec<Vec<f32>> = ids.clone().filter(|&id| counts[id] > 0).map(unit).collect();
        let other = (1 - class) * per_class..(2 - class) * per_class;
        let placed_before = class == 1;
        let others: Vec<Vec<f32>> = other
            .filter(|&id| counts[id] > 0 || placed_before)
            .map(unit)
            .collect();
        let scale = if reinit.bank_scale && !taken.is_empty() {
            let kept = ids.clone().filter(|&id| counts[id] > 0);
            let norms: Vec<f32> = kept.map(|id| dot(row(id), row(id)).sqrt()).collect();
            norms.iter().sum::<f32>() / norms.len() as f32
        } else {
            1.0
        };
        let mut source = Source::new(data, reinit);
        for id in empty {
            let (p, how) = place(&mut source, [&taken, &others], reinit.sigma, dim, rng);
            out[class].redrawn += usize::from(how != Placed::First);
            out[class].random += usize::from(how == Placed::Random);
            proxies[id * dim..(id + 1) * dim]
                .iter_mut()
                .zip(&p)
                .for_each(|(v, u)| *v = u * scale);
            taken.push(p);
            out[class].moved.push(id);
        }
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Placed {
    First,
    Redrawn,
    Random,
}

/// A unit direction near a draw from `source` (perturbed, and drawn again
/// while within [`NEAR_COSINE`] of a direction in `avoid`), or failing that
/// a random one.
fn place(
    source: &mut Source,
    avoid: [&[Vec<f32>]; 2],
    sigma: f32,
    dim: usize,
    rng: &mut impl Rng,
) -> (Vec<f32>, Placed) {
    let closest = |p: &[f32]| {
        avoid
            .iter()
            .flat_map(|a| a.iter())
            .map(|t| dot(p, t))
            .fold(f32::NEG_INFINITY, f32::max)
    };
    for attempt in 0..TRIES_PER_SIGMA * DOUBLINGS {
        let s = sigma * (1 << (attempt / TRIES_PER_SIGMA)) as f32;
        let mut p: Vec<f32> = source
            .draw(rng)
            .iter()
            .map(|&c| c + s * gaussian(rng))
            .collect();
        normalize(&mut p);
        if (closest(&p) as f64) < NEAR_COSINE {
            let how = if attempt == 0 {
                Placed::First
            } else {
                Placed::Redrawn
            };
            return (p, how);
        }
    }
    // In few dimensions a class may hold no free spot at all: the least
    // close of the random directions then.
    let mut best: Option<(f32, Vec<f32>)> = None;
    for _ in 0..RANDOM_TRIES {
        let mut p: Vec<f32> = (0..dim).map(|_| gaussian(rng)).collect();
        normalize(&mut p);
        let c = closest(&p);
        if best.as_ref().is_none_or(|(b, _)| c < *b) {
            best = Some((c, p));
        }
        if (c as f64) < NEAR_COSINE {
            break;
        }
    }
    (best.expect("tried at least once").1, Placed::Random)
}

/// Where the unperturbed draws come from.
struct Source<'a> {
    data: ClassSupport<'a>,
    from: ReinitFrom,
    share_centres: bool,
    /// Centres not yet taken this round (shared centres).
    order: Vec<usize>,
    /// Members: per component, the cumulative responsibility over the rows.
    cumulative: Vec<Vec<f32>>,
}

impl<'a> Source<'a> {
    fn new(data: &ClassSupport<'a>, reinit: &Reinit) -> Source<'a> {
        let cumulative = match reinit.from {
            ReinitFrom::Centres => Vec::new(),
            ReinitFrom::Members => {
                let m = data.mixture.len();
                let resp = responsibilities(data.embeddings, data.mixture, data.kappa);
                (0..m)
                    .map(|c| {
                        let mut total = 0.0f32;
                        resp.chunks_exact(m)
                            .map(|r| {
                                total += r[c];
                                total
                            })
                            .collect()
                    })
                    .collect()
            }
        };
        Source {
            data: *data,
            from: reinit.from,
            share_centres: reinit.share_centres,
            order: Vec::new(),
            cumulative,
        }
    }

    /// A component: in turn (shared centres) or by weight.
    fn component(&mut self, rng: &mut impl Rng) -> usize {
        let mixture = self.data.mixture;
        if self.from == ReinitFrom::Centres && self.share_centres {
            if self.order.is_empty() {
                self.order = (0..mixture.len()).collect();
                self.order.shuffle(rng);
            }
            return self.order.pop().expect("refilled");
        }
        if self.from == ReinitFrom::Centres {
            return rng.random_range(0..mixture.len());
        }
        pick(
            &mixture.weights,
            rng.random::<f32>() * mixture.weights.iter().sum::<f32>(),
        )
    }

    fn draw(&mut self, rng: &mut impl Rng) -> Vec<f32> {
        let c = self.component(rng);
        let dim = self.data.mixture.dim;
        match self.from {
            ReinitFrom::Centres => self.data.mixture.centre(c).to_vec(),
            ReinitFrom::Members => {
                let cum = &self.cumulative[c];
                let total = cum.last().copied().unwrap_or(0.0);
                if total <= 0.0 {
                    return self.data.mixture.centre(c).to_vec();
                }
                let u = rng.random::<f32>() * total;
                let i = cum.partition_point(|&v| v < u).min(cum.len() - 1);
                self.data.embeddings[i * dim..(i + 1) * dim].to_vec()
            }
        }
    }
}

/// The index whose cumulative weight first reaches `u`.
fn pick(weights: &[f32], u: f32) -> usize {
    let mut total = 0.0;
    for (i, &w) in weights.iter().enumerate() {
        total += w;
        if u < total {
            return i;
        }
    }
    weights.len() - 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bank::em::fit;
    use crate::bank::health::bank_health;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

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

    fn support(mixture: &Mixture) -> ClassSupport<'_> {
        ClassSupport {
            mixture,
            embeddings: &mixture.centres,
            kappa: 20.0,
        }
    }

    fn options(from: ReinitFrom, share_centres: bool, bank_scale: bool) -> Reinit {
        Reinit {
            sigma: 0.01,
            from,
            share_centres,
            bank_scale,
        }
    }

    #[test]
    fn fills_exactly_the_empty_proxies() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let dim = 4;
        // K = 3 per class: proxies 1 (positive) and 4, 5 (negative) are empty.
        let counts = [5, 0, 2, 7, 0, 0];
        let original: Vec<f32> = (0..6 * dim).map(|i| (i % 5) as f32 - 2.0).collect();
        let mut proxies = original.clone();
        let pos = Mixture {
            dim,
            centres: vec![0.0, 0.0, 1.0, 0.0],
            weights: vec![1.0],
        };
        let neg = axes(2, dim);
        let reinit = options(ReinitFrom::Centres, false, false);
        let out = reinit_empty(
            &mut proxies,
            &counts,
            [support(&pos), support(&neg)],
            &reinit,
            &mut rng,
        );
        assert_eq!(out[0].moved, vec![1]);
        assert_eq!(out[1].moved, vec![4, 5]);
        for id in [0, 2, 3] {
            assert_eq!(
                &proxies[id * dim..(id + 1) * dim],
                &original[id * dim..(id + 1) * dim],
                "proxy {id} kept"
            );
        }
        let p1 = &proxies[dim..2 * dim];
        assert!(dot(p1, pos.centre(0)) > 0.99, "{p1:?}");
        // The two negatives take the two centres: together they would be twins.
        let (p4, p5) = (&proxies[4 * dim..5 * dim], &proxies[5 * dim..6 * dim]);
        assert!(dot(p4, p5) < 0.9, "{p4:?} {p5:?}");
        for p in [p4, p5] {
            let best = (0..2)
                .map(|m| dot(p, neg.centre(m)))
                .fold(f32::MIN, f32::max);
            assert!(best > 0.97 && (dot(p, p) - 1.0).abs() < 1e-5, "{p:?}");
        }
    }

    /// Hand-made embeddings of one class: a few tight clusters, fewer
    /// than the empty proxies, so that draws from one centre collide.
    fn clustered(clusters: usize, per: usize, dim: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
        let mut x = Vec::new();
        for c in 0..clusters {
            for _ in 0..per {
                let mut v: Vec<f32> = (0..dim).map(|_| rng.random_range(-0.3..0.3)).collect();
                v[c] += 1.0;
                normalize(&mut v);
                x.extend(v);
            }
        }
        x
    }

    #[test]
    fn every_new_proxy_is_distinct_from_every_other_of_its_class_at_the_bank_scale() {
        let (dim, k) = (32, 64);
        for from in [ReinitFrom::Centres, ReinitFrom::Members] {
            for seed in 0..4 {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let x = clustered(4, 300, dim, &mut rng);
                let mixture = fit(&x, dim, 4, 10, 20.0, &mut rng);
                let data = ClassSupport {
                    mixture: &mixture,
                    embeddings: &x,
                    kappa: 20.0,
                };
                // Proxy 0 of each class stays, at norm 3, on the first
                // cluster; the other 63 a class are empty.
                let mut counts = vec![0u64; 2 * k];
                counts[0] = 9;
                counts[k] = 9;
                let mut proxies = vec![0.0f32; 2 * k * dim];
                proxies[0] = 3.0;
                proxies[k * dim] = 3.0;
                let reinit = options(from, true, true);
                let out = reinit_empty(&mut proxies, &counts, [data, data], &reinit, &mut rng);
                assert_eq!(out[0].moved.len(), k - 1);
                assert!(out[0].redrawn > 0, "{from:?}: four spots for 63 proxies");
                let h = bank_health(&proxies, k, dim, None);
                assert_eq!(
                    (h.positive.distinct, h.negative.distinct),
                    (k, k),
                    "{from:?}, seed {seed}"
                );
                for id in 0..2 * k {
                    let p = &proxies[id * dim..(id + 1) * dim];
                    assert!(
                        (dot(p, p).sqrt() - 3.0).abs() < 1e-4,
                        "proxy {id} at the bank's scale"
                    );
                }
                // Drawn from the data, not at random: each new proxy lies
                // nearer a cluster's axis than a random direction would.
                let near = out[0]
                    .moved
                    .iter()
                    .filter(|&&id| {
                        let p = &proxies[id * dim..(id + 1) * dim];
                        p[..4].iter().any(|&v| v / 3.0 > 0.5)
                    })
                    .count();
                assert!(
                    near >= k / 2,
                    "{from:?}: {near} of {} near a cluster",
                    k - 1
                );
                assert!(out[0].random < k / 2, "{from:?}: {} random", out[0].random);
            }
        }
    }

    #[test]
    fn a_new_proxy_keeps_away_from_the_proxies_that_stay() {
        let dim = 8;
        let mixture = axes(1, dim);
        // The one centre is taken by proxy 0 (kept): proxy 1 must go elsewhere.
        let mut proxies = vec![0.0f32; 4 * dim];
        proxies[0] = 1.0;
        proxies[2 * dim + 1] = 1.0;
        proxies[3 * dim + 2] = 1.0;
        let out = reinit_empty(
            &mut proxies,
            &[4, 0, 1, 1],
            [support(&mixture), support(&mixture)],
            &options(ReinitFrom::Centres, true, false),
            &mut ChaCha8Rng::seed_from_u64(3),
        );
        assert_eq!(out[0].moved, vec![1]);
        assert_eq!(out[0].redrawn, 1);
        let p1 = &proxies[dim..2 * dim];
        assert!(dot(p1, &proxies[..dim]) < 0.9, "{p1:?}");
        assert!(out[1].moved.is_empty());
    }

    #[test]
    fn a_new_proxy_keeps_away_from_the_other_class() {
        let dim = 8;
        let mixture = axes(1, dim);
        // The positives' one centre is where negative proxy 2 sits.
        let mut proxies = vec![0.0f32; 4 * dim];
        proxies[dim + 3] = 1.0;
        proxies[2 * dim] = 1.0;
        proxies[3 * dim + 2] = 1.0;
        let out = reinit_empty(
            &mut proxies,
            &[0, 4, 1, 1],
            [support(&mixture), support(&mixture)],
            &options(ReinitFrom::Centres, true, false),
            &mut ChaCha8Rng::seed_from_u64(5),
        );
        assert_eq!((out[0].moved.clone(), out[0].redrawn), (vec![0], 1));
        assert!(dot(&proxies[..dim], &proxies[2 * dim..3 * dim]) < 0.9);
    }

    #[test]
    fn shared_centres_are_each_taken_once_before_any_twice() {
        let (dim, k) = (8, 12);
        let mixture = axes(5, dim);
        for seed in 0..20 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            // Positive proxies 0 and 6 are occupied (off the axes), the other ten empty.
            let mut counts = vec![0u64; 2 * k];
            counts[0] = 3;
            counts[6] = 1;
            counts[k..].iter_mut().for_each(|c| *c = 1);
            let mut proxies = vec![0.0f32; 2 * k * dim];
            proxies[7] = 1.0;
            proxies[6 * dim + 6] = 1.0;
            let mut reinit = options(ReinitFrom::Centres, true, false);
            reinit.sigma = 0.001;
            let out = reinit_empty(
                &mut proxies,
                &counts,
                [support(&mixture), support(&mixture)],
                &reinit,
                &mut rng,
            );
            assert_eq!(out[0].moved.len(), 10);
            // The first five take the five centres once each; the next five
            // find them taken and are drawn again.
            let first: Vec<usize> = out[0].moved[..5]
                .iter()
                .map(|&id| {
                    let p = &proxies[id * dim..(id + 1) * dim];
                    (0..5).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap()
                })
                .collect();
            let mut sorted = first.clone();
            sorted.sort();
            assert_eq!(sorted, vec![0, 1, 2, 3, 4], "seed {seed}: {first:?}");
            assert_eq!(out[0].redrawn, 5, "seed {seed}");
        }
    }

    #[test]
    fn bank_scale_gives_new_proxies_the_norm_of_the_rest() {
        let dim = 4;
        let mixture = axes(2, dim);
        let mut reinit = options(ReinitFrom::Centres, true, true);
        reinit.sigma = 0.0;
        // Positive: proxy 0 (norm 6) stays, proxy 1 is empty; negative: both stay.
        let mut proxies = vec![
            6.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0,
        ];
        let out = reinit_empty(
            &mut proxies,
            &[2, 0, 1, 1],
            [support(&mixture), support(&mixture)],
            &reinit,
            &mut ChaCha8Rng::seed_from_u64(1),
        );
        assert_eq!(out[0].moved, vec![1]);
        let p = &proxies[dim..2 * dim];
        assert!((dot(p, p).sqrt() - 6.0).abs() < 1e-5, "{p:?}");
        assert_eq!(&proxies[8..], &[0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0]);
    }

    #[test]
    fn members_are_drawn_by_responsibility() {
        // Two components; all weight on the second: every draw is one of
        // the rows near it.
        let dim = 2;
        let mixture = Mixture {
            dim,
            centres: vec![1.0, 0.0, 0.0, 1.0],
            weights: vec![0.0, 1.0],
        };
        let rows = [1.0, 0.0, 0.0, 1.0, 0.1, 0.995];
        let data = ClassSupport {
            mixture: &mixture,
            embeddings: &rows,
            kappa: 50.0,
        };
        let reinit = options(ReinitFrom::Members, false, false);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut source = Source::new(&data, &reinit);
        for _ in 0..50 {
            let d = source.draw(&mut rng);
            assert!(d[1] > 0.99, "{d:?}");
        }
    }
}
