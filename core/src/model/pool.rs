//! Attentive pooling for training: a candle custom op with a hand-written
//! backward pass.
//!
//! A pair's scores `W [f_j, g_ij]` split into `W_f f_j`, the neighbour's
//! share, and `W_g g_ij`, the pair's. The neighbour's share is computed
//! once per source point rather than once per pair (a point is the
//! neighbour of about `K` others), and its gradient is gathered back per
//! source point in the same way. Nothing is copied per pair: the kernels
//! read `f` and `g` where they lie.

use std::sync::Arc;

use candle_core::{CpuStorage, CustomOp3, Layout, Result, Shape, Tensor, bail};
use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use super::kernels::Fused;
use super::kernels::{Arith, Fma, Plain, exp_nonpositive, prefetch, with_fma};
use super::ops::{CHUNK, add_outer, rows_mat, sum_in_order, tensor, values, with_values};
use crate::spatial::K;

/// Points per backward part: parts are fixed, so `dW`, summed part by part
/// in order, is the same on any number of threads.
const PART: usize = CHUNK * 16;

/// Attentive pooling over each point's `K` neighbours, fused: the
/// neighbour's features `f` and the pair's geometry `g` concatenated,
/// scores `W x` (no bias), softmax over the neighbours per channel, and the
/// weighted sum. Inputs: `f (n_src, cf)`, `g (n * K, cg)`, `W (c, c)` with
/// `c = cf + cg`; output `(n, c)`.
struct AttentivePool {
    neighbours: Arc<Vec<u32>>,
    fma: Option<Fma>,
}

/// `W`'s columns split at `cf`, laid out for the row kernels.
struct Split {
    c: usize,
    cf: usize,
    /// `(cf, c)`: `W_f` transposed, scores a neighbour's features.
    wt_f: Vec<f32>,
    /// `(cg, c)`: `W_g` transposed, scores a pair's geometry.
    wt_g: Vec<f32>,
    /// `(c, cf)`: carries the scores' gradient to the features.
    w_f: Vec<f32>,
    /// `(c, cg)`: carries the scores' gradient to the geometry.
    w_g: Vec<f32>,
}

impl Split {
    fn new(w: &[f32], c: usize, cf: usize) -> Split {
        let cg = c - cf;
        let column = |i: usize| (0..c).map(move |o| w[o * c + i]);
        Split {
            c,
            cf,
            wt_f: (0..cf).flat_map(column).collect(),
            wt_g: (cf..c).flat_map(column).collect(),
            w_f: w.chunks_exact(c).flat_map(|r| &r[..cf]).copied().collect(),
            w_g: w
                .chunks_exact(c)
                .flat_map(|r| &r[cf..cf + cg])
                .copied()
                .collect(),
        }
    }
}

/// The channel counts a kernel runs at: fixed at the default backbone's
/// first block (`cf = cg = 8`), so that every per-channel loop has a
/// constant trip count and a row is copied without a call; read at run
/// time for any other width (fixed, the second block's 32 and 32 made the
/// forward pass slower).
trait Widths: Copy {
    fn cf(self) -> usize;
    fn cg(self) -> usize;
    #[inline(always)]
    fn c(self) -> usize {
        self.cf() + self.cg()
    }
}

#[derive(Clone, Copy)]
struct Fixed<const F: usize, const G: usize>;

impl<const F: usize, const G: usize> Widths for Fixed<F, G> {
    #[inline(always)]
    fn cf(self) -> usize {
        F
    }
    #[inline(always)]
    fn cg(self) -> usize {
        G
    }
}

#[derive(Clone, Copy)]
struct Dynamic {
    cf: usize,
    cg: usize,
}

impl Widths for Dynamic {
    #[inline(always)]
    fn cf(self) -> usize {
        self.cf
    }
    #[inline(always)]
    fn cg(self) -> usize {
        self.cg
    }
}

