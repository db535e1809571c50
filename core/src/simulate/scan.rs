//! One scan in the simulated annotator's hands: its ground truth, the part
//! it may brush, the labels so far, and a round's strokes.

use rand::Rng;
use rand::seq::IndexedRandom;

use super::split::work_part;
use super::strategy::Strategy;
use super::stroke::{STROKE_RADIUS_M, paint};
use crate::accept::{confident, default_threshold};
use crate::grow::Grow;
use crate::infer::Prediction;
use crate::label_next::{Options, regions};
use crate::metrics::Confusion;
use crate::scene::Label;
use crate::spacing::point_spacing_m;
use crate::spatial::{Tree, tree};
use crate::synth::truth::evident;

/// The grow brush's default similarity (the app's slider starts there).
pub const GROW_MIN_COSINE: f32 = 0.8;

/// What one round added to a scan's labels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Brushed {
    pub strokes: usize,
    /// Points the strokes themselves painted.
    pub stroked: usize,
    /// Points grown from the strokes.
    pub grown: usize,
    /// Points taken from the model's confident predictions.
    pub accepted: usize,
}

impl Brushed {
    pub fn labelled(&self) -> usize {
        self.stroked + self.grown + self.accepted
    }

    pub fn add(&mut self, other: &Brushed) {
        self.strokes += other.strokes;
        self.stroked += other.stroked;
        self.grown += other.grown;
        self.accepted += other.accepted;
    }
}

/// A scan with ground truth, cut into the annotator's part and the part
/// that is scored.
pub struct Scan {
    pub positions: Vec<[f32; 3]>,
    pub truth: Vec<Label>,
    /// The annotator's part (the rest is held out).
    pub work: Vec<bool>,
    /// Evident points of the annotator's part.
    evident: Vec<bool>,
    tree: Tree,
    step_m: f32,
    pub labels: Vec<Label>,
    /// Strokes so far: random strokes take the classes in turn.
    strokes: usize,
}

