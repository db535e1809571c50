//! The model's confident predictions as labels: every point whose margin
//! `S_pos - S_neg` is farther from zero than a threshold takes the label
//! its sign gives. The app previews them and paints them as one stroke;
//! the simulated annotator accepts them before it brushes the rest.

use crate::label_next::sure_margin;
use crate::scene::Label;

/// The points a prediction is sure of, by the label it gives them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Confident {
    pub positive: Vec<u32>,
    pub negative: Vec<u32>,
}

impl Confident {
    pub fn len(&self) -> usize {
        self.positive.len() + self.negative.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The points whose `|margin|` is above `threshold` and whose label would
/// change: a labelled point is left as it is unless `overwrite`, and a
/// point already labelled as the prediction says is not listed. Points
/// without a margin (NaN) are never taken.
pub fn confident(margin: &[f32], labels: &[Label], threshold: f32, overwrite: bool) -> Confident {
    let mut out = Confident::default();
    for (i, (&m, &old)) in margin.iter().zip(labels).enumerate() {
        // NaN compares false: a point without a margin is never taken.
        if m.is_nan() || m.abs() <= threshold {
            continue;
        }
        let label = if m > 0.0 {
            Label::Positive
        } else {
            Label::Negative
        };
        if old == label || (old != Label::Unlabeled && !overwrite) {
            continue;
        }
        match label {
            Label::Positive => out.positive.push(i as u32),
            _ => out.negative.push(i as u32),
        }
    }
    out
}

/// Where a first preview starts: half the margin past which the doubt
/// colouring calls a point sure (`label_next::sure_margin`, the 90th
/// percentile of `|margin|`). `None` without margins.
pub fn default_threshold(margin: &[f32]) -> Option<f32> {
    sure_margin(margin).map(|m| 0.5 * m)
}

/// The largest finite `|margin|`: the top of a threshold slider.
pub fn max_abs_margin(margin: &[f32]) -> f32 {
    margin
        .iter()
        .map(|m| m.abs())
        .filter(|m| m.is_finite())
        .fold(0.0, f32::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use Label::{Negative as N, Positive as P, Unlabeled as U};

    #[test]
    fn only_points_beyond_the_threshold_by_their_sign() {
        let margin = [0.5, -0.5, 0.2, -0.21, 0.0, f32::NAN, 0.3];
        let labels = [U; 7];
        let c = confident(&margin, &labels, 0.2, false);
        assert_eq!(c.positive, vec![0, 6], "0.2 itself is not above 0.2");
        assert_eq!(c.negative, vec![1, 3]);
        assert_eq!(c.len(), 4);
        assert!(confident(&margin, &labels, 1.0, false).is_empty());
    }

    #[test]
    fn labelled_points_are_kept_unless_overwrite() {
        let margin = [0.9, 0.9, -0.9, -0.9];
        let labels = [N, P, P, N];
        let kept = confident(&margin, &labels, 0.1, false);
        assert!(kept.is_empty(), "every point is labelled");
        let over = confident(&margin, &labels, 0.1, true);
        assert_eq!(over.positive, vec![0], "point 1 is positive already");
        assert_eq!(over.negative, vec![2]);
    }

    #[test]
    fn the_default_threshold_is_half_the_90th_percentile() {
        let margin: Vec<f32> = (1..=10).map(|v| -(v as f32) / 10.0).collect();
        // |margin| sorted 0.1 .. 1.0; index 9 of 10 is 1.0.
        assert_eq!(default_threshold(&margin), Some(0.5));
        assert_eq!(default_threshold(&[f32::NAN]), None);
        assert_eq!(max_abs_margin(&margin), 1.0);
    }
}
