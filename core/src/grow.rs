//! The grow brush's selection: from the points under the brush, the points
//! connected to them (through neighbours no farther than a step) whose
//! embeddings are like theirs.

use std::collections::VecDeque;
use std::num::NonZeroUsize;

use kiddo::SquaredEuclidean;

use crate::spatial::Tree;

/// Neighbours a grown point reaches to.
const NEIGHBOURS: usize = 12;

/// What grows, and how far it may.
pub struct Grow<'a> {
    pub positions: &'a [[f32; 3]],
    pub tree: &'a Tree,
    /// Quantised unit embeddings, `dim` a point (as `Prediction::embedding`).
    pub embedding: &'a [i8],
    pub dim: usize,
    /// Neighbours farther apart than this are not connected.
    pub step_m: f32,
}

impl Grow<'_> {
    /// The unit mean of `seeds`' embeddings.
    pub fn reference(&self, seeds: &[u32]) -> Option<Vec<f32>> {
        let d = self.dim;
        let mut mean = vec![0.0f32; d];
        for &s in seeds {
            let e = self.embedding.get(s as usize * d..(s as usize + 1) * d)?;
            for (m, &v) in mean.iter_mut().zip(e) {
                *m += v as f32;
            }
        }
        let norm = mean.iter().map(|v| v * v).sum::<f32>().sqrt();
        (norm > 0.0).then(|| mean.iter().map(|v| v / norm).collect())
    }

    /// Cosine of point `i`'s embedding to the unit `reference`.
    pub fn cosine(&self, i: usize, reference: &[f32]) -> f32 {
        let d = self.dim;
        self.embedding[i * d..(i + 1) * d]
            .iter()
            .zip(reference)
            .map(|(&v, r)| v as f32 * r)
            .sum::<f32>()
            / 127.0
    }

    /// The points reached from `seeds` through neighbours with a cosine of
    /// at least `min_cosine` to the seeds' mean embedding, that `allowed`
    /// lets in; sorted. Seeds below the threshold are not taken.
    pub fn select(
        &self,
        seeds: &[u32],
        min_cosine: f32,
        allowed: impl Fn(usize) -> bool,
    ) -> Vec<u32> {
        let n = self.positions.len();
        if self.dim == 0 || self.embedding.len() != n * self.dim {
            return Vec::new();
        }
        let Some(reference) = self.reference(seeds) else {
            return Vec::new();
        };
        let takes = |i: usize| allowed(i) && self.cosine(i, &reference) >= min_cosine;
        let mut taken = vec![false; n];
        let mut queue = VecDeque::new();
        for &s in seeds {
            let s = s as usize;
            if s < n && !taken[s] && takes(s) {
                taken[s] = true;
                queue.push_back(s);
            }
        }
        let k = NonZeroUsize::new(NEIGHBOURS).expect("non-zero");
        let step2 = self.step_m * self.step_m;
        while let Some(i) = queue.pop_front() {
            let near = self
                .tree
                .query(&self.positions[i])
                .nearest_n::<SquaredEuclidean<f32>>(k)
                .execute();
            for r in near {
                let j = r.item as usize;
                if r.distance <= step2 && !taken[j] && takes(j) {
                    taken[j] = true;
                    queue.push_back(j);
                }
            }
        }
        (0..n as u32).filter(|&i| taken[i as usize]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::tree;

    /// A 40 x 40 grid at 0.1 m; a 10 x 10 block (x, y in 1.0..2.0) embeds
    /// along axis 0, the rest along axis 1, and a second block far off
    /// (x in 3.0..3.5) along axis 0 too.
    fn plane() -> (Vec<[f32; 3]>, Vec<i8>, Vec<bool>) {
        let (mut pts, mut emb, mut planted) = (Vec::new(), Vec::new(), Vec::new());
        for iy in 0..40 {
            for ix in 0..40 {
                let (x, y) = (ix as f32 * 0.1, iy as f32 * 0.1);
                let near = (10..20).contains(&ix) && (10..20).contains(&iy);
                let far = (30..35).contains(&ix) && (10..15).contains(&iy);
                pts.push([x, y, 0.0]);
                let e = if near || far {
                    [120i8, 20, 0, 0]
                } else {
                    [10, 126, 0, 0]
                };
                emb.extend(e);
                planted.push(near);
            }
        }
        (pts, emb, planted)
    }

    /// Growing over the plane, neighbours 0.15 m apart at most.
    fn over<'a>(pts: &'a [[f32; 3]], t: &'a Tree, emb: &'a [i8]) -> Grow<'a> {
        Grow {
            positions: pts,
            tree: t,
            embedding: emb,
            dim: 4,
            step_m: 0.15,
        }
    }

    #[test]
    fn grows_over_the_planted_block_and_stops_at_its_edge() {
        let (pts, emb, planted) = plane();
        let t = tree(&pts);
        let g = over(&pts, &t, &emb);
        let seed = (15 * 40 + 15) as u32;
        let got = g.select(&[seed], 0.9, |_| true);
        let want: Vec<u32> = (0..pts.len() as u32)
            .filter(|&i| planted[i as usize])
            .collect();
        assert_eq!(got, want, "the block, not its twin across the gap");
        // A threshold below the cosine of the two embeddings (about 0.3) takes all.
        assert_eq!(g.select(&[seed], 0.2, |_| true).len(), pts.len());
        // What `allowed` keeps out is neither taken nor crossed.
        let split = g.select(&[seed], 0.9, |i| i / 40 != 17);
        assert_eq!(split.len(), 70, "rows 10 to 16 of the block");
        // A seed unlike its reference's threshold takes nothing.
        assert!(g.select(&[seed], 1.01, |_| true).is_empty());
    }

    #[test]
    fn cosine_of_quantised_unit_vectors() {
        let (pts, emb, _) = plane();
        let t = tree(&pts);
        let g = over(&pts, &t, &emb);
        let r = g.reference(&[0]).unwrap();
        let expect = (10.0 * 10.0 + 126.0 * 126.0) / (126.4f32 * 127.0);
        assert!(
            (g.cosine(0, &r) - expect).abs() < 1e-3,
            "{}",
            g.cosine(0, &r)
        );
        assert!(g.reference(&[]).is_none());
    }
}
