//! Accepting the model's confident predictions: the threshold, and the
//! points it would label, previewed in their would-be colours until the
//! annotator accepts them as one stroke (`shell/accept.rs`).

use eframe::egui::Color32;
use travlab_core::accept::Confident;

use crate::colormap::{NEGATIVE, POSITIVE};
use crate::gui::workspace::{DocId, Workspace};

#[derive(Default)]
pub struct AcceptState {
    /// The `|margin|` a point must pass; `None` until a first preview
    /// sets it from the prediction.
    pub threshold: Option<f32>,
    /// Whether labelled points take the prediction too (the brush's own
    /// overwrite is for the annotator's strokes, not the model's).
    pub overwrite: bool,
    /// A scan just reached in a sequence, whose prediction is previewed
    /// as suggestions when it arrives.
    pub suggest_for: Option<DocId>,
    pub preview: Option<AcceptPreview>,
}

/// Points a prediction would label, not yet written.
#[derive(Clone, Debug, PartialEq)]
pub struct AcceptPreview {
    pub doc: DocId,
    /// `Document::prediction_rev` of the prediction they come from.
    pub prediction_rev: u64,
    pub confident: Confident,
}

impl AcceptState {
    /// Lets go of a preview whose document closed.
    pub(crate) fn retain(&mut self, workspace: &Workspace) {
        if self
            .preview
            .as_ref()
            .is_some_and(|p| !workspace.contains(p.doc))
        {
            self.preview = None;
        }
    }

    /// The preview of `doc`, if it has one.
    pub fn preview_of(&self, doc: DocId) -> Option<&AcceptPreview> {
        self.preview.as_ref().filter(|p| p.doc == doc)
    }
}

/// A suggested label's colour: the label's, lightened, so that what is
/// suggested reads apart from what is painted.
pub fn suggested(c: Color32) -> [u8; 4] {
    let mix = |v: u8| ((v as u16 + 255) / 2) as u8;
    [mix(c.r()), mix(c.g()), mix(c.b()), 255]
}

/// `colors` with the preview's points in their suggested labels' colours.
pub fn with_preview(colors: &mut [[u8; 4]], preview: &AcceptPreview) {
    for (indices, c) in [
        (&preview.confident.positive, POSITIVE),
        (&preview.confident.negative, NEGATIVE),
    ] {
        for &i in indices {
            if let Some(v) = colors.get_mut(i as usize) {
                *v = suggested(c);
            }
        }
    }
}
