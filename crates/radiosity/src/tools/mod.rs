//! Tools around the engine rather than stages of it: comparing two images, benchmarking the
//! pipeline stage by stage, and drawing false-colour figures with a labelled colour bar.

pub mod bench;
pub mod compare;
pub mod grid_image;
pub mod legend;
