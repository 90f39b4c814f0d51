//! Measuring the method: synthetic rigs with ground truth, truth label maps of real
//! recordings, scores (ARI, tree edges), accuracy sweeps that write `docs/`, folder batches.

pub mod accuracy;
pub mod applications;
pub mod artefacts;
pub mod batch;
pub mod bones;
pub mod eval;
pub mod fill;
pub mod joints;
pub mod label;
pub mod robustness;
pub mod suite;
pub mod sweep;
pub mod synth;
pub mod truth;
