//! What a model is used for, once inferred (the last step of the data flow in
//! [`crate::prepare`]): the joint centres of the recording ([`joints`]), the skeleton's
//! exports (JSON, joint TRC, BVH: [`export`]), smoothing at each marker's cut-off
//! ([`smooth`]), artefacts found and repaired ([`artefacts`]) and gap filling ([`fill`]).

pub mod artefacts;
pub mod export;
pub mod fill;
pub mod joints;
pub mod label;
pub mod smooth;
