//! The binary end to end: simulate, render, sweep, figures, report, the files it
//! writes, hostile input and the fuzzers.
//!
//! One test binary per layer (as cargo's own testsuite does): one link
//! instead of one per file.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

#[path = "../common/mod.rs"]
mod common;

mod defaults_and_permissions;
mod figures;
mod files;
mod fuzz;
mod help;
mod hostile_input;
mod render;
mod report;
mod simulate;
mod slurm;
mod sweep;
