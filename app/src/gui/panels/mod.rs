//! Panels that own their state: each draws from a [`context::PanelCtx`]
//! and says what it wants done as commands, so it can be built and tested
//! on its own.

pub mod context;
pub mod label_next;
pub mod proxy_inspector;
pub mod status_bar;
pub mod tools;
pub mod training;
