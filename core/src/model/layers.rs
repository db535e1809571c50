//! RandLA-Net's layers. Shapes: `n` points, `k` neighbours, `c` channels;
//! per-point features are `(n, c)`, per-neighbour features `(n * k, c)`
//! (neighbour `j` of point `i` in row `i * k + j`).

use std::sync::Arc;

use candle_core::{D, DType, ModuleT, Result, Tensor, Var};
use candle_nn::{BatchNorm, Linear, VarBuilder, batch_norm, linear, linear_no_bias};

use super::Encoding;
use super::block::{BlockShape, MLPS, Mlp, on_pairs, residual_block};
use super::decoder::up_norm;
use super::geometry::geometry_values;
use super::norm::linear_norm_leaky;
use super::ops::leaky_relu;
use super::pool::attentive_pool;
use crate::product::matmul;
use crate::spatial::K;

/// Which statistics batch norm normalises a forward pass with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Norm {
    /// The running statistics (inference, and embeddings for EM).
    Running,
    /// The batch's own statistics; the running statistics move toward
    /// them by `momentum` (0 leaves them alone; 1 / (i + 1) for the `i`-th
    /// of a run of batches makes them the plain mean of the batches').
    Batch { momentum: f64 },
}

impl Norm {
    /// A training step: batch statistics, running ones updated at candle's
    /// default momentum 0.1 (a decay of 0.9).
    pub const TRAIN: Norm = Norm::Batch { momentum: 0.1 };
}

/// A 1x1 convolution: linear over channels, batch norm, leaky ReLU (the
/// last two optional), on `(n, c)` or `(n, k, c)`.
#[derive(Clone, Debug)]
pub struct SharedMlp {
    linear: Linear,
    norm: Option<BatchNorm>,
    leaky_slope: Option<f64>,
}

impl SharedMlp {
    pub fn new(
        c_in: usize,
        c_out: usize,
        norm: bool,
        leaky_slope: Option<f64>,
        vb: VarBuilder,
    ) -> Result<SharedMlp> {
        Ok(SharedMlp {
            linear: linear(c_in, c_out, vb.pp("linear"))?,
            norm: if norm {
                Some(batch_norm(c_out, 1e-5, vb.pp("norm"))?)
            } else {
                None
            },
            leaky_slope,
        })
    }
    /// Linear, batch norm on the batch's statistics and leaky ReLU, through
    /// the fused op; updates the running statistics as candle's
    /// `BatchNorm` does. The linear bias is left out of the product: batch
    /// norm removes it, so it only shifts the running mean.
    fn train_norm(&self, x: &Tensor, norm: &BatchNorm, momentum: f64) -> Result<Tensor> {
        let Some((gamma, beta)) = norm.weight_and_bias() else {
            candle_core::bail!("batch norm without weight and bias");
        };
        let w = self.linear.weight();
        let (z, mean, var) = linear_norm_leaky(x, w, gamma, beta, norm.eps(), self.leaky_slope)?;
        self.update_running(norm, &mean, &var, x.dim(0)?, momentum)?;
        Ok(z)
    }

    /// Moves the running statistics toward a batch's (the mean and biased
    /// variance of `x W^T` over `rows` rows), as candle's `BatchNorm` does.
    fn update_running(
        &self,
        norm: &BatchNorm,
        mean: &[f32],
        var: &[f32],
        rows: usize,
        momentum: f64,
    ) -> Result<()> {
        let (rows, m) = (rows as f32, momentum as f32);
        let bias = match self.linear.bias() {
            Some(b) => b.to_vec1::<f32>()?,
            None => vec![0.0; mean.len()],
        };
        let update = |stat: &Tensor, batch: Vec<f32>| -> Result<()> {
            let old = stat.to_vec1::<f32>()?;
            let new: Vec<f32> = old
                .iter()
                .zip(batch)
                .map(|(o, b)| (1.0 - m) * o + m * b)
                .collect();
            Var::from_tensor(stat)?.set(&Tensor::from_vec(new, old.len(), stat.device())?)
        };
        update(
            norm.running_mean(),
            mean.iter().zip(&bias).map(|(a, b)| a + b).collect(),
        )?;
        update(
            norm.running_var(),
            var.iter().map(|v| v * rows / (rows - 1.0)).collect(),
        )
    }

