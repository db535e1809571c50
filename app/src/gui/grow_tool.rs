//! The grow brush: the points under the brush are seeds; the connected
//! points whose embeddings are like theirs are previewed, then painted as
//! one undoable stroke.

use eframe::egui;
use travlab_core::grow::Grow;
use travlab_core::spacing::point_spacing_m;
use travlab_core::spatial::{Tree, tree};

use super::app::TravlabApp;
use super::history::Stroke;
use super::workspace::{DocId, Workspace};

/// The seeds being brushed, the preview, and the neighbour index it grows over.
pub struct GrowState {
    /// Points under the brush in the stroke in progress.
    pub seeds: Vec<u32>,
    /// A grown point's embedding has at least this cosine to the seeds' mean.
    pub min_cosine: f32,
    pub preview: Option<GrowPreview>,
    /// The k-d tree and neighbour step of one document's points.
    index: Option<GrowIndex>,
}

/// The neighbour index the grow brush walks, for one document.
struct GrowIndex {
    doc: DocId,
    tree: Tree,
    step_m: f32,
}

impl Default for GrowState {
    fn default() -> GrowState {
        GrowState {
            seeds: Vec::new(),
            min_cosine: 0.8,
            preview: None,
            index: None,
        }
    }
}

impl GrowState {
    /// Lets go of what belongs to a closed document (its k-d tree is the
    /// size of its scene).
    pub(super) fn retain(&mut self, workspace: &Workspace) {
        if self
            .index
            .as_ref()
            .is_some_and(|g| !workspace.contains(g.doc))
        {
            self.index = None;
        }
        if self
            .preview
            .as_ref()
            .is_some_and(|p| !workspace.contains(p.doc))
        {
            self.preview = None;
        }
    }
}

/// Points grown from seeds, not yet applied.
#[derive(Clone, Debug, PartialEq)]
pub struct GrowPreview {
    pub doc: DocId,
    pub seeds: Vec<u32>,
    pub indices: Vec<u32>,
}

impl TravlabApp {
    /// Grows from the seeds just brushed and shows the result.
    pub(super) fn preview_grow(&mut self) {
        let mut seeds = std::mem::take(&mut self.grow.seeds);
        seeds.sort_unstable();
        seeds.dedup();
        let Some(doc) = self.workspace.active() else {
            return;
        };
        self.grow.preview = Some(GrowPreview {
            doc,
            seeds,
            indices: Vec::new(),
        });
        self.regrow();
    }

    /// Recomputes the preview (after the threshold changed).
    pub fn regrow(&mut self) {
        let Some(preview) = self.grow.preview.take() else {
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
        if self.grow.index.as_ref().is_none_or(|g| g.doc != doc) {
            let positions = &d.scene.positions_m;
            // Neighbours up to the median distance to a point's 16th: the
            // scan's own spacing, so gaps between objects are not crossed.
            let step = point_spacing_m(positions).max(1e-3);
            self.grow.index = Some(GrowIndex {
                doc,
                tree: tree(positions),
                step_m: step,
            });
        }
        let GrowIndex { tree, step_m, .. } = self.grow.index.as_ref().expect("just built");
        let band = self.tools.band();
        let tools = self.tools.clone();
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
        let indices = grow.select(&preview.seeds, self.grow.min_cosine, allowed);
        let what = format!(
            "grow preview: {} points (Enter paints them {}, Esc cancels)",
            indices.len(),
            self.tools.paint.name()
        );
        self.highlight(indices.clone(), what, false);
        self.grow.preview = Some(GrowPreview { indices, ..preview });
    }

    /// Paints the preview as one stroke.
    pub fn apply_grow(&mut self) {
        let Some(preview) = self.grow.preview.take() else {
            return;
        };
        self.clear_highlight();
        let tools = self.tools.clone();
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
        self.grow.seeds.clear();
        if self.grow.preview.take().is_some() {
            self.clear_highlight();
        }
    }

    /// The grow brush's settings, under the tools.
    pub(super) fn grow_ui(&mut self, ui: &mut egui::Ui) {
        ui.label("Grow: brush seeds; connected points with embeddings like theirs are previewed.");
        let mut c = self.grow.min_cosine;
        let changed = ui
            .add(egui::Slider::new(&mut c, 0.5..=1.0).text("similarity at least (cosine)"))
            .changed();
        self.grow.min_cosine = c;
        if changed {
            self.regrow();
        }
        let count = self.grow.preview.as_ref().map(|p| p.indices.len());
        ui.horizontal(|ui| {
            if ui
                .add_enabled(count.is_some(), egui::Button::new("Apply (Enter)"))
                .clicked()
            {
                self.apply_grow();
            }
            if ui
                .add_enabled(count.is_some(), egui::Button::new("Cancel (Esc)"))
                .clicked()
            {
                self.cancel_grow();
            }
        });
        if let Some(n) = count {
            ui.label(format!("{n} points in the preview"));
        }
    }
}
