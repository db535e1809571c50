//! Inference without autograd: the backbone and the regression head `h` as
//! plain loops over f32, batch norm folded into the linear layers, and each
//! neighbourhood's gather, scores, softmax and weighted sum fused per point.
//!
//! Candle's general ops make a full pass over a fresh `(n, k, c)` tensor for
//! every step of attentive pooling and batch norm; here a point's
//! neighbourhood stays in cache from gather to pooled feature. Same weights,
//! same maths as [`super::RandLaNet`] with `train = false` (a test compares
//! them).

use std::collections::HashMap;

use candle_core::{Result, Var, bail};
use gemm::Parallelism;
use rayon::prelude::*;

use super::geometry::pair_geometry;
#[cfg(target_arch = "x86_64")]
use super::kernels::Fused;
use super::kernels::{
    Arith, Fma, Plain, exp_nonpositive, leaky_in_place, mat_acc, vec_mat, with_fma,
};
use super::{BackboneConfig, Encoding};
use crate::product::product_with;
use crate::spatial::{K, Pyramid};

/// Batch norm's epsilon, as the layers build it.
const NORM_EPS: f32 = 1e-5;
/// Points per parallel task.
const CHUNK: usize = 128;

/// How the kernels run: with AVX2 + FMA or not, and split into parallel
/// tasks of [`CHUNK`] rows or as one task (when the caller already runs
/// patches in parallel, splitting each op again only adds overhead).
#[derive(Clone, Copy, Debug)]
struct Kernels {
    fma: Option<Fma>,
    split: bool,
}

impl Kernels {
    /// Rows per task for an op over `rows` rows.
    fn rows(self, rows: usize) -> usize {
        if self.split { CHUNK } else { rows.max(1) }
    }
}

/// A linear layer with its batch norm folded in, then an optional leaky ReLU.
#[derive(Clone, Debug)]
struct Dense {
    c_in: usize,
    c_out: usize,
    /// Transposed: `wt[i * c_out + o]`, so a row's outputs update as one vector.
    wt: Vec<f32>,
    b: Vec<f32>,
    slope: Option<f32>,
}

fn var(vars: &HashMap<String, Var>, name: &str) -> Result<Vec<f32>> {
    match vars.get(name) {
        Some(v) => v.as_tensor().flatten_all()?.to_vec1::<f32>(),
        None => bail!("the model has no weight '{name}'"),
    }
}

impl Dense {
    /// `prefix.linear.{weight, bias}` and, with `norm`, `prefix.norm.*`.
    fn load(
        vars: &HashMap<String, Var>,
        prefix: &str,
        norm: bool,
        slope: Option<f32>,
    ) -> Result<Dense> {
        let w = var(vars, &format!("{prefix}.linear.weight"))?;
        let b = var(vars, &format!("{prefix}.linear.bias"))?;
        let mut dense = Dense::from_weights(w, b, slope)?;
        if norm {
            let gamma = var(vars, &format!("{prefix}.norm.weight"))?;
            let beta = var(vars, &format!("{prefix}.norm.bias"))?;
            let mean = var(vars, &format!("{prefix}.norm.running_mean"))?;
            let variance = var(vars, &format!("{prefix}.norm.running_var"))?;
            for o in 0..dense.c_out {
                let s = gamma[o] / (variance[o] + NORM_EPS).sqrt();
                for i in 0..dense.c_in {
                    dense.wt[i * dense.c_out + o] *= s;
                }
                dense.b[o] = s * (dense.b[o] - mean[o]) + beta[o];
            }
        }
        Ok(dense)
    }

    /// `weight (c_out, c_in)` as candle's `Linear` holds it.
    fn from_weights(w: Vec<f32>, b: Vec<f32>, slope: Option<f32>) -> Result<Dense> {
        let c_out = b.len();
        if c_out == 0 || !w.len().is_multiple_of(c_out) {
            bail!("a linear layer of {} weights and {c_out} biases", w.len());
        }
        let c_in = w.len() / c_out;
        let mut wt = vec![0.0; w.len()];
        for o in 0..c_out {
            for i in 0..c_in {
                wt[i * c_out + o] = w[o * c_in + i];
            }
        }
        Ok(Dense {
            c_in,
            c_out,
            wt,
            b,
            slope,
        })
    }

    /// `out = act(x W + b)` for one row.
    #[inline(always)]
    fn row<A: Arith>(&self, x: &[f32], out: &mut [f32]) {
        self.row_from::<A>(x, &self.b, out)
    }

