//! One stroke of the simulated annotator: a ball around an evident point,
//! of which only the evident points of the centre's true class take the
//! label, as the synthetic generator's annotator brushes
//! (`synth::truth::brush_support`).

use kiddo::SquaredEuclidean;

use crate::scene::Label;
use crate::spatial::Tree;

/// Strokes are balls of 1.5 to 4 m, as the generator's.
pub const STROKE_RADIUS_M: (f32, f32) = (1.5, 4.0);

/// The points a stroke at `centre` of `radius_m` paints: within the ball,
/// allowed by `brushable` (evident, in the annotator's part, unlabelled),
/// and of the centre's true class. Sorted.
pub fn paint(
    tree: &Tree,
    positions: &[[f32; 3]],
    truth: &[Label],
    brushable: impl Fn(usize) -> bool,
    centre: usize,
    radius_m: f32,
) -> Vec<u32> {
    let class = truth[centre];
    if class == Label::Unlabeled {
        return Vec::new();
    }
    let mut out: Vec<u32> = tree
        .query(&positions[centre])
        .within::<SquaredEuclidean<f32>>(radius_m * radius_m)
        .execute()
        .into_iter()
        .map(|n| n.item as usize)
        .filter(|&i| truth[i] == class && brushable(i))
        .map(|i| i as u32)
        .collect();
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::tree;

    #[test]
    fn a_stroke_paints_only_its_centres_class_inside_its_ball() {
        // A line of points 0.5 m apart: positives up to x = 3, then negatives.
        let positions: Vec<[f32; 3]> = (0..12).map(|i| [i as f32 * 0.5, 0.0, 0.0]).collect();
        let truth: Vec<Label> = positions
            .iter()
            .map(|p| {
                if p[0] <= 3.0 {
                    Label::Positive
                } else {
                    Label::Negative
                }
            })
            .collect();
        let t = tree(&positions);
        // Centre at x = 2.5, radius 1.6: x = 1.0 ..= 4.0, positives to 3.0.
        let painted = paint(&t, &positions, &truth, |_| true, 5, 1.6);
        assert_eq!(painted, [2, 3, 4, 5, 6]);
        // Point 4 not brushable (already labelled, say).
        let painted = paint(&t, &positions, &truth, |i| i != 4, 5, 1.6);
        assert_eq!(painted, [2, 3, 5, 6]);
    }
}
