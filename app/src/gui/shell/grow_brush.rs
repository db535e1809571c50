//! The grow brush at work: previewing what grows from the seeds, growing
//! again at another threshold, painting the preview as one stroke.

use travlab_core::grow::Grow;
use travlab_core::spacing::point_spacing_m;
use travlab_core::spatial::tree;

use crate::gui::shell::TravlabApp;
use crate::gui::view::grow::{GrowIndex, GrowPreview};
use crate::gui::workspace::history::Stroke;

impl TravlabApp {
    /// Grows from the seeds just brushed and shows the result.
    pub(crate) fn preview_grow(&mut self) {
        let mut seeds = std::mem::take(&mut self.view.grow.seeds);
        seeds.sort_unstable();
        seeds.dedup();
        let Some(doc) = self.workspace.active() else {
            return;
        };
        self.view.grow.preview = Some(GrowPreview {
            doc,
            seeds,
            indices: Vec::new(),
        });
        self.regrow();
    }

    /// Recomputes the preview (after the threshold changed).
    pub fn regrow(&mut self) {
        let Some(preview) = self.view.grow.preview.take() else {
            return;
        };
        let doc = preview.doc;
        let Some(d) = self.workspace.get(doc) else {
            return;
        };
        let Some(pred) = d.prediction.as_ref().filter(|p| {
            p.embedding_dim > 0 && p.embedding.len() == d.scene.len() * p.embedding_dim
        }) else {
            self.info(
                "the grow brush needs the model's embeddings of this scene: run the model (Ctrl+R)",
            );
            return;
        };
        if self.view.grow.index.as_ref().is_none_or(|g| g.doc != doc) {
            let positions = &d.scene.positions_m;
            // Neighbours up to the median distance to a point's 16th: the
            // scan's own spacing, so gaps between objects are not crossed.
            let step = point_spacing_m(positions).max(1e-3);
            self.view.grow.index = Some(GrowIndex {
                doc,
                tree: tree(positions),
                step_m: step,
            });
        }
        let GrowIndex { tree, step_m, .. } = self.view.grow.index.as_ref().expect("just built");
        let band = self.view.tools.band();
        let tools = self.view.tools.clone();
        let (positions, labels) = (&d.scene.positions_m, &d.scene.labels);
        let allowed = |i: usize| {
            band.is_none_or(|(lo, hi)| (lo..=hi).contains(&positions[i][2]))
                && tools.takes(labels[i])
        };
        let grow = Grow {
            positions,
            tree,
            embedding: &pred.embedding,
            dim: pred.embedding_dim,
            step_m: *step_m,
        };
        let indices = grow.select(&preview.seeds, self.view.grow.min_cosine, allowed);
        let what = format!(
            "grow preview: {} points (Enter paints them {}, Esc cancels)",
            indices.len(),
            self.view.tools.paint.name()
        );
        self.highlight(indices.clone(), what, false);
        self.view.grow.preview = Some(GrowPreview { indices, ..preview });
    }

    /// Paints the preview as one stroke.
    pub fn apply_grow(&mut self) {
        let Some(preview) = self.view.grow.preview.take() else {
            return;
        };
        self.clear_highlight();
        let tools = self.view.tools.clone();
        let Some(doc) = self.workspace.get_mut(preview.doc) else {
            return;
        };
        let mut stroke = Stroke::default();
        let changed = stroke.paint(
            &mut doc.scene.labels,
            &preview.indices,
            tools.paint.label(),
            |old| tools.takes(old),
        );
        doc.commit(stroke);
        self.recolor_all();
        self.refresh_counts();
        self.info(format!(
            "grow: {changed} points painted {}",
            tools.paint.name()
        ));
    }

    pub fn cancel_grow(&mut self) {
        self.view.grow.seeds.clear();
        if self.view.grow.preview.take().is_some() {
            self.clear_highlight();
        }
    }
}
