//! The few-shot baselines of the paper's Table 1, on travlab's backbone and
//! episodes: ProtoNet (one prototype a class, the mean of the support
//! embeddings; Snell et al., NeurIPS 2017) and MPTI (several prototypes a
//! class by farthest-point sampling in embedding space, labels propagated
//! to query points over a kNN graph; Zhao et al., CVPR 2021).
//!
//! Embeddings are unit rows here, as the proxy bank sees them; prototypes
//! are unit rows too (a cluster's mean, normalised), so that a trained
//! model stores them as its bank and infers through the bank's code.

pub mod propagate;
pub mod prototypes;

pub use propagate::{Graph, PropagationConfig, propagate};

pub use prototypes::{class_mean, cluster_prototypes, farthest_point_seeds, nearest_seed};
use serde::{Deserialize, Serialize};

/// The few-shot baselines' constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FewShotConfig {
    /// ProtoNet's logit scale: `scale * cos(x, p_c)`.
    pub scale: f64,
    /// MPTI's graph and solve.
    pub propagation: PropagationConfig,
}

impl Default for FewShotConfig {
    fn default() -> FewShotConfig {
        FewShotConfig {
            scale: 10.0,
            propagation: PropagationConfig::default(),
        }
    }
}

/// MPTI's prediction for a patch: labels propagated from the model's
/// prototypes (`2 K` unit rows) to the patch's embeddings (`dim` values a
/// point); returns `Z_pos - Z_neg` a point.
pub fn mpti_margin(
    prototypes: &[f32],
    embeddings: &[f32],
    dim: usize,
    config: &PropagationConfig,
) -> candle_core::Result<Vec<f32>> {
    let p = prototypes.len() / dim;
    let mut nodes = prototypes.to_vec();
    for row in embeddings.chunks_exact(dim) {
        let norm = row.iter().map(|v| v * v).sum::<f32>().sqrt().max(1e-12);
        nodes.extend(row.iter().map(|v| v / norm));
    }
    let mut y = vec![0.0f32; 2 * p];
    for j in 0..p {
        y[2 * j + usize::from(j >= p / 2)] = 1.0;
    }
    let z = propagate(&nodes, dim, &y, 2, config)?;
    Ok(z[2 * p..].chunks_exact(2).map(|r| r[0] - r[1]).collect())
}
