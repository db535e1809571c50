//! The colours and class contexts of the logged views: the app's own, so a
//! scene looks the same in the app and in the viewer.

use eframe::egui;
use rerun::{AnnotationContext, Color, Rgba32};
use travlab_core::Label;

use crate::colormap::{NEGATIVE, POSITIVE, UNLABELED, diverging, proxy_color, ramp};

fn rgba(c: egui::Color32) -> Rgba32 {
    Rgba32::from_rgb(c.r(), c.g(), c.b())
}

pub fn color(c: egui::Color32) -> Color {
    Color::from_rgb(c.r(), c.g(), c.b())
}

/// Class id of a label: its stored value (0 unlabelled, 1, 2).
pub fn label_class(l: Label) -> u16 {
    l as u16
}

/// The context of labels, ground truth and `s`.
pub fn label_context() -> AnnotationContext {
    AnnotationContext::new([
        (label_class(Label::Unlabeled), "unlabelled", rgba(UNLABELED)),
        (label_class(Label::Positive), "traversable", rgba(POSITIVE)),
        (
            label_class(Label::Negative),
            "non-traversable",
            rgba(NEGATIVE),
        ),
    ])
}

/// `pos k` or `neg k` for proxy `id` of a bank of `per_class` a class.
pub fn proxy_name(id: usize, per_class: usize) -> String {
    if id < per_class {
        format!("pos {id}")
    } else {
        format!("neg {}", id - per_class)
    }
}

/// The context that names each of the 2K proxies.
pub fn proxy_context(per_class: usize) -> AnnotationContext {
    let names: Vec<String> = (0..2 * per_class)
        .map(|id| proxy_name(id, per_class))
        .collect();
    AnnotationContext::new(
        names
            .iter()
            .enumerate()
            .map(|(id, n)| (id as u16, n.as_str(), rgba(proxy_color(id, per_class)))),
    )
}

pub fn ramp_colors(values: &[f32]) -> Vec<Color> {
    values.iter().map(|&v| color(ramp(v))).collect()
}

/// Margins coloured blue (non-traversable) to red (traversable), scaled by
/// their 99th percentile of magnitude so a few outliers do not wash out.
pub fn margin_colors(margin: &[f32]) -> Vec<Color> {
    let mut mags: Vec<f32> = margin
        .iter()
        .map(|m| m.abs())
        .filter(|m| m.is_finite())
        .collect();
    let scale = if mags.is_empty() {
        1.0
    } else {
        let at = (mags.len() - 1) * 99 / 100;
        mags.select_nth_unstable_by(at, f32::total_cmp).1.max(1e-6)
    };
    margin
        .iter()
        .map(|&m| color(diverging(m / scale)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proxies_are_named_and_their_classes_coloured_apart() {
        assert_eq!(proxy_name(3, 128), "pos 3");
        assert_eq!(proxy_name(131, 128), "neg 3");
        for id in 0..256 {
            let hue = egui::ecolor::Hsva::from(proxy_color(id, 128)).h;
            let greenish = (0.2..0.5).contains(&hue);
            assert_eq!(greenish, id < 128, "proxy {id} hue {hue}");
        }
    }
}
