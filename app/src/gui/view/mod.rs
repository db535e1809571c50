//! What is drawn: the camera, the point renderer and the viewport, the
//! colour modes and their legends, the brush's screen index, what is
//! highlighted and grown, the tools.

pub mod accept;
pub mod camera;
pub mod colors;
pub mod grow;
pub mod highlight;
pub mod legend;
pub mod region;
pub mod renderer;
pub mod select;
pub mod tools;
pub mod viewport;
