//! The backbone's per-neighbourhood layers as candle custom ops with
//! hand-written backward passes, for training.
//!
//! Composed from candle's general ops, attentive pooling makes a dozen
//! full passes over fresh `(n, k, c)` tensors forward and more backward;
//! each of those tensors is tens of megabytes the allocator faults in from
//! the kernel. (Attentive pooling itself is in `pool.rs`; training batch
//! norm, fused with its linear layer, in `norm.rs`.)
//! Here each op reads its inputs once, keeps a point's neighbourhood in
//! cache, and recomputes what the backward pass needs instead of storing
//! it. The tests check every op and gradient against the composed candle
//! version.

use std::sync::Arc;

use candle_core::{CpuStorage, CustomOp1, Device, Layout, Result, Shape, Storage, Tensor, bail};
use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use super::kernels::Fused;
use super::kernels::{Arith, Fma, Plain, leaky, vec_mat, vec_mat_n, with_fma};
use crate::spatial::K;

/// Points (or rows, for `norm.rs`'s batch norm: this times 64) per parallel task.
pub(crate) const CHUNK: usize = 64;

/// The f32 values of a contiguous CPU storage.
pub(crate) fn values<'a>(s: &'a CpuStorage, l: &Layout, what: &str) -> Result<&'a [f32]> {
    let CpuStorage::F32(v) = s else {
        bail!("{what}: expected f32");
    };
    match l.contiguous_offsets() {
        Some((a, b)) => Ok(&v[a..b]),
        None => bail!("{what}: expected a contiguous tensor"),
    }
}

/// Runs `f` on the f32 values of `t` (made contiguous).
pub(crate) fn with_values<R>(t: &Tensor, what: &str, f: impl FnOnce(&[f32]) -> R) -> Result<R> {
    let t = t.contiguous()?;
    let (storage, layout) = t.storage_and_layout();
    let Storage::Cpu(cpu) = &*storage else {
        bail!("{what}: the training ops run on the CPU");
    };
    Ok(f(values(cpu, layout, what)?))
}

pub(crate) fn tensor(v: Vec<f32>, shape: impl Into<Shape>) -> Result<Tensor> {
    Tensor::from_vec(v, shape, &Device::Cpu)
}

/// `out[r] += x[r] M` for every row `r` of `out` (`n > 0` values; `x`'s rows
/// as long as `M` has rows). Rows go through `M` in blocks: a short row
/// alone keeps too few sums in flight to hide the multiply-add latency.
/// Each value is summed in the same order as [`vec_mat`] row by row.
#[inline(always)]
pub(super) fn rows_mat<A: Arith>(x: &[f32], m: &[f32], n: usize, out: &mut [f32]) {
    match n {
        8 => rows_mat_n::<A, 8, 8>(x, m, out),
        16 => rows_mat_n::<A, 16, 4>(x, m, out),
        32 => rows_mat_n::<A, 32, 2>(x, m, out),
        _ => {
            for (xr, o) in x.chunks_exact(m.len() / n).zip(out.chunks_exact_mut(n)) {
                vec_mat::<A>(xr, m, o);
            }
        }
    }
}

#[inline(always)]
fn rows_mat_n<A: Arith, const N: usize, const R: usize>(x: &[f32], m: &[f32], out: &mut [f32]) {
    let (m_rows, _) = m.as_chunks::<N>();
    let c_in = m_rows.len();
    let (blocks, _) = out.as_chunks_mut::<N>();
    let mut done = 0;
    for block in blocks.chunks_exact_mut(R) {
        let mut acc = [[0.0f32; N]; R];
        for (a, o) in acc.iter_mut().zip(block.iter()) {
            *a = *o;
        }
        for (i, m_row) in m_rows.iter().enumerate() {
            for (q, a) in acc.iter_mut().enumerate() {
                let xi = x[(done + q) * c_in + i];
                for o in 0..N {
                    a[o] = A::fma(xi, m_row[o], a[o]);
                }
            }
        }
        for (a, o) in acc.iter().zip(block.iter_mut()) {
            *o = *a;
        }
        done += R;
    }
    for (r, o) in blocks[done..].iter_mut().enumerate() {
        vec_mat_n::<A, N>(&x[(done + r) * c_in..(done + r + 1) * c_in], m, o);
    }
}

