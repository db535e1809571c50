//! travlab-app: the desktop app (also started by the web build), the
//! command line, and the Rerun inspection.

pub mod bank;
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
pub mod colormap;
pub mod gui;
#[cfg(not(target_arch = "wasm32"))]
pub mod recording;
pub mod training;
