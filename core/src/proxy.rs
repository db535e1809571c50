//! The proxy bank `B`: K learnable unit vectors per class, the SoftTriple
//! similarity and loss, pseudo-labels and proxy membership.
//!
//! Column and proxy order everywhere: positive (traversable) first. Proxy
//! ids `0..K` are positive, `K..2K` negative; similarity columns are
//! `[S_pos, S_neg]`.

use candle_core::{D, DType, Result, Tensor};
use candle_nn::{Init, VarBuilder};
use serde::{Deserialize, Serialize};

/// The bank's size and the SoftTriple constants (the paper's defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ProxyConfig {
    /// Proxies per class, `K`.
    pub per_class: usize,
    /// Embedding size `d`.
    pub dim: usize,
    /// `T`: similarities are divided by it inside the softmax over a class's proxies.
    pub temperature: f64,
    /// `delta`, the margin.
    pub margin: f64,
    /// `lambda`, the scale.
    pub scale: f64,
    /// `tau`, weight of SoftTriple's proxy-spreading regulariser (0: off).
    pub regulariser: f64,
}

impl Default for ProxyConfig {
    fn default() -> ProxyConfig {
        ProxyConfig {
            per_class: 128,
            dim: 32,
            temperature: 0.05,
            margin: 0.01,
            scale: 20.0,
            regulariser: 0.0,
        }
    }
}

/// `2K` learnable proxies, stored unnormalised and normalised on use.
#[derive(Clone, Debug)]
pub struct ProxyBank {
    proxies: Tensor,
    pub config: ProxyConfig,
}

/// Rows of `x` scaled to unit length.
pub fn l2_normalize(x: &Tensor) -> Result<Tensor> {
    let norm = x
        .sqr()?
        .sum_keepdim(D::Minus1)?
        .sqrt()?
        .clamp(1e-12, f64::MAX)?;
    x.broadcast_div(&norm)
}

impl ProxyBank {
    /// Proxies load as `proxies` `(2K, d)`; new ones are drawn from a
    /// normal distribution (normalised on use).
    pub fn new(config: ProxyConfig, vb: VarBuilder) -> Result<ProxyBank> {
        let proxies = vb.get_with_hints(
            (2 * config.per_class, config.dim),
            "proxies",
            Init::Randn {
                mean: 0.0,
                stdev: 1.0,
            },
        )?;
        Ok(ProxyBank { proxies, config })
    }

    /// The unit proxies, `(2K, d)`.
    pub fn normalized(&self) -> Result<Tensor> {
        l2_normalize(&self.proxies)
    }

    /// Cosine similarity of each embedding to each proxy: `(n, d)` unit
    /// rows in, `(n, 2K)` out.
    pub fn logits(&self, x: &Tensor) -> Result<Tensor> {
        x.matmul(&self.normalized()?.t()?)
    }

    /// `S_ic = sum_k softmax_k(x_i . p_ck / T) (x_i . p_ck)` for both
    /// classes, from [`logits`](Self::logits): `(n, 2K)` in, `(n, 2)` out.
    pub fn similarity(&self, logits: &Tensor) -> Result<Tensor> {
        let (k, t) = (self.config.per_class, self.config.temperature);
        if logits.dtype() == DType::F32 && logits.device().is_cpu() {
            crate::model::ops::class_similarity(logits, k, t)
        } else {
            ProxyBank::similarity_of(logits, k, t)
        }
    }

    /// [`similarity`](Self::similarity) composed from candle's ops (any
    /// dtype or device; the fused op is checked against it).
    pub fn similarity_of(logits: &Tensor, k: usize, temperature: f64) -> Result<Tensor> {
        let pos = class_similarity(&logits.narrow(1, 0, k)?, temperature)?;
        let neg = class_similarity(&logits.narrow(1, k, k)?, temperature)?;
        Tensor::stack(&[pos, neg], 1)
    }

    /// SoftTriple's regulariser: `tau * sum over pairs of proxies of one
    /// class of sqrt(2 + 1e-5 - 2 p.p')`, normalised by `cN K (K - 1)`
    /// (zero when `tau` is 0).
    pub fn regulariser(&self) -> Result<Tensor> {
        let tau = self.config.regulariser;
        let dtype = self.proxies.dtype();
        let device = self.proxies.device();
        if tau == 0.0 {
            return Tensor::zeros((), dtype, device);
        }
        let k = self.config.per_class;
        let p = self.normalized()?;
        let mut total = Tensor::zeros((), dtype, device)?;
        for c in 0..2 {
            let pc = p.narrow(0, c * k, k)?;
            let gram = pc.matmul(&pc.t()?)?;
            let dist = ((gram * -2.0)? + (2.0 + 1e-5))?.sqrt()?;
            // Off-diagonal pairs only: the diagonal is sqrt(1e-5) each.
            let off = (dist.sum_all()? - (k as f64) * 1e-5f64.sqrt())?;
            total = (total + off)?;
        }
        total * (tau / (2.0 * (k * (k.max(2) - 1)) as f64))
    }
}

