//! Segmentation and traversability metrics over labelled points: IoU per
//! class, mIoU and the Traversability Precision Error (DESIGN.md, decisions
//! 2 and 3), in the project's reading and as the paper's Eq. 6 prints it.
//! Pure functions over slices; points without ground truth (`Unlabeled`)
//! are left out.

use serde::{Deserialize, Serialize};

use crate::scene::Label;

/// Counts for the traversable (positive) class, plus the traversability
/// predicted on its false positives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Confusion {
    /// Positive predicted positive.
    pub tp: u64,
    /// Negative predicted positive.
    pub fp: u64,
    /// Positive predicted negative.
    pub fn_: u64,
    /// Negative predicted negative.
    pub tn: u64,
    /// Sum of the predicted traversability `t` over the false positives.
    pub fp_traversability: f64,
}

impl Confusion {
    /// Adds the points of one scene. `predicted_positive[i]` is `s_i`;
    /// `traversability[i]` is the predicted `t_i` (used on false positives).
    pub fn add(&mut self, truth: &[Label], predicted_positive: &[bool], traversability: &[f32]) {
        same_lengths(truth, predicted_positive, traversability);
        for ((&y, &s), &t) in truth.iter().zip(predicted_positive).zip(traversability) {
            self.add_point(y, s, t);
        }
    }

    /// Adds one point: truth `y`, predicted positive `s`, traversability `t`.
    pub fn add_point(&mut self, y: Label, s: bool, t: f32) {
        match (y, s) {
            (Label::Unlabeled, _) => {}
            (Label::Positive, true) => self.tp += 1,
            (Label::Positive, false) => self.fn_ += 1,
            (Label::Negative, true) => {
                self.fp += 1;
                self.fp_traversability += t.clamp(0.0, 1.0) as f64;
            }
            (Label::Negative, false) => self.tn += 1,
        }
    }

    /// Points with ground truth.
    pub fn points(&self) -> u64 {
        self.tp + self.fp + self.fn_ + self.tn
    }

    /// IoU of the traversable class: TP / (TP + FP + FN).
    pub fn iou_positive(&self) -> f64 {
        ratio(self.tp as f64, (self.tp + self.fp + self.fn_) as f64)
    }

    /// IoU of the non-traversable class: TN / (TN + FN + FP).
    pub fn iou_negative(&self) -> f64 {
        ratio(self.tn as f64, (self.tn + self.fn_ + self.fp) as f64)
    }

    /// Mean of the two classes' IoU.
    pub fn miou(&self) -> f64 {
        0.5 * (self.iou_positive() + self.iou_negative())
    }

    /// TPE = TP / (TP + sum over false positives of t_i + FN): a false
    /// positive predicted as less traversable costs less.
    pub fn tpe(&self) -> f64 {
        ratio(
            self.tp as f64,
            self.tp as f64 + self.fp_traversability + self.fn_ as f64,
        )
    }

    /// TPE as the paper's Eq. 6 prints it, read literally:
    /// TN / (TN + sum over false positives of (1 - t_i) + FN), with TN the
    /// negatives predicted negative and `t_i` the predicted traversability.
    /// DESIGN.md (decision 2) says why the project reports [`Confusion::tpe`].
    pub fn tpe_paper(&self) -> f64 {
        let fp_cost = self.fp as f64 - self.fp_traversability;
        ratio(self.tn as f64, self.tn as f64 + fp_cost + self.fn_ as f64)
    }

    /// The counts of `self` and `other` together.
    pub fn merged(&self, other: &Confusion) -> Confusion {
        Confusion {
            tp: self.tp + other.tp,
            fp: self.fp + other.fp,
            fn_: self.fn_ + other.fn_,
            tn: self.tn + other.tn,
            fp_traversability: self.fp_traversability + other.fp_traversability,
        }
    }
}

/// The counts of the points of one class id (a synthetic material, a
/// SemanticKITTI class): where a model's errors are.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ClassIdCounts {
    /// The scene's `class` property of these points.
    #[serde(alias = "class")]
    pub class_id: u16,
    /// Their positive-class counts, as the scene's.
    #[serde(flatten)]
    pub counts: Confusion,
}

impl ClassIdCounts {
    /// The share of the id's labelled points predicted wrong.
    pub fn error(&self) -> f64 {
        let c = &self.counts;
        1.0 - ratio((c.tp + c.tn) as f64, c.points() as f64)
    }