    /// `out = act(x W + start)` for one row: `start` in place of the bias.
    #[inline(always)]
    fn row_from<A: Arith>(&self, x: &[f32], start: &[f32], out: &mut [f32]) {
        // A width known at compile time keeps the outputs in registers
        // through the activation.
        match self.c_out {
            8 => self.row_n::<A, 8>(x, start, out),
            16 => self.row_n::<A, 16>(x, start, out),
            32 => self.row_n::<A, 32>(x, start, out),
            64 => self.row_n::<A, 64>(x, start, out),
            128 => self.row_n::<A, 128>(x, start, out),
            256 => self.row_n::<A, 256>(x, start, out),
            _ => {
                let out = &mut out[..self.c_out];
                out.copy_from_slice(&start[..self.c_out]);
                vec_mat::<A>(x, &self.wt, out);
                leaky_in_place(self.slope, out);
            }
        }
    }

    #[inline(always)]
    fn row_n<A: Arith, const N: usize>(&self, x: &[f32], start: &[f32], out: &mut [f32]) {
        let mut acc = [0.0f32; N];
        acc.copy_from_slice(&start[..N]);
        mat_acc::<A, N>(x, &self.wt, &mut acc);
        leaky_in_place(self.slope, &mut acc);
        out[..N].copy_from_slice(&acc);
    }

    /// The layer of inputs `..at` and the layer of inputs `at..` (no bias):
    /// `x W = x[..at] W_top + x[at..] W_bottom`.
    fn split_inputs(&self, at: usize) -> Result<(Dense, Dense)> {
        if at == 0 || at >= self.c_in || self.slope.is_some() {
            bail!("a layer of {} inputs split at {at}", self.c_in);
        }
        let part = |wt: &[f32], c_in| Dense {
            c_in,
            c_out: self.c_out,
            wt: wt.to_vec(),
            b: vec![0.0; self.c_out],
            slope: None,
        };
        let (top, bottom) = self.wt.split_at(at * self.c_out);
        Ok((part(top, at), part(bottom, self.c_in - at)))
    }
}

/// Attentive pooling: scores (no bias), softmax over the neighbours per
/// channel, the weighted sum, then a shared MLP. The scores of
/// `[f of the neighbour, g of the pair]` are split by input: the part of `f`
/// depends on the neighbour alone, so it is computed once per point, not
/// once per pair.
#[derive(Clone, Debug)]
struct Pool {
    score_f: Dense,
    score_g: Dense,
    mlp: Dense,
}

#[derive(Clone, Debug)]
struct Block {
    input: Dense,
    encode1: Dense,
    pool1: Pool,
    encode2: Dense,
    pool2: Pool,
    output: Dense,
    shortcut: Dense,
}

/// The backbone and `h`, ready for inference.
#[derive(Clone, Debug)]
pub struct FusedNet {
    kernels: Kernels,
    encoding: Encoding,
    slope: f32,
    input: Dense,
    blocks: Vec<Block>,
    middle: Dense,
    decoder: Vec<Dense>,
    fc1: Dense,
    fc2: Dense,
    embed: Dense,
    hidden: Dense,
    out: Dense,
}

