//! What the simulation publishes after each batch of steps: plain CPU data.

use std::sync::Arc;

use crate::runner::{Prediction, Timeline};
use crate::sim::{BoidState, Metrics, Model, SimParams};

/// Whether the simulation advances on its own.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RunMode {
    /// Advancing at the set speed.
    #[default]
    Running,
    /// Waiting for commands.
    Paused,
}

/// One boid as published.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoidSnapshot {
    /// Its state.
    pub state: BoidState,
    /// Translational acceleration σ_i.
    pub sigma: f64,
    /// Rotational acceleration η_i.
    pub eta: f64,
    /// Its target (the ghost target for a follower).
    pub target: [f64; 2],
}

/// The smallest clearances at the current state (∞ when there is nothing to clear).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    /// Centre distance − (ro + r_v), over boids and obstacles.
    pub obstacle: f64,
    /// Distance to the segment − (half thickness + r_v), over boids and walls.
    pub wall: f64,
    /// Distance − 2 r_v, over pairs of boids.
    pub boid: f64,
}

impl Default for Clearance {
    fn default() -> Self {
        Self {
            obstacle: f64::INFINITY,
            wall: f64::INFINITY,
            boid: f64::INFINITY,
        }
    }
}

/// The newest state of the simulation, in three parts: the state shown
/// ([`SimFrame`]), the values in force ([`ValuesInForce`], behind an `Arc`:
/// copies of a snapshot share them) and how the run is going ([`RunStatus`]).
#[derive(Clone, Debug, Default)]
pub struct SimSnapshot {
    /// The state shown.
    pub frame: SimFrame,
    /// The model and parameters in force.
    pub values: Arc<ValuesInForce>,
    /// Playback, recording and prediction.
    pub status: RunStatus,
}

/// The state shown: its time, the boids, L and what was measured there.
#[derive(Clone, Debug, Default)]
pub struct SimFrame {
    /// Strictly increasing with every publish.
    pub sequence: u64,
    /// Increases with every reset or load.
    pub generation: u64,
    /// Accepted integrator steps since the last reset.
    pub step_index: u64,
    /// Simulated time (s).
    pub sim_time_secs: f64,
    /// The last accepted integrator step (s; 0 before the first).
    pub last_step_secs: f64,
    /// L at the current state.
    pub lyapunov: f64,
    /// dL/dt now, as (the controls' dissipation ≤ 0, ∂L/∂t of the moving obstacles).
    pub lyapunov_rate: (f64, f64),
    /// The boids, leader first.
    pub boids: Vec<BoidSnapshot>,
    /// The state's entries after the boids' (ψ, the clock τ), if the model has them.
    pub extra_state: Vec<f64>,
    /// The smallest clearances now (the metrics hold the minima since reset).
    pub clearance: Clearance,
    /// Running metrics since the last reset.
    pub metrics: Option<Metrics>,
}

/// The values in force and where they came from.
#[derive(Clone, Debug, Default)]
pub struct ValuesInForce {
    /// The dense model in force (obstacles, gains, r_v …).
    pub model: Option<Arc<Model>>,
    /// The live parameters in force.
    pub params: Option<Arc<SimParams>>,
    /// The scenario's scheduled events (`[[events]]`), all of them.
    pub schedule: Option<Arc<crate::sim::Schedule>>,
    /// The parameters the scenario was loaded with (what "reset values" goes back to).
    pub scenario_params: Option<Arc<SimParams>>,
    /// Name of the scenario.
    pub scenario_name: String,
    /// The scenario as loaded: its scene (the initial flock), its values
    /// and its events as written (what a scene edit starts from).
    pub scenario: Option<Arc<crate::sim::Scenario>>,
}

impl ValuesInForce {
    /// The scenario as loaded with the parameters in force: what the scene
    /// editor's handles show and grab (a dragged disk's rim and velocity dot
    /// are where the disk is now, not where it was loaded).
    pub fn scenario_in_force(&self) -> Option<crate::sim::Scenario> {
        let loaded = self.scenario.as_deref()?;
        Some(crate::sim::Scenario {
            scene: loaded.scene.clone(),
            params: self.params.as_deref()?.clone(),
            events: loaded.events.clone(),
        })
    }
}

/// How the run is going: playback, the recorded run, the prediction.
#[derive(Clone, Debug, Default)]
pub struct RunStatus {
    /// Running or paused.
    pub mode: RunMode,
    /// Sim-seconds per wall-second.
    pub speed: f64,
    /// Accepted steps per wall-second over the last second (0 in lockstep).
    pub steps_per_sec: f64,
    /// The share of the speed asked (pacing included) that the live run kept
    /// over the last second: 1 when it kept up, 0.75 when a speed of 4 ran at
    /// 3 sim-s per s (the steps cost more wall time than the speed allows);
    /// `None` paused, or before a second of running.
    pub kept_speed: Option<f64>,
    /// The error that stopped the simulation, if it is stopped by one.
    pub error: Option<String>,
    /// The recorded run (rebuilt only when it changes).
    pub timeline: Option<Arc<Timeline>>,
    /// The end of the recorded run: the live state's time (s).
    pub head_secs: f64,
    /// The state shown is in the past (a scrub); play or an edit branches.
    pub scrubbed: bool,
    /// Increases whenever the run continues from the past as a new branch.
    pub branch: u64,
    /// Where the newest branch left the old run (s).
    pub branch_time_secs: f64,
    /// The newest prediction from the state and values in force (or its progress).
    pub prediction: Option<Arc<Prediction>>,
    /// Whether and how far the simulation predicts.
    pub prediction_settings: crate::runner::PredictionSettings,
    /// Presenter pacing is on.
    pub pacing: bool,
    /// The speed is slowed now (pacing, during the manoeuvre).
    pub paced: bool,
}

impl SimSnapshot {
    /// The leading boid (0-based; 0 before the first snapshot with a model).
    pub fn leader(&self) -> usize {
        self.values.model.as_ref().map_or(0, |model| model.leader)
    }
}
