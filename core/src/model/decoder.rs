//! A decoder layer's training pass as one candle custom op: nearest
//! up-sampling of the coarser layer, its concatenation after the skip
//! connection, and the shared MLP over both.
//!
//! The product of `[skip, coarse[up]]` with `W = [W_s, W_u]` is `skip
//! W_s^T + (coarse W_u^T)[up]`: the coarse half is multiplied at the
//! coarse layer's rows (a quarter of the fine ones) and gathered after,
//! and its gradient is summed into the coarse rows before its products.
//! Neither the gathered rows nor the concatenation is ever made, nor their
//! gradients, which candle's backward pass would zero and add first.

use std::sync::{Arc, Mutex};

use candle_core::{CpuStorage, CustomOp3, Layout, Result, Shape, Tensor, bail};

use super::norm::{State, batch_stats, norm_dy, normalise};
use super::ops::{tensor, values, with_values};
use crate::product::product;

/// `leaky(batch_norm([skip, coarse[up]] W^T))`. Inputs: `skip (n, cs)`,
/// `coarse (m, cu)`, `[W; gamma; beta]` flat with `W (c, cs + cu)`.
struct UpNorm {
    up: Arc<Vec<u32>>,
    c: usize,
    eps: f32,
    slope: Option<f32>,
    state: Arc<Mutex<Option<State>>>,
}

impl UpNorm {
    /// `(n, cs, m, cu)` from the inputs' shapes.
    fn dims(
        &self,
        skip: &Shape,
        coarse: &Shape,
        p: &Shape,
    ) -> Result<(usize, usize, usize, usize)> {
        let (n, cs) = skip.dims2()?;
        let (m, cu) = coarse.dims2()?;
        let c = self.c;
        if n != self.up.len() || p.elem_count() != c * (cs + cu) + 2 * c || cs == 0 || cu == 0 {
            bail!("up-sampling of {coarse:?} after {skip:?} by {p:?} into {c} channels");
        }
        Ok((n, cs, m, cu))
    }
}

impl CustomOp3 for UpNorm {
    fn name(&self) -> &'static str {
        "up-norm"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
        s3: &CpuStorage,
        l3: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let (n, cs, m, cu) = self.dims(l1.shape(), l2.shape(), l3.shape())?;
        if self.up.iter().any(|&j| j as usize >= m) {
            bail!("up-sampling: an index past the coarse layer's {m} points");
        }
        let (skip, coarse, p) = (
            values(s1, l1, "skip")?,
            values(s2, l2, "coarse")?,
            values(s3, l3, "parameters")?,
        );
        let (c, width) = (self.c, cs + cu);
        let (w, gb) = p.split_at(c * width);
        // W_s^T and W_u^T: W's columns, read in place.
        let mut y = product((n, c, cs), skip, (cs, 1), w, (1, width))?;
        let yu = product((m, c, cu), coarse, (cu, 1), &w[cs..], (1, width))?;
        for (row, &j) in y.chunks_exact_mut(c).zip(self.up.iter()) {
            let from = &yu[j as usize * c..(j as usize + 1) * c];
            row.iter_mut().zip(from).for_each(|(a, &b)| *a += b);
        }
        let (gamma, beta) = gb.split_at(c);
        let (out, state) = normalise(y, gamma, beta, self.eps, self.slope)?;
        *self.state.lock().expect("state lock") = Some(state);
        Ok((CpuStorage::F32(out), Shape::from((n, c))))
    }

    fn bwd(
        &self,
        skip: &Tensor,
        coarse: &Tensor,
        p: &Tensor,
        res: &Tensor,
        grad: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let (n, cs, m, cu) = self.dims(skip.shape(), coarse.shape(), p.shape())?;
        let Some(state) = self.state.lock().expect("state lock").take() else {
            bail!("up-sampling: backward before forward");
        };
        let (c, width) = (self.c, cs + cu);
        let pv = p.flatten_all()?.to_vec1::<f32>()?;
        let (w, gb) = pv.split_at(c * width);
        let gamma = &gb[..c];
        let (dy, dgb) = with_values(res, "res", |z| {
            with_values(grad, "grad", |g| {
                norm_dy(state, gamma, self.eps, self.slope, z, g)
            })
        })???;
        // The coarse rows' gradient: each fine row's, summed in row order.
        let mut dyc = vec![0.0f32; m * c];
        for (row, &j) in dy.chunks_exact(c).zip(self.up.iter()) {
            let to = &mut dyc[j as usize * c..(j as usize + 1) * c];
            to.iter_mut().zip(row).for_each(|(a, &b)| *a += b);
        }
        let d_skip = if skip.track_op() {
            Some(product((n, cs, c), &dy, (c, 1), w, (width, 1))?)
        } else {
            None
        };
        let d_coarse = if coarse.track_op() {
            Some(product((m, cu, c), &dyc, (c, 1), &w[cs..], (width, 1))?)
        } else {
            None
        };
        // dW^T's two blocks of rows, laid out as W's two blocks of columns.
        let dws = with_values(skip, "skip", |x| {
            product((cs, c, n), x, (1, cs), &dy, (c, 1))
        })??;
        let dwu = with_values(coarse, "coarse", |x| {
            product((cu, c, m), x, (1, cu), &dyc, (c, 1))
        })??;
        let mut dp = vec![0.0f32; pv.len()];
        for (i, row) in dws.chunks_exact(c).chain(dwu.chunks_exact(c)).enumerate() {
            for (o, &v) in row.iter().enumerate() {
                dp[o * width + i] = v;
            }
        }
        dp[c * width..].copy_from_slice(&dgb);
        Ok((
            d_skip.map(|d| tensor(d, (n, cs))).transpose()?,
            d_coarse.map(|d| tensor(d, (m, cu))).transpose()?,
            Some(tensor(dp, p.shape().clone())?),
        ))
    }
}