/// `$body` with `$w` the [`Widths`] of `$split`: the same arithmetic in the
/// same order at every width, compiled apart for the fixed one.
macro_rules! at_widths {
    ($split:expr, |$w:ident| $body:expr) => {
        match ($split.cf, $split.c - $split.cf) {
            (8, 8) => {
                let $w = Fixed::<8, 8>;
                $body
            }
            (cf, cg) => {
                let $w = Dynamic { cf, cg };
                $body
            }
        }
    };
}

/// One point's neighbourhood: its scores, then its softmax weights.
struct Hood {
    s: Vec<f32>,
    max: Vec<f32>,
    total: Vec<f32>,
}

impl Hood {
    fn new(c: usize) -> Hood {
        Hood {
            s: vec![0.0; K * c],
            max: vec![0.0; c],
            total: vec![0.0; c],
        }
    }

    /// Prefetches the rows point `i`'s pairs will read from `sf` and `f`,
    /// where there is such a point.
    #[inline(always)]
    fn ask<W: Widths>(w: W, i: usize, sf: &[f32], f: &[f32], nb: &[u32]) {
        let (c, cf) = (w.c(), w.cf());
        for &n in nb.get(i * K..(i + 1) * K).unwrap_or_default() {
            let n = n as usize;
            prefetch(sf.get(n * c..(n + 1) * c).unwrap_or_default());
            prefetch(f.get(n * cf..(n + 1) * cf).unwrap_or_default());
        }
    }

    /// Scores point `i`'s pairs, each its neighbour's share `sf` plus
    /// `W_g g_ij`, and leaves `s` as the unnormalised softmax weights,
    /// `total` their sums. Summed in the order of `W [f_j, g_ij]`.
    #[inline(always)]
    fn fill<A: Arith, W: Widths>(
        &mut self,
        w: W,
        i: usize,
        sf: &[f32],
        g: &[f32],
        nb: &[u32],
        wt_g: &[f32],
    ) {
        let (c, cg) = (w.c(), w.cg());
        for (s, &n) in self.s.chunks_exact_mut(c).zip(&nb[i * K..(i + 1) * K]) {
            s.copy_from_slice(&sf[n as usize * c..(n as usize + 1) * c]);
        }
        rows_mat::<A>(&g[i * K * cg..(i + 1) * K * cg], wt_g, c, &mut self.s);
        let (max, total) = (&mut self.max[..c], &mut self.total[..c]);
        max.fill(f32::NEG_INFINITY);
        for s in self.s.chunks_exact(c) {
            for (m, &v) in max.iter_mut().zip(s) {
                *m = m.max(v);
            }
        }
        total.fill(0.0);
        for s in self.s.chunks_exact_mut(c) {
            for ((v, &m), t) in s.iter_mut().zip(&*max).zip(total.iter_mut()) {
                *v = exp_nonpositive(*v - m);
                *t += *v;
            }
        }
    }
}

/// `x M` for the rows of `x` (`M` with as many rows as `x` has columns),
/// in parallel: the neighbours' shares of the scores, and their gradient.
fn rows_times(x: &[f32], m: &[f32], n: usize, fma: Option<Fma>) -> Vec<f32> {
    let c_in = m.len() / n;
    let mut out = vec![0.0f32; x.len() / c_in * n];
    out.par_chunks_mut(PART * n)
        .zip(x.par_chunks(PART * c_in))
        .for_each(|(o, x)| rows_kernel::dispatch(fma, x, m, n, o));
    out
}

mod rows_kernel {
    use super::*;

    #[inline(always)]
    fn rows<A: Arith>(x: &[f32], m: &[f32], n: usize, out: &mut [f32]) {
        rows_mat::<A>(x, m, n, out);
    }
    with_fma!(rows, rows_avx, (x: &[f32], m: &[f32], n: usize, out: &mut [f32]));
}

