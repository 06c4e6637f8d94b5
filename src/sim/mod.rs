//! The simulation core: the paper's flock under the Lyapunov-based control scheme.
//!
//! How it works: a [`Scenario`] (file form) validates into a [`Model`] (dense
//! parameters) and an initial state; a [`Flock`] advances that state with an
//! adaptive [`Integrator`] that never leaves the domain of
//! L, folding each accepted step into running [`Metrics`]. Nothing here knows
//! about threads, windows or GPUs; see `crate::runner` for the live thread.
//!
//! Paper: "Flocking of Multi-agents in Constrained Environments" (Sections 2–5).

pub mod attraction;
pub mod control;
pub mod domain;
pub mod drag;
pub mod integrate;
pub mod jacobian;
pub mod method;
pub mod metrics;
pub mod model;
pub mod params;
pub mod potential;
pub mod problem;
pub mod scenario;
pub mod state;

use std::fmt;

pub use attraction::Attraction;
pub use domain::{Barrier, DomainViolation};
pub use integrate::{IntegrateError, Integrator, IntegratorStats};
pub use method::Method;
pub use metrics::{Metrics, Passage, PassageSide};
pub use model::Model;
pub use params::{FormationPreset, FormationSpec, SimParams};
pub use potential::Workspace;
pub use problem::{Problem, Problems};
pub use scenario::{Scenario, SceneConfig, ValidScenario};
pub use state::BoidState;

/// Why a flock could not advance.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// The integrator could not stay inside D(L) or meet its tolerance.
    Integrate(IntegrateError),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Integrate(error) => error.fmt(f),
        }
    }
}

impl std::error::Error for SimError {}

impl From<IntegrateError> for SimError {
    fn from(error: IntegrateError) -> Self {
        Self::Integrate(error)
    }
}

/// Everything a [`Flock`] needs to continue exactly where it was (with its
/// model): the time, the state, the integrator's next step and the running
/// metrics. Serialisable; a flock restored from it steps on bit for bit like
/// the original and reports the same metrics.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    /// Simulated time (s).
    pub time_secs: f64,
    /// The state vector (5 numbers per boid).
    pub state: Vec<f64>,
    /// The step the integrator tries next (s).
    pub next_step_secs: f64,
    /// The last step taken (s).
    pub last_step_secs: f64,
    /// The integrator's counters so far.
    pub stats: IntegratorStats,
    /// The running metrics so far.
    pub metrics: Metrics,
}

impl Checkpoint {
    /// Bytes this checkpoint holds (for history budgets).
    pub fn size_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.state.len() * std::mem::size_of::<f64>()
            + self.metrics.size_bytes()
    }
}

/// Why [`Flock::set_model`] refused a model.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelRefused {
    /// The model is for another number of boids.
    BoidCount {
        /// Boids in the flock.
        flock: usize,
        /// Boids the model was validated for.
        model: usize,
    },
    /// The current state lies outside the new model's domain.
    Domain(DomainViolation),
}

impl fmt::Display for ModelRefused {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BoidCount { flock, model } => write!(
                f,
                "the parameters were validated for {model} boids but the flock has {flock}; \
                 changing the flock size needs a reset with a new scenario"
            ),
            Self::Domain(violation) => write!(
                f,
                "the current state would be outside the domain of L: {violation}"
            ),
        }
    }
}

impl std::error::Error for ModelRefused {}

impl From<DomainViolation> for ModelRefused {
    fn from(violation: DomainViolation) -> Self {
        Self::Domain(violation)
    }
}

/// A flock being simulated: model, state, clock, integrator and metrics.
///
/// ```
/// use flockfield::sim::{Flock, Scenario};
///
/// let scenario = Scenario::default().validate().expect("Table 1 is valid");
/// let mut flock = Flock::new(&scenario).expect("Table 1 starts inside D(L)");
/// let l0 = flock.lyapunov();
/// flock.advance_to(1.0).expect("stays inside D(L)");
/// assert_eq!(flock.time_secs(), 1.0);
/// assert!(flock.lyapunov() < l0);
/// ```
#[derive(Clone, Debug)]
pub struct Flock {
    model: Model,
    state: Vec<f64>,
    time_secs: f64,
    last_step_secs: f64,
    integrator: Integrator,
    metrics: Metrics,
}

impl Flock {
    /// Starts a flock at a validated scenario's initial state.
    pub fn new(scenario: &ValidScenario) -> Result<Self, DomainViolation> {
        Self::from_state(scenario.model.clone(), scenario.initial_state.clone(), 0.0)
    }

    /// Starts a flock at an arbitrary state and time.
    pub fn from_state(
        model: Model,
        mut state: Vec<f64>,
        time_secs: f64,
    ) -> Result<Self, DomainViolation> {
        model.adapt_state(&mut state);
        model.check_domain(&state)?;
        let integrator = Integrator::new(&model, &state)?;
        let mut metrics = Metrics::new(&model);
        metrics.observe(&model, &state, integrator.workspace(), time_secs);
        Ok(Self {
            model,
            state,
            time_secs,
            last_step_secs: 0.0,
            integrator,
            metrics,
        })
    }