/// `dW[o] += sum_j ds[j][o] x[j]` over the rows `j` of `ds` (`c` values
/// each) and `x` (as many as `dW`, `c` rows, has columns): each row of
/// `dW` stays in registers through all the rows. Per value, the same order
/// as adding `ds[j] x[j]^T` row after row.
#[inline(always)]
pub(super) fn add_outer<A: Arith>(ds: &[f32], c: usize, x: &[f32], dw: &mut [f32]) {
    match dw.len() / c {
        8 => add_outer_n::<A, 8>(ds, c, x, dw),
        16 => add_outer_n::<A, 16>(ds, c, x, dw),
        32 => add_outer_n::<A, 32>(ds, c, x, dw),
        64 => add_outer_n::<A, 64>(ds, c, x, dw),
        m => {
            for (d, xr) in ds.chunks_exact(c).zip(x.chunks_exact(m)) {
                for (o, &dso) in d.iter().enumerate() {
                    let row = &mut dw[o * m..(o + 1) * m];
                    for (v, &xv) in row.iter_mut().zip(xr) {
                        *v = A::fma(dso, xv, *v);
                    }
                }
            }
        }
    }
}

#[inline(always)]
fn add_outer_n<A: Arith, const N: usize>(ds: &[f32], c: usize, x: &[f32], dw: &mut [f32]) {
    let (x_rows, _) = x.as_chunks::<N>();
    let (dw_rows, _) = dw.as_chunks_mut::<N>();
    for (o, dw_row) in dw_rows.iter_mut().enumerate() {
        let mut acc = *dw_row;
        for (j, xr) in x_rows.iter().enumerate() {
            let dso = ds[j * c + o];
            for i in 0..N {
                acc[i] = A::fma(dso, xr[i], acc[i]);
            }
        }
        *dw_row = acc;
    }
}

/// The element-wise sum of `parts`, in their order.
pub(super) fn sum_in_order<T: Copy + Default + std::ops::AddAssign>(
    parts: Vec<Vec<T>>,
    width: usize,
) -> Vec<T> {
    let mut total = vec![T::default(); width];
    for part in parts {
        total.iter_mut().zip(part).for_each(|(t, v)| *t += v);
    }
    total
}

/// Random down-sampling's pooling: each kept point takes, per channel, the
/// max over its `K` neighbours of `x (n, c)`; output `(m, c)`.
struct GatherMax {
    pool: Arc<Vec<u32>>,
    /// The forward pass's argmax, for the backward pass.
    arg: Arc<std::sync::Mutex<Option<Vec<u32>>>>,
}

impl GatherMax {
    /// For each output value, the row of `x` that holds the max (first on ties).
    fn argmax(&self, x: &[f32], c: usize) -> Vec<u32> {
        let m = self.pool.len() / K;
        let mut arg = vec![0u32; m * c];
        let fma = Fma::detect();
        arg.par_chunks_mut(CHUNK * c)
            .enumerate()
            .for_each(|(k, out)| max_rows::dispatch(fma, x, c, &self.pool, k * CHUNK, out));
        arg
    }
}

mod max_rows {
    use super::*;

    /// `arg` (`c` per point) of points `first..`: per channel, the first of
    /// the point's `K` pooled rows of `x` that holds the max.
    #[inline(always)]
    fn points<A: Arith>(x: &[f32], c: usize, pool: &[u32], first: usize, arg: &mut [u32]) {
        let mut best = vec![0.0f32; c];
        for (r, a) in arg.chunks_exact_mut(c).enumerate() {
            let i = first + r;
            best.fill(f32::NEG_INFINITY);
            for &src in &pool[i * K..(i + 1) * K] {
                let row = &x[src as usize * c..(src as usize + 1) * c];
                // selects rather than branches, so that the loop vectorises
                for ((b, av), &v) in best.iter_mut().zip(a.iter_mut()).zip(row) {
                    let more = v > *b;
                    *b = if more { v } else { *b };
                    *av = if more { src } else { *av };
                }
            }
        }
    }
    with_fma!(points, points_avx, (x: &[f32], c: usize, pool: &[u32], first: usize, arg: &mut [u32]));
}

