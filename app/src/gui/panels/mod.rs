//! Panels that own their state: each draws from a [`context::PanelCtx`]
//! and says what it wants done as commands, so it can be built and tested
//! on its own.

pub mod context;
pub mod label_next;
pub mod menu_bar;
pub mod messages;
pub mod news;
pub mod proxy_inspector;
pub mod recovery;
pub mod scenes;
pub mod status_bar;
pub mod tools;
pub mod training;

use label_next::LabelNext;
use menu_bar::MenuBar;
use messages::{MessageLog, Toasts};
use proxy_inspector::ProxyInspector;
use recovery::RecoveryPanel;
use scenes::ScenesPanel;
use status_bar::StatusBar;
use tools::ToolsPanel;
use training::TrainPanel;

/// The panels' own state.
#[derive(Default)]
pub struct Panels {
    pub training: TrainPanel,
    pub proxies: ProxyInspector,
    pub label_next: LabelNext,
    /// Points shown and label counts, kept until labels or the band change:
    /// counting 4M points every frame would cost the frame.
    pub status_bar: StatusBar,
    pub(crate) tools_panel: ToolsPanel,
    pub(crate) scenes_panel: ScenesPanel,
    pub menu_bar: MenuBar,
    pub message_log: MessageLog,
    pub(crate) recovery: RecoveryPanel,
    pub(crate) toasts: Toasts,
    pub show_help: bool,
}
