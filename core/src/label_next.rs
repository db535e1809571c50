//! Where to label next: regions of a scene where the model is least sure
//! (small `|S_pos - S_neg|`) and where traversability and segmentation
//! disagree (high `t` with `s` negative, or low `t` with `s` positive).
//!
//! "High" and "low" are the scene's own: `h` is trained on traversable
//! points only, so its `t` on obstacles is not near 0 (the bundled model on
//! sample eval scene 0: 0.57 to 0.73 on points segmented non-traversable,
//! 0.79 to 0.88 on the others, 10th to 90th percentile). A point disagrees
//! where its `t` is as high as the median of the points segmented
//! traversable while `s` says no, or as low as the median of the others
//! while `s` says yes.

use std::collections::HashMap;

use crate::infer::Prediction;
use crate::scene::Label;

/// The `t` above which a non-traversable point, and below which a
/// traversable one, disagrees with its segmentation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    pub high_t: f32,
    pub low_t: f32,
}

impl Thresholds {
    /// The medians of `t` over each side of `s`. Where `t` does not rank
    /// the two sides (or one is empty), nothing disagrees.
    pub fn of(pred: &Prediction) -> Thresholds {
        let median = |positive: bool| {
            let mut v: Vec<f32> = pred
                .traversability
                .iter()
                .zip(&pred.positive)
                .filter(|(t, s)| **s == positive && t.is_finite())
                .map(|(t, _)| *t)
                .collect();
            if v.is_empty() {
                return None;
            }
            let at = (v.len() - 1) / 2;
            Some(*v.select_nth_unstable_by(at, f32::total_cmp).1)
        };
        match (median(true), median(false)) {
            (Some(high_t), Some(low_t)) if high_t > low_t => Thresholds { high_t, low_t },
            _ => Thresholds {
                high_t: f32::INFINITY,
                low_t: f32::NEG_INFINITY,
            },
        }
    }
}

/// Why a region is suggested.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Why {
    Unsure,
    Disagree,
}

/// A cell of the scene worth labelling.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    pub why: Why,
    /// The points it covers (unlabelled ones, where labels were given).
    pub indices: Vec<u32>,
    pub centre_m: [f32; 3],
    /// Mean `|margin|` of its points.
    pub mean_abs_margin: f32,
    /// Share of its points where `t` and `s` disagree.
    pub disagree_share: f32,
}

impl Region {
    /// Mean `|margin|` of this region's points under another prediction of
    /// the same scene (after a fine-tune).
    pub fn mean_abs_margin_in(&self, pred: &Prediction) -> Option<f32> {
        mean_abs(
            self.indices
                .iter()
                .filter_map(|&i| pred.margin.get(i as usize).copied()),
        )
    }
}

/// Whether point `i`'s `t` and `s` disagree.
pub fn disagrees(pred: &Prediction, th: &Thresholds, i: usize) -> bool {
    let t = pred.traversability[i];
    t.is_finite()
        && if pred.positive[i] {
            t <= th.low_t
        } else {
            t >= th.high_t
        }
}

fn mean_abs(values: impl Iterator<Item = f32>) -> Option<f32> {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for v in values.filter(|v| v.is_finite()) {
        sum += v.abs() as f64;
        n += 1;
    }
    (n > 0).then(|| (sum / n as f64) as f32)
}

/// How the scene is cut and how many regions each list keeps.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Cube cells of this side.
    pub cell_m: f32,
    /// Cells with fewer points are left out.
    pub min_points: usize,
    /// Regions per list.
    pub keep: usize,
    /// A cell joins the disagreement list from this share of its points
    /// (disagreements are rare and scattered: on the sample eval scenes no
    /// cell of 3 m reaches a quarter).
    pub min_disagree_share: f32,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            cell_m: 3.0,
            min_points: 60,
            keep: 20,
            min_disagree_share: 0.05,
        }
    }
}

/// The least sure regions (by mean `|margin|`, smallest first), then the
/// regions where `t` and `s` disagree most (largest share first). Points
/// already labelled in `labels` are left out when it is given.
pub fn regions(
    positions: &[[f32; 3]],
    pred: &Prediction,
    labels: Option<&[Label]>,
    options: &Options,
) -> (Vec<Region>, Vec<Region>) {
    let n = positions.len().min(pred.len());
    let cell = options.cell_m.max(1e-3);
    let th = Thresholds::of(pred);
    let mut cells: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
    for (i, p) in positions.iter().enumerate().take(n) {
        if !pred.margin[i].is_finite()
            || labels.is_some_and(|l| l.get(i).is_some_and(|&l| l != Label::Unlabeled))
        {
            continue;
        }
        let key = [0, 1, 2].map(|a| (p[a] / cell).floor() as i32);
        cells.entry(key).or_default().push(i as u32);
    }
    let mut all: Vec<Region> = cells
        .into_values()
        .filter(|v| v.len() >= options.min_points)
        .map(|indices| {
            let k = indices.len() as f32;
            let mut centre = [0.0f32; 3];
            for &i in &indices {
                for (c, v) in centre.iter_mut().zip(positions[i as usize]) {
                    *c += v / k;
                }
            }
            let disagree = indices
                .iter()
                .filter(|&&i| disagrees(pred, &th, i as usize))
                .count();
            Region {
                why: Why::Unsure,
                mean_abs_margin: mean_abs(indices.iter().map(|&i| pred.margin[i as usize]))
                    .unwrap_or(0.0),
                disagree_share: disagree as f32 / k,
                centre_m: centre,
                indices,
            }
        })
        .collect();
    // Ties broken by place, so the order does not depend on the hash map's.
    let by_place = |a: &Region, b: &Region| {
        a.centre_m
            .iter()
            .zip(&b.centre_m)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    };
    all.sort_by(|a, b| {
        a.mean_abs_margin
            .total_cmp(&b.mean_abs_margin)
            .then_with(|| by_place(a, b))
    });
    let unsure: Vec<Region> = all.iter().take(options.keep).cloned().collect();
    let mut disagree: Vec<Region> = all
        .into_iter()
        .filter(|r| r.disagree_share >= options.min_disagree_share)
        .map(|r| Region {
            why: Why::Disagree,
            ..r
        })
        .collect();
    disagree.sort_by(|a, b| {
        b.disagree_share
            .total_cmp(&a.disagree_share)
            .then_with(|| by_place(a, b))
    });
    disagree.truncate(options.keep);
    (unsure, disagree)
}

