//! ProtoNet (Snell et al., NeurIPS 2017): one prototype a class, the mean
//! of the episode's support embeddings; scaled cosine and cross-entropy
//! over the query positives and the labelled support. The model keeps the
//! whole support set's class means as its bank (one row a class).

use candle_core::{Result, Tensor};

use super::fewshot::{episode_terms, refresh_bank};
use super::{Episode, EpochEnd, Family, HeadKind, Terms};
use crate::bank::reinit::ClassReinit;
use crate::fewshot::class_mean;
use crate::loss::{bce_with_logits, mean_at};
use crate::model::l2_normalize;

pub(super) struct Protonet;

impl Family for Protonet {
    fn head(&self, _per_class: usize) -> HeadKind {
        HeadKind::Bank { per_class: 1 }
    }

    fn episode(&self, e: &Episode<'_>, counts: &mut [u64]) -> Result<Terms> {
        episode_terms(e, counts, |u| {
            let protos = l2_normalize(&Tensor::stack(
                &[u.members(0)?.mean(0)?, u.members(1)?.mean(0)?],
                0,
            )?)?;
            let scale = e.fewshot.scale;
            // Two classes: cross-entropy is BCE on the difference of logits.
            let margin = |x: &Tensor| -> Result<Tensor> {
                let logits = (x.matmul(&protos.t()?)? * scale)?;
                (logits.narrow(1, 0, 1)? - logits.narrow(1, 1, 1)?)?.squeeze(1)
            };
            let (mq, ms) = (margin(&u.unit_q)?, margin(&u.unit_s)?);
            mean_at(&bce_with_logits(&mq, &e.query_targets()?)?, e.q_pos)?
                + mean_at(&bce_with_logits(&ms, &e.support_targets()?)?, e.s_lab)?
        })
    }

    fn epoch_end(&self, run: &mut dyn EpochEnd) -> Result<Option<[ClassReinit; 2]>> {
        refresh_bank(run, |rows, dim| class_mean(rows, dim).unwrap_or_default())?;
        Ok(None)
    }
}
