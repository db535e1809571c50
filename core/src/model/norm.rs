//! A shared MLP's training pass as one candle custom op: the linear
//! layer's product, batch norm on the batch's statistics and the leaky
//! ReLU, with a hand-written backward pass.
//!
//! Composed from candle's ops, the product and the norm are two graph
//! nodes, and candle's backward pass gives the product's output, a
//! `(rows, c)` tensor of up to tens of megabytes, a zeroed gradient and
//! an add before the product's backward reads it. Fused, that gradient
//! never leaves the op. The products are the gemm crate calls candle's
//! CPU matmul makes, with the same strides, so they round as before.

use std::sync::{Arc, Mutex};

use candle_core::{CpuStorage, CustomOp3, Layout, Result, Shape, Tensor, bail};
use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use super::kernels::Fused;
use super::kernels::{Arith, Fma, Plain, leaky, with_fma};
use super::ops::{CHUNK, sum_in_order, tensor, values, with_values};
use crate::product::product;

/// `linear (no bias) -> batch norm -> optional leaky ReLU` over the rows
/// of `x (rows, c_in)`. Inputs: `x`, `W (c, c_in)`, `[gamma; beta] (2, c)`.
struct LinearNorm {
    eps: f32,
    slope: Option<f32>,
    /// The product and the batch's statistics, for the running statistics
    /// and the backward pass.
    state: Arc<Mutex<Option<State>>>,
}

pub(super) struct State {
    /// `x W^T`, `(rows, c)`.
    y: Vec<f32>,
    pub mean: Vec<f32>,
    /// The biased variance.
    pub var: Vec<f32>,
}

/// Per-channel sums over row chunks, in parallel: `f(rows, acc)` adds a
/// chunk's share to `acc` (`width` values). Chunks are fixed and summed in
/// order, so the result does not depend on the threads (training is
/// deterministic by seed).
fn channel_sums(
    rows: usize,
    width: usize,
    f: impl Fn(std::ops::Range<usize>, &mut [f64]) + Sync,
) -> Vec<f64> {
    let step = CHUNK * 64;
    let parts: Vec<Vec<f64>> = (0..rows.div_ceil(step))
        .into_par_iter()
        .map(|chunk| {
            let mut acc = vec![0.0f64; width];
            f(chunk * step..((chunk + 1) * step).min(rows), &mut acc);
            acc
        })
        .collect();
    sum_in_order(parts, width)
}

/// The batch's forward pass on row-major values: `leaky(batch_norm(x
/// W^T))` over `rows` rows of `x`, with `W (c, c_in)` and `c = gamma.len()`.
/// Returns the output and the [`State`] its backward pass takes.
#[allow(clippy::too_many_arguments)]
pub(super) fn norm_forward(
    x: &[f32],
    c_in: usize,
    w: &[f32],
    gamma: &[f32],
    beta: &[f32],
    eps: f32,
    slope: Option<f32>,
) -> Result<(Vec<f32>, State)> {
    let c = gamma.len();
    let rows = x.len() / c_in.max(1);
    if c_in == 0 || x.len() != rows * c_in || w.len() != c * c_in || beta.len() != c || rows < 2 {
        bail!(
            "linear and batch norm of {rows} x {c_in} by {} values for {c} channels",
            w.len()
        );
    }
    // W^T is W's storage read by columns, as `matmul(&w.t())` reads it.
    let y = product((rows, c, c_in), x, (c_in, 1), w, (1, c_in))?;
    normalise(y, gamma, beta, eps, slope)
}

