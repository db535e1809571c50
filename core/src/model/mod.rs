//! The backbone `f` (RandLA-Net with two down-sampling layers) and the
//! heads `h` (traversability regression) and `g` (the supervised
//! baseline's binary segmentation). A module per layer, each with
//! `new(config, vb)` and `forward`; weights load through `VarBuilder`.

mod block;
mod decoder;
pub mod fused;
mod geometry;
pub(crate) mod kernels;
pub mod layers;
mod norm;
pub mod ops;
mod pool;
pub mod randlanet;

use serde::{Deserialize, Serialize};

pub use fused::{FusedBank, FusedNet};
pub use layers::{AttentivePooling, DilatedResidualBlock, LocalSpatialEncoding, Norm, SharedMlp};
pub use pool::attentive_pool;
pub use randlanet::{Head, Neighbourhoods, RandLaNet, input_features, input_rows, l2_normalize};

/// What the local spatial encoding sees of a neighbourhood.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Encoding {
    /// `[dist, xyz_i - xyz_k]` (4 channels): the paper's choice, no global xyz.
    Relative,
    /// RandLA-Net's `[dist, xyz_i - xyz_k, xyz_i, xyz_k]` (10 channels).
    WithGlobal,
}

impl Encoding {
    pub fn channels(self) -> usize {
        match self {
            Encoding::Relative => 4,
            Encoding::WithGlobal => 10,
        }
    }
}

/// The backbone's shape. Widths follow the official RandLA-Net
/// (SemanticKITTI: 16, 64, 128, 256 for four layers; the first two here).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BackboneConfig {
    /// Input feature channels (3: xyz relative to the patch centre; 4 with intensity).
    pub input_channels: usize,
    /// `d_out` of each encoder layer; a layer outputs `2 * d_out`.
    pub widths: Vec<usize>,
    /// Random down-sampling ratio after each encoder layer.
    pub ratios: Vec<usize>,
    /// Embedding size `d`.
    pub embedding_dim: usize,
    pub encoding: Encoding,
    /// Slope of the leaky ReLUs.
    pub leaky_slope: f64,
}

impl Default for BackboneConfig {
    fn default() -> BackboneConfig {
        BackboneConfig {
            input_channels: 3,
            widths: vec![16, 64],
            ratios: vec![4, 4],
            embedding_dim: 32,
            encoding: Encoding::Relative,
            leaky_slope: 0.2,
        }
    }
}
