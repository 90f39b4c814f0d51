//! Inference on a recording: the pipeline (exact and streaming ranges, then the core's
//! stages), the parameters a model records, the `fbm-model/1` document and its comparison.

pub mod check;
pub mod document;
pub mod exact;
pub mod keypoints;
pub mod linkage;
pub mod method;
pub mod motion;
pub mod pipeline;
pub mod run;
pub mod settings;
pub mod subject;