    /// The layer's shape and its pieces in a residual block's flat
    /// parameters (`W`, `gamma`, `beta`), where it has batch norm.
    fn block_parts(&self) -> Option<(Mlp, [Tensor; 3])> {
        let norm = self.norm.as_ref()?;
        let (gamma, beta) = norm.weight_and_bias()?;
        let w = self.linear.weight();
        let (c, c_in) = w.dims2().ok()?;
        let mlp = Mlp {
            c_in,
            c,
            eps: norm.eps() as f32,
            slope: self.leaky_slope.map(|s| s as f32),
        };
        Some((mlp, [w.flatten_all().ok()?, gamma.clone(), beta.clone()]))
    }

    /// The layer on `(rows, c_in)`.
    fn forward_rows(&self, flat: &Tensor, mode: Norm) -> Result<Tensor> {
        Ok(match (&self.norm, mode) {
            (Some(norm), Norm::Batch { momentum }) => self.train_norm(flat, norm, momentum)?,
            (norm, _) => {
                // candle's `Linear` on rows, its product on the pool's threads.
                let mut y = matmul(flat, &self.linear.weight().t()?)?;
                if let Some(bias) = self.linear.bias() {
                    y = y.broadcast_add(bias)?;
                }
                if let Some(norm) = norm {
                    y = norm.forward_t(&y, false)?;
                }
                if let Some(slope) = self.leaky_slope {
                    y = leaky_relu(&y, slope)?;
                }
                y
            }
        })
    }
}

impl SharedMlp {
    /// The layer on `[skip, coarse[up]]`, a decoder layer's input: the
    /// skip connection `(n, cs)` and the coarser layer's `(m, cu)` taken at
    /// each fine point's nearest coarse point `up (n)`. On the batch's
    /// statistics through the fused op ([`up_norm`]), otherwise composed.
    pub fn forward_up(
        &self,
        skip: &Tensor,
        coarse: &Tensor,
        up: &Tensor,
        norm: Norm,
    ) -> Result<Tensor> {
        let cpu = |t: &Tensor| t.device().is_cpu() && t.dtype() == DType::F32;
        if let (Some(bn), Norm::Batch { momentum }) = (&self.norm, norm)
            && cpu(skip)
            && cpu(coarse)
            && let Some((gamma, beta)) = bn.weight_and_bias()
        {
            let rows = Arc::new(up.to_vec1::<u32>()?);
            let (z, mean, var) = up_norm(
                skip,
                coarse,
                &rows,
                self.linear.weight(),
                gamma,
                beta,
                bn.eps(),
                self.leaky_slope,
            )?;
            self.update_running(bn, &mean, &var, skip.dim(0)?, momentum)?;
            return Ok(z);
        }
        let gathered = coarse.index_select(up, 0)?;
        self.forward_t(&Tensor::cat(&[skip, &gathered], D::Minus1)?, norm)
    }

    /// The layer on `(n, c_in)` or `(n, k, c_in)`.
    pub fn forward_t(&self, x: &Tensor, norm: Norm) -> Result<Tensor> {
        // candle's backward pass gives every reshape a zeroed gradient and
        // an add, full passes over the tensor: rows stay rows without one.
        if x.rank() == 2 {
            return self.forward_rows(x, norm);
        }
        let dims = x.dims().to_vec();
        let c_in = *dims.last().expect("rank >= 1");
        let y = self.forward_rows(&x.reshape(((), c_in))?, norm)?;
        let mut out_dims = dims;
        *out_dims.last_mut().expect("rank >= 1") = y.dim(1)?;
        y.reshape(out_dims)
    }
}

