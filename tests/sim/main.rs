//! The simulation core and the runner, without a GPU or a window: the paper's
//! scenarios, the integrators and their Jacobian, scenario files and their errors,
//! the live runner, its history and prediction, and the paper's future work
//! (handover, turning, walls, moving obstacles, several flocks).
//!
//! One test binary per layer (as cargo's own testsuite does): one link
//! instead of one per file.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

#[path = "../common/mod.rs"]
mod common;

mod architecture;
mod final_orientation;
mod handover;
mod history_and_prediction;
mod integrator;
mod invariant_sweep;
mod jacobian;
mod long_runs;
mod moving_obstacles;
mod paper_scenarios;
mod random_scenarios;
mod runner;
mod scenario_errors;
mod several_flocks;
mod swarms;
mod turned_scenes;
mod turning_formations;
mod walls;
