//! Every term of the four objectives (DESIGN.md's objective table), as free
//! functions over tensors:
//!
//! | objective | terms |
//! | --- | --- |
//! | `supervised` | [`regression`] + [`bce_with_logits`] over query positives and support |
//! | `proxy` | [`regression`] + [`soft_triple_loss`] over query positives and support |
//! | `traverse-no-reinit`, `traverse` | `proxy` + [`unlabeled_loss`] over the unlabelled query points |
//!
//! plus SoftTriple's optional proxy-merging [`soft_triple_regulariser`].
//! Per-point losses come back as `(n)`; [`mean_at`] takes the mean over the
//! points a term is for.

use candle_core::{Result, Tensor};

use crate::product::matmul;

/// `softplus(z) = log(1 + e^z)`, computed without overflow.
fn softplus(z: &Tensor) -> Result<Tensor> {
    z.relu()? + (z.abs()?.neg()?.exp()? + 1.0)?.log()?
}

/// Mean of `values` `(n)` at `idx`, or zero when there are none.
pub fn mean_at(values: &Tensor, idx: &[u32]) -> Result<Tensor> {
    if idx.is_empty() {
        return Tensor::zeros((), values.dtype(), values.device());
    }
    values
        .index_select(&Tensor::from_slice(idx, idx.len(), values.device())?, 0)?
        .mean_all()
}

/// `Lreg`: the mean of `(h(x_i) - a_i)^2` over the points `idx`, from the
/// head's output `t` `(n)` and the felt traversability `a` `(n)`; zero when
/// `idx` is empty.
pub fn regression(t: &Tensor, a: &Tensor, idx: &[u32]) -> Result<Tensor> {
    if idx.is_empty() {
        return Tensor::zeros((), t.dtype(), t.device());
    }
    let idx = Tensor::from_slice(idx, idx.len(), t.device())?;
    (t.index_select(&idx, 0)? - a.index_select(&idx, 0)?)?
        .sqr()?
        .mean_all()
}

/// Binary cross-entropy of `sigmoid(z)` against `y` (1 positive, 0
/// negative), per point, stable for any `z`: `softplus(z) - z y`.
///
/// ```
/// use candle_core::{Device, Tensor};
/// use travlab_core::loss::bce_with_logits;
/// let z = Tensor::new(&[0.0f64, 2.0], &Device::Cpu).unwrap();
/// let y = Tensor::new(&[1.0f64, 0.0], &Device::Cpu).unwrap();
/// let l = bce_with_logits(&z, &y).unwrap().to_vec1::<f64>().unwrap();
/// assert!((l[0] - 2f64.ln()).abs() < 1e-12); // -log(sigmoid(0))
/// assert!((l[1] - (1.0 + 2f64.exp()).ln()).abs() < 1e-12); // -log(1 - sigmoid(2))
/// ```
pub fn bce_with_logits(z: &Tensor, y: &Tensor) -> Result<Tensor> {
    softplus(z)? - (z * y)?
}

/// `Lseg`, SoftTriple's segmentation loss per point,
/// `-log(e^{l (S_y - d)} / (e^{l (S_y - d)} + e^{l S_other}))`
/// `= softplus(l (S_other - S_y + d))`, for similarities `(n, 2)`
/// (`[S_pos, S_neg]`) and targets `(n)` (1 positive, 0 negative; float).
/// Returns `(n)`.
///
/// ```
/// use candle_core::{Device, Tensor};
/// use travlab_core::loss::soft_triple_loss;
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

/// `Lu`: [`soft_triple_loss`] against each point's own [`pseudo_labels`],
/// per point `(n)`.
pub fn unlabeled_loss(similarity: &Tensor, margin: f64, scale: f64) -> Result<Tensor> {
    soft_triple_loss(similarity, &pseudo_labels(similarity)?, margin, scale)
}

