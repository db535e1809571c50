//! `supervised`: BCE through the classifier head `g` over the query
//! positives and the labelled support; no bank.

use candle_core::{Result, bail};

use super::{Episode, Family, HeadKind, Segmenter, Terms, zero};
use crate::loss::{bce_with_logits, mean_at};

pub(super) struct Supervised;

impl Family for Supervised {
    fn head(&self, _per_class: usize) -> HeadKind {
        HeadKind::Classifier
    }

    fn episode(&self, e: &Episode<'_>, _counts: &mut [u64]) -> Result<Terms> {
        let Segmenter::Classifier(g) = e.segmenter else {
            bail!("supervised needs its classifier head");
        };
        let bce_q = mean_at(
            &bce_with_logits(&g.logit(e.emb_q)?, &e.query_targets()?)?,
            e.q_pos,
        )?;
        let bce_s = mean_at(
            &bce_with_logits(&g.logit(e.emb_s)?, &e.support_targets()?)?,
            e.s_lab,
        )?;
        Ok(Terms {
            segmentation: (bce_q + bce_s)?,
            unlabeled: zero(e.emb_q)?,
            regulariser: zero(e.emb_q)?,
        })
    }
}
