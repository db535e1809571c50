//! travlab-core: scenes, their file formats, scene sets and synthetic
//! off-road scenes. No UI, no logging sinks, no filesystem assumptions beyond
//! the convenience functions that take a path; everything parses from bytes,
//! so it runs in a browser too.
//!
//! ```
//! use travlab_core::io::ply::{read_ply, write_ply};
//! use travlab_core::{Label, Scene};
//!
//! let mut scene = Scene::from_positions(vec![[0.0, 0.0, 0.0], [1.0, 2.0, 0.5]]);
//! scene.labels[1] = Label::Negative;
//! let mut bytes = Vec::new();
//! write_ply(&scene, &[], &mut bytes).unwrap();
//! let (back, info) = read_ply(&bytes).unwrap();
//! assert_eq!(back, scene);
//! assert_eq!(info.encoding, "binary_little_endian");
//! assert_eq!(back.label_counts(), [1, 0, 1]);
//! ```

pub mod accept;
pub mod bank;
pub mod baseline;
pub mod bootstrap;
pub mod classmap;
pub mod describe;
pub mod fewshot;
pub mod gauss;
pub mod grow;
pub mod infer;
pub mod io;
pub mod label_next;
pub mod loss;
pub mod metrics;
pub mod model;
pub mod morton;
pub mod product;
pub mod projection;
pub mod scene;
pub mod sceneset;
pub mod sequence;
pub mod simulate;
pub mod spacing;
pub mod spatial;
pub mod synth;
pub mod train;

pub use classmap::ClassMap;
pub use io::{IoError, SceneFile};
pub use scene::{Label, Role, Scene};
pub use sceneset::SceneSet;
