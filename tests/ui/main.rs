//! The egui panel, the timeline and the what-if section, driven by egui_kittest.
//!
//! One test binary per layer (as cargo's own testsuite does): one link
//! instead of one per file.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

#[path = "../common/mod.rs"]
mod common;

mod first_run;
mod fonts;
mod harness;
mod panel;
mod panel_numbers_and_messages;
mod params_spec;
mod scene_editor;
mod sweep_section;
mod timeline_and_whatif;