    /// The share of its labelled points whose ground truth is positive.
    pub fn positive_share(&self) -> f64 {
        let c = &self.counts;
        ratio((c.tp + c.fn_) as f64, c.points() as f64)
    }
}

/// Adds one scene's points to `classes` (sorted by class id) by their
/// class id.
pub fn add_by_class_id(
    classes: &mut Vec<ClassIdCounts>,
    class_ids: &[u16],
    truth: &[Label],
    predicted_positive: &[bool],
    traversability: &[f32],
) {
    assert_eq!(class_ids.len(), truth.len(), "one class id per point");
    same_lengths(truth, predicted_positive, traversability);
    let mut by_id: std::collections::BTreeMap<u16, Confusion> =
        classes.drain(..).map(|c| (c.class_id, c.counts)).collect();
    // Points come in runs of one class more often than not: the run's
    // counts are kept aside until the class changes.
    let mut run: Option<(u16, Confusion)> = None;
    for (i, &id) in class_ids.iter().enumerate() {
        if run.as_ref().is_none_or(|(r, _)| *r != id) {
            if let Some((r, c)) = run.take() {
                by_id.insert(r, c);
            }
            run = Some((id, by_id.remove(&id).unwrap_or_default()));
        }
        if let Some((_, c)) = &mut run {
            c.add_point(truth[i], predicted_positive[i], traversability[i]);
        }
    }
    if let Some((r, c)) = run {
        by_id.insert(r, c);
    }
    classes.extend(
        by_id
            .into_iter()
            .map(|(class_id, counts)| ClassIdCounts { class_id, counts }),
    );
}

fn same_lengths(truth: &[Label], predicted_positive: &[bool], traversability: &[f32]) {
    assert_eq!(
        truth.len(),
        predicted_positive.len(),
        "one prediction per point"
    );
    assert_eq!(
        truth.len(),
        traversability.len(),
        "one traversability per point"
    );
}

/// 0/0 counts as a perfect score: nothing to get wrong.
fn ratio(num: f64, den: f64) -> f64 {
    if den == 0.0 { 1.0 } else { num / den }
}

/// What `travlab eval --json` prints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    pub miou: f64,
    pub iou_positive: f64,
    pub iou_negative: f64,
    /// `None` (JSON `null`) when the set carries no traversability.
    pub tpe: Option<f64>,
    /// The paper's Eq. 6 read literally ([`Confusion::tpe_paper`]).
    #[serde(default)]
    pub tpe_paper: Option<f64>,
    pub points: u64,
    pub scenes: usize,
    /// Each eval scene's counts, in the set's order (for intervals over
    /// scenes); empty where only the totals were kept.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub per_scene: Vec<Confusion>,
    /// Counts by class id over every eval scene, where the scenes carry
    /// class ids; sorted by id.
    #[serde(default, alias = "per_class", skip_serializing_if = "Vec::is_empty")]
    pub by_class_id: Vec<ClassIdCounts>,
}

impl Metrics {
    pub fn new(confusion: &Confusion, scenes: usize, with_traversability: bool) -> Metrics {
        Metrics {
            miou: confusion.miou(),
            iou_positive: confusion.iou_positive(),
            iou_negative: confusion.iou_negative(),
            tpe: with_traversability.then(|| confusion.tpe()),
            tpe_paper: with_traversability.then(|| confusion.tpe_paper()),
            points: confusion.points(),
            scenes,
            per_scene: Vec::new(),
            by_class_id: Vec::new(),
        }
    }

