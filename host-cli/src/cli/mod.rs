//! The `fbm` command line: arguments and actions (binary only).

pub mod actions;
pub mod args;
