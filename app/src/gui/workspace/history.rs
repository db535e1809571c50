//! Undo and redo, stroke by stroke, without limit.
//!
//! A stroke keeps only the points it changed and their labels before it:
//! six bytes a changed point, never a copy of the scene.

use travlab_core::scene::Label;

/// One user action: a brush stroke (press to release), a lasso, a recovery.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stroke {
    pub indices: Vec<u32>,
    pub before: Vec<Label>,
    pub after: Vec<Label>,
}

impl Stroke {
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// Sets `labels[i] = label` for each of `indices` that `take` accepts
    /// and that changes, recording what was there.
    pub fn paint(
        &mut self,
        labels: &mut [Label],
        indices: &[u32],
        label: Label,
        take: impl Fn(Label) -> bool,
    ) -> usize {
        let mut changed = 0;
        for &i in indices {
            let old = labels[i as usize];
            if old != label && take(old) {
                labels[i as usize] = label;
                self.indices.push(i);
                self.before.push(old);
                self.after.push(label);
                changed += 1;
            }
        }
        changed
    }

    /// A point changed twice in one stroke must end on its first `before`
    /// when undone and on its last `after` when redone.
    fn undo(&self, labels: &mut [Label]) {
        for (&i, &l) in self.indices.iter().zip(&self.before).rev() {
            labels[i as usize] = l;
        }
    }

    fn redo(&self, labels: &mut [Label]) {
        for (&i, &l) in self.indices.iter().zip(&self.after) {
            labels[i as usize] = l;
        }
    }

    fn memory_bytes(&self) -> usize {
        self.indices.capacity() * 4 + self.before.capacity() + self.after.capacity()
    }
}

/// Strokes done and undone. A new stroke clears the redo list.
#[derive(Clone, Debug, Default)]
pub struct History {
    done: Vec<Stroke>,
    undone: Vec<Stroke>,
}

impl History {
    pub fn push(&mut self, stroke: Stroke) {
        if !stroke.is_empty() {
            self.done.push(stroke);
            self.undone.clear();
        }
    }

    /// Undoes the last stroke; the indices it touched, or `None` if none.
    pub fn undo(&mut self, labels: &mut [Label]) -> Option<&Stroke> {
        let stroke = self.done.pop()?;
        stroke.undo(labels);
        self.undone.push(stroke);
        self.undone.last()
    }

    pub fn redo(&mut self, labels: &mut [Label]) -> Option<&Stroke> {
        let stroke = self.undone.pop()?;
        stroke.redo(labels);
        self.done.push(stroke);
        self.done.last()
    }

    pub fn can_undo(&self) -> bool {
        !self.done.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.undone.is_empty()
    }

    /// Strokes that can be undone.
    pub fn depth(&self) -> usize {
        self.done.len()
    }

    pub fn memory_bytes(&self) -> usize {
        self.done
            .iter()
            .chain(&self.undone)
            .map(Stroke::memory_bytes)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Label::*;

    #[test]
    fn undo_and_redo_walk_the_strokes() {
        let mut labels = vec![Unlabeled; 6];
        let mut history = History::default();
        let mut a = Stroke::default();
        assert_eq!(a.paint(&mut labels, &[0, 1, 2], Positive, |_| true), 3);
        history.push(a);
        let mut b = Stroke::default();
        // Overwrite off: only unlabelled points.
        assert_eq!(
            b.paint(&mut labels, &[2, 3], Negative, |l| l == Unlabeled),
            1
        );
        history.push(b);
        let mut c = Stroke::default();
        // Point 3 is negative already: not a change.
        assert_eq!(c.paint(&mut labels, &[1, 3, 5], Negative, |_| true), 2);
        history.push(c);
        let after_c = vec![Positive, Negative, Positive, Negative, Unlabeled, Negative];
        assert_eq!(labels, after_c);

        history.undo(&mut labels).unwrap();
        assert_eq!(
            labels,
            [Positive, Positive, Positive, Negative, Unlabeled, Unlabeled]
        );
        history.undo(&mut labels).unwrap();
        history.undo(&mut labels).unwrap();
        assert_eq!(labels, vec![Unlabeled; 6]);
        assert!(history.undo(&mut labels).is_none());
        for _ in 0..3 {
            history.redo(&mut labels).unwrap();
        }
        assert_eq!(labels, after_c);
        assert!(history.redo(&mut labels).is_none());
    }

    #[test]
    fn a_new_stroke_clears_redo_and_empty_strokes_are_dropped() {
        let mut labels = vec![Unlabeled; 3];
        let mut history = History::default();
        let mut a = Stroke::default();
        a.paint(&mut labels, &[0], Positive, |_| true);
        history.push(a);
        history.undo(&mut labels);
        assert!(history.can_redo());
        let mut b = Stroke::default();
        b.paint(&mut labels, &[1], Negative, |_| true);
        history.push(b);
        assert!(!history.can_redo());
        history.push(Stroke::default());
        assert_eq!(history.depth(), 1);
    }

    #[test]
    fn a_point_changed_twice_in_a_stroke_undoes_to_its_first_label() {
        let mut labels = vec![Negative; 2];
        let mut history = History::default();
        let mut s = Stroke::default();
        s.paint(&mut labels, &[0], Unlabeled, |_| true);
        s.paint(&mut labels, &[0, 1], Positive, |_| true);
        history.push(s);
        history.undo(&mut labels);
        assert_eq!(labels, vec![Negative; 2]);
        history.redo(&mut labels);
        assert_eq!(labels, vec![Positive; 2]);
    }

    #[test]
    fn memory_is_per_changed_point() {
        let mut labels = vec![Unlabeled; 1_000_000];
        let mut history = History::default();
        let mut s = Stroke::default();
        let idx: Vec<u32> = (0..1000).collect();
        s.paint(&mut labels, &idx, Positive, |_| true);
        history.push(s);
        assert!(
            history.memory_bytes() < 16 * 1000,
            "{}",
            history.memory_bytes()
        );
    }
}