impl FusedNet {
    /// The weights of `vars` (a model's var map) under `backbone.` and
    /// `regression.`, for the architecture of `config`.
    pub fn new(config: &BackboneConfig, vars: &HashMap<String, Var>) -> Result<FusedNet> {
        let slope = Some(config.leaky_slope as f32);
        let d = |p: &str, norm: bool, s: Option<f32>| Dense::load(vars, p, norm, s);
        // `half_f`: the channels of `f` in the pooled `[f, g]`.
        let pool = |p: &str, half_f: usize| -> Result<Pool> {
            let w = var(vars, &format!("{p}.score.weight"))?;
            let c = (w.len() as f64).sqrt() as usize;
            let (score_f, score_g) =
                Dense::from_weights(w, vec![0.0; c], None)?.split_inputs(half_f)?;
            Ok(Pool {
                score_f,
                score_g,
                mlp: d(&format!("{p}.mlp"), true, slope)?,
            })
        };
        let mut blocks = Vec::new();
        for i in 0..config.widths.len() {
            let p = format!("backbone.encoder.{i}");
            let input = d(&format!("{p}.input"), true, slope)?;
            let pool1 = pool(&format!("{p}.pool1"), input.c_out)?;
            let pool2 = pool(&format!("{p}.pool2"), pool1.mlp.c_out)?;
            blocks.push(Block {
                input,
                encode1: d(&format!("{p}.encode1.mlp"), true, slope)?,
                pool1,
                encode2: d(&format!("{p}.encode2"), true, slope)?,
                pool2,
                output: d(&format!("{p}.output"), true, None)?,
                shortcut: d(&format!("{p}.shortcut"), true, None)?,
            });
        }
        let decoder = (0..config.widths.len())
            .map(|j| d(&format!("backbone.decoder.{j}"), true, slope))
            .collect::<Result<Vec<_>>>()?;
        let net = FusedNet {
            kernels: Kernels {
                fma: Fma::detect(),
                split: true,
            },
            encoding: config.encoding,
            slope: config.leaky_slope as f32,
            input: d("backbone.input", true, slope)?,
            blocks,
            middle: d("backbone.middle", true, slope)?,
            decoder,
            fc1: d("backbone.fc1", true, slope)?,
            fc2: d("backbone.fc2", true, slope)?,
            embed: d("backbone.embed", false, None)?,
            hidden: d("regression.hidden", false, Some(0.2))?,
            out: d("regression.out", false, None)?,
        };
        if net.input.c_in != config.input_channels {
            bail!(
                "the input layer takes {} channels, the config says {}",
                net.input.c_in,
                config.input_channels
            );
        }
        Ok(net)
    }

    /// The same network on the kernels without FMA.
    pub fn plain(mut self) -> FusedNet {
        self.kernels.fma = None;
        self
    }

    /// The same network, each op one task: for running patches in parallel.
    pub fn unsplit(mut self) -> FusedNet {
        self.kernels.split = false;
        self
    }

    /// Unit embeddings `(n, d)` (row-major) and `t = h(x)` of a patch, in
    /// the pyramid's shuffled order. `features (n, c_in)` as
    /// [`super::input_features`] builds them.
    pub fn forward(&self, features: &[f32], pyramid: &Pyramid) -> Result<(Vec<f32>, Vec<f32>)> {
        let n = pyramid.layers.first().map_or(0, |l| l.points.len());
        if features.len() != n * self.input.c_in || pyramid.layers.len() != self.blocks.len() {
            bail!("the patch does not fit the network");
        }
        let k = self.kernels;
        let mut f = dense(&self.input, features, k);
        let mut skips = Vec::new();
        for (block, layer) in self.blocks.iter().zip(&pyramid.layers) {
            let encoded = self.block(block, &f, &layer.points, &layer.neighbours);
            let c = block.output.c_out;
            let sampled = max_pool(&encoded, c, &layer.pool, k);
            if skips.is_empty() {
                skips.push(encoded);
            }
            skips.push(sampled.clone());
            f = sampled;
        }
        f = dense(&self.middle, &f, k);
        let layers = self.blocks.len();
        for (j, mlp) in self.decoder.iter().enumerate() {
            let up = &pyramid.layers[layers - j - 1].up;
            let skip = &skips[skips.len() - j - 2];
            f = concat_dense(mlp, skip, &f, up, k);
        }
        let f = dense(&self.fc2, &dense(&self.fc1, &f, k), k);
        let mut emb = dense(&self.embed, &f, k);
        let d = self.embed.c_out;
        emb.par_chunks_mut(d * k.rows(n)).for_each(|rows| {
            for row in rows.chunks_mut(d) {
                let norm = row.iter().map(|v| v * v).sum::<f32>().sqrt().max(1e-12);
                row.iter_mut().for_each(|v| *v /= norm);
            }
        });
        let logit = dense(&self.out, &dense(&self.hidden, &emb, k), k);
        let t = logit.iter().map(|&z| 1.0 / (1.0 + (-z).exp())).collect();
        Ok((emb, t))
    }

    fn block(&self, b: &Block, x: &[f32], xyz: &[[f32; 3]], neighbours: &[u32]) -> Vec<f32> {
        let k = self.kernels;
        let f = dense(&b.input, x, k);
        let g1 = encode(&b.encode1, self.encoding, xyz, neighbours, k);
        let p1 = pool(&b.pool1, &f, &g1, neighbours, k);
        let g2 = dense(&b.encode2, &g1, k);
        let p2 = pool(&b.pool2, &p1, &g2, neighbours, k);
        let mut out = dense(&b.output, &p2, k);
        let shortcut = dense(&b.shortcut, x, k);
        let s = self.slope;
        let task = k.rows(out.len().div_ceil(64)) * 64;
        out.par_chunks_mut(task)
            .zip(shortcut.par_chunks(task))
            .for_each(|(o, sc)| {
                for (v, &w) in o.iter_mut().zip(sc) {
                    *v += w;
                }
                leaky_in_place(Some(s), o);
            });
        out
    }
}

