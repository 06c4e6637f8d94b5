//! File formats.

pub mod gif;
pub mod mp4;
pub mod png;