/// Batch norm on the batch's statistics and the optional leaky ReLU, over
/// the rows of the product `y` (`gamma.len()` channels).
pub(super) fn normalise(
    y: Vec<f32>,
    gamma: &[f32],
    beta: &[f32],
    eps: f32,
    slope: Option<f32>,
) -> Result<(Vec<f32>, State)> {
    let c = gamma.len();
    let rows = y.len() / c.max(1);
    if c == 0 || y.len() != rows * c || beta.len() != c || rows < 2 {
        bail!("batch norm of {} values over {c} channels", y.len());
    }
    let fma = Fma::detect();
    let sum = channel_sums(rows, c, |r, acc| {
        norm_sum::dispatch(fma, &y[r.start * c..r.end * c], acc)
    });
    let mean: Vec<f32> = sum.iter().map(|s| (s / rows as f64) as f32).collect();
    let sq = channel_sums(rows, c, |r, acc| {
        norm_square::dispatch(fma, &y[r.start * c..r.end * c], &mean, acc)
    });
    let var: Vec<f32> = sq.iter().map(|s| (s / rows as f64) as f32).collect();
    let scale: Vec<f32> = var
        .iter()
        .zip(gamma)
        .map(|(v, g)| g / (v + eps).sqrt())
        .collect();
    let shift: Vec<f32> = (0..c).map(|o| beta[o] - mean[o] * scale[o]).collect();
    let mut out = vec![0.0f32; y.len()];
    out.par_chunks_mut(CHUNK * 64 * c)
        .zip(y.par_chunks(CHUNK * 64 * c))
        .for_each(|(o, ys)| norm_apply::dispatch(fma, ys, &scale, &shift, slope, o));
    Ok((out, State { y, mean, var }))
}

/// What [`norm_backward`] gives: `dx` (where asked), `dW (c, c_in)` and
/// `[dgamma; dbeta] (2, c)`.
pub(super) struct NormGrads {
    pub dx: Option<Vec<f32>>,
    pub dw: Vec<f32>,
    pub dgb: Vec<f32>,
}

/// The backward pass of [`norm_forward`] from the output's gradient `g`.
/// The leaky ReLU's sign is read from `z` with `slope`: the pass's own
/// output, or, where the ReLU comes after a sum (a residual block's), that
/// sum's output.
#[allow(clippy::too_many_arguments)]
pub(super) fn norm_backward(
    state: State,
    x: &[f32],
    c_in: usize,
    w: &[f32],
    gamma: &[f32],
    eps: f32,
    slope: Option<f32>,
    z: &[f32],
    g: &[f32],
    want_dx: bool,
) -> Result<NormGrads> {
    let rows = state.y.len() / state.mean.len().max(1);
    if x.len() != rows * c_in {
        bail!("linear and batch norm: backward of {rows} rows from another input");
    }
    let (dy, dgb) = norm_dy(state, gamma, eps, slope, z, g)?;
    let c = gamma.len();
    // dx = dy W, skipped for inputs without a gradient (the geometry).
    let dx = if want_dx {
        Some(product((rows, c_in, c), &dy, (c, 1), w, (c_in, 1))?)
    } else {
        None
    };
    // dW^T = x^T dy, as candle computes it for `w.t()`, then laid out as W.
    let dwt = product((c_in, c, rows), x, (1, c_in), &dy, (c, 1))?;
    let mut dw = vec![0.0f32; c * c_in];
    for (i, row) in dwt.chunks_exact(c).enumerate() {
        for (o, &v) in row.iter().enumerate() {
            dw[o * c_in + i] = v;
        }
    }
    Ok(NormGrads { dx, dw, dgb })
}

/// Batch norm's (and the ReLU's) backward pass: the product's gradient
/// `dy` and `[dgamma; dbeta]`, from the output's gradient `g` (the sign
/// read from `z`, as [`norm_backward`] says).
pub(super) fn norm_dy(
    state: State,
    gamma: &[f32],
    eps: f32,
    slope: Option<f32>,
    z: &[f32],
    g: &[f32],
) -> Result<(Vec<f32>, Vec<f32>)> {
    let State { mut y, mean, var } = state;
    let c = mean.len();
    let rows = y.len() / c;
    if z.len() != y.len() || g.len() != y.len() || gamma.len() != c {
        bail!("batch norm: backward of {rows} x {c} on other shapes");
    }
    let inv: Vec<f32> = var.iter().map(|v| 1.0 / (v + eps).sqrt()).collect();
    let fma = Fma::detect();
    // The gradient of `y`, in `y`'s place (the backward pass is its last
    // reader), then the two products.
    let sums = channel_sums(rows, 2 * c, |r, acc| {
        let span = r.start * c..r.end * c;
        let (y, z, g) = (&y[span.clone()], &z[span.clone()], &g[span]);
        norm_grad_sums::dispatch(fma, y, z, g, &mean, &inv, slope, acc)
    });
    let n = rows as f32;
    let mean_dy: Vec<f32> = (0..c).map(|o| sums[o] as f32 / n).collect();
    let mean_dyx: Vec<f32> = (0..c).map(|o| sums[c + o] as f32 / n).collect();
    let stats = NormGrad {
        mean: &mean,
        inv: &inv,
        gamma,
        mean_dy: &mean_dy,
        mean_dyx: &mean_dyx,
        slope,
    };
    let step = CHUNK * 64 * c;
    y.par_chunks_mut(step).enumerate().for_each(|(chunk, ys)| {
        let span = chunk * step..chunk * step + ys.len();
        let (z, g) = (&z[span.clone()], &g[span]);
        norm_grad_rows::dispatch(fma, ys, z, g, &stats)
    });
    let dgb: Vec<f32> = (0..c)
        .map(|o| sums[c + o] as f32)
        .chain((0..c).map(|o| sums[o] as f32))
        .collect();
    Ok((y, dgb))
}

