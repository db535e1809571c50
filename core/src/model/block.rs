//! A dilated residual block's training pass as one candle custom op: its
//! seven shared MLPs, two local spatial encodings and two attentive
//! poolings, with the backward pass written out layer by layer.
//!
//! Composed, the block is a dozen graph nodes, and candle's backward pass
//! gives each node's input a zeroed gradient and an add before anything
//! reads it: at the first block of a step's two patches each per-pair
//! tensor is 46 MB, and there are three. Fused, the block's gradients
//! never leave the op, the geometry's two gradients are summed where they
//! are made, and the residual sum's leaky ReLU is read from the block's
//! output. The layers are the kernels the composed ops run, in the same
//! order, so the block's values and gradients are the composed block's to
//! the bit. Where the block's input feeds another layer too (the second
//! block's, a skip connection), candle adds that layer's gradient to the
//! block's sum rather than to one of its terms: the same to float rounding.

use std::sync::{Arc, Mutex};

use candle_core::{CpuStorage, CustomOp2, Layout, Result, Shape, Tensor, bail};
use rayon::prelude::*;

use super::Encoding;
use super::geometry::geometry_values;
use super::kernels::{Fma, leaky};
use super::norm::{State, norm_backward, norm_forward};
use super::ops::{CHUNK, tensor, values, with_values};
use super::pool::{Softmax, pool_backward_values, pool_forward_values};
use crate::spatial::K;

/// The block's shared MLPs, in the order of their weights and statistics.
pub(super) const MLPS: usize = 7;
const INPUT: usize = 0;
const ENCODE1: usize = 1;
const POOL1: usize = 2;
const ENCODE2: usize = 3;
const POOL2: usize = 4;
const OUTPUT: usize = 5;
const SHORTCUT: usize = 6;

/// Whether the block's `i`-th MLP runs on the pairs (an encoding: `n * K`
/// rows, its pooling's scores after its weights) rather than the points.
pub(super) fn on_pairs(i: usize) -> bool {
    i == ENCODE1 || i == ENCODE2
}

/// One shared MLP of the block: `W (c, c_in)`, batch norm's `eps`, the
/// leaky ReLU's slope (none for the output and the shortcut: theirs comes
/// after the residual sum).
#[derive(Clone, Copy, Debug)]
pub(super) struct Mlp {
    pub c_in: usize,
    pub c: usize,
    pub eps: f32,
    pub slope: Option<f32>,
}

/// The block's shapes. The flat parameters hold, in order, for each MLP
/// its `W` then `gamma` and `beta`, with pooling's `c x c` scores after
/// the first encoding (`scores[0]`) and after the second (`scores[1]`).
#[derive(Clone, Debug)]
pub(super) struct BlockShape {
    pub mlps: [Mlp; MLPS],
    /// `2 * half`: the width pooling scores.
    pub pooled: usize,
    /// The residual sum's leaky ReLU.
    pub slope: f32,
    pub encoding: Encoding,
}

impl BlockShape {
    /// Where each piece lies: `(mlp weights, gamma, beta)` a MLP, then the
    /// scores, as offsets into the flat parameters; and their length.
    fn offsets(&self) -> ([(usize, usize, usize); MLPS], [usize; 2], usize) {
        let mut at = 0;
        let mut mlp = [(0, 0, 0); MLPS];
        let mut scores = [0; 2];
        for (i, m) in self.mlps.iter().enumerate() {
            mlp[i] = (at, at + m.c * m.c_in, at + m.c * m.c_in + m.c);
            at += m.c * m.c_in + 2 * m.c;
            if on_pairs(i) {
                scores[(i == ENCODE2) as usize] = at;
                at += self.pooled * self.pooled;
            }
        }
        (mlp, scores, at)
    }
}

