//! Commands from the UI (or a test) to the simulation.

use crate::sim::{Scenario, SimParams};

/// Range of the simulation speed (sim-seconds per wall-second).
pub const SPEED_RANGE: std::ops::RangeInclusive<f64> = 0.01..=1000.0;
/// Range of the speed slider in the UI (sim-seconds per wall-second).
pub const SPEED_SLIDER_RANGE: std::ops::RangeInclusive<f64> = 0.1..=50.0;

/// A request to the simulation; each is answered by the next snapshot, or by a
/// [`SimEvent::Refused`](crate::runner::SimEvent) that says why nothing changed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimCommand {
    /// Replace every live parameter (gains, formation, obstacles, limits,
    /// target, attraction, tolerances). Refused if the current state would be
    /// outside the new domain of L.
    SetParams(Box<SimParams>),
    /// Hand the lead to this boid (0-based): it takes over the leader's
    /// target and the formation keeps its shape around it (see
    /// `sim::params::handover`).
    Handover(usize),
    /// Pause (`true`) or resume (`false`).
    Pause(bool),
    /// Pause and take one accepted integrator step.
    StepOnce,
    /// Simulation speed in sim-seconds per wall-second, within [`SPEED_RANGE`].
    SetSpeed(f64),
    /// Show the state at this sim time (clamped to the recorded span), exactly,
    /// paused; play or an edit from there continues as a new branch.
    Seek(f64),
    /// Prediction on or off, its horizon and budget.
    SetPrediction(crate::runner::PredictionSettings),
    /// Presenter pacing on or off: slower while the flock splits and rejoins.
    SetPacing(bool),
    /// Back to the scenario's initial state, keeping the current parameters
    /// (or the scenario's own, if the initial state is outside the current domain).
    Reset,
    /// Replace the scenario and reset to it.
    Load(Box<Scenario>),
    /// Stop the thread.
    Shutdown,
}