/// A decoder layer's training pass: `skip (n, cs)` and `coarse (m, cu)`
/// with `up (n)` each fine point's coarse point, through `W (c, cs + cu)`,
/// batch norm on the batch's statistics and the optional leaky ReLU.
/// Returns the output `(n, c)` and the batch's mean and biased variance
/// of the product.
#[allow(clippy::too_many_arguments)]
pub(super) fn up_norm(
    skip: &Tensor,
    coarse: &Tensor,
    up: &Arc<Vec<u32>>,
    w: &Tensor,
    gamma: &Tensor,
    beta: &Tensor,
    eps: f64,
    slope: Option<f64>,
) -> Result<(Tensor, Vec<f32>, Vec<f32>)> {
    let state = Arc::new(Mutex::new(None));
    let op = UpNorm {
        up: up.clone(),
        c: w.dim(0)?,
        eps: eps as f32,
        slope: slope.map(|s| s as f32),
        state: state.clone(),
    };
    let p = Tensor::cat(&[&w.flatten_all()?, gamma, beta], 0)?;
    let out = skip
        .contiguous()?
        .apply_op3(&coarse.contiguous()?, &p, op)?;
    let (mean, var) = batch_stats(&state)?;
    Ok((out, mean, var))
}

#[cfg(test)]
mod tests {
    use crate::model::layers::{Norm, SharedMlp};
    use crate::model::ops::tests::{close, random, same_gradients};
    use candle_core::{D, DType, Device, Tensor};
    use candle_nn::{VarBuilder, VarMap};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The fused decoder layer gives what gathering, concatenating and the
    /// shared MLP give, in values, running statistics and gradients.
    #[test]
    fn the_fused_decoder_layer_matches_the_composed_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for (n, m, cs, cu, c, slope) in [
            (900, 230, 32, 128, 32, Some(0.2)),
            (500, 120, 8, 16, 5, None),
        ] {
            let vm = VarMap::new();
            let vb = VarBuilder::from_varmap(&vm, DType::F32, &Device::Cpu);
            let mlp = SharedMlp::new(cs + cu, c, true, slope, vb).unwrap();
            let skip = random(&mut rng, &[n, cs]);
            let coarse = random(&mut rng, &[m, cu]);
            let up: Vec<u32> = (0..n).map(|_| rng.random_range(0..m as u32)).collect();
            let up = Tensor::from_vec(up, n, &Device::Cpu).unwrap();
            let train = Norm::Batch { momentum: 1.0 };
            let running = || {
                let data = vm.data().lock().unwrap();
                let mut names: Vec<&String> =
                    data.keys().filter(|k| k.contains("running")).collect();
                names.sort();
                names
                    .iter()
                    .map(|k| data[*k].as_tensor().copy().unwrap())
                    .collect::<Vec<_>>()
            };
            let fused = mlp
                .forward_up(skip.as_tensor(), coarse.as_tensor(), &up, train)
                .unwrap();
            let after_fused = running();
            let gathered = coarse.as_tensor().index_select(&up, 0).unwrap();
            let joined = Tensor::cat(&[skip.as_tensor(), &gathered], D::Minus1).unwrap();
            let composed = mlp.forward_t(&joined, train).unwrap();
            close(&fused, &composed, 1e-5, "output");
            for (a, b) in after_fused.iter().zip(running()) {
                close(a, &b, 1e-5, "running statistics");
            }
            let data = vm.data().lock().unwrap();
            let weight = data.get("linear.weight").unwrap().clone();
            let gamma = data.get("norm.weight").unwrap().clone();
            let beta = data.get("norm.bias").unwrap().clone();
            drop(data);
            let vars = [
                (&skip, "d skip"),
                (&coarse, "d coarse"),
                (&weight, "dW"),
                (&gamma, "dgamma"),
                (&beta, "dbeta"),
            ];
            same_gradients(&fused, &composed, &vars, 1e-4);
        }
    }
}
