//! A simulated annotator: on scans with ground truth it brushes evident
//! strokes where a strategy says, so that the strokes (and labelled
//! points) an annotator needs to reach a given mIoU can be measured
//! without a person. Each scan is cut into sectors around its centre: the
//! annotator works on the even ones, the odd ones are scored
//! (`app/docs/experiments/real-scan.md`'s split).
//!
//! The command line (`travlab simulate`) fine-tunes the model between
//! rounds and scores it; this module holds what the annotator does.

mod scan;
mod split;
mod strategy;
mod stroke;

pub use scan::{Brushed, Scan};
pub use split::{centre_xy, sector_of, work_part};
pub use strategy::Strategy;
pub use stroke::{STROKE_RADIUS_M, paint};
