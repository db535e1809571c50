//! One episode's segmentation loss for the few-shot baselines, and the
//! prototypes a trained model keeps: ProtoNet's class means and MPTI's
//! cluster means of the support set's embeddings.

use candle_core::{DType, Result, Tensor};

use super::config::{Objective, TrainConfig};
use crate::fewshot::{class_mean, cluster_prototypes, propagate::propagation_loss};
use crate::loss::{bce_with_logits, mean_at};
use crate::model::l2_normalize;
use crate::scene::Label;

/// Column of each class: positive first, as in the bank.
fn class_of(label: Label) -> Option<usize> {
    match label {
        Label::Positive => Some(0),
        Label::Negative => Some(1),
        Label::Unlabeled => None,
    }
}

/// The segmentation loss of ProtoNet or MPTI over the query positives
/// `q_pos` and the labelled support points `s_lab`, with prototypes from
/// this episode's support patch (`s_labels` per row of `emb_s`). Zero when
/// the patch lacks a class.
pub(super) fn episode_loss(
    config: &TrainConfig,
    emb_q: &Tensor,
    emb_s: &Tensor,
    q_pos: &[u32],
    s_lab: &[u32],
    s_labels: &[Label],
) -> Result<Tensor> {
    let device = emb_q.device();
    let (unit_q, unit_s) = (l2_normalize(emb_q)?, l2_normalize(emb_s)?);
    let mut rows: [Vec<u32>; 2] = [Vec::new(), Vec::new()];
    for &i in s_lab {
        if let Some(c) = class_of(s_labels[i as usize]) {
            rows[c].push(i);
        }
    }
    if rows.iter().any(Vec::is_empty) {
        return Tensor::zeros((), DType::F32, device);
    }
    let members = |c: usize| -> Result<Tensor> {
        unit_s.index_select(&Tensor::from_slice(&rows[c], rows[c].len(), device)?, 0)
    };
    match config.objective {
        Objective::Protonet => {
            let protos = l2_normalize(&Tensor::stack(
                &[members(0)?.mean(0)?, members(1)?.mean(0)?],
                0,
            )?)?;
            let scale = config.fewshot.scale;
            // Two classes: cross-entropy is BCE on the difference of logits.
            let margin = |x: &Tensor| -> Result<Tensor> {
                let logits = (x.matmul(&protos.t()?)? * scale)?;
                logits.narrow(1, 0, 1)? - logits.narrow(1, 1, 1)?
            };
            let (mq, ms) = (margin(&unit_q)?.squeeze(1)?, margin(&unit_s)?.squeeze(1)?);
            let ones = Tensor::ones(mq.dims1()?, DType::F32, device)?;
            let y_s: Vec<f32> = s_labels
                .iter()
                .map(|&l| (l == Label::Positive) as u8 as f32)
                .collect();
            let y_s = Tensor::from_vec(y_s, s_labels.len(), device)?;
            mean_at(&bce_with_logits(&mq, &ones)?, q_pos)?
                + mean_at(&bce_with_logits(&ms, &y_s)?, s_lab)?
        }
        Objective::Mpti => {
            let k = config.proxy.per_class;
            let mut protos = Vec::new();
            let mut y = Vec::new();
            for c in 0..2 {
                let m = members(c)?;
                let (n, dim) = m.dims2()?;
                let (_, cluster) =
                    cluster_prototypes(&m.detach().flatten_all()?.to_vec1()?, dim, k);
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
            let cfg = &config.fewshot.propagation;
            let q_targets: Vec<(u32, usize)> = q_pos.iter().map(|&i| (p + i, 0)).collect();
            let s_targets: Vec<(u32, usize)> = s_lab
                .iter()
                .filter_map(|&i| class_of(s_labels[i as usize]).map(|c| (p + i, c)))
                .collect();
            let (lq, _) = propagation_loss(
                &Tensor::cat(&[&protos, &unit_q], 0)?,
                &y,
                2,
                &q_targets,
                cfg,
            )?;
            let (ls, _) = propagation_loss(
                &Tensor::cat(&[&protos, &unit_s], 0)?,
                &y,
                2,
                &s_targets,
                cfg,
            )?;
            lq + ls
        }
        other => candle_core::bail!("{} is not a few-shot objective", other.name()),
    }
}

/// The bank a few-shot model keeps, `2 K` unit rows (positive first), from
/// the support embeddings of each class (`dim` values a row): ProtoNet's
/// class means (`K` = 1) or MPTI's `K` cluster means. A class with fewer
/// distinct rows than `K` repeats its prototypes; one with none keeps
/// `current`'s rows.
pub(super) fn support_prototypes(
    objective: Objective,
    by_class: &[Vec<f32>; 2],
    dim: usize,
    k: usize,
    current: &[f32],
) -> Vec<f32> {
    let mut bank = current.to_vec();
    for (c, rows) in by_class.iter().enumerate() {
        let protos = match objective {
            Objective::Protonet => class_mean(rows, dim).unwrap_or_default(),
            _ => cluster_prototypes(rows, dim, k).0,
        };
        if protos.is_empty() {
            continue;
        }
        let n = protos.len() / dim;
        for j in 0..k {
            let at = (c * k + j) * dim;
            bank[at..at + dim].copy_from_slice(&protos[(j % n) * dim..(j % n + 1) * dim]);
        }
    }
    bank
}
