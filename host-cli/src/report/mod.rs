//! What a person reads: the description of a recording (`fbm info`), the tree as text, and
//! the pictures of a model (SVG skeleton, HTML report) and the 3-D viewer (`view`).

pub mod hull;
pub mod info;
pub mod palette;
pub mod picture;
pub mod plot;
pub mod render;
pub mod tree;
pub mod view;
