//! The colour legend drawn over the viewport: a ramp or a list of classes.

use eframe::egui::{self, Color32};

use crate::colormap::{diverging, ramp};

/// What a colouring's colours mean.
pub enum ColorLegend {
    Ramp {
        title: String,
        lo: f32,
        hi: f32,
        diverging: bool,
    },
    Classes {
        title: String,
        entries: Vec<(Color32, String)>,
    },
}

const LEGEND_TEXT: Color32 = Color32::from_gray(230);

/// The legend's box of `size` in the top-right corner of `rect`, titled.
fn legend_frame(
    painter: &egui::Painter,
    rect: egui::Rect,
    size: egui::Vec2,
    title: &str,
) -> egui::Rect {
    let margin = 8.0;
    let frame = egui::Rect::from_min_size(
        egui::pos2(rect.right() - size.x - margin, rect.top() + margin),
        size,
    );
    painter.rect_filled(frame, 4.0, Color32::from_black_alpha(170));
    painter.text(
        frame.left_top() + egui::vec2(6.0, 4.0),
        egui::Align2::LEFT_TOP,
        title,
        egui::FontId::proportional(13.0),
        LEGEND_TEXT,
    );
    frame
}

/// Draws `legend` in the top-right corner of `rect`.
pub fn legend_ui(painter: &egui::Painter, rect: egui::Rect, legend: &ColorLegend) {
    let font = egui::FontId::proportional(13.0);
    let text = LEGEND_TEXT;
    match legend {
        ColorLegend::Ramp {
            title,
            lo,
            hi,
            diverging: div,
        } => {
            let size = egui::vec2(170.0, 52.0);
            let frame = legend_frame(painter, rect, size, title);
            let bar = egui::Rect::from_min_size(
                frame.left_top() + egui::vec2(6.0, 22.0),
                egui::vec2(size.x - 12.0, 10.0),
            );
            let steps = 32;
            for s in 0..steps {
                let t = s as f32 / (steps - 1) as f32;
                let c = if *div {
                    diverging(2.0 * t - 1.0)
                } else {
                    ramp(t)
                };
                let x0 = bar.left() + bar.width() * s as f32 / steps as f32;
                let x1 = bar.left() + bar.width() * (s + 1) as f32 / steps as f32;
                painter.rect_filled(egui::Rect::from_x_y_ranges(x0..=x1, bar.y_range()), 0.0, c);
            }
            let small = egui::FontId::proportional(11.0);
            painter.text(
                bar.left_bottom() + egui::vec2(0.0, 2.0),
                egui::Align2::LEFT_TOP,
                format!("{lo:.2}"),
                small.clone(),
                text,
            );
            painter.text(
                bar.right_bottom() + egui::vec2(0.0, 2.0),
                egui::Align2::RIGHT_TOP,
                format!("{hi:.2}"),
                small,
                text,
            );
        }
        ColorLegend::Classes { title, entries } => {
            let shown = entries.len().min(16);
            let size = egui::vec2(
                170.0,
                24.0 + 17.0 * shown as f32 + if entries.len() > shown { 17.0 } else { 0.0 },
            );
            let frame = legend_frame(painter, rect, size, title);
            for (k, (c, name)) in entries.iter().take(shown).enumerate() {
                let y = frame.top() + 24.0 + 17.0 * k as f32;
                painter.rect_filled(
                    egui::Rect::from_min_size(
                        egui::pos2(frame.left() + 6.0, y + 2.0),
                        egui::vec2(11.0, 11.0),
                    ),
                    2.0,
                    *c,
                );
                painter.text(
                    egui::pos2(frame.left() + 23.0, y),
                    egui::Align2::LEFT_TOP,
                    name,
                    font.clone(),
                    text,
                );
            }
            if entries.len() > shown {
                let y = frame.top() + 24.0 + 17.0 * shown as f32;
                painter.text(
                    egui::pos2(frame.left() + 6.0, y),
                    egui::Align2::LEFT_TOP,
                    format!("and {} more", entries.len() - shown),
                    font,
                    text,
                );
            }
        }
    }
}
