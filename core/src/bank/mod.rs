//! The proxy bank: its proxies (`proxy`) and their class similarity as a
//! custom op (`similarity`), how healthy they are and the room a class's
//! points leave for distinct ones (`health`, `room`), and how empty
//! proxies are re-initialised from EM cluster centres of the support
//! embeddings (`em`, `reinit`). The fused inference bank stays with the
//! fused network (`model::fused`), whose dense layer and kernels it runs on.

pub mod em;
pub mod health;
pub mod proxy;
pub mod reinit;
pub mod room;
pub mod similarity;
