//! The `fbm` library: everything the `fbm` command does, for other programs too. Data flow
//! in one direction: [`formats`] (a recording in) → [`infer`] (ranges, then the core's
//! stages, then the model document) → [`report`] (text and pictures) or [`device`] (the same
//! inference on a device over the wire); [`study`] measures the method against ground truth.

pub mod device;
pub mod error;
pub mod formats;
pub mod infer;
pub mod progress;
pub mod report;
pub mod robust;
pub mod study;
