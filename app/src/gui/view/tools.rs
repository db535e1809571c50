//! The labelling tools and their settings panel.

use eframe::egui;
use travlab_core::scene::Label;

use crate::gui::view::select::Filter;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tool {
    /// Left drag orbits.
    #[default]
    Navigate,
    /// A screen-space circle that paints while the button is held.
    Brush,
    /// Draw a closed outline; what it encloses is painted on release.
    Lasso,
    /// Brush seeds; the connected points with embeddings like theirs are
    /// previewed, then painted as one stroke.
    Grow,
}

/// What a stroke writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Paint {
    #[default]
    Positive,
    Negative,
    Erase,
}

impl Paint {
    pub fn label(self) -> Label {
        match self {
            Paint::Positive => Label::Positive,
            Paint::Negative => Label::Negative,
            Paint::Erase => Label::Unlabeled,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Paint::Positive => "positive (traversable)",
            Paint::Negative => "negative (not traversable)",
            Paint::Erase => "erase",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Tools {
    pub tool: Tool,
    pub paint: Paint,
    /// Brush radius in screen points.
    pub radius_px: f32,
    pub visible_only: bool,
    /// Off: strokes only take unlabelled points (erase still clears).
    pub overwrite: bool,
    pub height_band: bool,
    pub band_m: (f32, f32),
}

impl Default for Tools {
    fn default() -> Tools {
        Tools {
            tool: Tool::Navigate,
            paint: Paint::Positive,
            radius_px: 24.0,
            visible_only: true,
            overwrite: true,
            height_band: false,
            band_m: (-1.0, 3.0),
        }
    }
}

pub const MIN_RADIUS_PX: f32 = 2.0;
pub const MAX_RADIUS_PX: f32 = 400.0;

impl Tools {
    pub fn set_radius(&mut self, radius_px: f32) {
        self.radius_px = radius_px.clamp(MIN_RADIUS_PX, MAX_RADIUS_PX);
    }

    /// The height band, when on.
    pub fn band(&self) -> Option<(f32, f32)> {
        self.height_band.then_some(self.band_m)
    }

    pub fn filter(&self, point_size_px: f32) -> Filter {
        Filter {
            height_band_m: self.band(),
            visible_only: self.visible_only,
            splat_px: point_size_px,
        }
    }

    /// Whether a stroke may change a point that has `old`.
    pub fn takes(&self, old: Label) -> bool {
        self.overwrite || self.paint == Paint::Erase || old == Label::Unlabeled
    }

    /// The settings panel. `z_range` bounds the height band sliders.
    pub fn ui(&mut self, ui: &mut egui::Ui, z_range: (f32, f32)) {
        ui.heading("Tools");
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tool, Tool::Navigate, "Navigate (V)");
            ui.selectable_value(&mut self.tool, Tool::Brush, "Brush (B)");
            ui.selectable_value(&mut self.tool, Tool::Lasso, "Lasso (L)");
            ui.selectable_value(&mut self.tool, Tool::Grow, "Grow (M)");
        });
        ui.label("Paint");
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.paint, Paint::Positive, "Positive (1)");
            ui.selectable_value(&mut self.paint, Paint::Negative, "Negative (2)");
            ui.selectable_value(&mut self.paint, Paint::Erase, "Erase (3)");
        });
        let mut radius = self.radius_px;
        ui.add(
            egui::Slider::new(&mut radius, MIN_RADIUS_PX..=MAX_RADIUS_PX)
                .logarithmic(true)
                .text("brush radius ([ ])"),
        );
        self.set_radius(radius);
        ui.checkbox(&mut self.visible_only, "Only visible points (G)")
            .on_hover_text("The brush does not paint through the ground onto what lies beneath.");
        ui.checkbox(&mut self.overwrite, "Overwrite labels (O)")
            .on_hover_text("Off: strokes only take unlabelled points.");
        ui.checkbox(&mut self.height_band, "Height band (H)")
            .on_hover_text(
                "Hide and protect points outside the band, e.g. the canopy or the ground.",
            );
        ui.add_enabled_ui(self.height_band, |ui| {
            let (lo, hi) = (z_range.0 - 1.0, z_range.1 + 1.0);
            let (mut a, mut b) = self.band_m;
            ui.add(egui::Slider::new(&mut a, lo..=hi).text("from z (m)"));
            ui.add(egui::Slider::new(&mut b, lo..=hi).text("to z (m)"));
            self.band_m = (a.min(b), a.max(b));
        });
    }
}