/// Local spatial encoding: the geometry of each neighbourhood, encoded by
/// a shared MLP. `xyz (n, 3)`, `neighbours (n * k)` -> `(n * k, c_out)`.
#[derive(Clone, Debug)]
pub struct LocalSpatialEncoding {
    encoding: Encoding,
    mlp: SharedMlp,
}

impl LocalSpatialEncoding {
    pub fn new(
        encoding: Encoding,
        c_out: usize,
        slope: f64,
        vb: VarBuilder,
    ) -> Result<LocalSpatialEncoding> {
        Ok(LocalSpatialEncoding {
            encoding,
            mlp: SharedMlp::new(encoding.channels(), c_out, true, Some(slope), vb.pp("mlp"))?,
        })
    }

    /// The encoded geometry of every pair, `(n * K, c_out)`.
    pub fn forward_t(&self, xyz: &[[f32; 3]], neighbours: &[u32], norm: Norm) -> Result<Tensor> {
        self.mlp
            .forward_t(&geometry(self.encoding, xyz, neighbours)?, norm)
    }
}

/// The raw geometry of every pair (point `i`, its neighbour `j`), as
/// constants: `[dist, xyz_i - xyz_j]` (`(n * K, 4)`) or with
/// `xyz_i, xyz_j` appended (`(n * K, 10)`).
pub fn geometry(encoding: Encoding, xyz: &[[f32; 3]], neighbours: &[u32]) -> Result<Tensor> {
    let width = encoding.channels();
    let g = geometry_values(encoding, xyz, neighbours);
    Tensor::from_vec(g, (neighbours.len(), width), &candle_core::Device::Cpu)
}

/// Attentive pooling: scores from a linear layer, softmax over the
/// neighbours, the weighted sum, then a shared MLP. `(n * k, c)` -> `(n, c_out)`.
#[derive(Clone, Debug)]
pub struct AttentivePooling {
    score: Linear,
    mlp: SharedMlp,
}

impl AttentivePooling {
    pub fn new(c: usize, c_out: usize, slope: f64, vb: VarBuilder) -> Result<AttentivePooling> {
        Ok(AttentivePooling {
            score: linear_no_bias(c, c, vb.pp("score"))?,
            mlp: SharedMlp::new(c, c_out, true, Some(slope), vb.pp("mlp"))?,
        })
    }

    /// `f (n_src, cf)` of the neighbours and `g (n * K, cg)` of the pairs,
    /// concatenated per pair and pooled: `(n, c_out)`.
    pub fn forward_t(
        &self,
        f: &Tensor,
        g: &Tensor,
        neighbours: &Arc<Vec<u32>>,
        norm: Norm,
    ) -> Result<Tensor> {
        let pooled = attentive_pool(f, g, self.score.weight(), neighbours)?;
        self.mlp.forward_t(&pooled, norm)
    }
}

/// Dilated residual block: two rounds of (local spatial encoding, gather,
/// attentive pooling) between shared MLPs, plus a shortcut.
/// `(n, c_in)` -> `(n, 2 d_out)`.
#[derive(Clone, Debug)]
pub struct DilatedResidualBlock {
    input: SharedMlp,
    encode1: LocalSpatialEncoding,
    pool1: AttentivePooling,
    encode2: SharedMlp,
    pool2: AttentivePooling,
    output: SharedMlp,
    shortcut: SharedMlp,
    slope: f64,
}

impl DilatedResidualBlock {
    pub fn new(
        c_in: usize,
        d_out: usize,
        encoding: Encoding,
        slope: f64,
        vb: VarBuilder,
    ) -> Result<DilatedResidualBlock> {
        let half = d_out / 2;
        Ok(DilatedResidualBlock {
            input: SharedMlp::new(c_in, half, true, Some(slope), vb.pp("input"))?,
            encode1: LocalSpatialEncoding::new(encoding, half, slope, vb.pp("encode1"))?,
            pool1: AttentivePooling::new(2 * half, half, slope, vb.pp("pool1"))?,
            encode2: SharedMlp::new(half, half, true, Some(slope), vb.pp("encode2"))?,
            pool2: AttentivePooling::new(2 * half, d_out, slope, vb.pp("pool2"))?,
            output: SharedMlp::new(d_out, 2 * d_out, true, None, vb.pp("output"))?,
            shortcut: SharedMlp::new(c_in, 2 * d_out, true, None, vb.pp("shortcut"))?,
            slope,
        })
    }