    /// Where the flock is, to continue from later ([`Flock::restore`]).
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            time_secs: self.time_secs,
            state: self.state.clone(),
            next_step_secs: self.integrator.next_step_secs(),
            last_step_secs: self.last_step_secs,
            stats: self.integrator.stats(),
            metrics: self.metrics.clone(),
        }
    }

    /// A flock with `model` that continues from `checkpoint` exactly as the
    /// flock it was taken from would, with its metrics so far.
    pub fn restore(model: Model, checkpoint: &Checkpoint) -> Result<Self, DomainViolation> {
        let mut flock = Self::from_state(model, checkpoint.state.clone(), checkpoint.time_secs)?;
        flock
            .integrator
            .resume_with(checkpoint.next_step_secs, checkpoint.stats);
        flock.last_step_secs = checkpoint.last_step_secs;
        if checkpoint.metrics.passages.len() == flock.metrics.passages.len() {
            flock.metrics = checkpoint.metrics.clone();
        }
        Ok(flock)
    }

    /// The whole step the integrator tries next (s), within the model's largest step.
    pub fn next_step_secs(&self) -> f64 {
        self.integrator
            .next_step_secs()
            .min(self.model.max_step_secs)
    }

    /// The dense model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The state vector (5 numbers per boid).
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// Boid `index` (0-based).
    pub fn boid(&self, index: usize) -> Option<BoidState> {
        BoidState::read(&self.state, index)
    }

    /// Simulated time (s).
    pub fn time_secs(&self) -> f64 {
        self.time_secs
    }

    /// The last accepted step (s; 0 before the first).
    pub fn last_step_secs(&self) -> f64 {
        self.last_step_secs
    }

    /// The smallest clearances now: (obstacle, boid) with obstacle =
    /// centre distance − (ro + r_v) and boid = distance − 2 r_v (∞ without
    /// obstacles or with one boid).
    pub fn clearances(&self) -> (f64, f64) {
        let evaluation = self.integrator.workspace();
        let two_rv = 2.0 * self.model.protective_radius;
        // V = ½ (d² − (2 r_v)²), so d = √(2 V + (2 r_v)²).
        let boid = (2.0 * evaluation.min_pair_v + two_rv * two_rv).sqrt() - two_rv;
        (evaluation.min_obstacle_clearance, boid)
    }

    /// L at the current state.
    pub fn lyapunov(&self) -> f64 {
        self.integrator.workspace().lyapunov
    }

    /// The evaluation (gradient, controls σ and η, targets) at the current state.
    pub fn evaluation(&self) -> &Workspace {
        self.integrator.workspace()
    }

    /// Running metrics.
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    /// Integrator work counters.
    pub fn integrator_stats(&self) -> IntegratorStats {
        self.integrator.stats()
    }

    /// Takes one adaptive step of at most `max_step_secs`. Returns the step taken.
    pub fn step(&mut self, max_step_secs: f64) -> Result<f64, SimError> {
        let taken = self.integrator.step(
            &self.model,
            &mut self.state,
            &mut self.time_secs,
            max_step_secs,
        )?;
        self.last_step_secs = taken;
        self.metrics.observe(
            &self.model,
            &self.state,
            self.integrator.workspace(),
            self.time_secs,
        );
        Ok(taken)
    }

    /// Advances to exactly `time_secs` (the last step is clipped to land on it).
    pub fn advance_to(&mut self, time_secs: f64) -> Result<(), SimError> {
        self.advance_to_with(time_secs, |_| {})
    }

    /// Advances to exactly `time_secs`, calling `on_step` after every accepted step.
    pub fn advance_to_with(
        &mut self,
        time_secs: f64,
        mut on_step: impl FnMut(&Self),
    ) -> Result<(), SimError> {
        loop {
            let remaining = time_secs - self.time_secs;
            if remaining <= 16.0 * f64::EPSILON * time_secs.abs().max(1.0) {
                // Land exactly: the rest is below rounding of t.
                self.time_secs = self.time_secs.max(time_secs);
                return Ok(());
            }
            self.step(remaining)?;
            on_step(self);
        }
    }

    /// Replaces the model (a live edit), refusing one for another flock size
    /// or whose domain excludes the current state; then nothing changes.
    pub fn set_model(&mut self, model: Model) -> Result<(), ModelRefused> {
        if model.boid_count != self.model.boid_count {
            return Err(ModelRefused::BoidCount {
                flock: self.model.boid_count,
                model: model.boid_count,
            });
        }
        // Turning on a formation heading adds ψ to the state, turning it off drops it.
        let mut state = self.state.clone();
        model.adapt_state(&mut state);
        model.check_domain(&state)?;
        let mut integrator = self.integrator.clone();
        integrator.restart(&model, &state)?;
        let mut metrics = self.metrics.clone();
        if metrics.passages.len() != Metrics::new(&model).passages.len() {
            metrics = Metrics::new(&model);
        }
        // L jumps with the parameters; monotonicity is tracked from here on.
        metrics.lyapunov = integrator.workspace().lyapunov;
        metrics.observe(&model, &state, integrator.workspace(), self.time_secs);
        self.state = state;
        self.model = model;
        self.integrator = integrator;
        self.metrics = metrics;
        Ok(())
    }
}