/// `x (rows, c_in)` through `d`: `(rows, c_out)`.
fn dense(d: &Dense, x: &[f32], k: Kernels) -> Vec<f32> {
    let rows = x.len() / d.c_in;
    let mut out = vec![0.0; rows * d.c_out];
    let task = k.rows(rows);
    out.par_chunks_mut(task * d.c_out)
        .zip(x.par_chunks(task * d.c_in))
        .for_each(|(o, xs)| dense_rows::dispatch(k.fma, d, xs, o));
    out
}

mod dense_rows {
    use super::*;

    #[inline(always)]
    fn rows<A: Arith>(d: &Dense, x: &[f32], out: &mut [f32]) {
        for (xr, or) in x.chunks_exact(d.c_in).zip(out.chunks_exact_mut(d.c_out)) {
            d.row::<A>(xr, or);
        }
    }
    with_fma!(rows, rows_avx, (d: &Dense, x: &[f32], out: &mut [f32]));
}

/// The local spatial encoding of every neighbourhood: geometry, then `d`.
/// `(n * K, d.c_out)`.
fn encode(
    d: &Dense,
    encoding: Encoding,
    xyz: &[[f32; 3]],
    neighbours: &[u32],
    k: Kernels,
) -> Vec<f32> {
    let mut out = vec![0.0; neighbours.len() * d.c_out];
    let task = k.rows(neighbours.len() / K);
    out.par_chunks_mut(task * K * d.c_out)
        .enumerate()
        .for_each(|(c, o)| {
            let first = c * task;
            encode_rows::dispatch(k.fma, d, encoding, xyz, neighbours, first, o)
        });
    out
}

mod encode_rows {
    use super::*;

    #[inline(always)]
    fn rows<A: Arith>(
        d: &Dense,
        encoding: Encoding,
        xyz: &[[f32; 3]],
        neighbours: &[u32],
        first: usize,
        out: &mut [f32],
    ) {
        let mut g = [0.0f32; 10];
        let width = encoding.channels();
        for (r, o) in out.chunks_exact_mut(d.c_out).enumerate() {
            let row = first * K + r;
            pair_geometry(
                encoding,
                xyz[row / K],
                xyz[neighbours[row] as usize],
                &mut g,
            );
            d.row::<A>(&g[..width], o);
        }
    }
    with_fma!(rows, rows_avx, (d: &Dense, encoding: Encoding, xyz: &[[f32; 3]], neighbours: &[u32], first: usize, out: &mut [f32]));
}

/// Attentive pooling of `[f of the neighbour, g of the pair]` over each
/// point's neighbours: `(n, p.mlp.c_out)`.
fn pool(p: &Pool, f: &[f32], g: &[f32], neighbours: &[u32], k: Kernels) -> Vec<f32> {
    let n = neighbours.len() / K;
    let score_f = dense(&p.score_f, f, k);
    let mut out = vec![0.0; n * p.mlp.c_out];
    let task = k.rows(n);
    out.par_chunks_mut(task * p.mlp.c_out)
        .enumerate()
        .for_each(|(c, o)| {
            pool_points::dispatch(k.fma, p, f, g, &score_f, neighbours, c * task, o)
        });
    out
}

