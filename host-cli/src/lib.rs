//! Host side of FBM.
