//! Points picked out in the viewport (a proxy's members, a suggested
//! region, a grow preview): they keep their colours, the rest are dimmed,
//! and the view can frame them.

use super::app::{TravlabApp, framing_bounds};
use super::camera::Camera;
use super::workspace::DocId;

/// What is highlighted, on which scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Highlight {
    /// The document it belongs to.
    pub doc: DocId,
    /// Sorted point indices.
    pub indices: Vec<u32>,
    /// What they are, for the status line.
    pub what: String,
}

/// How much of its colour a point outside the highlight keeps.
const DIM: f32 = 0.35;

/// The smallest extent framing a highlight shows, in metres.
const MIN_FRAME_M: f32 = 8.0;

/// `colors` with every point not in the sorted `indices` dimmed.
pub fn dimmed(colors: &[[u8; 4]], indices: &[u32]) -> Vec<[u8; 4]> {
    let dim = |c: [u8; 4]| {
        let f = |v: u8| (v as f32 * DIM) as u8;
        [f(c[0]), f(c[1]), f(c[2]), c[3]]
    };
    let mut out: Vec<[u8; 4]> = colors.iter().map(|&c| dim(c)).collect();
    for &i in indices {
        if let Some(c) = colors.get(i as usize) {
            out[i as usize] = *c;
        }
    }
    out
}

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
                self.viewport.camera = Camera::framing_in((lo, hi), self.viewport.rect);
            }
        }
        self.highlighted = Some(Highlight {
            doc,
            indices,
            what: what.into(),
        });
        self.recolor_all();
    }

    pub fn clear_highlight(&mut self) {
        if self.highlighted.take().is_some() {
            self.recolor_all();
        }
    }

    /// The highlight of the active scene, if any.
    pub fn highlighted(&self) -> Option<&Highlight> {
        self.highlighted
            .as_ref()
            .filter(|h| Some(h.doc) == self.workspace.active())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_picked_points_keep_their_colour() {
        let colors = vec![[200, 100, 50, 255]; 4];
        let out = dimmed(&colors, &[1, 3, 9]);
        assert_eq!(out[1], colors[1]);
        assert_eq!(out[3], colors[3]);
        assert_eq!(out[0], [70, 35, 17, 255]);
    }
}
