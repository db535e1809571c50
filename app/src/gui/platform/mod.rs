//! What differs between the desktop and the browser: where jobs run (a
//! thread, a web worker), the clock, file dialogs, saving and autosaving,
//! dropped and fetched files, the window, the link to Rerun. The only
//! place in the GUI that names a target; the rest asks [`CAPS`] what this
//! platform can do.

mod types;
pub use types::{
    Caps, Control, FromWorker, Inbox, Incoming, Post, Serve, ToWorker, decode, encode,
};

#[cfg(not(target_arch = "wasm32"))]
mod native;
#[cfg(not(target_arch = "wasm32"))]
pub use native::*;
#[cfg(not(target_arch = "wasm32"))]
mod rerun_link;
#[cfg(not(target_arch = "wasm32"))]
pub use rerun_link::RerunLink;

#[cfg(target_arch = "wasm32")]
mod web;
#[cfg(target_arch = "wasm32")]
pub use web::*;
#[cfg(target_arch = "wasm32")]
mod web_folder;
#[cfg(target_arch = "wasm32")]
mod web_store;
#[cfg(target_arch = "wasm32")]
pub use web_folder::{is_dropped_folder, listen_for_folder_drops, pick_folder_to, read_listed};