mod pool_points {
    use super::*;

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn points<A: Arith>(
        p: &Pool,
        f: &[f32],
        g: &[f32],
        score_f: &[f32],
        neighbours: &[u32],
        first: usize,
        out: &mut [f32],
    ) {
        let (half_f, half_g) = (p.score_f.c_in, p.score_g.c_in);
        let c = half_f + half_g;
        let mut score = vec![0.0f32; K * c];
        let (mut pooled, mut max, mut total) = (vec![0.0f32; c], vec![0.0f32; c], vec![0.0f32; c]);
        for (r, o) in out.chunks_exact_mut(p.mlp.c_out).enumerate() {
            let i = first + r;
            let rows = &neighbours[i * K..(i + 1) * K];
            for (j, (&nb, s)) in rows.iter().zip(score.chunks_exact_mut(c)).enumerate() {
                let (nb, row) = (nb as usize, i * K + j);
                let gr = &g[row * half_g..(row + 1) * half_g];
                p.score_g
                    .row_from::<A>(gr, &score_f[nb * c..(nb + 1) * c], s);
            }
            // Softmax over the neighbours, channel by channel.
            max.fill(f32::NEG_INFINITY);
            for s in score.chunks_exact(c) {
                for (m, &v) in max.iter_mut().zip(s) {
                    *m = m.max(v);
                }
            }
            total.fill(0.0);
            pooled.fill(0.0);
            // The weighted sum of `[f of the neighbour, g of the pair]`, read
            // where they lie (a copy per pair cost more than the sum).
            let (total_f, total_g) = total.split_at_mut(half_f);
            let (pooled_f, pooled_g) = pooled.split_at_mut(half_f);
            let (max_f, max_g) = max.split_at(half_f);
            for (j, (&nb, s)) in rows.iter().zip(score.chunks_exact(c)).enumerate() {
                let (nb, row) = (nb as usize, i * K + j);
                let (s_f, s_g) = s.split_at(half_f);
                weigh::<A>(
                    total_f,
                    pooled_f,
                    s_f,
                    max_f,
                    &f[nb * half_f..(nb + 1) * half_f],
                );
                weigh::<A>(
                    total_g,
                    pooled_g,
                    s_g,
                    max_g,
                    &g[row * half_g..(row + 1) * half_g],
                );
            }
            for (v, t) in pooled.iter_mut().zip(total.iter()) {
                *v /= t;
            }
            p.mlp.row::<A>(&pooled, o);
        }
    }
    /// One neighbour's part of the softmax-weighted sum: `e = exp(s - max)`
    /// into `total`, `e * v` into `pooled`. Zipped slices: no bounds
    /// checks, so the loop vectorises.
    #[inline(always)]
    fn weigh<A: Arith>(total: &mut [f32], pooled: &mut [f32], s: &[f32], max: &[f32], v: &[f32]) {
        for (((t, pv), (&sv, &m)), &fv) in total
            .iter_mut()
            .zip(pooled.iter_mut())
            .zip(s.iter().zip(max))
            .zip(v)
        {
            let e = exp_nonpositive(sv - m);
            *t += e;
            *pv = A::fma(e, fv, *pv);
        }
    }

    with_fma!(points, points_avx, (p: &Pool, f: &[f32], g: &[f32], score_f: &[f32], neighbours: &[u32], first: usize, out: &mut [f32]));
}

/// The proxy bank at inference: each point's `S_pos - S_neg` and its most
/// similar proxy, the maths of [`crate::bank::proxy::ProxyBank::similarity`] and
/// [`crate::bank::proxy::nearest_proxy`] on its logits.
#[derive(Clone, Debug)]
pub struct FusedBank {
    kernels: Kernels,
    /// Embedding to the 2K cosine similarities.
    logits: Dense,
    per_class: usize,
    inv_temperature: f32,
}

impl FusedBank {
    /// `unit_proxies (2K, d)` row-major, as [`crate::bank::proxy::ProxyBank::normalized`] gives them.
    pub fn new(unit_proxies: Vec<f32>, per_class: usize, temperature: f32) -> Result<FusedBank> {
        Ok(FusedBank {
            kernels: Kernels {
                fma: Fma::detect(),
                split: true,
            },
            logits: Dense::from_weights(unit_proxies, vec![0.0; 2 * per_class], None)?,
            per_class,
            inv_temperature: 1.0 / temperature,
        })
    }

    /// The same bank as one task per call: for running patches in parallel.
    pub fn unsplit(mut self) -> FusedBank {
        self.kernels.split = false;
        self
    }

    /// For unit embeddings `emb (n, d)` row-major: margins and nearest proxies.
    pub fn margin_and_nearest(&self, emb: &[f32]) -> Result<(Vec<f32>, Vec<u32>)> {
        let d = self.logits.c_in;
        let n = emb.len() / d;
        let mut margin = vec![0.0f32; n];
        let mut nearest = vec![0u32; n];
        let (fma, task) = (self.kernels.fma, self.kernels.rows(n));
        margin
            .par_chunks_mut(task)
            .zip(nearest.par_chunks_mut(task))
            .zip(emb.par_chunks(task * d))
            .try_for_each(|((m, p), e)| {
                // The similarities a block at a time, as one product: each
                // proxy is read once a block, not once a point.
                for ((m, p), e) in m
                    .chunks_mut(BANK_BLOCK)
                    .zip(p.chunks_mut(BANK_BLOCK))
                    .zip(e.chunks(BANK_BLOCK * d))
                {
                    let two_k = self.logits.c_out;
                    let logits = product_with(
                        (m.len(), two_k, d),
                        e,
                        (d, 1),
                        &self.logits.wt,
                        (two_k, 1),
                        Parallelism::None,
                    )?;
                    bank_points::dispatch(fma, self, &logits, m, p);
                }
                Ok::<_, candle_core::Error>(())
            })?;
        Ok((margin, nearest))
    }
}