impl CustomOp3 for LinearNorm {
    fn name(&self) -> &'static str {
        "linear-norm"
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
        let x = values(s1, l1, "linear input")?;
        let w = values(s2, l2, "linear weight")?;
        let gb = values(s3, l3, "gamma and beta")?;
        let (rows, c_in) = l1.shape().dims2()?;
        let (c, w_in) = l2.shape().dims2()?;
        if w_in != c_in || gb.len() != 2 * c {
            bail!("linear and batch norm of {rows} x {c_in} by {c} x {w_in}");
        }
        let (gamma, beta) = gb.split_at(c);
        let (out, state) = norm_forward(x, c_in, w, gamma, beta, self.eps, self.slope)?;
        *self.state.lock().expect("state lock") = Some(state);
        Ok((CpuStorage::F32(out), Shape::from((rows, c))))
    }

    fn bwd(
        &self,
        x: &Tensor,
        w: &Tensor,
        gb: &Tensor,
        res: &Tensor,
        grad: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let state = self.state.lock().expect("state lock").take();
        let Some(state) = state else {
            bail!("linear and batch norm: backward before forward");
        };
        let (rows, c_in) = x.dims2()?;
        let c = state.mean.len();
        let gamma = gb.narrow(0, 0, 1)?.flatten_all()?.to_vec1::<f32>()?;
        let grads = with_values(x, "x", |xv| {
            with_values(w, "W", |wv| {
                with_values(res, "res", |z| {
                    with_values(grad, "grad", |g| {
                        norm_backward(
                            state,
                            xv,
                            c_in,
                            wv,
                            &gamma,
                            self.eps,
                            self.slope,
                            z,
                            g,
                            x.track_op(),
                        )
                    })
                })
            })
        })?????;
        let dx = grads.dx.map(|dx| tensor(dx, (rows, c_in))).transpose()?;
        Ok((
            dx,
            Some(tensor(grads.dw, (c, c_in))?),
            Some(tensor(grads.dgb, (2, c))?),
        ))
    }
}

// Batch norm's row kernels, compiled for AVX2 where the CPU has it. They
// use no multiply-add, so every CPU computes the same values.

mod norm_sum {
    use super::*;

    /// Adds each row of `x` (`acc.len()` channels) to `acc`.
    #[inline(always)]
    fn rows<A: Arith>(x: &[f32], acc: &mut [f64]) {
        for row in x.chunks_exact(acc.len()) {
            acc.iter_mut().zip(row).for_each(|(a, &v)| *a += v as f64);
        }
    }
    with_fma!(rows, rows_avx, (x: &[f32], acc: &mut [f64]));
}

mod norm_square {
    use super::*;

    /// Adds each row's squared deviation from `mean` to `acc`.
    #[inline(always)]
    fn rows<A: Arith>(x: &[f32], mean: &[f32], acc: &mut [f64]) {
        for row in x.chunks_exact(acc.len()) {
            for ((a, &v), &m) in acc.iter_mut().zip(row).zip(mean) {
                let d = (v - m) as f64;
                *a += d * d;
            }
        }
    }
    with_fma!(rows, rows_avx, (x: &[f32], mean: &[f32], acc: &mut [f64]));
}

mod norm_apply {
    use super::*;