mod pool_forward {
    use super::*;

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn points<A: Arith, W: Widths>(
        w: W,
        f: &[f32],
        g: &[f32],
        sf: &[f32],
        nb: &[u32],
        split: &Split,
        first: usize,
        out: &mut [f32],
        mut kept: Option<(&mut [f32], &mut [f32])>,
    ) {
        let (c, cf, cg) = (w.c(), w.cf(), w.cg());
        let mut hood = Hood::new(c);
        for (r, o) in out.chunks_exact_mut(c).enumerate() {
            let i = first + r;
            Hood::ask(w, i + 1, sf, f, nb);
            hood.fill::<A, W>(w, i, sf, g, nb, &split.wt_g);
            if let Some((e, total)) = kept.as_mut() {
                e[r * K * c..(r + 1) * K * c].copy_from_slice(&hood.s);
                total[r * c..(r + 1) * c].copy_from_slice(&hood.total[..c]);
            }
            o.fill(0.0);
            let (of, og) = o.split_at_mut(cf);
            for (j, e) in hood.s.chunks_exact(c).enumerate() {
                let n = nb[i * K + j] as usize;
                let (xf, xg) = (&f[n * cf..(n + 1) * cf], &g[(i * K + j) * cg..][..cg]);
                for ((ov, &ev), &xv) in of.iter_mut().zip(&e[..cf]).zip(xf) {
                    *ov = A::fma(ev, xv, *ov);
                }
                for ((ov, &ev), &xv) in og.iter_mut().zip(&e[cf..]).zip(xg) {
                    *ov = A::fma(ev, xv, *ov);
                }
            }
            for (ov, &t) in o.iter_mut().zip(&hood.total[..c]) {
                *ov /= t;
            }
        }
    }
    with_fma!(points, points_avx, <W: Widths>, (w: W, f: &[f32], g: &[f32], sf: &[f32], nb: &[u32], split: &Split, first: usize, out: &mut [f32], kept: Option<(&mut [f32], &mut [f32])>));
}

mod pool_backward {
    use super::*;

    /// The pairs of points `first..`, from `dout`: each pair's gradient of
    /// its scores (`ds`, `c` a pair) and of its neighbour's features
    /// through the weighted sum alone (`da`, `cf` a pair), both for the
    /// source points to gather; the geometry's whole gradient (`dg`); the
    /// part's share of `dW_g`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn points<A: Arith, W: Widths>(
        w: W,
        f: &[f32],
        g: &[f32],
        sf: &[f32],
        nb: &[u32],
        split: &Split,
        first: usize,
        pooled: &[f32],
        dout: &[f32],
        ds: &mut [f32],
        da: &mut [f32],
        dg: &mut [f32],
        dw_g: &mut [f32],
        kept: Option<(&[f32], &[f32])>,
    ) {
        let (c, cf, cg) = (w.c(), w.cf(), w.cg());
        let mut hood = Hood::new(c);
        for (r, ((dsp, dap), dgp)) in ds
            .chunks_exact_mut(K * c)
            .zip(da.chunks_exact_mut(K * cf))
            .zip(dg.chunks_exact_mut(K * cg))
            .enumerate()
        {
            let i = first + r;
            let (weights, total) = match kept {
                Some((e, t)) => (&e[r * K * c..(r + 1) * K * c], &t[r * c..(r + 1) * c]),
                None => {
                    Hood::ask(w, i + 1, sf, f, nb);
                    hood.fill::<A, W>(w, i, sf, g, nb, &split.wt_g);
                    (&hood.s[..], &hood.total[..c])
                }
            };
            let (p, d) = (&pooled[r * c..(r + 1) * c], &dout[r * c..(r + 1) * c]);
            let (pf, pg) = p.split_at(cf);
            let gp = &g[i * K * cg..(i + 1) * K * cg];
            let pairs = weights
                .chunks_exact(c)
                .zip(dsp.chunks_exact_mut(c))
                .zip(dap.chunks_exact_mut(cf))
                .zip(dgp.chunks_exact_mut(cg))
                .zip(gp.chunks_exact(cg));
            let (tf, tg) = total.split_at(cf);
            let (d_f, d_g) = d.split_at(cf);
            for (j, ((((e, dsj), daj), dgj), xg)) in pairs.enumerate() {
                let n = nb[i * K + j] as usize;
                let xf = &f[n * cf..(n + 1) * cf];
                let (ef, eg) = e.split_at(cf);
                let (dsf, dsg) = dsj.split_at_mut(cf);
                pair_grads(ef, tf, d_f, xf, pf, daj, dsf);
                pair_grads(eg, tg, d_g, xg, pg, dgj, dsg);
            }
            rows_mat::<A>(dsp, &split.w_g, cg, dgp);
            add_outer::<A>(dsp, c, gp, dw_g);
        }
    }
    with_fma!(points, points_avx, <W: Widths>, (w: W, f: &[f32], g: &[f32], sf: &[f32], nb: &[u32], split: &Split, first: usize, pooled: &[f32], dout: &[f32], ds: &mut [f32], da: &mut [f32], dg: &mut [f32], dw_g: &mut [f32], kept: Option<(&[f32], &[f32])>));
}

