//! Points picked out in the viewport (a proxy's members, a suggested
//! region, a grow preview): they keep their colours, the rest are dimmed,
//! and the view can frame them.

use crate::gui::workspace::DocId;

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
pub const MIN_FRAME_M: f32 = 8.0;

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
