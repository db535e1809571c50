//! MPTI (Zhao et al., CVPR 2021): prototypes by farthest-point sampling of
//! the episode's support embeddings, labels propagated over a kNN graph of
//! prototypes and points; cross-entropy over the query positives and the
//! labelled support. The model keeps `K` cluster means a class of the whole
//! support set, and inference propagates from them.

use candle_core::{Result, Tensor};

use super::fewshot::{UnitEpisode, class_of, episode_terms, refresh_bank};
use super::{Episode, EpochEnd, Family, HeadKind, Terms};
use crate::bank::reinit::ClassReinit;
use crate::fewshot::{cluster_prototypes, propagate::propagation_loss};
use crate::model::l2_normalize;

pub(super) struct Mpti;

impl Mpti {
    fn segmentation(&self, e: &Episode<'_>, u: &UnitEpisode) -> Result<Tensor> {
        let device = e.emb_q.device();
        let mut protos = Vec::new();
        let mut y = Vec::new();
        for c in 0..2 {
            let m = u.members(c)?;
            let (n, dim) = m.dims2()?;
            let (_, cluster) =
                cluster_prototypes(&m.detach().flatten_all()?.to_vec1()?, dim, e.per_class);
            let clusters = cluster.iter().max().map_or(0, |&c| c + 1);
            // Each prototype the mean of its cluster: an averaging matrix.
            let mut sizes = vec![0f32; clusters];
            cluster.iter().for_each(|&c| sizes[c] += 1.0);
            let mut average = vec![0f32; clusters * n];
            for (i, &c) in cluster.iter().enumerate() {
                average[c * n + i] = 1.0 / sizes[c];
            }
            let average = Tensor::from_vec(average, (clusters, n), device)?;
            protos.push(l2_normalize(&average.matmul(&m)?)?);
            for _ in 0..clusters {
                y.extend(if c == 0 { [1.0, 0.0] } else { [0.0, 1.0] });
            }
        }
        let protos = Tensor::cat(&protos, 0)?;
        let p = protos.dim(0)? as u32;
        let cfg = &e.fewshot.propagation;
        let q_targets: Vec<(u32, usize)> = e.q_pos.iter().map(|&i| (p + i, 0)).collect();
        let s_targets: Vec<(u32, usize)> = e
            .s_lab
            .iter()
            .filter_map(|&i| class_of(e.s_labels[i as usize]).map(|c| (p + i, c)))
            .collect();
        // Labels propagate over a graph of the prototypes and one patch.
        let loss = |unit: &Tensor, targets: &[(u32, usize)]| -> Result<Tensor> {
            let nodes = Tensor::cat(&[&protos, unit], 0)?;
            Ok(propagation_loss(&nodes, &y, 2, targets, cfg)?.0)
        };
        loss(&u.unit_q, &q_targets)? + loss(&u.unit_s, &s_targets)?
    }
}

impl Family for Mpti {
    fn head(&self, per_class: usize) -> HeadKind {
        HeadKind::Bank { per_class }
    }

    fn episode(&self, e: &Episode<'_>, counts: &mut [u64]) -> Result<Terms> {
        episode_terms(e, counts, |u| self.segmentation(e, u))
    }

    fn epoch_end(&self, run: &mut dyn EpochEnd) -> Result<Option<[ClassReinit; 2]>> {
        let k = run.per_class();
        refresh_bank(run, |rows, dim| cluster_prototypes(rows, dim, k).0)?;
        Ok(None)
    }

    fn propagates_from_bank(&self) -> bool {
        true
    }
}
