//! Accepting the model's predictions: previewing the points it is sure of,
//! following the threshold live, and painting them as one stroke.

use travlab_core::accept::{confident, default_threshold};
use travlab_core::scene::Label;

use crate::gui::shell::TravlabApp;
use crate::gui::view::accept::AcceptPreview;
use crate::gui::workspace::history::Stroke;

impl TravlabApp {
    /// Previews the active scene's confident predictions at the threshold.
    pub fn preview_accept(&mut self) {
        let Some(doc) = self.workspace.active() else {
            return;
        };
        let d = &self.workspace[doc];
        let Some(pred) = d.prediction.as_ref().filter(|p| p.len() == d.scene.len()) else {
            self.info("accepting predictions needs the model's run on this scene (Ctrl+R)");
            return;
        };
        let Some(threshold) = self
            .view
            .accept
            .threshold
            .or_else(|| default_threshold(&pred.margin))
        else {
            self.info("the prediction has no margins to accept");
            return;
        };
        self.view.accept.threshold = Some(threshold);
        let confident = confident(
            &pred.margin,
            &d.scene.labels,
            threshold,
            self.view.accept.overwrite,
        );
        let what = format!(
            "accept preview: {} points at |margin| > {threshold:.3}, {} traversable and {} not (Enter accepts them, Esc cancels)",
            confident.len(),
            confident.positive.len(),
            confident.negative.len(),
        );
        let mut shown: Vec<u32> = confident
            .positive
            .iter()
            .chain(&confident.negative)
            .copied()
            .collect();
        shown.sort_unstable();
        self.view.accept.preview = Some(AcceptPreview {
            doc,
            prediction_rev: d.prediction_rev,
            confident,
        });
        self.highlight(shown, what, false);
        self.recolor_all();
    }

    /// A new threshold, and whether labelled points are overwritten; an
    /// open preview follows them.
    pub fn set_accept(&mut self, threshold: f32, overwrite: bool) {
        self.view.accept.threshold = Some(threshold.max(0.0));
        self.view.accept.overwrite = overwrite;
        if self.view.accept.preview.is_some() {
            self.preview_accept();
        }
    }

    /// Paints the preview's points with their predicted labels, as one
    /// stroke (Ctrl+Z takes it back whole).
    pub fn apply_accept(&mut self) {
        let Some(preview) = self.view.accept.preview.take() else {
            return;
        };
        self.clear_highlight();
        let overwrite = self.view.accept.overwrite;
        let Some(doc) = self.workspace.get_mut(preview.doc) else {
            return;
        };
        let take = |old: Label| overwrite || old == Label::Unlabeled;
        let mut stroke = Stroke::default();
        let labels = &mut doc.scene.labels;
        let c = &preview.confident;
        let positive = stroke.paint(labels, &c.positive, Label::Positive, take);
        let negative = stroke.paint(labels, &c.negative, Label::Negative, take);
        doc.commit(stroke);
        self.recolor_all();
        self.refresh_counts();
        self.info(format!(
            "accepted {} predictions: {positive} traversable, {negative} not (Ctrl+Z undoes)",
            positive + negative
        ));
    }

    pub fn cancel_accept(&mut self) {
        if self.view.accept.preview.take().is_some() {
            self.clear_highlight();
            self.recolor_all();
        }
    }

    /// A new prediction of `doc`: its open preview is made again from it.
    pub(crate) fn prediction_arrived_for_accept(&mut self, doc: crate::gui::workspace::DocId) {
        if self.view.accept.preview_of(doc).is_some() && self.workspace.active() == Some(doc) {
            self.preview_accept();
        }
    }
}
