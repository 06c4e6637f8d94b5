//! flockfield: a flock of car-like robots steered by the Lyapunov-based control
//! scheme of "Flocking of Multi-agents in Constrained Environments", splitting
//! around obstacles and rejoining, simulated exactly and drawn live or headless.
#![warn(missing_docs)]

pub mod app;
pub mod cli;
pub mod config;
pub mod figures;
pub mod headless;
pub mod invariants;
pub mod io;
pub mod render;
pub mod report;
pub mod runner;
pub mod sim;
pub mod simulate;
pub mod sweep;
pub mod ui;
