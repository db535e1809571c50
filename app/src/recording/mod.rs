//! Inspection in Rerun (native only; core knows nothing of it): where a
//! recording goes ([`SinkArgs`]), a scene and its views ([`SceneViews`]),
//! the proxy bank ([`log_bank`]), training curves ([`TrainingLog`]) and
//! the layout a recording opens in ([`blueprint`]).
//!
//! Entities:
//! - `scene/NAME/{labels,truth,s,t,T,margin,proxy}`: one `Points3D` per view;
//!   positions are sent once per entity, later updates send colours or
//!   class ids only; `t`, `T` and `margin` carry their values too;
//! - `bank/proxies` (a PCA projection of the unit proxies), `bank/occupancy`;
//! - `health/...`, `loss/...`, `train/...`: scalars on the `step` timeline.

mod bank;
mod blueprint;
mod palette;
mod scene;
mod sinks;
mod training;

pub use crate::bank::{BankView, Occupancy};
pub use bank::{log_bank, log_health};
pub use blueprint::{Layout, blueprint};
pub use scene::{LabelsAre, SceneViews, Timing, scene_name, scene_root};
pub use sinks::{APP_ID, Opened, SPAWN_PORT, SinkArgs, open};
pub use training::TrainingLog;
