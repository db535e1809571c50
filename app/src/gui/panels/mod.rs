//! Panels that own their state: each draws from a [`context::PanelCtx`]
//! and says what it wants done as commands, so it can be built and tested
//! on its own.

pub mod context;
pub mod label_next;
pub mod menu_bar;
pub mod messages;
pub mod proxy_inspector;
pub mod recovery;
pub mod scenes;
pub mod status_bar;
pub mod tools;
pub mod training;
