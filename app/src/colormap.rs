//! The colour maps the app and its Rerun recordings share, so a scene
//! looks the same in both.

use eframe::egui::{self, Color32};
use travlab_core::scene::Label;

pub const UNLABELED: Color32 = Color32::from_rgb(150, 150, 150);
pub const POSITIVE: Color32 = Color32::from_rgb(40, 200, 90);
pub const NEGATIVE: Color32 = Color32::from_rgb(230, 60, 50);

pub fn label_color(label: Label) -> Color32 {
    match label {
        Label::Unlabeled => UNLABELED,
        Label::Positive => POSITIVE,
        Label::Negative => NEGATIVE,
    }
}

/// A sequential map from dark blue through green to yellow.
pub fn ramp(t: f32) -> Color32 {
    const STOPS: [[f32; 3]; 6] = [
        [48.0, 18.0, 100.0],
        [50.0, 80.0, 160.0],
        [30.0, 145.0, 140.0],
        [80.0, 195.0, 90.0],
        [190.0, 220.0, 50.0],
        [250.0, 235.0, 40.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f32;
    let i = (x as usize).min(STOPS.len() - 2);
    let f = x - i as f32;
    let c = |a: usize| (STOPS[i][a] + f * (STOPS[i + 1][a] - STOPS[i][a])) as u8;
    Color32::from_rgb(c(0), c(1), c(2))
}

/// Blue below zero, white at zero, red above, for `v` in [-1, 1].
pub fn diverging(v: f32) -> Color32 {
    let v = if v.is_finite() {
        v.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let fade = |full: f32| (255.0 + v.abs() * (full - 255.0)) as u8;
    if v < 0.0 {
        Color32::from_rgb(fade(40.0), fade(90.0), 255)
    } else {
        Color32::from_rgb(255, fade(80.0), fade(40.0))
    }
}

/// Well separated colours for ids.
pub fn categorical(id: u32) -> Color32 {
    // The golden angle spreads consecutive ids around the hue circle.
    let hue = (id as f32 * 0.618_034).fract();
    let value = if id.is_multiple_of(2) { 0.95 } else { 0.75 };
    egui::ecolor::Hsva::new(hue, 0.75, value, 1.0).into()
}

/// Disagreements of `t` and `s` in magenta; elsewhere the doubt ramp.
pub const DISAGREE: Color32 = Color32::from_rgb(235, 60, 235);

/// Positives in greens and teals, negatives in reds and oranges: the
/// class shows at a glance, the proxy within it by shade.
pub fn proxy_color(id: usize, per_class: usize) -> egui::Color32 {
    let (k, base, span) = if id < per_class {
        (id, 0.25, 0.2)
    } else {
        (id - per_class, 0.95, 0.15)
    };
    let spread = (k as f32 * 0.618_034).fract();
    let hue = (base + span * spread).fract();
    let value = if k % 2 == 0 { 0.95 } else { 0.7 };
    egui::ecolor::Hsva::new(hue, 0.8, value, 1.0).into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_hit_their_ends() {
        assert_eq!(ramp(0.0), Color32::from_rgb(48, 18, 100));
        assert_eq!(ramp(1.0), Color32::from_rgb(250, 235, 40));
        assert_eq!(ramp(f32::NAN), ramp(0.0));
        assert_eq!(diverging(0.0), Color32::WHITE);
        assert_eq!(diverging(-1.0), Color32::from_rgb(40, 90, 255));
    }
}