/// One pair's gradients over `n` channels: `a = e / total`, the value's
/// `dx = a * dout` and the score's `ds = dx * (x - pooled)`. Every slice
/// cut to `dx`'s length first, so that the loop has no bounds checks and
/// vectorises.
#[inline(always)]
fn pair_grads(
    e: &[f32],
    total: &[f32],
    dout: &[f32],
    x: &[f32],
    pooled: &[f32],
    dx: &mut [f32],
    ds: &mut [f32],
) {
    let n = dx.len();
    let (e, total, dout, x, pooled, ds) = (
        &e[..n],
        &total[..n],
        &dout[..n],
        &x[..n],
        &pooled[..n],
        &mut ds[..n],
    );
    for o in 0..n {
        dx[o] = e[o] / total[o] * dout[o];
        ds[o] = dx[o] * (x[o] - pooled[o]);
    }
}

mod pool_sources {
    use super::*;

    /// Source points `first..`: the pairs that take each as their
    /// neighbour (`rows[starts[s]..starts[s + 1]]`) gathered in row
    /// order into its score gradient `dp` and its `df = da + dp W_f`; the
    /// part's share of `dW_f`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn points<A: Arith, W: Widths>(
        w: W,
        f: &[f32],
        split: &Split,
        starts: &[u32],
        rows: &[u32],
        ds: &[f32],
        da: &[f32],
        first: usize,
        df: &mut [f32],
        dw_f: &mut [f32],
    ) {
        let (c, cf) = (w.c(), w.cf());
        let m = df.len() / cf;
        let mut dp = vec![0.0f32; m * c];
        for (r, (dpr, dfr)) in dp
            .chunks_exact_mut(c)
            .zip(df.chunks_exact_mut(cf))
            .enumerate()
        {
            let s = first + r;
            if let Some(&end) = starts.get(s + 2) {
                for &row in &rows[starts[s + 1] as usize..end as usize] {
                    let row = row as usize;
                    prefetch(&ds[row * c..(row + 1) * c]);
                    prefetch(&da[row * cf..(row + 1) * cf]);
                }
            }
            for &row in &rows[starts[s] as usize..starts[s + 1] as usize] {
                let row = row as usize;
                let dsr = &ds[row * c..(row + 1) * c];
                dpr.iter_mut().zip(dsr).for_each(|(a, &b)| *a += b);
                let dar = &da[row * cf..(row + 1) * cf];
                dfr.iter_mut().zip(dar).for_each(|(a, &b)| *a += b);
            }
        }
        rows_mat::<A>(&dp, &split.w_f, cf, df);
        add_outer::<A>(&dp, c, &f[first * cf..(first + m) * cf], dw_f);
    }
    with_fma!(points, points_avx, <W: Widths>, (w: W, f: &[f32], split: &Split, starts: &[u32], rows: &[u32], ds: &[f32], da: &[f32], first: usize, df: &mut [f32], dw_f: &mut [f32]));
}

