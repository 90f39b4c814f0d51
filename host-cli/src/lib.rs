//! The `fbm` library: everything the `fbm` command does, for other programs too. Data flow
//! in one direction: [`formats`] (a file read into a [`recording::Recording`]) → [`prepare`]
//! (cleaned, pooled) → [`infer`] (ranges, then the core's stages, then the model document;
//! then joints, smoothing and exports applied with it) → [`report`] (text and pictures) or
//! [`device`] (the same inference on a device over the wire); [`study`] measures the method
//! against ground truth. Errors are [`error::Error`]; long work reports to a
//! [`progress::Progress`]; nothing here draws on a terminal.

pub mod apply;
pub mod device;
pub mod error;
pub mod formats;
pub mod infer;
pub mod prepare;
pub mod progress;
pub mod recording;
pub mod report;
pub mod robust;
pub mod study;