impl CustomOp1 for GatherMax {
    fn name(&self) -> &'static str {
        "gather-max"
    }

    fn cpu_fwd(&self, s: &CpuStorage, l: &Layout) -> Result<(CpuStorage, Shape)> {
        let (n, c) = l.shape().dims2()?;
        if self.pool.iter().any(|&j| j as usize >= n) || !self.pool.len().is_multiple_of(K) {
            bail!("max pooling: {} indices into {n} points", self.pool.len());
        }
        let x = values(s, l, "max pooling input")?;
        let arg = self.argmax(x, c);
        let out = arg
            .chunks_exact(c)
            .flat_map(|a| {
                a.iter()
                    .enumerate()
                    .map(|(o, &src)| x[src as usize * c + o])
            })
            .collect();
        *self.arg.lock().expect("argmax lock") = Some(arg);
        Ok((CpuStorage::F32(out), (self.pool.len() / K, c).into()))
    }

    fn bwd(&self, x: &Tensor, _res: &Tensor, grad: &Tensor) -> Result<Option<Tensor>> {
        let (n, c) = x.dims2()?;
        // A second backward pass of the same graph finds it taken: recomputed.
        let kept = self.arg.lock().expect("argmax lock").take();
        let arg = match kept {
            Some(arg) => arg,
            None => with_values(x, "x", |x| self.argmax(x, c))?,
        };
        let dx = with_values(grad, "grad", |g| {
            let mut dx = vec![0.0f32; n * c];
            for (a, g) in arg.chunks_exact(c).zip(g.chunks_exact(c)) {
                for (o, (&src, &gv)) in a.iter().zip(g).enumerate() {
                    dx[src as usize * c + o] += gv;
                }
            }
            dx
        })?;
        Ok(Some(tensor(dx, (n, c))?))
    }
}

/// `x (n, c)` max-pooled over the `K` rows `pool` names for each output
/// point: `(pool.len() / K, c)`.
pub fn gather_max(x: &Tensor, pool: &Arc<Vec<u32>>) -> Result<Tensor> {
    x.contiguous()?.apply_op1(GatherMax {
        pool: pool.clone(),
        arg: Default::default(),
    })
}

/// Leaky ReLU in one pass (candle's composes five), its gradient from the
/// output's sign.
struct LeakyRelu {
    slope: f32,
}

impl CustomOp1 for LeakyRelu {
    fn name(&self) -> &'static str {
        "leaky-relu"
    }

    fn cpu_fwd(&self, st: &CpuStorage, l: &Layout) -> Result<(CpuStorage, Shape)> {
        let x = values(st, l, "leaky ReLU input")?;
        let a = self.slope;
        let fma = Fma::detect();
        let mut out = vec![0.0f32; x.len()];
        out.par_chunks_mut(CHUNK * 256)
            .zip(x.par_chunks(CHUNK * 256))
            .for_each(|(o, x)| leaky_rows::dispatch(fma, a, x, x, o));
        Ok((CpuStorage::F32(out), l.shape().clone()))
    }

    fn bwd(&self, _x: &Tensor, res: &Tensor, grad: &Tensor) -> Result<Option<Tensor>> {
        let a = self.slope;
        let dx = with_values(res, "leaky ReLU output", |z| {
            with_values(grad, "grad", |g| {
                let fma = Fma::detect();
                let mut dx = vec![0.0f32; g.len()];
                dx.par_chunks_mut(CHUNK * 256)
                    .zip(z.par_chunks(CHUNK * 256).zip(g.par_chunks(CHUNK * 256)))
                    .for_each(|(o, (z, g))| leaky_rows::dispatch(fma, a, z, g, o));
                dx
            })
        })??;
        Ok(Some(tensor(dx, res.shape().clone())?))
    }
}

mod leaky_rows {
    use super::*;

    /// [`leaky`] of each value.
    #[inline(always)]
    fn rows<A: Arith>(slope: f32, sign: &[f32], v: &[f32], out: &mut [f32]) {
        for ((o, &s), &v) in out.iter_mut().zip(sign).zip(v) {
            *o = leaky(Some(slope), s, v);
        }
    }
    with_fma!(rows, rows_avx, (slope: f32, sign: &[f32], v: &[f32], out: &mut [f32]));
}