/// The backward pass's per-pair buffers, kept from call to call: each
/// call overwrites them whole, and a fresh one would be zeroed first (a
/// pass over 92 MB at the first block of a step's two patches).
static SCRATCH: std::sync::Mutex<Vec<Vec<f32>>> = std::sync::Mutex::new(Vec::new());

/// Buffers kept: a backward pass uses two at a time, and each residual
/// block's two poolings keep their softmax from the forward pass.
const SCRATCH_KEPT: usize = 6;

/// A buffer of `len` values from [`SCRATCH`] (the largest kept), its
/// contents whatever they were.
fn scratch(len: usize) -> Vec<f32> {
    let kept = SCRATCH.lock().ok().and_then(|mut kept| {
        let largest = (0..kept.len()).max_by_key(|&i| kept[i].capacity())?;
        Some(kept.swap_remove(largest))
    });
    let mut v = kept.unwrap_or_default();
    v.truncate(len);
    v.resize(len, 0.0);
    v
}

/// Gives `v` back to [`SCRATCH`], which keeps the largest few.
fn keep(v: Vec<f32>) {
    if let Ok(mut kept) = SCRATCH.lock() {
        kept.push(v);
        kept.sort_by_key(|v| std::cmp::Reverse(v.capacity()));
        kept.truncate(SCRATCH_KEPT);
    }
}

