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
