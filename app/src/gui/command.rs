//! What a panel asks the app to do. Panels draw from a read-only context
//! and push commands; the shell applies them once, at the end of the frame.

use std::path::PathBuf;

use travlab_core::sceneset::Role;

use crate::gui::jobs::registry::JobNews;
use crate::gui::shortcuts::Action;
use crate::gui::view::region::ScreenRegion;
use crate::gui::view::tools::Tools;
use crate::gui::workspace::DocId;
use crate::gui::workspace::document_io::PendingRecovery;

#[derive(Debug)]
pub enum Command {
    /// What a shortcut or the menu does.
    Action(Action),
    /// What a background job said since the last frame.
    Job(Box<JobNews>),
    /// A labelling tool swept this region of the viewport.
    Paint(ScreenRegion),
    /// The tool's button went up: the stroke is one undo step.
    EndStroke,
    /// Shows an open document.
    Activate(DocId),
    /// Closes a document (its unsaved labels autosaved first).
    Close(DocId),
    /// Opens a scene of the scene set in its role.
    OpenListed {
        path: PathBuf,
        role: Role,
    },
    /// Adds the active scene's saved labels to the scene set.
    AddToSet,
    /// Picks out points of the active scene; `frame` points the view at them.
    Highlight {
        indices: Vec<u32>,
        what: String,
        frame: bool,
    },
    ClearHighlight,
    /// The tools as the tools panel left them.
    SetTools(Box<Tools>),
    /// The `|margin|` accepted predictions pass, and whether they overwrite
    /// labelled points; an open preview follows.
    SetAccept {
        threshold: f32,
        overwrite: bool,
    },
    /// The grow brush's similarity threshold; the preview grows again.
    SetGrowThreshold(f32),
    /// Train a new model (`false`) or fine-tune the current one (`true`)
    /// from the training panel's settings.
    StartTraining {
        fine_tune: bool,
    },
    PauseTraining(bool),
    CancelTraining,
    /// Pick the scene set the training panel trains on.
    ChooseTrainingSet,
    /// Open the training panel (the status bar's link to a run).
    OpenTraining,
    ToggleMessageLog,
    /// Pick the folder of the model that runs.
    ChooseModelDir,
    SetPointSize(f32),
    /// Send the open scene to a viewer: spawn one (`None`) or connect.
    SendToRerun {
        url: Option<String>,
    },
    StopRerun,
    /// Takes message `i` out of the toasts.
    DismissToast(usize),
    ClearMessages,
    /// The user's answer to the offered autosave.
    Recover(PendingRecovery),
    DiscardRecovery(PendingRecovery),
    /// Saves a model the page holds as its two files (a browser's download).
    DownloadModel(travlab_core::train::ModelFiles),
    Info(String),
    Error(String),
}

/// The commands of one frame, in the order they were given.
#[derive(Default)]
pub struct Commands(Vec<Command>);

impl Commands {
    pub fn push(&mut self, command: Command) {
        self.0.push(command);
    }

    pub fn take(&mut self) -> Vec<Command> {
        std::mem::take(&mut self.0)
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// For tests of a panel alone: what it asked for.
    pub fn as_slice(&self) -> &[Command] {
        &self.0
    }
}
