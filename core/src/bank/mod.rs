//! The proxy bank: its proxies (`proxy`), how healthy they are and the
//! room a class's points leave for distinct ones (`health`, `room`), and
//! how empty proxies are re-initialised from EM cluster centres of the
//! support embeddings (`em`, `reinit`). The similarity op the loss runs on
//! the proxies lives with the network's ops (`model::ops`), and the fused
//! inference bank with the fused network (`model::fused`).

pub mod em;
pub mod health;
pub mod proxy;
pub mod reinit;
pub mod room;