    /// `out = leaky(x * scale + shift)`, row by row.
    #[inline(always)]
    fn rows<A: Arith>(
        x: &[f32],
        scale: &[f32],
        shift: &[f32],
        slope: Option<f32>,
        out: &mut [f32],
    ) {
        let c = scale.len();
        for (orow, xrow) in out.chunks_exact_mut(c).zip(x.chunks_exact(c)) {
            for (((ov, &xv), &s), &b) in orow.iter_mut().zip(xrow).zip(scale).zip(shift) {
                let y = xv * s + b;
                *ov = leaky(slope, y, y);
            }
        }
    }
    with_fma!(rows, rows_avx, (x: &[f32], scale: &[f32], shift: &[f32], slope: Option<f32>, out: &mut [f32]));
}

mod norm_grad_sums {
    use super::*;

    /// Adds each row's `dy` to `acc[..c]` and `dy * xhat` to `acc[c..]`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn rows<A: Arith>(
        x: &[f32],
        z: &[f32],
        g: &[f32],
        mean: &[f32],
        inv: &[f32],
        slope: Option<f32>,
        acc: &mut [f64],
    ) {
        let c = mean.len();
        let (acc_dy, acc_dyx) = acc.split_at_mut(c);
        for ((xr, zr), gr) in x
            .chunks_exact(c)
            .zip(z.chunks_exact(c))
            .zip(g.chunks_exact(c))
        {
            for o in 0..c {
                let d = leaky(slope, zr[o], gr[o]) as f64;
                acc_dy[o] += d;
                acc_dyx[o] += d * ((xr[o] - mean[o]) * inv[o]) as f64;
            }
        }
    }
    with_fma!(rows, rows_avx, (x: &[f32], z: &[f32], g: &[f32], mean: &[f32], inv: &[f32], slope: Option<f32>, acc: &mut [f64]));
}

/// What batch norm's `dx` needs per channel.
struct NormGrad<'a> {
    mean: &'a [f32],
    inv: &'a [f32],
    gamma: &'a [f32],
    mean_dy: &'a [f32],
    mean_dyx: &'a [f32],
    slope: Option<f32>,
}

mod norm_grad_rows {
    use super::*;

    /// `dx = gamma * inv * (dy - mean(dy) - xhat * mean(dy * xhat))`, in
    /// place of `x`.
    #[inline(always)]
    fn rows<A: Arith>(x: &mut [f32], z: &[f32], g: &[f32], s: &NormGrad) {
        let c = s.mean.len();
        for ((xr, zr), gr) in x
            .chunks_exact_mut(c)
            .zip(z.chunks_exact(c))
            .zip(g.chunks_exact(c))
        {
            for o in 0..c {
                let xhat = (xr[o] - s.mean[o]) * s.inv[o];
                let d = leaky(s.slope, zr[o], gr[o]);
                xr[o] = s.gamma[o] * s.inv[o] * (d - s.mean_dy[o] - xhat * s.mean_dyx[o]);
            }
        }
    }
    with_fma!(rows, rows_avx, (x: &mut [f32], z: &[f32], g: &[f32], s: &NormGrad));
}

/// A shared MLP's training pass: `leaky(batch_norm(x W^T))` over the rows
/// of `x (rows, c_in)`, with `W (c, c_in)`, on the batch's statistics.
/// Returns the output `(rows, c)` and the batch's mean and biased
/// variance of `x W^T`.
pub fn linear_norm_leaky(
    x: &Tensor,
    w: &Tensor,
    gamma: &Tensor,
    beta: &Tensor,
    eps: f64,
    slope: Option<f64>,
) -> Result<(Tensor, Vec<f32>, Vec<f32>)> {
    let state = Arc::new(Mutex::new(None));
    let op = LinearNorm {
        eps: eps as f32,
        slope: slope.map(|s| s as f32),
        state: state.clone(),
    };
    let gb = Tensor::stack(&[gamma, beta], 0)?;
    let out = x.contiguous()?.apply_op3(&w.contiguous()?, &gb, op)?;
    let (mean, var) = batch_stats(&state)?;
    Ok((out, mean, var))
}

