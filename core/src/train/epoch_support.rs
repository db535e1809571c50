//! The labelled support embeddings an epoch's own steps computed, kept as
//! a seeded reservoir sample per class: re-initialisation fits EM on them
//! instead of embedding the support set again at the epoch's end (which
//! took nearly all of that step's extra time: app/docs/BENCHMARKS.md).
//! They are the embeddings the loss saw, on batch statistics beside a
//! query patch, of weights at most an epoch old.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::scene::Label;

/// How re-initialisation gets the support set's embeddings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReinitEmbeddings {
    /// Those the epoch's steps computed, a reservoir sample of at most
    /// `reinit_support_points` a class.
    #[default]
    Steps,
    /// Balanced patches of every support scene embedded afresh at the
    /// epoch's end (`reinit_support_patches`), as the paper's Algorithm 1
    /// feeds the whole support set.
    Fresh,
}

/// Per class (positive first), rows of `dim` values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpochSupport {
    pub rows: [Vec<f32>; 2],
    /// Rows offered per class since the last take.
    pub offered: [u64; 2],
}

impl EpochSupport {
    /// Offers a patch's embeddings (`labels.len()` rows of `dim`): each
    /// labelled row joins its class's sample of at most `cap` rows (0: all)
    /// with the chance every row offered so far had (Algorithm R).
    pub fn offer(
        &mut self,
        emb: &[f32],
        dim: usize,
        labels: &[Label],
        cap: usize,
        rng: &mut impl Rng,
    ) {
        for (row, label) in emb.chunks_exact(dim).zip(labels) {
            let c = match label {
                Label::Positive => 0,
                Label::Negative => 1,
                Label::Unlabeled => continue,
            };
            let seen = self.offered[c];
            self.offered[c] += 1;
            let kept = self.rows[c].len() / dim;
            if cap == 0 || kept < cap {
                self.rows[c].extend_from_slice(row);
                continue;
            }
            let j = rng.random_range(0..=seen) as usize;
            if j < cap {
                self.rows[c][j * dim..(j + 1) * dim].copy_from_slice(row);
            }
        }
    }

    /// Whether both classes have rows.
    pub fn has_both(&self) -> bool {
        self.rows.iter().all(|r| !r.is_empty())
    }

    /// The rows, leaving the sample empty for the next epoch.
    pub fn take(&mut self) -> [Vec<f32>; 2] {
        self.offered = [0, 0];
        std::mem::take(&mut self.rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn labelled_rows_go_to_their_class_and_unlabelled_nowhere() {
        let mut s = EpochSupport::default();
        let emb = [1.0, 1.0, 2.0, 2.0, 3.0, 3.0];
        let labels = [Label::Negative, Label::Unlabeled, Label::Positive];
        s.offer(&emb, 2, &labels, 0, &mut ChaCha8Rng::seed_from_u64(1));
        assert_eq!(s.rows, [vec![3.0, 3.0], vec![1.0, 1.0]]);
        assert_eq!(s.offered, [1, 1]);
        assert!(s.has_both());
        assert_eq!(s.take(), [vec![3.0, 3.0], vec![1.0, 1.0]]);
        assert!(!s.has_both());
        assert_eq!(s.offered, [0, 0]);
    }

    #[test]
    fn the_reservoir_keeps_cap_rows_each_about_equally_likely() {
        // 100 rows offered in five patches, 10 kept: each row about 1 in 10,
        // over many seeds.
        let mut kept = [0u32; 100];
        for seed in 0..2000 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut s = EpochSupport::default();
            for patch in 0..5 {
                let emb: Vec<f32> = (0..20).map(|i| (patch * 20 + i) as f32).collect();
                s.offer(&emb, 1, &[Label::Positive; 20], 10, &mut rng);
            }
            assert_eq!(s.rows[0].len(), 10);
            assert_eq!(s.offered[0], 100);
            for v in &s.rows[0] {
                kept[*v as usize] += 1;
            }
        }
        // Expected 200 each; binomial sd about 13.4.
        for (i, k) in kept.iter().enumerate() {
            assert!((140..=260).contains(k), "row {i} kept {k} times");
        }
    }
}
