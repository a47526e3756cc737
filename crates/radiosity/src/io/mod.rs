//! Files in and out: scene files, images, atomic writes.

pub mod atomic;
pub mod export;
pub mod image_file;
pub mod import;
pub mod input;
pub mod scene_file;
pub mod solution_file;
mod utf8;
