//! What a panel may read: the open documents, the model and its jobs, the
//! tools, the messages.

use crate::gui::jobs::predict_runner::ModelRunner;
use crate::gui::jobs::train_run::TrainRun;
use crate::gui::messages::Message;
use crate::gui::view::accept::AcceptState;
use crate::gui::view::colors::ColorMode;
use crate::gui::view::grow::GrowState;
use crate::gui::view::highlight::Highlight;
use crate::gui::view::tools::Tools;
use crate::gui::workspace::Workspace;
use crate::gui::workspace::scene_list::SceneList;

pub struct PanelCtx<'a> {
    pub workspace: &'a Workspace,
    /// The model folder, the prediction in flight and the last bank.
    pub model: &'a ModelRunner,
    /// The training run, in flight or ended.
    pub training_run: Option<&'a TrainRun>,
    /// The open scene set and its label counts.
    pub scene_list: Option<&'a SceneList>,
    pub tools: &'a Tools,
    pub grow: &'a GrowState,
    pub accept: &'a AcceptState,
    pub color_mode: ColorMode,
    /// The active scene's highlight.
    pub highlight: Option<&'a Highlight>,
    pub messages: &'a [Message],
    /// Whether the message log is open (its button is lit).
    pub message_log_open: bool,
    /// Points in the stroke being painted.
    pub stroke_len: usize,
    /// What the last brush selection took, in milliseconds.
    pub last_select_ms: f32,
    pub point_size_px: f32,
    /// Whether the open scene is being sent to a Rerun viewer.
    pub rerun_live: bool,
    /// The training set's support scenes that are open, and how many of
    /// them have unsaved labels.
    pub support_on_screen: (usize, usize),
}
