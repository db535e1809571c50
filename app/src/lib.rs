//! travlab-app: the command line (and, behind it, the desktop app and the
//! Rerun inspection).

pub mod cli;