/// The 90th percentile of the finite `|margin|`: from there up the doubt
/// colouring calls a point sure. `None` without margins.
pub fn sure_margin(margin: &[f32]) -> Option<f32> {
    let mut abs: Vec<f32> = margin
        .iter()
        .map(|m| m.abs())
        .filter(|m| m.is_finite())
        .collect();
    if abs.is_empty() {
        return None;
    }
    let at = (abs.len() * 9 / 10).min(abs.len() - 1);
    Some(*abs.select_nth_unstable_by(at, f32::total_cmp).1)
}

/// Each point's doubt in [0, 1]: 1 at margin 0, 0 from the 90th percentile
/// of `|margin|` up (NaN where the margin is).
pub fn doubt(pred: &Prediction) -> Vec<f32> {
    let Some(scale) = sure_margin(&pred.margin) else {
        return vec![f32::NAN; pred.len()];
    };
    let scale = scale.max(1e-6);
    pred.margin
        .iter()
        .map(|m| (1.0 - m.abs() / scale).clamp(0.0, 1.0))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four cells of 2 m in a row, 50 points each, margins 0.1, 2, 0.5, 4
    /// (one cell's `t` high with `s` negative).
    fn scene() -> (Vec<[f32; 3]>, Prediction) {
        let (mut pts, mut margin, mut t) = (Vec::new(), Vec::new(), Vec::new());
        for (c, (m, tv)) in [(0.1f32, 0.8f32), (2.0, 0.8), (-0.5, 0.9), (-4.0, 0.1)]
            .into_iter()
            .enumerate()
        {
            for j in 0..50 {
                pts.push([
                    c as f32 * 2.0 + 0.5 + (j % 10) as f32 * 0.1,
                    0.5 + (j / 10) as f32 * 0.1,
                    0.5,
                ]);
                margin.push(m);
                t.push(tv);
            }
        }
        let pred = Prediction {
            positive: margin.iter().map(|&m| m > 0.0).collect(),
            traversability: t,
            masked: vec![0.0; 200],
            proxy: vec![-1; 200],
            margin,
            ..Default::default()
        };
        (pts, pred)
    }

    /// The test scene's cells.
    const CELLS: Options = Options {
        cell_m: 2.0,
        min_points: 30,
        keep: 20,
        min_disagree_share: 0.25,
    };

    #[test]
    fn least_sure_first_and_disagreements_by_share() {
        let (pts, pred) = scene();
        let (unsure, disagree) = regions(&pts, &pred, None, &CELLS);
        let margins: Vec<f32> = unsure.iter().map(|r| r.mean_abs_margin).collect();
        assert_eq!(margins, vec![0.1, 0.5, 2.0, 4.0]);
        assert!(
            unsure
                .iter()
                .all(|r| r.indices.len() == 50 && r.why == Why::Unsure)
        );
        assert_eq!(disagree.len(), 1, "only the cell with s negative and t 0.9");
        assert_eq!(disagree[0].disagree_share, 1.0);
        assert_eq!(disagree[0].indices[0], 100);
        assert!((disagree[0].centre_m[0] - 4.95).abs() < 1e-4);
    }

    #[test]
    fn labelled_points_and_small_cells_are_left_out() {
        let (pts, pred) = scene();
        let mut labels = vec![Label::Unlabeled; 200];
        for l in &mut labels[..30] {
            *l = Label::Positive;
        }
        let (unsure, _) = regions(&pts, &pred, Some(&labels), &CELLS);
        assert_eq!(unsure.len(), 3, "20 points left in the first cell");
        let after = Prediction {
            margin: vec![1.5; 200],
            ..pred.clone()
        };
        assert_eq!(unsure[0].mean_abs_margin_in(&after), Some(1.5));
    }

    #[test]
    fn thresholds_are_the_medians_of_each_side() {
        let (_, mut pred) = scene();
        let th = Thresholds::of(&pred);
        assert_eq!((th.high_t, th.low_t), (0.8, 0.1));
        assert!(disagrees(&pred, &th, 100) && !disagrees(&pred, &th, 0));
        // A traversable point with an obstacle's t.
        pred.traversability[0] = 0.05;
        assert!(disagrees(&pred, &th, 0));
        // t that does not rank the sides flags nothing.
        pred.traversability = vec![0.5; 200];
        let flat = Thresholds::of(&pred);
        assert!((0..200).all(|i| !disagrees(&pred, &flat, i)));
    }

    #[test]
    fn doubt_is_one_at_zero_margin() {
        let (_, mut pred) = scene();
        pred.margin[0] = 0.0;
        pred.margin[1] = f32::NAN;
        let d = doubt(&pred);
        assert_eq!(d[0], 1.0);
        assert!(d[1].is_nan());
        assert_eq!(d[199], 0.0);
    }
}
