//! The backbone's per-neighbourhood layers as candle custom ops with
//! hand-written backward passes, for training.
//!
//! Composed from candle's general ops, attentive pooling makes a dozen
//! full passes over fresh `(n, k, c)` tensors forward and more backward;
//! each of those tensors is tens of megabytes the allocator faults in from
//! the kernel. (Training batch norm, fused with its linear layer, is in
//! `norm.rs`.)
//! Here each op reads its inputs once, keeps a point's neighbourhood in
//! cache, and recomputes what the backward pass needs instead of storing
//! it. The tests check every op and gradient against the composed candle
//! version.

use std::sync::Arc;

use candle_core::{
    CpuStorage, CustomOp1, CustomOp3, Device, Layout, Result, Shape, Storage, Tensor, bail,
};
use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use super::kernels::Fused;
use super::kernels::{Arith, Fma, Plain, exp_nonpositive, leaky, vec_mat, vec_mat_n, with_fma};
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
fn rows_mat<A: Arith>(x: &[f32], m: &[f32], n: usize, out: &mut [f32]) {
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

/// `dW[o] += sum_j ds[j][o] x[j]` over the rows `j` of `ds` and `x` (`c`
/// values each; `dW` is `c x c`): each row of `dW` stays in registers
/// through all the rows. Per value, the same order as adding `ds[j] x[j]^T`
/// row after row.
#[inline(always)]
fn add_outer<A: Arith>(ds: &[f32], x: &[f32], dw: &mut [f32]) {
    match (dw.len() as f64).sqrt() as usize {
        8 => add_outer_n::<A, 8>(ds, x, dw),
        16 => add_outer_n::<A, 16>(ds, x, dw),
        32 => add_outer_n::<A, 32>(ds, x, dw),
        64 => add_outer_n::<A, 64>(ds, x, dw),
        c => {
            for (d, xr) in ds.chunks_exact(c).zip(x.chunks_exact(c)) {
                for (o, &dso) in d.iter().enumerate() {
                    let row = &mut dw[o * c..(o + 1) * c];
                    for (v, &xv) in row.iter_mut().zip(xr) {
                        *v = A::fma(dso, xv, *v);
                    }
                }
            }
        }
    }
}

#[inline(always)]
fn add_outer_n<A: Arith, const N: usize>(ds: &[f32], x: &[f32], dw: &mut [f32]) {
    let (x_rows, _) = x.as_chunks::<N>();
    let (dw_rows, _) = dw.as_chunks_mut::<N>();
    for (o, dw_row) in dw_rows.iter_mut().enumerate() {
        let mut acc = *dw_row;
        for (j, xr) in x_rows.iter().enumerate() {
            let dso = ds[j * N + o];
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

/// Attentive pooling over each point's `K` neighbours, fused: the
/// neighbour's features `f` and the pair's geometry `g` concatenated,
/// scores `W x` (no bias), softmax over the neighbours per channel, and the
/// weighted sum. Inputs: `f (n_src, cf)`, `g (n * K, cg)`, `W (c, c)` with
/// `c = cf + cg`; output `(n, c)`.
struct AttentivePool {
    neighbours: Arc<Vec<u32>>,
    fma: Option<Fma>,
}

/// One point's neighbourhood: `x_j`, scores, and softmax weights.
struct Hood {
    x: Vec<f32>,
    s: Vec<f32>,
    max: Vec<f32>,
    total: Vec<f32>,
}

impl Hood {
    fn new(c: usize) -> Hood {
        Hood {
            x: vec![0.0; K * c],
            s: vec![0.0; K * c],
            max: vec![0.0; c],
            total: vec![0.0; c],
        }
    }

    /// Gathers point `i`'s `x_j`, scores them with `wt` (`W` transposed),
    /// and leaves `s` as the unnormalised softmax weights, `total` their sums.
    #[inline(always)]
    fn fill<A: Arith>(
        &mut self,
        i: usize,
        f: &[f32],
        g: &[f32],
        nb: &[u32],
        wt: &[f32],
        cf: usize,
    ) {
        let c = self.max.len();
        let cg = c - cf;
        for j in 0..K {
            let row = i * K + j;
            let n = nb[row] as usize;
            let xr = &mut self.x[j * c..(j + 1) * c];
            xr[..cf].copy_from_slice(&f[n * cf..(n + 1) * cf]);
            xr[cf..].copy_from_slice(&g[row * cg..(row + 1) * cg]);
        }
        self.s.fill(0.0);
        rows_mat::<A>(&self.x, wt, c, &mut self.s);
        self.max.fill(f32::NEG_INFINITY);
        for s in self.s.chunks_exact(c) {
            for (m, &v) in self.max.iter_mut().zip(s) {
                *m = m.max(v);
            }
        }
        self.total.fill(0.0);
        for s in self.s.chunks_exact_mut(c) {
            for ((v, &m), t) in s.iter_mut().zip(&self.max).zip(self.total.iter_mut()) {
                *v = exp_nonpositive(*v - m);
                *t += *v;
            }
        }
    }
}

mod pool_forward {
    use super::*;

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn points<A: Arith>(
        f: &[f32],
        g: &[f32],
        nb: &[u32],
        wt: &[f32],
        cf: usize,
        first: usize,
        out: &mut [f32],
    ) {
        let c = (wt.len() as f64).sqrt() as usize;
        let mut hood = Hood::new(c);
        for (r, o) in out.chunks_exact_mut(c).enumerate() {
            hood.fill::<A>(first + r, f, g, nb, wt, cf);
            o.fill(0.0);
            for (e, x) in hood.s.chunks_exact(c).zip(hood.x.chunks_exact(c)) {
                for ((ov, &ev), &xv) in o.iter_mut().zip(e).zip(x) {
                    *ov = A::fma(ev, xv, *ov);
                }
            }
            for (ov, &t) in o.iter_mut().zip(&hood.total) {
                *ov /= t;
            }
        }
    }
    with_fma!(points, points_avx, (f: &[f32], g: &[f32], nb: &[u32], wt: &[f32], cf: usize, first: usize, out: &mut [f32]));
}

mod pool_backward {
    use super::*;

    /// Gradients of points `first..` from `dout`: each pair's `dx` split
    /// into its neighbour's features (`df`, `cf` per pair) and its
    /// geometry (`dg`, the rest), and the chunk's share of `dW`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn points<A: Arith>(
        f: &[f32],
        g: &[f32],
        nb: &[u32],
        w: &[f32],
        wt: &[f32],
        cf: usize,
        first: usize,
        pooled: &[f32],
        dout: &[f32],
        df: &mut [f32],
        dg: &mut [f32],
        dw: &mut [f32],
    ) {
        let c = (w.len() as f64).sqrt() as usize;
        let cg = c - cf;
        let mut hood = Hood::new(c);
        let mut ds = vec![0.0f32; K * c];
        let mut dxp = vec![0.0f32; K * c];
        for (r, (dfp, dgp)) in df
            .chunks_exact_mut(K * cf)
            .zip(dg.chunks_exact_mut(K * cg))
            .enumerate()
        {
            let i = first + r;
            hood.fill::<A>(i, f, g, nb, wt, cf);
            let (p, d) = (&pooled[r * c..(r + 1) * c], &dout[r * c..(r + 1) * c]);
            for (((e, x), dxj), dsj) in hood
                .s
                .chunks_exact(c)
                .zip(hood.x.chunks_exact(c))
                .zip(dxp.chunks_exact_mut(c))
                .zip(ds.chunks_exact_mut(c))
            {
                // a = e / total; ds = a * dout * (x - pooled); dx = a * dout + W^T ds
                for o in 0..c {
                    let a = e[o] / hood.total[o];
                    dsj[o] = a * d[o] * (x[o] - p[o]);
                    dxj[o] = a * d[o];
                }
            }
            rows_mat::<A>(&ds, w, c, &mut dxp);
            add_outer::<A>(&ds, &hood.x, dw);
            for ((dxj, dfj), dgj) in dxp
                .chunks_exact(c)
                .zip(dfp.chunks_exact_mut(cf))
                .zip(dgp.chunks_exact_mut(cg))
            {
                dfj.copy_from_slice(&dxj[..cf]);
                dgj.copy_from_slice(&dxj[cf..]);
            }
        }
    }
    with_fma!(points, points_avx, (f: &[f32], g: &[f32], nb: &[u32], w: &[f32], wt: &[f32], cf: usize, first: usize, pooled: &[f32], dout: &[f32], df: &mut [f32], dg: &mut [f32], dw: &mut [f32]));
}

fn transpose(w: &[f32], c: usize) -> Vec<f32> {
    let mut t = vec![0.0; c * c];
    for o in 0..c {
        for i in 0..c {
            t[i * c + o] = w[o * c + i];
        }
    }
    t
}

impl AttentivePool {
    /// `(n, c, cf)` from the inputs' shapes.
    fn dims(&self, f: &Shape, g: &Shape, w: &Shape) -> Result<(usize, usize, usize)> {
        let (_, cf) = f.dims2()?;
        let (rows, cg) = g.dims2()?;
        let (c, c2) = w.dims2()?;
        if c != c2
            || c != cf + cg
            || cf == 0
            || cg == 0
            || rows != self.neighbours.len()
            || !rows.is_multiple_of(K)
        {
            bail!("attentive pooling of f {f:?}, g {g:?} with scores {w:?}");
        }
        Ok((rows / K, c, cf))
    }
}

impl CustomOp3 for AttentivePool {
    fn name(&self) -> &'static str {
        "attentive-pool"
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
        let (n, c, cf) = self.dims(l1.shape(), l2.shape(), l3.shape())?;
        let (f, g, w) = (
            values(s1, l1, "f")?,
            values(s2, l2, "g")?,
            values(s3, l3, "W")?,
        );
        let n_src = f.len() / cf;
        if self.neighbours.iter().any(|&j| j as usize >= n_src) {
            bail!("attentive pooling: a neighbour index past {n_src} points");
        }
        let wt = transpose(w, c);
        let mut out = vec![0.0f32; n * c];
        let (nb, fma) = (&self.neighbours[..], self.fma);
        out.par_chunks_mut(CHUNK * c)
            .enumerate()
            .for_each(|(k, o)| pool_forward::dispatch(fma, f, g, nb, &wt, cf, k * CHUNK, o));
        Ok((CpuStorage::F32(out), (n, c).into()))
    }

    fn bwd(
        &self,
        f: &Tensor,
        g: &Tensor,
        w: &Tensor,
        res: &Tensor,
        grad: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let (n, c, cf) = self.dims(f.shape(), g.shape(), w.shape())?;
        let n_src = f.dim(0)?;
        let cg = c - cf;
        let wv = w.flatten_all()?.to_vec1::<f32>()?;
        let wt = transpose(&wv, c);
        let (nb, fma) = (&self.neighbours[..], self.fma);
        let (dx_f, dg, dw) = with_values(f, "f", |f| {
            with_values(g, "g", |g| {
                with_values(res, "pooled", |pooled| {
                    with_values(grad, "grad", |dout| {
                        let mut dx_f = vec![0.0f32; n * K * cf];
                        let mut dg = vec![0.0f32; n * K * cg];
                        // Fixed parts, their `dW` summed in order: the same
                        // result on any number of threads.
                        let part = CHUNK * 16;
                        let parts: Vec<Vec<f32>> = dx_f
                            .par_chunks_mut(part * K * cf)
                            .zip(dg.par_chunks_mut(part * K * cg))
                            .enumerate()
                            .map(|(k, (dfc, dgc))| {
                                let mut dw = vec![0.0f32; c * c];
                                let first = k * part;
                                let span = first * c..(first + dgc.len() / (K * cg)) * c;
                                pool_backward::dispatch(
                                    fma,
                                    f,
                                    g,
                                    nb,
                                    &wv,
                                    &wt,
                                    cf,
                                    first,
                                    &pooled[span.clone()],
                                    &dout[span],
                                    dfc,
                                    dgc,
                                    &mut dw,
                                );
                                dw
                            })
                            .collect();
                        let dw = sum_in_order(parts, c * c);
                        (dx_f, dg, dw)
                    })
                })
            })
        })????;
        // Each pair's share of its neighbour's features, summed into its row.
        let mut df = vec![0.0f32; n_src * cf];
        for (row, dfj) in dx_f.chunks_exact(cf).enumerate() {
            let src = nb[row] as usize;
            df[src * cf..(src + 1) * cf]
                .iter_mut()
                .zip(dfj)
                .for_each(|(a, &b)| *a += b);
        }
        Ok((
            Some(tensor(df, (n_src, cf))?),
            Some(tensor(dg, (n * K, cg))?),
            Some(tensor(dw, (c, c))?),
        ))
    }
}

/// Attentive pooling's scores, softmax and weighted sum (before its MLP):
/// `f (n_src, cf)` of the neighbours, `g (n * K, cg)` of the pairs,
/// `score (c, c)` -> `(n, c)`.
pub fn attentive_pool(
    f: &Tensor,
    g: &Tensor,
    score: &Tensor,
    neighbours: &Arc<Vec<u32>>,
) -> Result<Tensor> {
    attentive_pool_with(f, g, score, neighbours, Fma::detect())
}

fn attentive_pool_with(
    f: &Tensor,
    g: &Tensor,
    score: &Tensor,
    neighbours: &Arc<Vec<u32>>,
    fma: Option<Fma>,
) -> Result<Tensor> {
    let op = AttentivePool {
        neighbours: neighbours.clone(),
        fma,
    };
    f.contiguous()?
        .apply_op3(&g.contiguous()?, &score.contiguous()?, op)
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
                for ((b, av), &v) in best.iter_mut().zip(a.iter_mut()).zip(row) {
                    if v > *b {
                        *b = v;
                        *av = src;
                    }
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
            .iter()
            .enumerate()
            .map(|(at, &src)| x[src as usize * c + at % c])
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
            for (at, (&src, &gv)) in arg.iter().zip(g).enumerate() {
                dx[src as usize * c + at % c] += gv;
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

/// The same kernels without FMA, for the tests.
#[cfg(test)]
fn attentive_pool_plain(
    f: &Tensor,
    g: &Tensor,
    score: &Tensor,
    neighbours: &Arc<Vec<u32>>,
) -> Result<Tensor> {
    attentive_pool_with(f, g, score, neighbours, None)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use candle_core::{D, Var};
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

    #[test]
    fn attentive_pool_matches_candle_forward_and_backward() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for (n_src, n, cf, cg) in [(50, 70, 8, 8), (30, 20, 3, 5)] {
            let nb: Vec<u32> = (0..n * K)
                .map(|_| rng.random_range(0..n_src as u32))
                .collect();
            let nb = Arc::new(nb);
            let c = cf + cg;
            let f = random(&mut rng, &[n_src, cf]);
            let g = random(&mut rng, &[n * K, cg]);
            let w = random(&mut rng, &[c, c]);
            let idx = Tensor::from_slice(&nb[..], nb.len(), &Device::Cpu).unwrap();
            // Composed from candle's ops, as layers.rs did.
            let x = Tensor::cat(
                &[
                    &gather(f.as_tensor(), &idx, K).unwrap(),
                    &g.as_tensor().reshape((n, K, cg)).unwrap(),
                ],
                D::Minus1,
            )
            .unwrap();
            let scores = x
                .reshape((n * K, c))
                .unwrap()
                .matmul(&w.as_tensor().t().unwrap())
                .unwrap()
                .reshape((n, K, c))
                .unwrap();
            let a = candle_nn::ops::softmax(&scores, 1).unwrap();
            let reference = (x * a).unwrap().sum(1).unwrap();
            for fused in [
                attentive_pool(f.as_tensor(), g.as_tensor(), w.as_tensor(), &nb).unwrap(),
                attentive_pool_plain(f.as_tensor(), g.as_tensor(), w.as_tensor(), &nb).unwrap(),
            ] {
                close(&fused, &reference, 1e-5, "pooled");
                let vars = [(&f, "df"), (&g, "dg"), (&w, "dW")];
                same_gradients(&fused, &reference, &vars, 1e-4);
            }
        }
    }

    #[test]
    fn attentive_pool_gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (n_src, n, cf, cg) = (6, 4, 2, 2);
        let nb = Arc::new(
            (0..n * K)
                .map(|_| rng.random_range(0..n_src as u32))
                .collect(),
        );
        let f = random(&mut rng, &[n_src, cf]);
        let g = random(&mut rng, &[n * K, cg]);
        let w = random(&mut rng, &[cf + cg, cf + cg]);
        let loss = |w: &Tensor| -> f64 {
            let out = attentive_pool(f.as_tensor(), g.as_tensor(), w, &nb).unwrap();
            out.sqr()
                .unwrap()
                .sum_all()
                .unwrap()
                .to_scalar::<f32>()
                .unwrap() as f64
        };
        let out = attentive_pool(f.as_tensor(), g.as_tensor(), w.as_tensor(), &nb).unwrap();
        let grads = out.sqr().unwrap().sum_all().unwrap().backward().unwrap();
        let dw = grads
            .get(w.as_tensor())
            .unwrap()
            .flatten_all()
            .unwrap()
            .to_vec1::<f32>()
            .unwrap();
        let w0 = w
            .as_tensor()
            .flatten_all()
            .unwrap()
            .to_vec1::<f32>()
            .unwrap();
        let h = 1e-2f32;
        for i in 0..w0.len() {
            let at = |d: f32| {
                let mut v = w0.clone();
                v[i] += d;
                loss(&tensor(v, (cf + cg, cf + cg)).unwrap())
            };
            let numeric = (at(h) - at(-h)) / (2.0 * h as f64);
            assert!(
                (numeric - dw[i] as f64).abs() < 2e-3 * (1.0 + numeric.abs()),
                "dW[{i}]: {} against {numeric}",
                dw[i]
            );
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