impl Scan {
    /// `truth` per point (`Unlabeled` where a scan has none); the sectors
    /// of parity `fold` are the annotator's.
    pub fn new(positions: Vec<[f32; 3]>, truth: Vec<Label>, sectors: usize, fold: usize) -> Scan {
        let work = work_part(&positions, sectors, fold);
        let evident = evident(&positions, &truth)
            .into_iter()
            .zip(&work)
            .map(|(e, &w)| e && w)
            .collect();
        let step_m = point_spacing_m(&positions).max(1e-3);
        Scan {
            tree: tree(&positions),
            labels: vec![Label::Unlabeled; positions.len()],
            positions,
            truth,
            work,
            evident,
            step_m,
            strokes: 0,
        }
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Labels and strokes from before (a resumed run).
    pub fn restore(&mut self, labels: Vec<Label>, strokes: usize) {
        if labels.len() == self.len() {
            self.labels = labels;
            self.strokes = strokes;
        }
    }

    /// Strokes brushed on this scan so far.
    pub fn strokes(&self) -> usize {
        self.strokes
    }

    pub fn labelled(&self) -> usize {
        self.labels
            .iter()
            .filter(|&&l| l != Label::Unlabeled)
            .count()
    }

    /// Labelled points whose label is not their truth (accepted or grown
    /// in error).
    pub fn wrong(&self) -> usize {
        self.labels
            .iter()
            .zip(&self.truth)
            .filter(|(l, t)| **l != Label::Unlabeled && **t != Label::Unlabeled && l != t)
            .count()
    }

    /// The labels so far with the held-out part unlabelled: what a
    /// fine-tune may learn from.
    pub fn learnable_labels(&self) -> Vec<Label> {
        self.labels
            .iter()
            .zip(&self.work)
            .map(|(&l, &w)| if w { l } else { Label::Unlabeled })
            .collect()
    }

    /// The held-out part's confusion under `pred` (of the whole scan).
    pub fn score(&self, pred: &Prediction) -> Confusion {
        let held: Vec<usize> = (0..self.len()).filter(|&i| !self.work[i]).collect();
        let mut c = Confusion::default();
        c.add(
            &held.iter().map(|&i| self.truth[i]).collect::<Vec<_>>(),
            &held.iter().map(|&i| pred.positive[i]).collect::<Vec<_>>(),
            &held
                .iter()
                .map(|&i| pred.traversability[i])
                .collect::<Vec<_>>(),
        );
        c
    }

    /// The labels with the held-out part marked labelled, so that what
    /// skips labelled points skips it too.
    fn work_labels(&self) -> Vec<Label> {
        self.labels
            .iter()
            .zip(&self.work)
            .map(|(&l, &w)| if w { l } else { Label::Negative })
            .collect()
    }

    /// Whether an evident point is left to brush.
    pub fn can_brush(&self) -> bool {
        (0..self.len()).any(|i| self.brushable(i))
    }

    fn brushable(&self, i: usize) -> bool {
        self.evident[i] && self.labels[i] == Label::Unlabeled
    }

    /// One round: `strokes` strokes where `strategy` says (after accepting
    /// confident predictions, for [`Strategy::Accept`]). `pred` is the
    /// current model's prediction of this scan (embeddings kept for
    /// [`Strategy::LabelNextGrow`]); without one every strategy brushes
    /// at random.
    pub fn round(
        &mut self,
        strategy: Strategy,
        pred: Option<&Prediction>,
        strokes: usize,
        rng: &mut impl Rng,
    ) -> Brushed {
        let pred = pred.filter(|p| p.len() == self.len() && strategy.needs_prediction());
        let mut out = Brushed::default();
        if let (Strategy::Accept, Some(p)) = (strategy, pred) {
            out.accepted = self.accept(p);
        }
        let mut centres = match pred {
            Some(p) => self.next_centres(p, strokes),
            None => Vec::new(),
        };
        while out.strokes < strokes {
            let centre = match centres.pop() {
                Some(c) if self.brushable(c) => c,
                Some(_) => continue,
                None => match self.random_centre(rng) {
                    Some(c) => c,
                    None => break,
                },
            };
            let radius = rng.random_range(STROKE_RADIUS_M.0..STROKE_RADIUS_M.1);
            let painted = paint(
                &self.tree,
                &self.positions,
                &self.truth,
                |i| self.brushable(i),
                centre,
                radius,
            );
            let class = self.truth[centre];
            // Grown from the stroke's points while they are unlabelled, as
            // the grow brush grows from the points under it.
            let grown = match (strategy, pred) {
                (Strategy::LabelNextGrow, Some(p)) => self.grow(p, &painted),
                _ => Vec::new(),
            };
            for &i in &painted {
                self.labels[i as usize] = class;
            }
            let grown: Vec<u32> = grown
                .into_iter()
                .filter(|&i| self.labels[i as usize] == Label::Unlabeled)
                .collect();
            for &i in &grown {
                self.labels[i as usize] = class;
            }
            out.strokes += 1;
            self.strokes += 1;
            out.stroked += painted.len();
            out.grown += grown.len();
        }
        out
    }

    /// Takes the confident predictions of the annotator's unlabelled
    /// points, at the app's first threshold over this part's margins.
    fn accept(&mut self, pred: &Prediction) -> usize {
        let work_margin: Vec<f32> = (0..self.len())
            .filter(|&i| self.work[i])
            .map(|i| pred.margin[i])
            .collect();
        let Some(threshold) = default_threshold(&work_margin) else {
            return 0;
        };
        let sure = confident(&pred.margin, &self.work_labels(), threshold, false);
        for &i in &sure.positive {
            self.labels[i as usize] = Label::Positive;
        }
        for &i in &sure.negative {
            self.labels[i as usize] = Label::Negative;
        }
        sure.len()
    }

    /// Up to `k` stroke centres in the regions where to label next, the
    /// best last (they are popped): in each region the brushable point
    /// nearest its centre.
    fn next_centres(&self, pred: &Prediction, k: usize) -> Vec<usize> {
        let labels = self.work_labels();
        let (unsure, disagree) = regions(&self.positions, pred, Some(&labels), &Options::default());
        let mut out: Vec<usize> = Vec::new();
        for region in unsure.iter().chain(&disagree) {
            if out.len() == k {
                break;
            }
            let d2 = |i: usize| {
                (0..3)
                    .map(|a| (self.positions[i][a] - region.centre_m[a]).powi(2))
                    .sum::<f32>()
            };
            let best = region
                .indices
                .iter()
                .map(|&i| i as usize)
                .filter(|&i| self.brushable(i))
                .min_by(|&a, &b| d2(a).total_cmp(&d2(b)));
            if let Some(c) = best.filter(|c| !out.contains(c)) {
                out.push(c);
            }
        }
        out.reverse();
        out
    }

    /// A brushable point drawn at random, of the class whose turn it is
    /// (the other when that one has none left).
    fn random_centre(&self, rng: &mut impl Rng) -> Option<usize> {
        let first = if self.strokes.is_multiple_of(2) {
            Label::Positive
        } else {
            Label::Negative
        };
        let of = |class: Label| -> Vec<usize> {
            (0..self.len())
                .filter(|&i| self.truth[i] == class && self.brushable(i))
                .collect()
        };
        let mut pool = of(first);
        if pool.is_empty() {
            pool = of(match first {
                Label::Positive => Label::Negative,
                _ => Label::Positive,
            });
        }
        pool.choose(rng).copied()
    }

    /// The points `seeds` grow to as the grow brush grows them at its
    /// default similarity, in the annotator's unlabelled part (the seeds
    /// among them).
    fn grow(&self, pred: &Prediction, seeds: &[u32]) -> Vec<u32> {
        if seeds.is_empty() || pred.embedding_dim == 0 {
            return Vec::new();
        }
        let grow = Grow {
            positions: &self.positions,
            tree: &self.tree,
            embedding: &pred.embedding,
            dim: pred.embedding_dim,
            step_m: self.step_m,
        };
        grow.select(seeds, GROW_MIN_COSINE, |i| {
            self.work[i] && self.labels[i] == Label::Unlabeled
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// A 40 m square of ground around the sensor, 0.5 m apart: traversable
    /// where x < 0, not where x >= 0.
    fn square() -> Scan {
        let mut positions = Vec::new();
        for i in 0..80 {
            for j in 0..80 {
                positions.push([i as f32 * 0.5 - 19.75, j as f32 * 0.5 - 19.75, 0.0]);
            }
        }
        let truth = positions
            .iter()
            .map(|p| {
                if p[0] < 0.0 {
                    Label::Positive
                } else {
                    Label::Negative
                }
            })
            .collect();
        Scan::new(positions, truth, 8, 0)
    }

    fn prediction(margin: Vec<f32>) -> Prediction {
        let n = margin.len();
        Prediction {
            positive: margin.iter().map(|&m| m > 0.0).collect(),
            traversability: vec![0.5; n],
            masked: vec![0.5; n],
            margin,
            proxy: vec![-1; n],
            ..Prediction::default()
        }
    }

    #[test]
    fn strokes_touch_one_true_class_each_and_only_the_brushed_half() {
        let mut scan = square();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut total = Brushed::default();
        for _ in 0..6 {
            let before = scan.labels.clone();
            let b = scan.round(Strategy::Random, None, 1, &mut rng);
            assert_eq!(b.strokes, 1);
            let painted: Vec<usize> = (0..scan.len())
                .filter(|&i| before[i] != scan.labels[i])
                .collect();
            assert_eq!(painted.len(), b.stroked);
            assert!(!painted.is_empty());
            let class = scan.truth[painted[0]];
            for &i in &painted {
                assert_eq!(scan.truth[i], class, "one class a stroke");
                assert_eq!(scan.labels[i], class);
                assert!(scan.work[i], "never the held-out half");
                assert!(scan.evident[i], "only evident points");
            }
            total.add(&b);
        }
        assert_eq!(scan.wrong(), 0);
        assert_eq!(scan.labelled(), total.stroked);
        assert_eq!(scan.strokes(), 6);
        // Random strokes take the classes in turn.
        let has = |l| scan.labels.contains(&l);
        assert!(has(Label::Positive) && has(Label::Negative));
        // What a fine-tune learns: the labels, none of the held-out half.
        scan.labels[scan.work.iter().position(|w| !w).unwrap()] = Label::Positive;
        let learnt = scan.learnable_labels();
        for ((&got, &label), &work) in learnt.iter().zip(&scan.labels).zip(&scan.work) {
            assert_eq!(got, if work { label } else { Label::Unlabeled });
        }
    }

    #[test]
    fn accept_takes_the_sure_unlabelled_points_of_the_brushed_half() {
        let mut scan = square();
        let n = scan.len();
        // Margins spread from -1 to 1; the truth's sign except at i % 7 == 0.
        let margin: Vec<f32> = (0..n)
            .map(|i| {
                let m = ((i * 37) % 101) as f32 / 100.0;
                let sign = if scan.truth[i] == Label::Positive {
                    1.0
                } else {
                    -1.0
                };
                if i % 7 == 0 { -sign * m } else { sign * m }
            })
            .collect();
        scan.labels[1] = Label::Negative;
        let work_margin: Vec<f32> = (0..n)
            .filter(|&i| scan.work[i])
            .map(|i| margin[i])
            .collect();
        let threshold = default_threshold(&work_margin).unwrap();
        let pred = prediction(margin.clone());
        let before = scan.labels.clone();
        let accepted = scan.accept(&pred);
        let expected: Vec<usize> = (0..n)
            .filter(|&i| {
                scan.work[i] && before[i] == Label::Unlabeled && margin[i].abs() > threshold
            })
            .collect();
        assert_eq!(accepted, expected.len());
        for i in 0..n {
            if expected.contains(&i) {
                let l = if margin[i] > 0.0 {
                    Label::Positive
                } else {
                    Label::Negative
                };
                assert_eq!(scan.labels[i], l);
            } else {
                assert_eq!(scan.labels[i], before[i], "point {i} is left as it was");
            }
        }
        // The predictions' errors are counted as such.
        assert!(scan.wrong() > 0);
    }

    #[test]
    fn a_grown_stroke_takes_the_connected_points_its_embedding_matches() {
        let mut scan = square();
        let n = scan.len();
        // One embedding for x < 5 m, an orthogonal one beyond: the grow
        // crosses the class boundary at x = 0 and stops at x = 5.
        let mut pred = prediction(vec![0.1; n]);
        pred.embedding_dim = 2;
        pred.embedding = scan
            .positions
            .iter()
            .flat_map(|p| if p[0] < 5.0 { [127i8, 0] } else { [0, 127] })
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let b = scan.round(Strategy::LabelNextGrow, Some(&pred), 1, &mut rng);
        assert_eq!(b.strokes, 1);
        assert!(b.grown > b.stroked, "{b:?}");
        assert_eq!(scan.labelled(), b.stroked + b.grown);
        let xs: Vec<f32> = (0..n)
            .filter(|&i| scan.labels[i] != Label::Unlabeled)
            .inspect(|&i| assert!(scan.work[i], "never the held-out half"))
            .map(|i| scan.positions[i][0])
            .collect();
        // One side of x = 5 m: the grow does not pass the embedding's edge.
        assert!(xs.iter().all(|&x| x < 5.0) || xs.iter().all(|&x| x >= 5.0));
        // Grown across the class boundary at x = 0: wrong labels, counted.
        if xs.iter().any(|&x| x < 0.0) && xs.iter().any(|&x| (0.0..5.0).contains(&x)) {
            assert!(scan.wrong() > 0);
        }
    }

    #[test]
    fn held_out_score_counts_the_other_half_only() {
        let scan = square();
        let perfect = prediction(
            scan.truth
                .iter()
                .map(|&l| if l == Label::Positive { 1.0 } else { -1.0 })
                .collect(),
        );
        let c = scan.score(&perfect);
        assert_eq!(
            c.points() as usize,
            scan.work.iter().filter(|w| !**w).count()
        );
        assert_eq!(c.miou(), 1.0);
    }
}
