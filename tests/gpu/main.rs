//! The renderer on a GPU (lavapipe/llvmpipe in CI): golden images, the app's
//! offscreen drawing, the GL backend, the look, the colour range, recordings,
//! and the WGSL shaders against their Rust twins (naga, no GPU).
//!
//! One test binary per layer (as cargo's own testsuite does): one link
//! instead of one per file.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

#[path = "../common/mod.rs"]
mod common;

mod app;
mod colour_range;
mod gl_backend;
mod golden;
mod look;
mod recording;
mod shaders;
