//! What a training run needs beside the trainer, for the command line and
//! the app's training panel alike: the configuration file laid over a
//! model's, the scenes at one spacing, the run's folder, the evaluation.

pub mod config;
pub mod data;
pub mod eval;
pub mod folder;
pub mod start;
pub mod steps;
