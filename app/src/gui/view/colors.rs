//! What the points are coloured by (the legend is drawn by `legend.rs`).

use eframe::egui::{self, Color32};
use travlab_core::scene::Label;

use crate::colormap::{
    DISAGREE, NEGATIVE, POSITIVE, UNLABELED, categorical, diverging, label_color, ramp,
};
use crate::gui::view::legend::ColorLegend;
use crate::gui::workspace::document::Document;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColorMode {
    Height,
    Intensity,
    #[default]
    Label,
    /// The dataset's class ids.
    Truth,
    /// The model's segmentation `s`.
    Prediction,
    /// `t = h(x)`.
    Traversability,
    /// `T = t * s`.
    Masked,
    Proxy,
    Margin,
    /// Where to label next: doubt, disagreements of `t` and `s` marked.
    LabelNext,
}

impl ColorMode {
    pub const ALL: [ColorMode; 10] = [
        ColorMode::Height,
        ColorMode::Intensity,
        ColorMode::Label,
        ColorMode::Truth,
        ColorMode::Prediction,
        ColorMode::Traversability,
        ColorMode::Masked,
        ColorMode::Proxy,
        ColorMode::Margin,
        ColorMode::LabelNext,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ColorMode::Height => "height",
            ColorMode::Intensity => "intensity",
            ColorMode::Label => "label",
            ColorMode::Truth => "ground truth",
            ColorMode::Prediction => "prediction s",
            ColorMode::Traversability => "traversability t",
            ColorMode::Masked => "masked T",
            ColorMode::Proxy => "proxy id",
            ColorMode::Margin => "margin",
            ColorMode::LabelNext => "where to label next",
        }
    }

    /// F2 to F11, in the order of [`ColorMode::ALL`].
    pub fn key(self) -> egui::Key {
        use egui::Key::*;
        [F2, F3, F4, F5, F6, F7, F8, F9, F10, F11][self as usize]
    }

    /// Whether `doc` has what this mode shows.
    pub fn available(self, doc: &Document) -> bool {
        match self {
            ColorMode::Height | ColorMode::Label => true,
            ColorMode::Intensity => doc.scene.intensity.is_some(),
            ColorMode::Truth => doc.scene.class_ids.is_some() || doc.scene.traversability.is_some(),
            ColorMode::Prediction
            | ColorMode::Traversability
            | ColorMode::Masked
            | ColorMode::Margin
            | ColorMode::LabelNext => doc.prediction.is_some(),
            ColorMode::Proxy => doc
                .prediction
                .as_ref()
                .is_some_and(|p| p.proxy.iter().any(|&k| k >= 0)),
        }
    }
}

/// The range shown by a continuous mode: 1st to 99th percentile, so a few
/// outliers do not wash the scene out.
fn robust_range(values: impl Iterator<Item = f32>) -> (f32, f32) {
    let mut v: Vec<f32> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    let lo_at = v.len() / 100;
    let hi_at = (v.len() - 1).saturating_sub(v.len() / 100);
    let lo = *v.select_nth_unstable_by(lo_at, f32::total_cmp).1;
    let hi = *v.select_nth_unstable_by(hi_at, f32::total_cmp).1;
    if hi > lo { (lo, hi) } else { (lo, lo + 1.0) }
}

/// Point colours of `doc` in `mode`, and their legend.
pub struct Coloring {
    pub mode: ColorMode,
    pub colors: Vec<[u8; 4]>,
    pub legend: ColorLegend,
}

pub fn rgba(c: Color32) -> [u8; 4] {
    [c.r(), c.g(), c.b(), 255]
}

pub fn coloring(doc: &Document, mode: ColorMode) -> Coloring {
    let scene = &doc.scene;
    let n = scene.len();
    let pred = doc.prediction.as_ref().filter(|p| p.positive.len() == n);
    let by_value = |title: &str, values: &[f32], range: (f32, f32)| {
        let (lo, hi) = range;
        let colors = values
            .iter()
            .map(|&v| {
                if v.is_finite() {
                    rgba(ramp((v - lo) / (hi - lo)))
                } else {
                    rgba(UNLABELED)
                }
            })
            .collect();
        (
            colors,
            ColorLegend::Ramp {
                title: title.to_string(),
                lo,
                hi,
                diverging: false,
            },
        )
    };
    let labels_legend = |title: &str| ColorLegend::Classes {
        title: title.to_string(),
        entries: Label::ALL
            .iter()
            .map(|&l| (label_color(l), l.name().to_string()))
            .collect(),
    };
    let label_colors = || -> (Vec<[u8; 4]>, ColorLegend) {
        (
            scene.labels.iter().map(|&l| rgba(label_color(l))).collect(),
            labels_legend("label"),
        )
    };
    let (colors, legend) = match (mode, pred) {
        (ColorMode::Height, _) => {
            let z: Vec<f32> = scene.positions_m.iter().map(|p| p[2]).collect();
            let range = robust_range(z.iter().copied());
            by_value("height (m)", &z, range)
        }
        (ColorMode::Intensity, _) => match &scene.intensity {
            Some(v) => by_value("intensity", v, robust_range(v.iter().copied())),
            None => label_colors(),
        },
        (ColorMode::Truth, _) => truth(doc),
        (ColorMode::Label, _) | (_, None) => label_colors(),
        (ColorMode::Prediction, Some(p)) => (
            p.positive
                .iter()
                .map(|&s| rgba(if s { POSITIVE } else { NEGATIVE }))
                .collect(),
            ColorLegend::Classes {
                title: "prediction s".into(),
                entries: vec![
                    (POSITIVE, "traversable".into()),
                    (NEGATIVE, "not traversable".into()),
                ],
            },
        ),
        (ColorMode::Traversability, Some(p)) => by_value("t = h(x)", &p.traversability, (0.0, 1.0)),
        (ColorMode::Masked, Some(p)) => by_value("T = t * s", &p.masked, (0.0, 1.0)),
        (ColorMode::Proxy, Some(p)) => proxies(&p.proxy),
        (ColorMode::LabelNext, Some(p)) => label_next(p, &scene.labels),
        (ColorMode::Margin, Some(p)) => {
            let (lo, hi) = robust_range(p.margin.iter().copied());
            let scale = lo.abs().max(hi.abs()).max(1e-6);
            (
                p.margin
                    .iter()
                    .map(|&m| rgba(diverging(m / scale)))
                    .collect(),
                ColorLegend::Ramp {
                    title: "margin S_pos - S_neg".into(),
                    lo: -scale,
                    hi: scale,
                    diverging: true,
                },
            )
        }
    };
    Coloring {
        mode,
        colors,
        legend,
    }
}

