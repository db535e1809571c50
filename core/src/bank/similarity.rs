//! The proxy bank's class similarity as a candle custom op with a
//! hand-written backward pass: SoftTriple's `S_c` of each point from its
//! `2K` logits, the softmax weights recomputed backward instead of stored.
//! A test checks it and its gradient against the composed candle version
//! ([`super::proxy::ProxyBank::similarity_of`]).

use candle_core::{CpuStorage, CustomOp1, Layout, Result, Shape, Tensor, bail};
use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use crate::model::kernels::Fused;
use crate::model::kernels::{Arith, Fma, Plain, exp_nonpositive, with_fma};
use crate::model::ops::{CHUNK, tensor, values, with_values};

/// The proxy bank's SoftTriple similarity of each point to both classes,
/// from its logits `(n, 2K)`: `S_c = sum_k w_k l_k` over class `c`'s `K`
/// logits with `w = softmax(l / T)`; output `(n, 2)`. Its gradient,
/// `dS_c / dl_k = w_k (1 + (l_k - S_c) / T)`, needs only `w` again.
struct ClassSimilarity {
    per_class: usize,
    temperature: f32,
}

/// Lanes of the class similarity's loops.
const L: usize = 8;

/// The max of `l8` and `l_rest`, in `L` lanes (so that the loop vectorises).
#[inline(always)]
fn lane_max(l8: &[[f32; L]], l_rest: &[f32]) -> f32 {
    let mut m8 = [f32::NEG_INFINITY; L];
    for c in l8 {
        for j in 0..L {
            m8[j] = m8[j].max(c[j]);
        }
    }
    l_rest
        .iter()
        .chain(&m8)
        .fold(f32::NEG_INFINITY, |m, &v| m.max(v))
}

impl ClassSimilarity {
    /// `S` of one class's logits, `sum_k e_k l_k / sum_k e_k` with
    /// `e = exp((l - max) / T)`: the forward pass needs no weights stored.
    #[inline(always)]
    fn similarity(&self, l: &[f32]) -> f32 {
        let inv_t = 1.0 / self.temperature;
        let (l8, l_rest) = l.as_chunks::<L>();
        let m = lane_max(l8, l_rest);
        let (mut t8, mut s8) = ([0.0f32; L], [0.0f32; L]);
        for c in l8 {
            for j in 0..L {
                let e = exp_nonpositive((c[j] - m) * inv_t);
                t8[j] += e;
                s8[j] += e * c[j];
            }
        }
        let (mut t, mut s) = (0.0f32, 0.0f32);
        for &lv in l_rest {
            let e = exp_nonpositive((lv - m) * inv_t);
            t += e;
            s += e * lv;
        }
        let t = t8.iter().fold(t, |a, &b| a + b);
        let s = s8.iter().fold(s, |a, &b| a + b);
        s / t
    }

    /// `w` of one class's logits, into `w`; returns `S`. The max and the
    /// sums run in eight lanes (then added in a fixed order): one running
    /// sum would keep the loops from vectorising.
    #[inline(always)]
    fn weights(&self, l: &[f32], w: &mut [f32]) -> f32 {
        let inv_t = 1.0 / self.temperature;
        let (l8, l_rest) = l.as_chunks::<L>();
        let m = lane_max(l8, l_rest);
        let lanes = |v: [f32; L], rest: f32| v.iter().fold(rest, |a, &b| a + b);
        let (w8, w_rest) = w.as_chunks_mut::<L>();
        let mut t8 = [0.0f32; L];
        for (wc, lc) in w8.iter_mut().zip(l8) {
            for j in 0..L {
                wc[j] = exp_nonpositive((lc[j] - m) * inv_t);
                t8[j] += wc[j];
            }
        }
        let mut rest = 0.0;
        for (wv, &lv) in w_rest.iter_mut().zip(l_rest) {
            *wv = exp_nonpositive((lv - m) * inv_t);
            rest += *wv;
        }
        let inv_total = 1.0 / lanes(t8, rest);
        let mut s8 = [0.0f32; L];
        for (wc, lc) in w8.iter_mut().zip(l8) {
            for j in 0..L {
                wc[j] *= inv_total;
                s8[j] += wc[j] * lc[j];
            }
        }
        let mut rest = 0.0;
        for (wv, &lv) in w_rest.iter_mut().zip(l_rest) {
            *wv *= inv_total;
            rest += *wv * lv;
        }
        lanes(s8, rest)
    }
}

