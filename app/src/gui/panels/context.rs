//! What a panel may read: the open documents, the model and its jobs.

use super::super::predict::ModelRunner;
use super::super::workspace::Workspace;

pub struct PanelCtx<'a> {
    pub workspace: &'a Workspace,
    /// The model folder, the prediction in flight and the last bank.
    pub model: &'a ModelRunner,
    /// The training set's support scenes that are open, and how many of
    /// them have unsaved labels.
    pub support_on_screen: (usize, usize),
}
