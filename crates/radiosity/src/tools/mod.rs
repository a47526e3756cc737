//! Tools around the engine rather than stages of it: comparing two images, and benchmarking
//! the pipeline stage by stage.

pub mod bench;
pub mod compare;
