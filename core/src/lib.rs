//! travlab-core: scenes, their file formats, scene sets and synthetic
//! off-road scenes. No UI, no logging sinks, no filesystem assumptions beyond
//! the convenience functions that take a path; everything parses from bytes,
//! so it runs in a browser too.

pub mod classmap;
pub mod describe;
pub mod io;
pub mod morton;
pub mod scene;
pub mod sceneset;
pub mod synth;

pub use classmap::ClassMap;
pub use io::{IoError, SceneFile};
pub use scene::{Label, Scene};
pub use sceneset::{Role, SceneSet};