/// The batch's mean and biased variance an op's forward pass left in
/// `state`, for the running statistics.
pub(super) fn batch_stats(state: &Mutex<Option<State>>) -> Result<(Vec<f32>, Vec<f32>)> {
    let guard = state.lock().expect("state lock");
    let Some(s) = guard.as_ref() else {
        bail!("batch norm: no statistics");
    };
    Ok((s.mean.clone(), s.var.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ops::tests::{close, random, same_gradients};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The composed candle version: product, batch norm, leaky ReLU.
    fn composed(
        x: &Tensor,
        w: &Tensor,
        gamma: &Tensor,
        beta: &Tensor,
        slope: Option<f64>,
    ) -> (Tensor, Tensor, Tensor) {
        let y = x.matmul(&w.t().unwrap()).unwrap();
        let mu = y.mean_keepdim(0).unwrap();
        let centred = y.broadcast_sub(&mu).unwrap();
        let v = centred.sqr().unwrap().mean_keepdim(0).unwrap();
        let mut out = centred
            .broadcast_div(&(v.clone() + 1e-5).unwrap().sqrt().unwrap())
            .unwrap()
            .broadcast_mul(gamma)
            .unwrap()
            .broadcast_add(beta)
            .unwrap();
        if let Some(s) = slope {
            out = candle_nn::ops::leaky_relu(&out, s).unwrap();
        }
        (out, mu.squeeze(0).unwrap(), v.squeeze(0).unwrap())
    }

    #[test]
    fn linear_norm_matches_candle_forward_and_backward() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for (slope, c_in, c) in [(Some(0.2), 4, 8), (None, 6, 3)] {
            let rows = 5000;
            let x = random(&mut rng, &[rows, c_in]);
            let x_shifted = (x.as_tensor() * 3.0).unwrap().affine(1.0, 0.5).unwrap();
            let w = random(&mut rng, &[c, c_in]);
            let gamma = random(&mut rng, &[c]);
            let beta = random(&mut rng, &[c]);
            let (g, b) = (gamma.as_tensor(), beta.as_tensor());
            let (fused, mean, var) =
                linear_norm_leaky(&x_shifted, w.as_tensor(), g, b, 1e-5, slope).unwrap();
            let (reference, mu, v) = composed(&x_shifted, w.as_tensor(), g, b, slope);
            close(&fused, &reference, 1e-5, "normalised");
            close(&tensor(mean, c).unwrap(), &mu, 1e-5, "mean");
            close(&tensor(var, c).unwrap(), &v, 1e-5, "var");
            let vars = [(&x, "dx"), (&w, "dW"), (&gamma, "dgamma"), (&beta, "dbeta")];
            same_gradients(&fused, &reference, &vars, 1e-3);
        }
    }

    #[test]
    fn an_input_without_a_gradient_gets_none_and_the_weight_still_learns() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let x = random(&mut rng, &[300, 4]).as_tensor().detach();
        let w = random(&mut rng, &[8, 4]);
        let (gamma, beta) = (random(&mut rng, &[8]), random(&mut rng, &[8]));
        let (out, _, _) = linear_norm_leaky(
            &x,
            w.as_tensor(),
            gamma.as_tensor(),
            beta.as_tensor(),
            1e-5,
            Some(0.2),
        )
        .unwrap();
        let (reference, _, _) = composed(
            &x,
            w.as_tensor(),
            gamma.as_tensor(),
            beta.as_tensor(),
            Some(0.2),
        );
        let grads = (out * 1.5).unwrap().sum_all().unwrap().backward().unwrap();
        assert!(grads.get(&x).is_none(), "a constant input gets no gradient");
        let expected = (reference * 1.5)
            .unwrap()
            .sum_all()
            .unwrap()
            .backward()
            .unwrap();
        close(
            grads.get(w.as_tensor()).unwrap(),
            expected.get(w.as_tensor()).unwrap(),
            1e-4,
            "dW",
        );
    }

    #[test]
    fn mismatched_shapes_and_single_rows_are_refused() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (gamma, beta) = (random(&mut rng, &[8]), random(&mut rng, &[8]));
        let (g, b) = (gamma.as_tensor(), beta.as_tensor());
        let w = random(&mut rng, &[8, 4]);
        let wrong_width = random(&mut rng, &[10, 5]);
        assert!(
            linear_norm_leaky(wrong_width.as_tensor(), w.as_tensor(), g, b, 1e-5, None).is_err()
        );
        let one_row = random(&mut rng, &[1, 4]);
        assert!(linear_norm_leaky(one_row.as_tensor(), w.as_tensor(), g, b, 1e-5, None).is_err());
    }
}
