//! File formats.

pub mod png;