/// SoftTriple's regulariser over unit proxies `(2K, d)` (positive rows
/// first): `tau * sum over unordered pairs of proxies of one class of
/// sqrt(2 + 1e-5 - 2 p.p')`, normalised by `cN K (K - 1)` with `cN = 2`
/// classes, as SoftTriple's code does; zero when `tau` is 0. Minimising it
/// pulls a class's proxies *together*, so that near ones merge (SoftTriple's
/// adaptive number of centres): it does not spread them.
pub fn soft_triple_regulariser(
    unit_proxies: &Tensor,
    per_class: usize,
    tau: f64,
) -> Result<Tensor> {
    let (dtype, device) = (unit_proxies.dtype(), unit_proxies.device());
    if tau == 0.0 {
        return Tensor::zeros((), dtype, device);
    }
    let k = per_class;
    let mut total = Tensor::zeros((), dtype, device)?;
    for c in 0..2 {
        let pc = unit_proxies.narrow(0, c * k, k)?;
        let gram = matmul(&pc, &pc.t()?)?;
        let dist = ((gram * -2.0)? + (2.0 + 1e-5))?.sqrt()?;
        // Off-diagonal entries only (the diagonal is sqrt(1e-5) each); the
        // Gram matrix holds each pair twice.
        let off = ((dist.sum_all()? - (k as f64) * 1e-5f64.sqrt())? * 0.5)?;
        total = (total + off)?;
    }
    total * (tau / (2.0 * (k * (k.max(2) - 1)) as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;

    fn t1(v: &[f64]) -> Tensor {
        Tensor::new(v, &Device::Cpu).unwrap()
    }

    #[test]
    fn soft_triple_by_hand_for_both_targets() {
        let sim = Tensor::new(&[[0.8f64, 0.2], [0.8, 0.2]], &Device::Cpu).unwrap();
        let l = soft_triple_loss(&sim, &t1(&[1.0, 0.0]), 0.01, 20.0)
            .unwrap()
            .to_vec1::<f64>()
            .unwrap();
        assert!((l[0] - (1.0 + (-11.8f64).exp()).ln()).abs() < 1e-12);
        // Wrong side: softplus(20 * (0.8 - 0.2 + 0.01)) = log(1 + e^12.2).
        assert!((l[1] - (1.0 + 12.2f64.exp()).ln()).abs() < 1e-9);
        // No overflow far on the wrong side.
        let far = soft_triple_loss(
            &Tensor::new(&[[1.0f64, -1.0]], &Device::Cpu).unwrap(),
            &t1(&[0.0]),
            0.01,
            1000.0,
        )
        .unwrap()
        .to_vec1::<f64>()
        .unwrap();
        assert!((far[0] - 1000.0 * 2.01).abs() < 1e-6);
    }

    #[test]
    fn the_unlabeled_loss_takes_the_argmax_class() {
        let sim = Tensor::new(&[[0.9f64, 0.1], [0.2, 0.3]], &Device::Cpu).unwrap();
        assert_eq!(
            pseudo_labels(&sim).unwrap().to_vec1::<f64>().unwrap(),
            vec![1.0, 0.0]
        );
        let lu = unlabeled_loss(&sim, 0.01, 20.0)
            .unwrap()
            .to_vec1::<f64>()
            .unwrap();
        // Both on their own side: softplus(20 * (-0.8 + 0.01)), softplus(20 * (-0.1 + 0.01)).
        assert!((lu[0] - (1.0 + (-15.8f64).exp()).ln()).abs() < 1e-12);
        assert!((lu[1] - (1.0 + (-1.8f64).exp()).ln()).abs() < 1e-12);
    }

    #[test]
    fn regression_and_means_over_chosen_points() {
        let t = t1(&[0.5, 0.9, 0.1]);
        let a = t1(&[1.0, 0.9, 0.6]);
        let r = regression(&t, &a, &[0, 2]).unwrap();
        assert!((r.to_scalar::<f64>().unwrap() - 0.25).abs() < 1e-12);
        assert_eq!(
            regression(&t, &a, &[]).unwrap().to_scalar::<f64>().unwrap(),
            0.0
        );
        let m = mean_at(&t1(&[1.0, 2.0, 4.0]), &[1, 2]).unwrap();
        assert_eq!(m.to_scalar::<f64>().unwrap(), 3.0);
        assert_eq!(mean_at(&t, &[]).unwrap().to_scalar::<f64>().unwrap(), 0.0);
    }

    #[test]
    fn bce_gradient_is_sigmoid_minus_target() {
        let z = candle_core::Var::new(&[-1.5f64, 0.3, 4.0], &Device::Cpu).unwrap();
        let y = t1(&[1.0, 0.0, 1.0]);
        let grads = bce_with_logits(z.as_tensor(), &y)
            .unwrap()
            .sum_all()
            .unwrap()
            .backward()
            .unwrap();
        let g = grads.get(z.as_tensor()).unwrap().to_vec1::<f64>().unwrap();
        for (i, (&zi, yi)) in [-1.5f64, 0.3, 4.0].iter().zip([1.0, 0.0, 1.0]).enumerate() {
            let want = 1.0 / (1.0 + (-zi).exp()) - yi;
            assert!((g[i] - want).abs() < 1e-12, "{i}: {} vs {want}", g[i]);
        }
    }

    #[test]
    fn the_regulariser_is_zero_when_off_and_matches_by_hand() {
        // Positive proxies orthogonal, negative ones opposite.
        let p = Tensor::new(
            &[[1.0f64, 0.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]],
            &Device::Cpu,
        )
        .unwrap();
        let r = soft_triple_regulariser(&p, 2, 1.0)
            .unwrap()
            .to_scalar::<f64>()
            .unwrap();
        // One pair a class: sqrt(2 + 1e-5) (orthogonal) and sqrt(4 + 1e-5)
        // (opposite), over cN K (K - 1) = 2 * 2 * 1.
        let want = ((2.0f64 + 1e-5).sqrt() + (4.0f64 + 1e-5).sqrt()) / 4.0;
        assert!((r - want).abs() < 1e-9, "{r} vs {want}");
        let off = soft_triple_regulariser(&p, 2, 0.0).unwrap();
        assert_eq!(off.to_scalar::<f64>().unwrap(), 0.0);
    }
}
