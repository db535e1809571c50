//! The grow brush's state: the points under the brush are seeds; the
//! connected points whose embeddings are like theirs are previewed, then
//! painted as one undoable stroke (`grow_brush.rs`).

use travlab_core::spatial::Tree;

use crate::gui::workspace::{DocId, Workspace};

/// The seeds being brushed, the preview, and the neighbour index it grows over.
pub struct GrowState {
    /// Points under the brush in the stroke in progress.
    pub seeds: Vec<u32>,
    /// A grown point's embedding has at least this cosine to the seeds' mean.
    pub min_cosine: f32,
    pub preview: Option<GrowPreview>,
    /// The k-d tree and neighbour step of one document's points.
    pub(crate) index: Option<GrowIndex>,
}

/// The neighbour index the grow brush walks, for one document.
pub(crate) struct GrowIndex {
    pub doc: DocId,
    pub tree: Tree,
    pub step_m: f32,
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
    pub(crate) fn retain(&mut self, workspace: &Workspace) {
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