/// Points whose similarities to the bank are one product.
const BANK_BLOCK: usize = 128;

mod bank_points {
    use super::*;

    /// Margins and nearest proxies of a block from its `logits (rows, 2K)`.
    #[inline(always)]
    fn points<A: Arith>(bank: &FusedBank, logits: &[f32], margin: &mut [f32], nearest: &mut [u32]) {
        let k = bank.per_class;
        let class = |l: &[f32]| softmax_mean::<A>(l, bank.inv_temperature);
        for ((l, m), best) in logits
            .chunks_exact(2 * k)
            .zip(margin.iter_mut())
            .zip(nearest.iter_mut())
        {
            *best = first_max(l) as u32;
            *m = class(&l[..k]) - class(&l[k..]);
        }
    }
    with_fma!(points, points_avx, (bank: &FusedBank, logits: &[f32], margin: &mut [f32], nearest: &mut [u32]));
}

/// The index of the first maximum of `l` (as argmax takes it), in eight
/// lanes so that it vectorises.
#[inline(always)]
fn first_max(l: &[f32]) -> usize {
    const LANES: usize = 8;
    let (chunks, rest) = l.as_chunks::<LANES>();
    let mut max = [f32::NEG_INFINITY; LANES];
    let mut at = [0usize; LANES];
    for (c, chunk) in chunks.iter().enumerate() {
        for j in 0..LANES {
            // Strictly greater: a lane keeps its first maximum.
            if chunk[j] > max[j] {
                max[j] = chunk[j];
                at[j] = c;
            }
        }
    }
    let mut best = (f32::NEG_INFINITY, 0usize);
    if !chunks.is_empty() {
        for j in 0..LANES {
            let i = at[j] * LANES + j;
            if max[j] > best.0 || (max[j] == best.0 && i < best.1) {
                best = (max[j], i);
            }
        }
    }
    for (r, &v) in rest.iter().enumerate() {
        if v > best.0 {
            best = (v, chunks.len() * LANES + r);
        }
    }
    best.1
}

/// `sum_k softmax_k(l / T) l_k`, in eight lanes so that it vectorises.
#[inline(always)]
fn softmax_mean<A: Arith>(l: &[f32], inv_t: f32) -> f32 {
    const LANES: usize = 8;
    let (chunks, rest) = l.as_chunks::<LANES>();
    let mut max = [f32::NEG_INFINITY; LANES];
    for c in chunks {
        for j in 0..LANES {
            max[j] = max[j].max(c[j]);
        }
    }
    let m = rest
        .iter()
        .chain(&max)
        .copied()
        .fold(f32::NEG_INFINITY, f32::max);
    let (mut num, mut den) = ([0.0f32; LANES], [0.0f32; LANES]);
    for c in chunks {
        for j in 0..LANES {
            let w = exp_nonpositive((c[j] - m) * inv_t);
            num[j] = A::fma(w, c[j], num[j]);
            den[j] += w;
        }
    }
    let (mut n, mut d) = (num.iter().sum::<f32>(), den.iter().sum::<f32>());
    for &v in rest {
        let w = exp_nonpositive((v - m) * inv_t);
        n += w * v;
        d += w;
    }
    n / d
}

/// Random down-sampling: the max of each kept point's neighbourhood.
fn max_pool(x: &[f32], c: usize, pool: &[u32], k: Kernels) -> Vec<f32> {
    let n = pool.len() / K;
    let mut out = vec![f32::NEG_INFINITY; n * c];
    let task = k.rows(n);
    out.par_chunks_mut(task * c)
        .enumerate()
        .for_each(|(ci, o)| {
            for (r, row) in o.chunks_exact_mut(c).enumerate() {
                let i = ci * task + r;
                for &nb in &pool[i * K..(i + 1) * K] {
                    let src = &x[nb as usize * c..(nb as usize + 1) * c];
                    for (v, &s) in row.iter_mut().zip(src) {
                        *v = v.max(s);
                    }
                }
            }
        });
    out
}

