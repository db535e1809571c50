//! The right panel: the labelling tools and the colour modes.

use eframe::egui;

use super::app::TravlabApp;
use super::colors::ColorMode;

impl TravlabApp {
    pub(super) fn tools_ui(&mut self, ui: &mut egui::Ui) {
        let z = self
            .document()
            .and_then(|d| d.scene.bounds_m())
            .map(|(lo, hi)| (lo[2], hi[2]))
            .unwrap_or((-1.0, 3.0));
        self.tools.ui(ui, z);
        if self.tools.tool == super::tools::Tool::Grow {
            self.grow_ui(ui);
        }
        ui.separator();
        ui.label("Colour by");
        let modes: Vec<(ColorMode, bool)> = ColorMode::ALL
            .iter()
            .map(|&m| (m, self.document().is_some_and(|d| m.available(d))))
            .collect();
        for (mode, enabled) in modes {
            let text = format!("{} ({:?})", mode.name(), mode.key());
            if ui
                .add_enabled(
                    enabled,
                    egui::Button::selectable(self.color_mode == mode, text),
                )
                .clicked()
            {
                self.set_color_mode(mode);
            }
        }
    }
}
