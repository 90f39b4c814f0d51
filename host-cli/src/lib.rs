//! Host side of FBM: file readers and writers, the exact (reference) pipeline, the
//! synthetic-rig generator, model files and scoring. The `fbm` binary is a thin CLI over it.

pub mod accuracy;
pub mod batch;
pub mod budget;
pub mod c3d;
pub mod c3d_write;
pub mod check;
pub mod csvfile;
pub mod docs;
pub mod eval;
pub mod exact;
pub mod info;
pub mod io;
pub mod model_json;
pub mod picture;
pub mod pipeline;
pub mod qemu;
pub mod recording;
pub mod stream;
pub mod synth;
pub mod trc;
