//! The proxy bank's objectives: SoftTriple over the query positives and
//! the labelled support (`proxy`), plus the unlabelled loss `Lu` over the
//! unlabelled query points (`traverse-no-reinit`), plus re-initialisation
//! of the proxies no point took (`traverse`, the method).

use candle_core::Result;

use super::{Episode, EpochEnd, Family, HeadKind, Terms, count_members, zero};
use crate::bank::reinit::ClassReinit;
use crate::loss::{mean_at, soft_triple_loss, unlabeled_loss};

pub(super) struct Metric {
    unlabeled: bool,
    reinitialise: bool,
}

pub(super) const PROXY: Metric = Metric {
    unlabeled: false,
    reinitialise: false,
};
pub(super) const TRAVERSE_NO_REINIT: Metric = Metric {
    unlabeled: true,
    reinitialise: false,
};
pub(super) const TRAVERSE: Metric = Metric {
    unlabeled: true,
    reinitialise: true,
};

impl Family for Metric {
    fn head(&self, per_class: usize) -> HeadKind {
        HeadKind::Bank { per_class }
    }

    fn learns_bank(&self) -> bool {
        true
    }

    fn epoch_end_embeds_support(&self) -> bool {
        self.reinitialise
    }

    fn episode(&self, e: &Episode<'_>, counts: &mut [u64]) -> Result<Terms> {
        let bank = e.bank()?;
        let (lq, ls) = (bank.logits(e.emb_q)?, bank.logits(e.emb_s)?);
        let (sim_q, sim_s) = (bank.similarity(&lq)?, bank.similarity(&ls)?);
        let (margin, scale) = (bank.config.margin, bank.config.scale);
        let seg_q = mean_at(
            &soft_triple_loss(&sim_q, &e.query_targets()?, margin, scale)?,
            e.q_pos,
        )?;
        let seg_s = mean_at(
            &soft_triple_loss(&sim_s, &e.support_targets()?, margin, scale)?,
            e.s_lab,
        )?;
        let unlabeled = if self.unlabeled {
            mean_at(&unlabeled_loss(&sim_q, margin, scale)?, e.q_unl)?
        } else {
            zero(e.emb_q)?
        };
        count_members(e, &lq, &ls, counts)?;
        Ok(Terms {
            segmentation: (seg_q + seg_s)?,
            unlabeled,
            regulariser: bank.regulariser()?,
        })
    }

    /// Re-initialisation once a span, while proxies are empty and the run
    /// is not settling.
    fn epoch_end(&self, run: &mut dyn EpochEnd) -> Result<Option<[ClassReinit; 2]>> {
        if self.reinitialise && run.span_end() && run.empty_proxies() > 0 && !run.settling() {
            return run.reinitialise_empty().map(Some);
        }
        Ok(None)
    }
}
