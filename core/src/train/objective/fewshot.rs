//! What the few-shot baselines share: the support patch's unit rows by
//! class, counting members, and a bank filled with prototypes of the
//! whole support set at an epoch's end.

use candle_core::{Result, Tensor};

use super::{Episode, EpochEnd, Terms, count_members, zero};
use crate::model::l2_normalize;
use crate::scene::Label;

/// Column of each class: positive first, as in the bank.
pub(super) fn class_of(label: Label) -> Option<usize> {
    match label {
        Label::Positive => Some(0),
        Label::Negative => Some(1),
        Label::Unlabeled => None,
    }
}

/// An episode's unit embeddings and its labelled support rows by class;
/// `None` when the support patch lacks a class (the episode's loss is then
/// zero). Counts the bank's members, as the metric objectives do.
pub(super) struct UnitEpisode {
    pub unit_q: Tensor,
    pub unit_s: Tensor,
    pub rows: [Vec<u32>; 2],
}

impl UnitEpisode {
    pub fn new(e: &Episode<'_>, counts: &mut [u64]) -> Result<Option<UnitEpisode>> {
        let bank = e.bank()?;
        count_members(e, &bank.logits(e.emb_q)?, &bank.logits(e.emb_s)?, counts)?;
        let mut rows: [Vec<u32>; 2] = [Vec::new(), Vec::new()];
        for &i in e.s_lab {
            if let Some(c) = class_of(e.s_labels[i as usize]) {
                rows[c].push(i);
            }
        }
        if rows.iter().any(Vec::is_empty) {
            return Ok(None);
        }
        Ok(Some(UnitEpisode {
            unit_q: l2_normalize(e.emb_q)?,
            unit_s: l2_normalize(e.emb_s)?,
            rows,
        }))
    }

    /// The unit support rows of class `c`.
    pub fn members(&self, c: usize) -> Result<Tensor> {
        let rows = &self.rows[c];
        let at = Tensor::from_slice(rows, rows.len(), self.unit_s.device())?;
        self.unit_s.index_select(&at, 0)
    }
}

/// A few-shot episode's terms: `segmentation` of its unit embeddings, or
/// zero where the support patch lacks a class; no `Lu`, no regulariser.
pub(super) fn episode_terms(
    e: &Episode<'_>,
    counts: &mut [u64],
    segmentation: impl FnOnce(&UnitEpisode) -> Result<Tensor>,
) -> Result<Terms> {
    let segmentation = match UnitEpisode::new(e, counts)? {
        Some(u) => segmentation(&u)?,
        None => zero(e.emb_q)?,
    };
    Ok(Terms {
        segmentation,
        unlabeled: zero(e.emb_q)?,
        regulariser: zero(e.emb_q)?,
    })
}

/// Sets the bank to prototypes of the whole support set, `prototypes` of
/// each class's rows (`dim` values a row): `K` rows a class (positive
/// first), a class with fewer prototypes than `K` repeating them, one with
/// none keeping its rows.
pub(super) fn refresh_bank(
    run: &mut dyn EpochEnd,
    prototypes: impl Fn(&[f32], usize) -> Vec<f32>,
) -> Result<()> {
    let by_class = run.support_embeddings()?;
    let (dim, k) = (run.embedding_dim(), run.per_class());
    let mut bank = run.bank_rows()?;
    fill_bank(&mut bank, &by_class, dim, k, prototypes);
    run.set_bank_rows(bank)
}

fn fill_bank(
    bank: &mut [f32],
    by_class: &[Vec<f32>; 2],
    dim: usize,
    k: usize,
    prototypes: impl Fn(&[f32], usize) -> Vec<f32>,
) {
    for (c, rows) in by_class.iter().enumerate() {
        let protos = prototypes(rows, dim);
        if protos.is_empty() {
            continue;
        }
        let n = protos.len() / dim;
        for j in 0..k {
            let at = (c * k + j) * dim;
            bank[at..at + dim].copy_from_slice(&protos[(j % n) * dim..(j % n + 1) * dim]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::fill_bank;

    #[test]
    fn a_class_without_prototypes_keeps_its_rows_and_few_repeat() {
        // K = 2, dim 2: the positive class has one prototype, the negative none.
        let mut bank = vec![9.0; 8];
        let by_class = [vec![1.0, 0.0], Vec::new()];
        fill_bank(&mut bank, &by_class, 2, 2, |rows, _| rows.to_vec());
        assert_eq!(bank, vec![1.0, 0.0, 1.0, 0.0, 9.0, 9.0, 9.0, 9.0]);
    }
}