/// Nearest up-sampling of `coarse` through `up`, after `skip`, through `d`.
fn concat_dense(d: &Dense, skip: &[f32], coarse: &[f32], up: &[u32], k: Kernels) -> Vec<f32> {
    let n = up.len();
    let c_skip = skip.len() / n.max(1);
    let c_up = d.c_in - c_skip;
    let mut x = vec![0.0; n * d.c_in];
    let task = k.rows(n);
    x.par_chunks_mut(task * d.c_in)
        .enumerate()
        .for_each(|(ci, rows)| {
            for (r, row) in rows.chunks_exact_mut(d.c_in).enumerate() {
                let i = ci * task + r;
                let u = up[i] as usize;
                row[..c_skip].copy_from_slice(&skip[i * c_skip..(i + 1) * c_skip]);
                row[c_skip..].copy_from_slice(&coarse[u * c_up..(u + 1) * c_up]);
            }
        });
    dense(d, &x, k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Neighbourhoods, Norm, input_features};
    use crate::train::Model;
    use crate::train::TrainConfig;
    use candle_core::Tensor;

    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_bank_matches_candle() {
        use crate::bank::proxy::{ProxyBank, ProxyConfig, nearest_proxy};
        use crate::model::l2_normalize;
        use candle_core::{DType, Device};
        use candle_nn::{VarBuilder, VarMap};
        let config = ProxyConfig {
            per_class: 5,
            dim: 8,
            temperature: 0.1,
            ..ProxyConfig::default()
        };
        let vm = VarMap::new();
        let vb = VarBuilder::from_varmap(&vm, DType::F32, &Device::Cpu);
        let bank = ProxyBank::new(config, vb).unwrap();
        let emb = l2_normalize(&Tensor::randn(0f32, 1.0, (300, 8), &Device::Cpu).unwrap()).unwrap();
        let logits = bank.logits(&emb).unwrap();
        let sim = bank.similarity(&logits).unwrap().to_vec2::<f32>().unwrap();
        let nearest = nearest_proxy(&logits).unwrap();
        let unit = bank
            .normalized()
            .unwrap()
            .flatten_all()
            .unwrap()
            .to_vec1::<f32>()
            .unwrap();
        let flat = emb.flatten_all().unwrap().to_vec1::<f32>().unwrap();
        let fused = FusedBank::new(unit, 5, 0.1).unwrap();
        for fused in [
            fused.clone(),
            FusedBank {
                kernels: Kernels {
                    fma: None,
                    split: true,
                },
                ..fused.clone()
            },
            fused.unsplit(),
        ] {
            let (margin, best) = fused.margin_and_nearest(&flat).unwrap();
            assert_eq!(best, nearest);
            for (m, s) in margin.iter().zip(&sim) {
                assert!((m - (s[0] - s[1])).abs() < 1e-5, "{m} vs {}", s[0] - s[1]);
            }
        }
    }

    #[test]
    fn first_max_is_argmax() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for len in [1, 7, 8, 13, 64, 256] {
            for _ in 0..200 {
                // Few distinct values: ties across lanes and within one.
                let l: Vec<f32> = (0..len).map(|_| rng.random_range(0..4) as f32).collect();
                let fold = (0..len).fold(0, |b, j| if l[j] > l[b] { j } else { b });
                assert_eq!(first_max(&l), fold, "{l:?}");
            }
        }
    }

    #[test]
    fn exp_matches_std() {
        // Down to the clamp at -87 (e^-87 is below any softmax weight that counts).
        for i in 0..1740 {
            let x = -(i as f32) * 0.05;
            let (a, b) = (exp_nonpositive(x), x.exp());
            assert!((a - b).abs() <= 5e-7 * b + 1e-38, "exp({x}) = {a}, std {b}");
        }
        assert_eq!(exp_nonpositive(-1000.0), exp_nonpositive(-87.0));
    }

    #[test]
    fn folding_batch_norm_keeps_the_layer() {
        // y = gamma (w x + b - mean) / sqrt(var + eps) + beta, by hand.
        let w = vec![1.0, 2.0, -1.0, 0.5];
        let mut d = Dense::from_weights(w, vec![0.5, -1.0], None).unwrap();
        let (gamma, beta, mean, var) =
            ([2.0f32, 0.5], [0.1f32, -0.2], [1.0f32, 0.0], [3.0f32, 0.25]);
        for o in 0..2 {
            let s = gamma[o] / (var[o] + NORM_EPS).sqrt();
            for i in 0..2 {
                d.wt[i * 2 + o] *= s;
            }
            d.b[o] = s * (d.b[o] - mean[o]) + beta[o];
        }
        let mut y = [0.0; 2];
        d.row::<Plain>(&[3.0, 4.0], &mut y);
        let raw = [1.0 * 3.0 + 2.0 * 4.0 + 0.5, -3.0 + 0.5 * 4.0 - 1.0];
        for o in 0..2 {
            let want = gamma[o] * (raw[o] - mean[o]) / (var[o] + NORM_EPS).sqrt() + beta[o];
            assert!((y[o] - want).abs() < 1e-5, "{} vs {want}", y[o]);
        }
    }

    /// A model with random weights and random batch-norm statistics, so
    /// folding has something to get wrong.
    fn random_model(config: TrainConfig) -> Model {
        let model = Model::new(config).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let data = model.varmap.data().lock().unwrap();
        for (name, v) in data.iter() {
            let n = v.elem_count();
            let values: Vec<f32> = if name.ends_with("running_var") {
                (0..n).map(|_| rng.random_range(0.2..3.0)).collect()
            } else if name.ends_with("running_mean") || name.contains("norm") {
                (0..n)
                    .map(|_| {
                        rng.random_range(-0.5..0.5)
                            + if name.ends_with("norm.weight") {
                                1.0
                            } else {
                                0.0
                            }
                    })
                    .collect()
            } else {
                continue;
            };
            v.set(&Tensor::from_vec(values, v.dims(), &model.device).unwrap())
                .unwrap();
        }
        drop(data);
        model
    }

    #[test]
    fn matches_the_candle_network() {
        for (encoding, channels) in [(Encoding::Relative, 4), (Encoding::WithGlobal, 3)] {
            let mut config = TrainConfig::default();
            config.backbone.encoding = encoding;
            config.backbone.input_channels = channels;
            let model = random_model(config);
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let points: Vec<[f32; 3]> = (0..1500)
                .map(|_| {
                    [
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-0.3..1.0),
                    ]
                })
                .collect();
            let intensity: Vec<f32> = (0..points.len()).map(|_| rng.random()).collect();
            let pyramid = Pyramid::new(&points, &model.config.backbone.ratios, &mut rng);
            let nh = Neighbourhoods::new(&pyramid, &model.device).unwrap();
            let features = input_features(&nh, &pyramid.order, Some(&intensity), channels).unwrap();
            let emb = model
                .backbone
                .forward_t(&features, &nh, Norm::Running)
                .unwrap();
            let t = model
                .regression
                .forward(&emb)
                .unwrap()
                .to_vec1::<f32>()
                .unwrap();
            let emb = emb.flatten_all().unwrap().to_vec1::<f32>().unwrap();

            let vars = model.varmap.data().lock().unwrap().clone();
            let net = FusedNet::new(&model.config.backbone, &vars).unwrap();
            let flat = features.flatten_all().unwrap().to_vec1::<f32>().unwrap();
            let (fused_emb, fused_t) = net.forward(&flat, &pyramid).unwrap();
            let worst = |a: &[f32], b: &[f32]| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f32::max)
            };
            assert_eq!(fused_emb.len(), emb.len());
            assert!(
                worst(&emb, &fused_emb) < 1e-4,
                "{encoding:?}: embeddings differ by {}",
                worst(&emb, &fused_emb)
            );
            assert!(
                worst(&t, &fused_t) < 1e-5,
                "{encoding:?}: t differs by {}",
                worst(&t, &fused_t)
            );
            // One task per op gives the very same numbers.
            let (unsplit_emb, unsplit_t) = net.clone().unsplit().forward(&flat, &pyramid).unwrap();
            assert_eq!((&unsplit_emb, &unsplit_t), (&fused_emb, &fused_t));
            // The kernels without FMA (other CPUs, wasm) agree too.
            let (plain_emb, _) = net.plain().forward(&flat, &pyramid).unwrap();
            assert!(
                worst(&emb, &plain_emb) < 1e-4,
                "{encoding:?}: plain kernels differ by {}",
                worst(&emb, &plain_emb)
            );
        }
    }
}
