//! What a person reads: the description of a recording (`fbm info`), the tree as text, and
//! the pictures of a model (SVG skeleton, HTML report).

pub mod info;
pub mod picture;
pub mod tree;
