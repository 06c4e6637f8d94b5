//! File formats.

pub mod gif;
pub mod png;