impl CustomOp1 for ClassSimilarity {
    fn name(&self) -> &'static str {
        "class-similarity"
    }

    fn cpu_fwd(&self, st: &CpuStorage, l: &Layout) -> Result<(CpuStorage, Shape)> {
        let (n, width) = l.shape().dims2()?;
        let k = self.per_class;
        if width != 2 * k || k == 0 {
            bail!("similarity of {width} logits with {k} proxies per class");
        }
        let logits = values(st, l, "logits")?;
        let mut out = vec![0.0f32; 2 * n];
        let fma = Fma::detect();
        out.par_chunks_mut(2 * CHUNK)
            .zip(logits.par_chunks(2 * k * CHUNK))
            .for_each(|(o, rows)| similarity_rows::dispatch(fma, self, rows, o));
        Ok((CpuStorage::F32(out), (n, 2).into()))
    }

    fn bwd(&self, logits: &Tensor, res: &Tensor, grad: &Tensor) -> Result<Option<Tensor>> {
        let (n, width) = logits.dims2()?;
        let dl = with_values(logits, "logits", |logits| {
            with_values(res, "similarity", |sim| {
                with_values(grad, "grad", |g| {
                    let mut dl = vec![0.0f32; n * width];
                    let fma = Fma::detect();
                    dl.par_chunks_mut(width * CHUNK)
                        .enumerate()
                        .for_each(|(chunk, out)| {
                            let span = chunk * CHUNK..chunk * CHUNK + out.len() / width;
                            let rows = &logits[span.start * width..span.end * width];
                            let (sim, g) = (
                                &sim[2 * span.start..2 * span.end],
                                &g[2 * span.start..2 * span.end],
                            );
                            similarity_grad_rows::dispatch(fma, self, rows, sim, g, out)
                        });
                    dl
                })
            })
        })???;
        Ok(Some(tensor(dl, (n, width))?))
    }
}

mod similarity_rows {
    use super::*;

    /// `[S_pos, S_neg]` of each row of `logits` into `out`.
    #[inline(always)]
    fn rows<A: Arith>(op: &ClassSimilarity, logits: &[f32], out: &mut [f32]) {
        let k = op.per_class;
        for (o, row) in out.chunks_exact_mut(2).zip(logits.chunks_exact(2 * k)) {
            o[0] = op.similarity(&row[..k]);
            o[1] = op.similarity(&row[k..]);
        }
    }
    with_fma!(rows, rows_avx, (op: &ClassSimilarity, logits: &[f32], out: &mut [f32]));
}

mod similarity_grad_rows {
    use super::*;

    /// `dl` of each row of `logits` from its similarities `sim` and their
    /// gradients `g` (2 per row).
    #[inline(always)]
    fn rows<A: Arith>(
        op: &ClassSimilarity,
        logits: &[f32],
        sim: &[f32],
        g: &[f32],
        out: &mut [f32],
    ) {
        let k = op.per_class;
        let inv_t = 1.0 / op.temperature;
        for (i, (orow, row)) in out
            .chunks_exact_mut(2 * k)
            .zip(logits.chunks_exact(2 * k))
            .enumerate()
        {
            for c in 0..2 {
                let span = c * k..(c + 1) * k;
                let (s, gc) = (sim[2 * i + c], g[2 * i + c]);
                let o = &mut orow[span.clone()];
                op.weights(&row[span.clone()], o);
                for (ov, &lv) in o.iter_mut().zip(&row[span.clone()]) {
                    *ov *= gc * (1.0 + (lv - s) * inv_t);
                }
            }
        }
    }
    with_fma!(rows, rows_avx, (op: &ClassSimilarity, logits: &[f32], sim: &[f32], g: &[f32], out: &mut [f32]));
}

/// `[S_pos, S_neg]` `(n, 2)` from the logits `(n, 2K)` (positive proxies
/// first) at temperature `T`.
pub fn class_similarity(logits: &Tensor, per_class: usize, temperature: f64) -> Result<Tensor> {
    logits.contiguous()?.apply_op1(ClassSimilarity {
        per_class,
        temperature: temperature as f32,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ops::tests::{close, random, same_gradients};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn class_similarity_matches_candle() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let (n, k, t) = (300, 8, 0.05);
        let l = random(&mut rng, &[n, 2 * k]);
        let fused = class_similarity(l.as_tensor(), k, t).unwrap();
        let reference = super::super::proxy::ProxyBank::similarity_of(l.as_tensor(), k, t).unwrap();
        close(&fused, &reference, 1e-5, "similarity");
        same_gradients(&fused, &reference, &[(&l, "dlogits")], 1e-4);
    }
}