/// The pairs that take each source point as their neighbour, in row order:
/// source `s`'s are `rows[starts[s]..starts[s + 1]]`.
fn takers(nb: &[u32], n_src: usize) -> (Vec<u32>, Vec<u32>) {
    let mut starts = vec![0u32; n_src + 1];
    for &s in nb {
        starts[s as usize + 1] += 1;
    }
    for s in 0..n_src {
        starts[s + 1] += starts[s];
    }
    let mut next = starts.clone();
    let mut rows = vec![0u32; nb.len()];
    for (row, &s) in nb.iter().enumerate() {
        rows[next[s as usize] as usize] = row as u32;
        next[s as usize] += 1;
    }
    (starts, rows)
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

/// Attentive pooling's forward pass on row-major values: `f (n_src, cf)`,
/// `g (n * K, cg)`, `W (c, c)` -> `(n, c)`.
pub(super) fn pool_forward_values(
    f: &[f32],
    g: &[f32],
    w: &[f32],
    nb: &[u32],
    cf: usize,
    fma: Option<Fma>,
    keep_softmax: bool,
) -> Result<(Vec<f32>, Option<Softmax>)> {
    let c = (w.len() as f64).sqrt() as usize;
    let n = nb.len() / K;
    check_widths(f, g, w, nb, c, cf)?;
    let split = Split::new(w, c, cf);
    let sf = rows_times(f, &split.wt_f, c, fma);
    let mut out = vec![0.0f32; n * c];
    let mut kept = keep_softmax.then(|| Softmax {
        e: scratch(n * K * c),
        total: vec![0.0; n * c],
    });
    let run = |k: usize, o: &mut [f32], kept: Option<(&mut [f32], &mut [f32])>| {
        at_widths!(split, |w| pool_forward::dispatch(
            fma,
            w,
            f,
            g,
            &sf,
            nb,
            &split,
            k * CHUNK,
            o,
            kept
        ))
    };
    match kept.as_mut() {
        Some(Softmax { e, total }) => out
            .par_chunks_mut(CHUNK * c)
            .zip(e.par_chunks_mut(CHUNK * K * c))
            .zip(total.par_chunks_mut(CHUNK * c))
            .enumerate()
            .for_each(|(k, ((o, e), t))| run(k, o, Some((e, t)))),
        None => out
            .par_chunks_mut(CHUNK * c)
            .enumerate()
            .for_each(|(k, o)| run(k, o, None)),
    }
    Ok((out, kept))
}

/// A forward pass's softmax, kept for its backward pass so that it need
/// not score every pair again: each pair's unnormalised weights (`c` a
/// pair) and each point's sums of them (`c` a point).
pub(super) struct Softmax {
    e: Vec<f32>,
    total: Vec<f32>,
}

/// The values' shapes agree with `W (c, c)` split at `cf` and with the
/// neighbour lists, and every neighbour is a row of `f`.
fn check_widths(f: &[f32], g: &[f32], w: &[f32], nb: &[u32], c: usize, cf: usize) -> Result<()> {
    let cg = c.saturating_sub(cf);
    if w.len() != c * c
        || cf == 0
        || cg == 0
        || !nb.len().is_multiple_of(K)
        || g.len() != nb.len() * cg
        || !f.len().is_multiple_of(cf)
    {
        bail!(
            "attentive pooling of {} feature values ({cf} a point), {} pair values, {} scores",
            f.len(),
            g.len(),
            w.len()
        );
    }
    let n_src = f.len() / cf;
    if nb.iter().any(|&j| j as usize >= n_src) {
        bail!("attentive pooling: a neighbour index past {n_src} points");
    }
    Ok(())
}

/// What [`pool_backward_values`] gives: `df (n_src, cf)`, `dg (n * K, cg)`,
/// `dW (c, c)`.
pub(super) struct PoolGrads {
    pub df: Vec<f32>,
    pub dg: Vec<f32>,
    pub dw: Vec<f32>,
}

/// Attentive pooling's backward pass on row-major values, from the
/// forward pass's inputs, its output `pooled` and that output's gradient.
#[allow(clippy::too_many_arguments)]
pub(super) fn pool_backward_values(
    f: &[f32],
    g: &[f32],
    w: &[f32],
    nb: &[u32],
    cf: usize,
    pooled: &[f32],
    dout: &[f32],
    fma: Option<Fma>,
    softmax: Option<Softmax>,
) -> Result<PoolGrads> {
    let c = (w.len() as f64).sqrt() as usize;
    check_widths(f, g, w, nb, c, cf)?;
    let (n, n_src, cg) = (nb.len() / K, f.len() / cf, c - cf);
    if pooled.len() != n * c || dout.len() != n * c {
        bail!("attentive pooling: backward of {n} points from other shapes");
    }
    if softmax
        .as_ref()
        .is_some_and(|s| s.e.len() != n * K * c || s.total.len() != n * c)
    {
        bail!("attentive pooling: a kept softmax of another shape");
    }
    let split = Split::new(w, c, cf);
    let sf = rows_times(f, &split.wt_f, c, fma);
    let mut ds = scratch(n * K * c);
    let mut da = scratch(n * K * cf);
    let mut dg = vec![0.0f32; n * K * cg];
    let parts: Vec<Vec<f32>> = ds
        .par_chunks_mut(PART * K * c)
        .zip(da.par_chunks_mut(PART * K * cf))
        .zip(dg.par_chunks_mut(PART * K * cg))
        .enumerate()
        .map(|(k, ((dsc, dac), dgc))| {
            let mut dw_g = vec![0.0f32; c * cg];
            let first = k * PART;
            let points = dgc.len() / (K * cg);
            let span = first * c..(first + points) * c;
            let kept = softmax.as_ref().map(|s| {
                (
                    &s.e[first * K * c..(first + points) * K * c],
                    &s.total[span.clone()],
                )
            });
            at_widths!(&split, |w| pool_backward::dispatch(
                fma,
                w,
                f,
                g,
                &sf,
                nb,
                &split,
                first,
                &pooled[span.clone()],
                &dout[span],
                dsc,
                dac,
                dgc,
                &mut dw_g,
                kept,
            ));
            dw_g
        })
        .collect();
    let dw_g = sum_in_order(parts, c * cg);
    let (starts, rows) = takers(nb, n_src);
    let mut df = vec![0.0f32; n_src * cf];
    let parts: Vec<Vec<f32>> = df
        .par_chunks_mut(PART * cf)
        .enumerate()
        .map(|(k, dfc)| {
            let mut dw_f = vec![0.0f32; c * cf];
            at_widths!(&split, |w| pool_sources::dispatch(
                fma,
                w,
                f,
                &split,
                &starts,
                &rows,
                &ds,
                &da,
                k * PART,
                dfc,
                &mut dw_f,
            ));
            dw_f
        })
        .collect();
    keep(ds);
    keep(da);
    if let Some(s) = softmax {
        keep(s.e);
    }
    let dw_f = sum_in_order(parts, c * cf);
    let dw: Vec<f32> = dw_f
        .chunks_exact(cf)
        .zip(dw_g.chunks_exact(cg))
        .flat_map(|(a, b)| a.iter().chain(b))
        .copied()
        .collect();
    Ok(PoolGrads { df, dg, dw })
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
        let (out, _) = pool_forward_values(f, g, w, &self.neighbours, cf, self.fma, false)?;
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
        let (n_src, cg) = (f.dim(0)?, c - cf);
        let grads = with_values(f, "f", |f| {
            with_values(g, "g", |g| {
                with_values(w, "W", |w| {
                    with_values(res, "pooled", |pooled| {
                        with_values(grad, "grad", |dout| {
                            pool_backward_values(
                                f,
                                g,
                                w,
                                &self.neighbours,
                                cf,
                                pooled,
                                dout,
                                self.fma,
                                None,
                            )
                        })
                    })
                })
            })
        })??????;
        Ok((
            Some(tensor(grads.df, (n_src, cf))?),
            Some(tensor(grads.dg, (n * K, cg))?),
            Some(tensor(grads.dw, (c, c))?),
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
mod tests {
    use super::*;
    use crate::model::ops::tests::{close, random, same_gradients};
    use candle_core::{D, Device};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Rows of `x` at `idx`, as `(m, K, c)`: the composed version.
    fn gather(x: &Tensor, idx: &Tensor, k: usize) -> Result<Tensor> {
        let c = x.dim(1)?;
        x.index_select(idx, 0)?.reshape(((), k, c))
    }

    #[test]
    fn attentive_pool_matches_candle_forward_and_backward() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        // The last spans several backward parts, at the backbone's widths.
        for (n_src, n, cf, cg) in [(50, 70, 8, 8), (30, 20, 3, 5), (1500, 1300, 32, 32)] {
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
    fn takers_list_each_sources_pairs_in_row_order() {
        let (starts, rows) = takers(&[2, 0, 2, 3, 0, 2], 5);
        assert_eq!(starts, [0, 2, 2, 5, 6, 6]);
        assert_eq!(rows, [1, 4, 0, 2, 5, 3]);
    }

    #[test]
    fn gradients_are_the_same_on_any_number_of_threads() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (n_src, n, cf, cg) = (3000, 2500, 8, 8);
        let nb: Arc<Vec<u32>> = Arc::new(
            (0..n * K)
                .map(|_| rng.random_range(0..n_src as u32))
                .collect(),
        );
        let f = random(&mut rng, &[n_src, cf]);
        let g = random(&mut rng, &[n * K, cg]);
        let w = random(&mut rng, &[cf + cg, cf + cg]);
        let grads = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let out = attentive_pool(f.as_tensor(), g.as_tensor(), w.as_tensor(), &nb).unwrap();
                let grads = out.sqr().unwrap().sum_all().unwrap().backward().unwrap();
                [&f, &g, &w].map(|v| {
                    grads
                        .get(v.as_tensor())
                        .unwrap()
                        .flatten_all()
                        .unwrap()
                        .to_vec1::<f32>()
                        .unwrap()
                })
            })
        };
        assert_eq!(grads(1), grads(3));
    }
}
