//! Picking points out in the viewport: the highlight of the active scene,
//! framed on request, and clearing it.

use crate::gui::shell::TravlabApp;
use crate::gui::view::camera::{Camera, framing_bounds};
use crate::gui::view::highlight::{Highlight, MIN_FRAME_M};

impl TravlabApp {
    /// Picks out `indices` of the active scene (replacing any highlight);
    /// `frame` points the view at them.
    pub fn highlight(&mut self, mut indices: Vec<u32>, what: impl Into<String>, frame: bool) {
        let Some(doc) = self.workspace.active() else {
            return;
        };
        indices.sort_unstable();
        indices.dedup();
        if frame {
            let positions = &self.workspace[doc].scene.positions_m;
            let picked: Vec<[f32; 3]> = indices
                .iter()
                .filter_map(|&i| positions.get(i as usize).copied())
                .collect();
            if let Some((lo, hi)) = framing_bounds(&picked) {
                // A few points still get a view with some of their
                // surroundings (8 m across at least).
                let pad = |a: usize| (MIN_FRAME_M - (hi[a] - lo[a])).max(0.0) * 0.5;
                let lo = [0, 1, 2].map(|a| lo[a] - pad(a));
                let hi = [0, 1, 2].map(|a| hi[a] + pad(a));
                self.view.viewport.camera = Camera::framing_in((lo, hi), self.view.viewport.rect);
            }
        }
        self.view.highlighted = Some(Highlight {
            doc,
            indices,
            what: what.into(),
        });
        self.recolor_all();
    }

    pub fn clear_highlight(&mut self) {
        if self.view.highlighted.take().is_some() {
            self.recolor_all();
        }
    }

    /// The highlight of the active scene, if any.
    pub fn highlighted(&self) -> Option<&Highlight> {
        self.view
            .highlighted
            .as_ref()
            .filter(|h| Some(h.doc) == self.workspace.active())
    }
}