/// The flat parameters, cut into the block's pieces.
struct Pieces<'a> {
    w: [&'a [f32]; MLPS],
    gamma: [&'a [f32]; MLPS],
    beta: [&'a [f32]; MLPS],
    scores: [&'a [f32]; 2],
}

impl<'a> Pieces<'a> {
    fn new(shape: &BlockShape, p: &'a [f32]) -> Result<Pieces<'a>> {
        let (mlp, scores, len) = shape.offsets();
        if p.len() != len {
            bail!(
                "residual block: {} parameters where {len} were expected",
                p.len()
            );
        }
        let cut = |i: usize| {
            let (w, g, b) = mlp[i];
            let c = shape.mlps[i].c;
            (&p[w..g], &p[g..b], &p[b..b + c])
        };
        let q = shape.pooled * shape.pooled;
        Ok(Pieces {
            w: std::array::from_fn(|i| cut(i).0),
            gamma: std::array::from_fn(|i| cut(i).1),
            beta: std::array::from_fn(|i| cut(i).2),
            scores: [&p[scores[0]..scores[0] + q], &p[scores[1]..scores[1] + q]],
        })
    }
}

/// What the forward pass keeps for the backward pass.
struct Saved {
    geometry: Vec<f32>,
    /// The MLPs' outputs (the output's and the shortcut's are folded into
    /// the block's output and kept empty).
    out: [Vec<f32>; MLPS],
    /// The poolings' outputs and their softmax weights.
    pooled: [Vec<f32>; 2],
    softmax: [Option<Softmax>; 2],
    states: [Option<State>; MLPS],
}

pub(super) struct ResidualBlock {
    pub shape: BlockShape,
    pub xyz: Arc<Vec<[f32; 3]>>,
    pub neighbours: Arc<Vec<u32>>,
    saved: Arc<Mutex<Option<Saved>>>,
}

impl ResidualBlock {
    fn forward_values(&self, x: &[f32], p: &[f32]) -> Result<(Vec<f32>, Saved)> {
        let s = &self.shape;
        let m = &s.mlps;
        let ps = Pieces::new(s, p)?;
        let nb = &self.neighbours[..];
        let (fma, half) = (Fma::detect(), m[INPUT].c);
        if nb.len() != self.xyz.len() * K || nb.iter().any(|&j| j as usize >= self.xyz.len()) {
            bail!("residual block: neighbour lists for another cloud");
        }
        let layer = |i: usize, input: &[f32]| {
            norm_forward(
                input,
                m[i].c_in,
                ps.w[i],
                ps.gamma[i],
                ps.beta[i],
                m[i].eps,
                m[i].slope,
            )
        };
        let geometry = geometry_values(s.encoding, &self.xyz, nb);
        let (f, st_in) = layer(INPUT, x)?;
        let (g1, st_e1) = layer(ENCODE1, &geometry)?;
        let (p1, sm1) = pool_forward_values(&f, &g1, ps.scores[0], nb, half, fma, true)?;
        let (f1, st_p1) = layer(POOL1, &p1)?;
        let (g2, st_e2) = layer(ENCODE2, &g1)?;
        let (p2, sm2) = pool_forward_values(&f1, &g2, ps.scores[1], nb, half, fma, true)?;
        let (f2, st_p2) = layer(POOL2, &p2)?;
        let (mut out, st_out) = layer(OUTPUT, &f2)?;
        let (short, st_short) = layer(SHORTCUT, x)?;
        if out.len() != short.len() {
            bail!("residual block: the shortcut's shape is not the output's");
        }
        let slope = s.slope;
        out.par_chunks_mut(CHUNK * 256)
            .zip(short.par_chunks(CHUNK * 256))
            .for_each(|(o, s)| {
                o.iter_mut().zip(s).for_each(|(o, &s)| {
                    let v = *o + s;
                    *o = leaky(Some(slope), v, v);
                })
            });
        let saved = Saved {
            geometry,
            out: [f, g1, f1, g2, f2, Vec::new(), Vec::new()],
            pooled: [p1, p2],
            softmax: [sm1, sm2],
            states: [st_in, st_e1, st_p1, st_e2, st_p2, st_out, st_short].map(Some),
        };
        Ok((out, saved))
    }

    #[allow(clippy::too_many_arguments)]
    fn backward_values(
        &self,
        mut saved: Saved,
        x: &[f32],
        p: &[f32],
        res: &[f32],
        dout: &[f32],
        want_dx: bool,
    ) -> Result<(Option<Vec<f32>>, Vec<f32>)> {
        let s = &self.shape;
        let m = &s.mlps;
        let ps = Pieces::new(s, p)?;
        let nb = &self.neighbours[..];
        let (fma, half) = (Fma::detect(), m[INPUT].c);
        let (offsets, score_at, len) = s.offsets();
        let mut dp = vec![0.0f32; len];
        let mut layer = |i: usize, input: &[f32], sign: &[f32], slope, g: &[f32], dx: bool| {
            let Some(state) = saved.states[i].take() else {
                bail!("residual block: backward twice");
            };
            let grads = norm_backward(
                state,
                input,
                m[i].c_in,
                ps.w[i],
                ps.gamma[i],
                m[i].eps,
                slope,
                sign,
                g,
                dx,
            )?;
            let (w, gamma, _) = offsets[i];
            dp[w..gamma].copy_from_slice(&grads.dw);
            dp[gamma..gamma + 2 * m[i].c].copy_from_slice(&grads.dgb);
            Ok(grads.dx)
        };
        let [f, g1, f1, g2, f2, ..] = &saved.out;
        let [p1, p2] = &saved.pooled;
        let [sm1, sm2] = std::mem::take(&mut saved.softmax);
        // The output and the shortcut, through the residual sum's ReLU.
        let d_f2 = layer(OUTPUT, f2, res, Some(s.slope), dout, true)?;
        let dx_short = layer(SHORTCUT, x, res, Some(s.slope), dout, want_dx)?;
        let d_p2 = layer(
            POOL2,
            p2,
            f2,
            m[POOL2].slope,
            &d_f2.unwrap_or_default(),
            true,
        )?;
        let pool2 = pool_backward_values(
            f1,
            g2,
            ps.scores[1],
            nb,
            half,
            p2,
            &d_p2.unwrap_or_default(),
            fma,
            sm2,
        )?;
        let d_g1 = layer(ENCODE2, g1, g2, m[ENCODE2].slope, &pool2.dg, true)?;
        let d_p1 = layer(POOL1, p1, f1, m[POOL1].slope, &pool2.df, true)?;
        let pool1 = pool_backward_values(
            f,
            g1,
            ps.scores[0],
            nb,
            half,
            p1,
            &d_p1.unwrap_or_default(),
            fma,
            sm1,
        )?;
        // The first encoding feeds the first pooling and the second encoding.
        let mut d_g1 = d_g1.unwrap_or_default();
        add_in_place(&mut d_g1, &pool1.dg);
        layer(ENCODE1, &saved.geometry, g1, m[ENCODE1].slope, &d_g1, false)?;
        let dx_in = layer(INPUT, x, f, m[INPUT].slope, &pool1.df, want_dx)?;
        for (k, d) in [(0, &pool1.dw), (1, &pool2.dw)] {
            dp[score_at[k]..score_at[k] + d.len()].copy_from_slice(d);
        }
        let dx = match (dx_in, dx_short) {
            (Some(mut a), Some(b)) => {
                add_in_place(&mut a, &b);
                Some(a)
            }
            _ => None,
        };
        Ok((dx, dp))
    }
}

/// `a += b`, in parallel.
fn add_in_place(a: &mut [f32], b: &[f32]) {
    a.par_chunks_mut(CHUNK * 256)
        .zip(b.par_chunks(CHUNK * 256))
        .for_each(|(a, b)| a.iter_mut().zip(b).for_each(|(a, &b)| *a += b));
}

impl CustomOp2 for ResidualBlock {
    fn name(&self) -> &'static str {
        "residual-block"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> Result<(CpuStorage, Shape)> {
        let (rows, c_in) = l1.shape().dims2()?;
        if c_in != self.shape.mlps[INPUT].c_in || rows != self.xyz.len() {
            bail!(
                "residual block of {rows} x {c_in} on {} points",
                self.xyz.len()
            );
        }
        let x = values(s1, l1, "block input")?;
        let p = values(s2, l2, "block parameters")?;
        let (out, saved) = self.forward_values(x, p)?;
        *self.saved.lock().expect("block lock") = Some(saved);
        let c = self.shape.mlps[OUTPUT].c;
        Ok((CpuStorage::F32(out), Shape::from((rows, c))))
    }

    fn bwd(
        &self,
        x: &Tensor,
        p: &Tensor,
        res: &Tensor,
        grad: &Tensor,
    ) -> Result<(Option<Tensor>, Option<Tensor>)> {
        let saved = self.saved.lock().expect("block lock").take();
        let Some(saved) = saved else {
            bail!("residual block: backward before forward");
        };
        let want_dx = x.track_op();
        let (dx, dp) = with_values(x, "x", |xv| {
            with_values(p, "parameters", |pv| {
                with_values(res, "res", |r| {
                    with_values(grad, "grad", |g| {
                        self.backward_values(saved, xv, pv, r, g, want_dx)
                    })
                })
            })
        })?????;
        let dx = dx.map(|dx| tensor(dx, x.shape().clone())).transpose()?;
        Ok((dx, Some(tensor(dp, p.shape().clone())?)))
    }
}

/// One MLP's batch mean and biased variance of its product.
pub(super) type BatchStats = (Vec<f32>, Vec<f32>);

/// The block's training pass on `x (n, c_in)` with its flat parameters
/// (laid out as [`BlockShape`] says): the output `(n, c)` and each MLP's
/// batch mean and biased variance of its product, for the running
/// statistics.
pub(super) fn residual_block(
    x: &Tensor,
    params: &Tensor,
    shape: BlockShape,
    xyz: &Arc<Vec<[f32; 3]>>,
    neighbours: &Arc<Vec<u32>>,
) -> Result<(Tensor, Vec<BatchStats>)> {
    let saved = Arc::new(Mutex::new(None));
    let op = ResidualBlock {
        shape,
        xyz: xyz.clone(),
        neighbours: neighbours.clone(),
        saved: saved.clone(),
    };
    let out = x.contiguous()?.apply_op2(&params.contiguous()?, op)?;
    let guard = saved.lock().expect("block lock");
    let Some(kept) = guard.as_ref() else {
        bail!("residual block: no statistics");
    };
    let stats = kept
        .states
        .iter()
        .map(|s| s.as_ref().map(|s| (s.mean.clone(), s.var.clone())))
        .collect::<Option<Vec<_>>>();
    stats
        .ok_or_else(|| candle_core::Error::Msg("residual block: statistics taken".into()))
        .map(|stats| (out, stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::layers::{DilatedResidualBlock, Norm};
    use candle_core::{DType, Device, Var};
    use candle_nn::{VarBuilder, VarMap};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn values(t: &Tensor) -> Vec<f32> {
        t.flatten_all().unwrap().to_vec1::<f32>().unwrap()
    }

    /// The fused block and the composed one give the same output, the
    /// same running statistics and the same gradients, to the bit.
    #[test]
    fn the_fused_block_is_the_composed_one_to_the_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for (encoding, c_in, d_out, n) in [
            (Encoding::Relative, 8, 16, 700),
            (Encoding::WithGlobal, 32, 64, 300),
        ] {
            let vm = VarMap::new();
            let vb = VarBuilder::from_varmap(&vm, DType::F32, &Device::Cpu);
            let block = DilatedResidualBlock::new(c_in, d_out, encoding, 0.2, vb).unwrap();
            // batch norm away from its identity start
            for (name, var) in vm.data().lock().unwrap().iter() {
                if name.ends_with("weight") || name.ends_with("bias") {
                    let v: Vec<f32> = values(var.as_tensor())
                        .iter()
                        .map(|v| v + rng.random_range(-0.5..0.5))
                        .collect();
                    var.set(&Tensor::from_vec(v, var.shape(), &Device::Cpu).unwrap())
                        .unwrap();
                }
            }
            let xyz: Arc<Vec<[f32; 3]>> = Arc::new(
                (0..n)
                    .map(|_| [0, 1, 2].map(|_| rng.random_range(-2.0..2.0)))
                    .collect(),
            );
            let nb: Arc<Vec<u32>> =
                Arc::new((0..n * K).map(|_| rng.random_range(0..n as u32)).collect());
            let x_values: Vec<f32> = (0..n * c_in).map(|_| rng.random_range(-1.0..1.0)).collect();
            let x = Var::from_tensor(&tensor(x_values, (n, c_in)).unwrap()).unwrap();
            let weights = tensor(
                (0..n * 2 * d_out)
                    .map(|_| rng.random_range(-1.0..1.0))
                    .collect(),
                (n, 2 * d_out),
            )
            .unwrap();
            let train = Norm::Batch { momentum: 1.0 };
            let run = |fused: bool| {
                let out = if fused {
                    block.forward_t(&x, &xyz, &nb, train).unwrap()
                } else {
                    block.forward_composed(&x, &xyz, &nb, train).unwrap()
                };
                let grads = (&out * &weights)
                    .unwrap()
                    .sum_all()
                    .unwrap()
                    .backward()
                    .unwrap();
                let data = vm.data().lock().unwrap();
                let mut names: Vec<&String> = data.keys().collect();
                names.sort();
                let mut all = vec![("out".to_string(), values(&out))];
                all.push(("dx".to_string(), values(grads.get(x.as_tensor()).unwrap())));
                for name in names {
                    let var = &data[name];
                    all.push((name.clone(), values(var.as_tensor())));
                    if let Some(g) = grads.get(var.as_tensor()) {
                        all.push((format!("d {name}"), values(g)));
                    }
                }
                all
            };
            let (fused, composed) = (run(true), run(false));
            assert_eq!(fused.len(), composed.len());
            assert!(fused.len() > 40, "{} entries", fused.len());
            for ((name, a), (other, b)) in fused.iter().zip(&composed) {
                assert_eq!(name, other);
                assert!(
                    a == b,
                    "{name} differs: {:?} against {:?}",
                    &a[..4.min(a.len())],
                    &b[..4.min(b.len())]
                );
            }
        }
    }
}
