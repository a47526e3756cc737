//! Files in and out: scene files, images, atomic writes.

pub mod atomic;
pub mod image_file;
pub mod scene_file;
