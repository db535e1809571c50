//! RandLA-Net's layers. Shapes: `n` points, `k` neighbours, `c` channels;
//! per-point features are `(n, c)`, per-neighbour features `(n, k, c)`.

use candle_core::{D, Module, ModuleT, Result, Tensor};
use candle_nn::{BatchNorm, Linear, VarBuilder, batch_norm, linear, linear_no_bias};

use super::Encoding;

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
}

impl ModuleT for SharedMlp {
    fn forward_t(&self, x: &Tensor, train: bool) -> Result<Tensor> {
        let dims = x.dims().to_vec();
        let c_in = *dims.last().expect("rank >= 1");
        let flat = x.reshape(((), c_in))?;
        let mut y = self.linear.forward(&flat)?;
        if let Some(norm) = &self.norm {
            y = norm.forward_t(&y, train)?;
        }
        if let Some(slope) = self.leaky_slope {
            y = candle_nn::ops::leaky_relu(&y, slope)?;
        }
        let mut out_dims = dims;
        *out_dims.last_mut().expect("rank >= 1") = y.dim(1)?;
        y.reshape(out_dims)
    }
}

/// Rows of `x` `(n, c)` at `idx` (`m * k` indices): `(m, k, c)`.
pub fn gather(x: &Tensor, idx: &Tensor, k: usize) -> Result<Tensor> {
    let c = x.dim(1)?;
    x.index_select(idx, 0)?.reshape(((), k, c))
}

/// Local spatial encoding: the geometry of each neighbourhood, encoded by
/// a shared MLP. `xyz (n, 3)`, `neighbours (n * k)` -> `(n, k, c_out)`.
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

    /// The raw encoding `(n, k, 4)` or `(n, k, 10)`.
    pub fn geometry(&self, xyz: &Tensor, neighbours: &Tensor, k: usize) -> Result<Tensor> {
        let n = xyz.dim(0)?;
        let neighbour_xyz = gather(xyz, neighbours, k)?;
        let centre = xyz.unsqueeze(1)?.broadcast_as((n, k, 3))?;
        let relative = (&centre - &neighbour_xyz)?;
        let dist = relative.sqr()?.sum_keepdim(D::Minus1)?.sqrt()?;
        match self.encoding {
            Encoding::Relative => Tensor::cat(&[&dist, &relative], D::Minus1),
            Encoding::WithGlobal => Tensor::cat(
                &[&dist, &relative, &centre.contiguous()?, &neighbour_xyz],
                D::Minus1,
            ),
        }
    }

    pub fn forward_t(
        &self,
        xyz: &Tensor,
        neighbours: &Tensor,
        k: usize,
        train: bool,
    ) -> Result<Tensor> {
        self.mlp
            .forward_t(&self.geometry(xyz, neighbours, k)?, train)
    }
}

/// Attentive pooling: scores from a linear layer, softmax over the
/// neighbours, the weighted sum, then a shared MLP. `(n, k, c)` -> `(n, c_out)`.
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

    pub fn forward_t(&self, x: &Tensor, train: bool) -> Result<Tensor> {
        let (n, k, c) = x.dims3()?;
        let scores = self
            .score
            .forward(&x.reshape((n * k, c))?)?
            .reshape((n, k, c))?;
        let weights = candle_nn::ops::softmax(&scores, 1)?;
        let pooled = (x * weights)?.sum(1)?;
        self.mlp.forward_t(&pooled, train)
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

    pub fn forward_t(
        &self,
        x: &Tensor,
        xyz: &Tensor,
        neighbours: &Tensor,
        k: usize,
        train: bool,
    ) -> Result<Tensor> {
        let f = self.input.forward_t(x, train)?;
        let geometry = self.encode1.forward_t(xyz, neighbours, k, train)?;
        let f = self.pool1.forward_t(
            &Tensor::cat(&[&gather(&f, neighbours, k)?, &geometry], D::Minus1)?,
            train,
        )?;
        let geometry = self.encode2.forward_t(&geometry, train)?;
        let f = self.pool2.forward_t(
            &Tensor::cat(&[&gather(&f, neighbours, k)?, &geometry], D::Minus1)?,
            train,
        )?;
        let f = self.output.forward_t(&f, train)?;
        let shortcut = self.shortcut.forward_t(x, train)?;
        candle_nn::ops::leaky_relu(&(f + shortcut)?, self.slope)
    }
}