/// One class's similarity from its `(n, K)` proxy logits: the softmax
/// (at temperature `t`) weighted mean of the logits, `(n)`.
pub fn class_similarity(logits: &Tensor, temperature: f64) -> Result<Tensor> {
    let weights = candle_nn::ops::softmax(&(logits / temperature)?, D::Minus1)?;
    (weights * logits)?.sum(D::Minus1)
}

/// `softplus(z) = log(1 + e^z)`, computed without overflow.
fn softplus(z: &Tensor) -> Result<Tensor> {
    z.relu()? + (z.abs()?.neg()?.exp()? + 1.0)?.log()?
}

/// SoftTriple segmentation loss per point,
/// `-log(e^{l (S_y - d)} / (e^{l (S_y - d)} + e^{l S_other}))`
/// `= softplus(l (S_other - S_y + d))`, for similarities `(n, 2)` and
/// targets `(n)` (1 positive, 0 negative; float). Returns `(n)`.
///
/// ```
/// use candle_core::{Device, Tensor};
/// use travlab_core::proxy::soft_triple_loss;
/// let sim = Tensor::new(&[[0.8f64, 0.2]], &Device::Cpu).unwrap();
/// let y = Tensor::new(&[1.0f64], &Device::Cpu).unwrap();
/// let loss = soft_triple_loss(&sim, &y, 0.01, 20.0).unwrap().to_vec1::<f64>().unwrap();
/// // softplus(20 * (0.2 - 0.8 + 0.01))
/// assert!((loss[0] - (1.0 + (-11.8f64).exp()).ln()).abs() < 1e-12);
/// ```
pub fn soft_triple_loss(
    similarity: &Tensor,
    target: &Tensor,
    margin: f64,
    scale: f64,
) -> Result<Tensor> {
    let s_pos = similarity.narrow(1, 0, 1)?.squeeze(1)?;
    let s_neg = similarity.narrow(1, 1, 1)?.squeeze(1)?;
    // S_y - S_other: positive targets want S_pos high, negative S_neg.
    let diff = (s_pos - s_neg)?;
    let sign = ((target * 2.0)? - 1.0)?;
    let z = (((diff * sign)?.neg()? + margin)? * scale)?;
    softplus(&z)
}

/// Pseudo-classes `y^_i = argmax_c S_ic` as float targets (1 where
/// `S_pos > S_neg`), detached from the graph.
pub fn pseudo_labels(similarity: &Tensor) -> Result<Tensor> {
    let s = similarity.detach();
    let s_pos = s.narrow(1, 0, 1)?.squeeze(1)?;
    let s_neg = s.narrow(1, 1, 1)?.squeeze(1)?;
    s_pos.gt(&s_neg)?.to_dtype(s.dtype())
}

/// The most similar proxy of each point among all `2K` (its membership).
pub fn nearest_proxy(logits: &Tensor) -> Result<Vec<u32>> {
    logits
        .detach()
        .argmax(D::Minus1)?
        .to_dtype(DType::U32)?
        .to_vec1()
}

