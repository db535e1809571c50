//! The open documents, each under an id that is never reused, and which
//! one is active. Whatever a panel keeps about a document it keys by the
//! id, so a closed document's views simply stop matching.

pub mod document;
pub mod document_io;
pub mod folder;
pub mod history;
pub mod label_text;
pub mod scene_list;
pub mod sequence;

use std::ops::{Index, IndexMut};
use std::path::Path;

use document::Document;

/// An open document's id: its own until the app exits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DocId(u64);

/// A document with its id, in the order the documents were opened.
pub struct OpenDocument {
    pub id: DocId,
    pub doc: Document,
}

#[derive(Default)]
pub struct Workspace {
    /// The folder of scans being walked, if one was opened.
    pub sequence: Option<sequence::Sequence>,
    /// The files of a browser's folder being read, and what for.
    pub reads: folder::Reads,
    docs: Vec<OpenDocument>,
    next_id: u64,
    active: Option<DocId>,
}

impl Workspace {
    /// Adds `doc` after the others; it is not made active.
    pub fn add(&mut self, doc: Document) -> DocId {
        let id = DocId(self.next_id);
        self.next_id += 1;
        self.docs.push(OpenDocument { id, doc });
        id
    }

    /// Removes `id`; the active document, if it was that one, becomes the
    /// one in its place (or the last), as a tab bar does.
    pub fn remove(&mut self, id: DocId) -> Option<Document> {
        let at = self.position(id)?;
        let gone = self.docs.remove(at).doc;
        if self.active == Some(id) {
            self.active = self
                .docs
                .get(at.min(self.docs.len().saturating_sub(1)))
                .map(|d| d.id);
        }
        Some(gone)
    }

    pub fn get(&self, id: DocId) -> Option<&Document> {
        self.docs.iter().find(|d| d.id == id).map(|d| &d.doc)
    }

    pub fn get_mut(&mut self, id: DocId) -> Option<&mut Document> {
        self.docs
            .iter_mut()
            .find(|d| d.id == id)
            .map(|d| &mut d.doc)
    }

    pub fn contains(&self, id: DocId) -> bool {
        self.position(id).is_some()
    }

    pub fn active(&self) -> Option<DocId> {
        self.active
    }

    /// Makes `id` active, if it is open.
    pub fn set_active(&mut self, id: DocId) {
        if self.contains(id) {
            self.active = Some(id);
        }
    }

    pub fn active_doc(&self) -> Option<&Document> {
        self.get(self.active?)
    }

    pub fn active_doc_mut(&mut self) -> Option<&mut Document> {
        self.get_mut(self.active?)
    }

    pub fn iter(&self) -> impl Iterator<Item = (DocId, &Document)> {
        self.docs.iter().map(|d| (d.id, &d.doc))
    }

    pub fn iter_mut(&mut self) -> impl Iterator<Item = &mut Document> {
        self.docs.iter_mut().map(|d| &mut d.doc)
    }

    pub fn len(&self) -> usize {
        self.docs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.docs.is_empty()
    }

    /// Where `id` stands in the open order.
    pub fn position(&self, id: DocId) -> Option<usize> {
        self.docs.iter().position(|d| d.id == id)
    }

    /// The id of the document at `position` in the open order.
    pub fn id_at(&self, position: usize) -> Option<DocId> {
        self.docs.get(position).map(|d| d.id)
    }

    /// The active document's place in the open order.
    pub fn active_index(&self) -> Option<usize> {
        self.position(self.active?)
    }

    /// The open document of the scan at `path`.
    pub fn find_source(&self, path: &Path) -> Option<DocId> {
        self.docs
            .iter()
            .find(|d| d.doc.source == path)
            .map(|d| d.id)
    }

    /// The document after (or before) `id` in the open order, round the end.
    pub fn step_from(&self, id: DocId, forward: bool) -> Option<DocId> {
        let n = self.docs.len();
        let at = self.position(id)?;
        let next = if forward {
            (at + 1) % n
        } else {
            (at + n - 1) % n
        };
        self.id_at(next)
    }
}

/// For an id known to be open (just taken from the workspace): a closed
/// one is a bug of the caller, not a user's doing.
impl Index<DocId> for Workspace {
    type Output = Document;
    fn index(&self, id: DocId) -> &Document {
        self.get(id).expect("an open document's id")
    }
}

impl IndexMut<DocId> for Workspace {
    fn index_mut(&mut self, id: DocId) -> &mut Document {
        self.get_mut(id).expect("an open document's id")
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use travlab_core::Scene;

    use super::*;

    fn doc(name: &str) -> Document {
        Document::new(
            PathBuf::from(name),
            Scene::from_positions(vec![[0.0; 3]]),
            None,
        )
    }

    #[test]
    fn ids_are_never_reused_and_closing_moves_the_active_one_along() {
        let mut ws = Workspace::default();
        let a = ws.add(doc("a.ply"));
        let b = ws.add(doc("b.ply"));
        let c = ws.add(doc("c.ply"));
        ws.set_active(b);
        assert_eq!(ws.active_index(), Some(1));
        assert!(ws.remove(b).is_some());
        assert_eq!(ws.active(), Some(c), "the one in its place");
        let d = ws.add(doc("b.ply"));
        assert!(d != b && !ws.contains(b) && ws.get(b).is_none());
        assert_eq!(ws.find_source(Path::new("b.ply")), Some(d));
        assert_eq!(ws.step_from(a, false), Some(d));
        assert_eq!(ws.step_from(d, true), Some(a));
        ws.set_active(d);
        ws.remove(d);
        assert_eq!(ws.active(), Some(c), "the last, when the last closes");
        ws.remove(a);
        ws.remove(c);
        assert_eq!((ws.active(), ws.len()), (None, 0));
        ws.set_active(a);
        assert_eq!(ws.active(), None, "a closed id is not made active");
    }
}