/// A labelled point's colour where the doubt is shown: its label's, dimmed.
pub fn labelled_done(label: Label) -> [u8; 4] {
    let c = label_color(label);
    let f = |v: u8| (v as u16 * 2 / 5) as u8;
    [f(c.r()), f(c.g()), f(c.b()), 255]
}

/// Doubt on the unlabelled points; labelled ones in their labels' colours,
/// dimmed: what is left to brush stands out.
fn label_next(
    p: &travlab_core::infer::Prediction,
    labels: &[Label],
) -> (Vec<[u8; 4]>, ColorLegend) {
    let doubt = travlab_core::label_next::doubt(p);
    let th = travlab_core::label_next::Thresholds::of(p);
    let colors = doubt
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            let label = labels.get(i).copied().unwrap_or(Label::Unlabeled);
            if label != Label::Unlabeled {
                labelled_done(label)
            } else if travlab_core::label_next::disagrees(p, &th, i) {
                rgba(DISAGREE)
            } else if d.is_finite() {
                rgba(ramp(d))
            } else {
                rgba(UNLABELED)
            }
        })
        .collect();
    (
        colors,
        ColorLegend::Ramp {
            title: "doubt of unlabelled points (magenta: t/s differ)".into(),
            lo: 0.0,
            hi: 1.0,
            diverging: false,
        },
    )
}

fn proxies(proxy: &[i32]) -> (Vec<[u8; 4]>, ColorLegend) {
    let mut used = proxy.to_vec();
    used.sort_unstable();
    used.dedup();
    used.retain(|&id| id >= 0);
    let colors = proxy
        .iter()
        .map(|&id| {
            rgba(if id >= 0 {
                categorical(id as u32)
            } else {
                UNLABELED
            })
        })
        .collect();
    let entries = used
        .iter()
        .map(|&id| (categorical(id as u32), format!("proxy {id}")))
        .collect();
    (
        colors,
        ColorLegend::Classes {
            title: format!("most similar proxy ({} used)", used.len()),
            entries,
        },
    )
}

/// Class ids as categories; without them, the traversability `a`.
fn truth(doc: &Document) -> (Vec<[u8; 4]>, ColorLegend) {
    let scene = &doc.scene;
    if let Some(ids) = &scene.class_ids {
        let mut used = ids.clone();
        used.sort_unstable();
        used.dedup();
        let synthetic = used
            .iter()
            .all(|&id| travlab_core::synth::class_name(id).is_some());
        let name = |id: u16| {
            let named = if synthetic {
                travlab_core::synth::class_name(id)
            } else {
                travlab_core::classmap::semantic_kitti_name(id)
            };
            format!("{id} {}", named.unwrap_or("?"))
        };
        let colors = ids.iter().map(|&id| rgba(categorical(id as u32))).collect();
        let entries = used
            .iter()
            .map(|&id| (categorical(id as u32), name(id)))
            .collect();
        return (
            colors,
            ColorLegend::Classes {
                title: "class".into(),
                entries,
            },
        );
    }
    let a = scene.traversability.as_deref().unwrap_or(&[]);
    let colors = a
        .iter()
        .map(|&v| {
            if v.is_finite() {
                rgba(ramp(v))
            } else {
                rgba(UNLABELED)
            }
        })
        .collect();
    (
        colors,
        ColorLegend::Ramp {
            title: "traversability a".into(),
            lo: 0.0,
            hi: 1.0,
            diverging: false,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robust_range_ignores_outliers() {
        let mut v: Vec<f32> = (0..1000).map(|i| i as f32 / 1000.0).collect();
        v.push(1.0e6);
        v.push(f32::NAN);
        let (lo, hi) = robust_range(v.into_iter());
        assert!(lo < 0.02 && (0.97..1.0).contains(&hi), "{lo} {hi}");
    }
}