/// `x` where positive, `slope * x` elsewhere (f32 on the CPU; candle's
/// version otherwise).
pub fn leaky_relu(x: &Tensor, slope: f64) -> Result<Tensor> {
    if x.dtype() != candle_core::DType::F32 || !x.device().is_cpu() {
        return candle_nn::ops::leaky_relu(x, slope);
    }
    x.contiguous()?.apply_op1(LeakyRelu {
        slope: slope as f32,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use candle_core::Var;
    use rand::seq::SliceRandom;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Rows of `x` at `idx`, as `(m, K, c)`: the composed version.
    fn gather(x: &Tensor, idx: &Tensor, k: usize) -> Result<Tensor> {
        let c = x.dim(1)?;
        x.index_select(idx, 0)?.reshape(((), k, c))
    }

    pub(crate) fn random(rng: &mut ChaCha8Rng, shape: &[usize]) -> Var {
        let n = shape.iter().product();
        let v: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        Var::from_tensor(&tensor(v, shape).unwrap()).unwrap()
    }

    pub(crate) fn close(a: &Tensor, b: &Tensor, tol: f32, what: &str) {
        let a = a.flatten_all().unwrap().to_vec1::<f32>().unwrap();
        let b = b.flatten_all().unwrap().to_vec1::<f32>().unwrap();
        assert_eq!(a.len(), b.len(), "{what}: sizes");
        let scale = b.iter().fold(1e-3f32, |m, v| m.max(v.abs()));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(
                (x - y).abs() <= tol * scale,
                "{what}[{i}]: {x} against {y} (scale {scale})"
            );
        }
    }

    /// A loss that weighs every output differently, so every gradient entry
    /// is checked.
    fn weighted(out: &Tensor, rng: &mut ChaCha8Rng) -> Tensor {
        let w = random(rng, out.dims());
        (out * w.as_tensor()).unwrap().sum_all().unwrap()
    }

    /// The gradients of the same weighted loss of `fused` and `reference`
    /// with respect to each of `vars` agree within `tol`.
    pub(crate) fn same_gradients(
        fused: &Tensor,
        reference: &Tensor,
        vars: &[(&Var, &str)],
        tol: f32,
    ) {
        let ga = weighted(fused, &mut ChaCha8Rng::seed_from_u64(1))
            .backward()
            .unwrap();
        let gb = weighted(reference, &mut ChaCha8Rng::seed_from_u64(1))
            .backward()
            .unwrap();
        for (v, what) in vars {
            close(
                ga.get(v.as_tensor()).unwrap(),
                gb.get(v.as_tensor()).unwrap(),
                tol,
                what,
            );
        }
    }

    /// The blocked kernels give, to the bit, what one value at a time in
    /// the same order gives (the order training's results depend on).
    #[test]
    fn blocked_products_sum_in_row_order() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut draw =
            |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-1.0..1.0)).collect() };
        for (rows, c_in, n) in [
            (16, 8, 8),
            (17, 8, 16),
            (15, 32, 32),
            (16, 32, 64),
            (17, 64, 128),
            (5, 3, 24),
        ] {
            let (x, m, start) = (draw(rows * c_in), draw(c_in * n), draw(rows * n));
            let mut out = start.clone();
            rows_mat::<Plain>(&x, &m, n, &mut out);
            let mut want = start;
            for r in 0..rows {
                for o in 0..n {
                    for i in 0..c_in {
                        want[r * n + o] += x[r * c_in + i] * m[i * n + o];
                    }
                }
            }
            assert_eq!(out, want, "rows_mat, {rows} rows of {c_in} by {n}");
        }
        for (pairs, c, m) in [
            (16, 16, 8),
            (16, 8, 16),
            (7, 64, 32),
            (16, 64, 64),
            (16, 5, 64),
            (3, 6, 24),
        ] {
            let (ds, x, start) = (draw(pairs * c), draw(pairs * m), draw(c * m));
            let mut dw = start.clone();
            add_outer::<Plain>(&ds, c, &x, &mut dw);
            let mut want = start;
            for j in 0..pairs {
                for o in 0..c {
                    for i in 0..m {
                        want[o * m + i] += ds[j * c + o] * x[j * m + i];
                    }
                }
            }
            assert_eq!(dw, want, "add_outer, {pairs} pairs of {c} by {m}");
        }
    }

    #[test]
    fn gather_max_matches_candle() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (n, m, c) = (40, 10, 6);
        // Distinct rows per neighbourhood, as kNN gives (candle's max
        // backward counts a repeated row once per copy).
        let pool: Vec<u32> = (0..m)
            .flat_map(|_| {
                let mut rows: Vec<u32> = (0..n as u32).collect();
                rows.shuffle(&mut rng);
                rows.truncate(K);
                rows
            })
            .collect();
        let pool = Arc::new(pool);
        let x = random(&mut rng, &[n, c]);
        let idx = Tensor::from_slice(&pool[..], pool.len(), &Device::Cpu).unwrap();
        let reference = gather(x.as_tensor(), &idx, K).unwrap().max(1).unwrap();
        let fused = gather_max(x.as_tensor(), &pool).unwrap();
        close(&fused, &reference, 0.0, "max");
        same_gradients(&fused, &reference, &[(&x, "dx")], 1e-6);
    }

    #[test]
    fn leaky_relu_matches_candle() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let x = random(&mut rng, &[700, 5]);
        let fused = leaky_relu(x.as_tensor(), 0.2).unwrap();
        let reference = candle_nn::ops::leaky_relu(x.as_tensor(), 0.2).unwrap();
        close(&fused, &reference, 0.0, "leaky");
        same_gradients(&fused, &reference, &[(&x, "dx")], 0.0);
    }
}