    /// The totals of `per_scene`, which it keeps.
    pub fn of_scenes(per_scene: Vec<Confusion>, with_traversability: bool) -> Metrics {
        let total = per_scene
            .iter()
            .fold(Confusion::default(), |a, c| a.merged(c));
        let scenes = per_scene.len();
        Metrics {
            per_scene,
            ..Metrics::new(&total, scenes, with_traversability)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Label::{Negative as N, Positive as P, Unlabeled as U};

    #[test]
    fn hand_computed_case() {
        // truth:     P P P P N N N U
        // predicted: + + + - + - - +
        let truth = [P, P, P, P, N, N, N, U];
        let pred = [true, true, true, false, true, false, false, true];
        let t = [0.9, 0.8, 0.7, 0.1, 0.25, 0.5, 0.5, 1.0];
        let mut c = Confusion::default();
        c.add(&truth, &pred, &t);
        assert_eq!((c.tp, c.fp, c.fn_, c.tn), (3, 1, 1, 2));
        assert_eq!(c.points(), 7, "the unlabeled point is left out");
        // IoU+ = 3 / (3 + 1 + 1), IoU- = 2 / (2 + 1 + 1).
        assert!((c.iou_positive() - 0.6).abs() < 1e-12);
        assert!((c.iou_negative() - 0.5).abs() < 1e-12);
        assert!((c.miou() - 0.55).abs() < 1e-12);
        // TPE = 3 / (3 + 0.25 + 1).
        assert!((c.tpe() - 3.0 / 4.25).abs() < 1e-12);
        // The paper's Eq. 6: TN / (TN + FP (1 - t) + FN) = 2 / (2 + 0.75 + 1).
        assert!((c.tpe_paper() - 2.0 / 3.75).abs() < 1e-12);
    }

    #[test]
    fn counts_by_class_add_up_across_scenes() {
        // Class 7: P P N (predicted + - +); class 2: N U (predicted - +).
        let mut classes = Vec::new();
        add_by_class_id(
            &mut classes,
            &[7, 7, 2, 7],
            &[P, P, N, N],
            &[true, false, false, true],
            &[1.0, 0.0, 0.0, 0.5],
        );
        add_by_class_id(&mut classes, &[2, 2], &[N, U], &[false, true], &[0.0, 1.0]);
        let ids: Vec<u16> = classes.iter().map(|c| c.class_id).collect();
        assert_eq!(ids, [2, 7], "sorted by id");
        let (two, seven) = (classes[0].counts, classes[1].counts);
        assert_eq!(
            (two.tn, two.points()),
            (2, 2),
            "the unlabeled point is left out"
        );
        assert_eq!((seven.tp, seven.fn_, seven.fp, seven.tn), (1, 1, 1, 0));
        assert_eq!(seven.fp_traversability, 0.5);
        assert!((classes[1].error() - 2.0 / 3.0).abs() < 1e-12);
        assert!((classes[1].positive_share() - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(classes[0].error(), 0.0);
        // A line written before the field's rename still reads.
        let old: ClassIdCounts = serde_json::from_str(
            r#"{"class":7,"tp":1,"fp":1,"fn_":1,"tn":0,"fp_traversability":0.5}"#,
        )
        .unwrap();
        assert_eq!(old, classes[1]);
    }

    #[test]
    fn a_less_traversable_false_positive_costs_less() {
        let truth = [P, N];
        let pred = [true, true];
        let (mut hard, mut soft) = (Confusion::default(), Confusion::default());
        hard.add(&truth, &pred, &[1.0, 1.0]);
        soft.add(&truth, &pred, &[1.0, 0.1]);
        assert!((hard.tpe() - 0.5).abs() < 1e-12);
        assert!((soft.tpe() - 1.0 / 1.1).abs() < 1e-6);
        // IoU does not see t.
        assert_eq!(hard.miou(), soft.miou());
    }

    #[test]
    fn sums_over_scenes_and_perfect_prediction() {
        let mut c = Confusion::default();
        c.add(&[P, N], &[true, false], &[1.0, 0.0]);
        c.add(&[N, P, P], &[false, true, true], &[0.0, 0.3, 0.2]);
        assert_eq!((c.tp, c.tn), (3, 2));
        let m = Metrics::new(&c, 2, true);
        assert_eq!((m.miou, m.tpe, m.points, m.scenes), (1.0, Some(1.0), 5, 2));
        assert_eq!(Metrics::new(&c, 2, false).tpe, None);
        assert_eq!(Metrics::new(&c, 2, false).tpe_paper, None);
    }

    #[test]
    fn per_scene_counts_add_up_to_the_totals() {
        let (mut a, mut b) = (Confusion::default(), Confusion::default());
        a.add(&[P, N, N], &[true, true, false], &[1.0, 0.4, 0.0]);
        b.add(&[P, P, N], &[false, true, true], &[0.0, 1.0, 0.5]);
        let m = Metrics::of_scenes(vec![a, b], true);
        let total = a.merged(&b);
        assert_eq!((total.tp, total.fp, total.fn_, total.tn), (2, 2, 1, 1));
        assert!((total.fp_traversability - 0.9).abs() < 1e-6);
        assert_eq!((m.scenes, m.points, m.miou), (2, 6, total.miou()));
        assert_eq!(m.tpe_paper, Some(total.tpe_paper()));
        let json = serde_json::to_string(&m).unwrap();
        assert_eq!(serde_json::from_str::<Metrics>(&json).unwrap(), m);
    }
}
