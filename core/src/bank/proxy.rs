//! The proxy bank `B`: K learnable unit vectors per class, the SoftTriple
//! similarity and loss, pseudo-labels and proxy membership.
//!
//! Column and proxy order everywhere: positive (traversable) first. Proxy
//! ids `0..K` are positive, `K..2K` negative; similarity columns are
//! `[S_pos, S_neg]`.

use candle_core::{D, DType, Result, Tensor};
use candle_nn::{Init, VarBuilder};
use serde::{Deserialize, Serialize};

use crate::loss::soft_triple_regulariser;
use crate::model::l2_normalize;
use crate::product::matmul;

/// The bank's size and the SoftTriple constants (the paper's defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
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
    /// `tau`, weight of SoftTriple's regulariser, which pulls a class's
    /// proxies together so that near ones merge (0: off).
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

    /// The proxies as stored (not normalised), `(2K, d)`.
    pub fn raw(&self) -> &Tensor {
        &self.proxies
    }

    /// The unit proxies, `(2K, d)`.
    pub fn normalized(&self) -> Result<Tensor> {
        l2_normalize(&self.proxies)
    }

    /// Cosine similarity of each embedding to each proxy: `(n, d)` unit
    /// rows in, `(n, 2K)` out.
    pub fn logits(&self, x: &Tensor) -> Result<Tensor> {
        matmul(x, &self.normalized()?.t()?)
    }

    /// `S_ic = sum_k softmax_k(x_i . p_ck / T) (x_i . p_ck)` for both
    /// classes, from [`logits`](Self::logits): `(n, 2K)` in, `(n, 2)` out.
    pub fn similarity(&self, logits: &Tensor) -> Result<Tensor> {
        let (k, t) = (self.config.per_class, self.config.temperature);
        if logits.dtype() == DType::F32 && logits.device().is_cpu() {
            super::similarity::class_similarity(logits, k, t)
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

    /// SoftTriple's regulariser on this bank
    /// ([`crate::loss::soft_triple_regulariser`]; zero when `tau` is 0).
    pub fn regulariser(&self) -> Result<Tensor> {
        let tau = self.config.regulariser;
        if tau == 0.0 {
            return Tensor::zeros((), self.proxies.dtype(), self.proxies.device());
        }
        soft_triple_regulariser(&self.normalized()?, self.config.per_class, tau)
    }
}

/// One class's similarity from its `(n, K)` proxy logits: the softmax
/// (at temperature `t`) weighted mean of the logits, `(n)`.
pub fn class_similarity(logits: &Tensor, temperature: f64) -> Result<Tensor> {
    let weights = candle_nn::ops::softmax(&(logits / temperature)?, D::Minus1)?;
    (weights * logits)?.sum(D::Minus1)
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
    use crate::loss::soft_triple_loss;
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
    fn membership_counts_nearest_proxies() {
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
}