/// How many points took each proxy as their nearest.
pub fn membership(nearest: &[u32], proxies: usize) -> Vec<u64> {
    let mut counts = vec![0u64; proxies];
    for &p in nearest {
        counts[p as usize] += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::{Device, Var};

    fn dev() -> Device {
        Device::Cpu
    }

    #[test]
    fn class_similarity_by_hand() {
        let logits = Tensor::new(&[[0.5f64, 0.1]], &dev()).unwrap();
        let s = class_similarity(&logits, 0.05)
            .unwrap()
            .to_vec1::<f64>()
            .unwrap();
        // softmax of [10, 2]: weights 1 / (1 + e^-8) and e^-8 / (1 + e^-8).
        let w0 = 1.0 / (1.0 + (-8.0f64).exp());
        assert!((s[0] - (0.5 * w0 + 0.1 * (1.0 - w0))).abs() < 1e-12);
        // A high temperature averages, a low one takes the max.
        let avg = class_similarity(&logits, 1e6)
            .unwrap()
            .to_vec1::<f64>()
            .unwrap();
        assert!((avg[0] - 0.3).abs() < 1e-6);
        let max = class_similarity(&logits, 1e-4)
            .unwrap()
            .to_vec1::<f64>()
            .unwrap();
        assert!((max[0] - 0.5).abs() < 1e-9);
    }

    #[test]
    fn loss_by_hand_for_both_targets() {
        let sim = Tensor::new(&[[0.8f64, 0.2], [0.8, 0.2]], &dev()).unwrap();
        let y = Tensor::new(&[1.0f64, 0.0], &dev()).unwrap();
        let l = soft_triple_loss(&sim, &y, 0.01, 20.0)
            .unwrap()
            .to_vec1::<f64>()
            .unwrap();
        assert!((l[0] - (1.0 + (-11.8f64).exp()).ln()).abs() < 1e-12);
        // Wrong side: softplus(20 * (0.8 - 0.2 + 0.01)) = log(1 + e^12.2).
        assert!((l[1] - (1.0 + 12.2f64.exp()).ln()).abs() < 1e-9);
        // No overflow far on the wrong side.
        let far = soft_triple_loss(
            &Tensor::new(&[[1.0f64, -1.0]], &dev()).unwrap(),
            &Tensor::new(&[0.0f64], &dev()).unwrap(),
            0.01,
            1000.0,
        )
        .unwrap()
        .to_vec1::<f64>()
        .unwrap();
        assert!((far[0] - 1000.0 * 2.01).abs() < 1e-6);
    }

    #[test]
    fn pseudo_labels_and_membership() {
        let sim = Tensor::new(&[[0.9f64, 0.1], [0.2, 0.3]], &dev()).unwrap();
        assert_eq!(
            pseudo_labels(&sim).unwrap().to_vec1::<f64>().unwrap(),
            vec![1.0, 0.0]
        );
        let logits = Tensor::new(
            &[
                [0.1f64, 0.9, 0.0, 0.2],
                [0.3, 0.1, 0.8, 0.0],
                [0.0, 0.7, 0.1, 0.1],
            ],
            &dev(),
        )
        .unwrap();
        let nearest = nearest_proxy(&logits).unwrap();
        assert_eq!(nearest, vec![1, 2, 1]);
        assert_eq!(membership(&nearest, 4), vec![0, 2, 1, 0]);
    }

    /// The loss through the whole bank (normalisation, logits, softmax,
    /// SoftTriple, regulariser), as a function of the raw proxies.
    fn bank_loss(proxies: &Tensor, x: &Tensor, y: &Tensor, cfg: &ProxyConfig) -> Tensor {
        let bank = ProxyBank {
            proxies: proxies.clone(),
            config: cfg.clone(),
        };
        let logits = bank.logits(x).unwrap();
        let sim = bank.similarity(&logits).unwrap();
        let loss = soft_triple_loss(&sim, y, cfg.margin, cfg.scale)
            .unwrap()
            .mean_all()
            .unwrap();
        (loss + bank.regulariser().unwrap()).unwrap()
    }

    #[test]
    fn gradients_match_finite_differences() {
        let cfg = ProxyConfig {
            per_class: 3,
            dim: 4,
            regulariser: 0.2,
            ..ProxyConfig::default()
        };
        let raw: Vec<f64> = (0..24)
            .map(|i| ((i * 37 % 11) as f64 - 5.0) / 5.0 + 0.05 * i as f64)
            .collect();
        let proxies = Var::from_vec(raw.clone(), (6, 4), &dev()).unwrap();
        let xs: Vec<f64> = (0..20).map(|i| ((i * 13 % 7) as f64 - 3.0) / 3.0).collect();
        let x = l2_normalize(&Tensor::from_vec(xs, (5, 4), &dev()).unwrap()).unwrap();
        let y = Tensor::new(&[1.0f64, 0.0, 1.0, 0.0, 0.0], &dev()).unwrap();
        let loss = bank_loss(proxies.as_tensor(), &x, &y, &cfg);
        let grads = loss.backward().unwrap();
        let g = grads
            .get(proxies.as_tensor())
            .unwrap()
            .flatten_all()
            .unwrap()
            .to_vec1::<f64>()
            .unwrap();
        let h = 1e-6;
        for i in 0..raw.len() {
            let at = |delta: f64| {
                let mut r = raw.clone();
                r[i] += delta;
                let p = Tensor::from_vec(r, (6, 4), &dev()).unwrap();
                bank_loss(&p, &x, &y, &cfg).to_scalar::<f64>().unwrap()
            };
            let numeric = (at(h) - at(-h)) / (2.0 * h);
            assert!(
                (numeric - g[i]).abs() < 1e-6 * (1.0 + numeric.abs()),
                "proxy entry {i}: autograd {} vs numeric {numeric}",
                g[i]
            );
        }
    }

    #[test]
    fn the_regulariser_is_zero_when_off_and_matches_by_hand() {
        let cfg = ProxyConfig {
            per_class: 2,
            dim: 2,
            regulariser: 1.0,
            ..ProxyConfig::default()
        };
        // Positive proxies orthogonal, negative ones opposite.
        let p = Tensor::new(
            &[[1.0f64, 0.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]],
            &dev(),
        )
        .unwrap();
        let bank = ProxyBank {
            proxies: p.clone(),
            config: cfg.clone(),
        };
        let r = bank.regulariser().unwrap().to_scalar::<f64>().unwrap();
        // Pairs (both orders): 2 * sqrt(2 + 1e-5) + 2 * sqrt(4 + 1e-5), over 2 * 2 * 1.
        let want = (2.0 * (2.0f64 + 1e-5).sqrt() + 2.0 * (4.0f64 + 1e-5).sqrt()) / 4.0;
        assert!((r - want).abs() < 1e-9, "{r} vs {want}");
        let off = ProxyBank {
            proxies: p,
            config: ProxyConfig {
                regulariser: 0.0,
                ..cfg
            },
        };
        assert_eq!(off.regulariser().unwrap().to_scalar::<f64>().unwrap(), 0.0);
    }
}