    /// The block on `x (n, c_in)`: on the batch's statistics through the
    /// fused op ([`residual_block`]), otherwise composed.
    pub fn forward_t(
        &self,
        x: &Tensor,
        xyz: &Arc<Vec<[f32; 3]>>,
        neighbours: &Arc<Vec<u32>>,
        norm: Norm,
    ) -> Result<Tensor> {
        match norm {
            Norm::Batch { momentum } if x.device().is_cpu() && x.dtype() == DType::F32 => {
                match self.fused(x, xyz, neighbours, momentum)? {
                    Some(out) => Ok(out),
                    None => self.forward_composed(x, xyz, neighbours, norm),
                }
            }
            _ => self.forward_composed(x, xyz, neighbours, norm),
        }
    }

    /// The block's training pass as one op; `None` where a layer has no
    /// batch norm to fuse.
    fn fused(
        &self,
        x: &Tensor,
        xyz: &Arc<Vec<[f32; 3]>>,
        neighbours: &Arc<Vec<u32>>,
        momentum: f64,
    ) -> Result<Option<Tensor>> {
        let mlps = self.mlps();
        let Some(parts) = mlps
            .iter()
            .map(|m| m.block_parts())
            .collect::<Option<Vec<_>>>()
        else {
            return Ok(None);
        };
        let mut pieces = Vec::new();
        let mut scores = [&self.pool1.score, &self.pool2.score].into_iter();
        for (i, (_, tensors)) in parts.iter().enumerate() {
            pieces.extend(tensors.iter().cloned());
            // pooling's scores after each encoding
            if on_pairs(i)
                && let Some(score) = scores.next()
            {
                pieces.push(score.weight().flatten_all()?);
            }
        }
        let shape = BlockShape {
            mlps: std::array::from_fn(|i| parts[i].0),
            pooled: self.pool1.score.weight().dim(0)?,
            slope: self.slope as f32,
            encoding: self.encode1.encoding,
        };
        let params = Tensor::cat(&pieces, 0)?;
        let (out, stats) = residual_block(x, &params, shape, xyz, neighbours)?;
        let n = x.dim(0)?;
        for (i, (mlp, (mean, var))) in mlps.iter().zip(&stats).enumerate() {
            let rows = if on_pairs(i) { n * K } else { n };
            if let Some(norm) = &mlp.norm {
                mlp.update_running(norm, mean, var, rows, momentum)?;
            }
        }
        Ok(Some(out))
    }

    /// The block's MLPs in the fused op's order.
    fn mlps(&self) -> [&SharedMlp; MLPS] {
        [
            &self.input,
            &self.encode1.mlp,
            &self.pool1.mlp,
            &self.encode2,
            &self.pool2.mlp,
            &self.output,
            &self.shortcut,
        ]
    }

    /// The block from candle's ops and the per-layer custom ops.
    pub fn forward_composed(
        &self,
        x: &Tensor,
        xyz: &[[f32; 3]],
        neighbours: &Arc<Vec<u32>>,
        norm: Norm,
    ) -> Result<Tensor> {
        let f = self.input.forward_t(x, norm)?;
        let geometry = self.encode1.forward_t(xyz, neighbours, norm)?;
        let f = self.pool1.forward_t(&f, &geometry, neighbours, norm)?;
        let geometry = self.encode2.forward_t(&geometry, norm)?;
        let f = self.pool2.forward_t(&f, &geometry, neighbours, norm)?;
        let f = self.output.forward_t(&f, norm)?;
        let shortcut = self.shortcut.forward_t(x, norm)?;
        leaky_relu(&(f + shortcut)?, self.slope)
    }
}
