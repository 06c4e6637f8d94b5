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
pub mod dense;
pub mod domain;
pub mod ending;
pub mod events;
pub mod integrate;
pub mod jacobian;
pub mod lu;
pub mod method;
pub mod metrics;
pub mod model;
pub mod params;
pub mod parking;
pub mod potential;
pub mod problem;
pub mod random;
pub mod reach;
pub mod scenario;
pub mod scene_edit;
pub mod state;
pub mod swarm;
pub mod wall;

use std::fmt;
use std::sync::Arc;

pub use attraction::Attraction;
pub use domain::{Barrier, DomainViolation};
pub use ending::{Ending, StallWatch};
pub use events::{AppliedEvent, EventSpec, Schedule};
pub use integrate::{IntegrateError, Integrator, IntegratorStats};
pub use method::{Method, Solver};
pub use metrics::{Metrics, Passage, PassageSide};
pub use model::Model;
pub use params::{FormationPreset, FormationSpec, SimParams};
pub use potential::Workspace;
pub use problem::{Problem, Problems};
pub use scenario::{Scenario, SceneConfig, ValidScenario};
pub use state::BoidState;

/// G_i below which a boid counts as on its target when a stop is explained
/// ([`SimError::Unguarded`]): within ≈ 0.045 of its slot and heading, where
/// its barriers weigh a thousandth of what they weigh a unit away.
pub const ON_TARGET_WEIGHT: f64 = 1e-3;

/// Why a flock could not advance.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// The integrator could not stay inside D(L) or meet its tolerance
    /// (boxed: the integrator's reasons carry their numbers, and a `Result`
    /// of this error stays small).
    Integrate(Box<IntegrateError>),
    /// The integrator could not stay inside D(L) while a moving obstacle
    /// closed in on a boid: it ran into the flock faster than the controls
    /// could take the boid away.
    Overrun {
        /// What the integrator found.
        cause: Box<IntegrateError>,
        /// The moving disk or wall nearest a boid's ring.
        repeller: model::RepellerKind,
        /// That boid (0-based).
        boid: usize,
        /// The obstacle's speed then (length units / s).
        speed: f64,
        /// The boid's clearance from the obstacle's ring then.
        clearance: f64,
    },
    /// The scheme itself leaves D(L): a boid ran onto a barrier while on its
    /// (ghost) target, where G_i, the weight of all its barriers in L
    /// (paper eq. 4.3), is ≈ 0, so none of them holds it inside. (A follower
    /// that closes on a ghost target moving at its own speed or turn-rate
    /// limit reaches the limit in finite time, with L still falling.)
    Unguarded {
        /// What the integrator found.
        cause: Box<IntegrateError>,
        /// That boid (0-based).
        boid: usize,
        /// Its G_i then (the larger of the two boids' for a pair).
        weight: f64,
    },
    /// A scheduled event could not apply (the run stops at its time).
    Event {
        /// When (s).
        time_secs: f64,
        /// The file (or built-in), the entry and the reason, in words.
        message: String,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Integrate(error) => error.fmt(f),
            Self::Overrun {
                cause,
                repeller,
                boid,
                speed,
                clearance,
            } => {
                let (kind, index) = match repeller {
                    model::RepellerKind::Disk(k) => ("obstacle", k),
                    model::RepellerKind::Wall(k) => ("wall", k),
                };
                write!(
                    f,
                    "moving {kind} {} (speed {speed:.3}) runs into the flock faster than the \
                     controls can take boid {} away: it is {clearance:.3e} from the boid's ring \
                     (slow it, change its path, or raise limits.v_max); {cause}",
                    index + 1,
                    boid + 1
                )
            }
            Self::Unguarded {
                cause,
                boid,
                weight,
            } => write!(
                f,
                "the paper's scheme itself leaves its domain here, with L still falling: boid {b} is \
                 on its target (G_{b} = {weight:.3e}), and the scheme weighs every barrier of boid {b} \
                 by G_{b} (paper eq. 4.3), so there they no longer hold it inside D(L) (a follower that \
                 closes on a ghost target moving at the follower's own speed or turn-rate limit reaches \
                 that limit in finite time); {cause}",
                b = boid + 1
            ),
            Self::Event { message, .. } => f.write_str(message),
        }
    }
}

impl std::error::Error for SimError {}

impl From<IntegrateError> for SimError {
    fn from(error: IntegrateError) -> Self {
        Self::Integrate(Box::new(error))
    }
}

/// The smallest clearances of the state `evaluation` evaluated: (obstacle,
/// boid) with obstacle = centre distance − (ro + r_v) and boid = distance −
/// 2 r_v (∞ without obstacles or with one boid).
pub fn clearances_of(model: &Model, evaluation: &Workspace) -> (f64, f64) {
    let two_rv = 2.0 * model.protective_radius;
    // V = ½ (d² − (2 r_v)²), so d = √(2 V + (2 r_v)²).
    let boid = (2.0 * evaluation.min_pair_v + two_rv * two_rv).sqrt() - two_rv;
    (evaluation.min_obstacle_clearance, boid)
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
    /// The driver's memory between steps (the lowest L since the last
    /// restart, the watchdog's count); `None` starts them afresh.
    #[serde(default)]
    pub driver: Option<integrate::DriverMemory>,
    /// The running metrics so far.
    pub metrics: Metrics,
    /// Scheduled events applied so far (the next one to apply is this index).
    #[serde(default)]
    pub events_done: usize,
    /// The events applied so far, oldest first.
    #[serde(default)]
    pub applied: Vec<AppliedEvent>,
    /// The parameters in force (scheduled events apply on top of them).
    #[serde(default, with = "shared::option")]
    pub params: Option<Arc<SimParams>>,
    /// The scheduled events.
    #[serde(default, with = "shared::plain")]
    pub schedule: Arc<Schedule>,
}

/// Serde for shared (`Arc`) fields, written as their contents.
mod shared {
    use std::sync::Arc;

    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub mod plain {
        use super::*;

        pub fn serialize<S: Serializer, T: Serialize>(
            value: &Arc<T>,
            serializer: S,
        ) -> Result<S::Ok, S::Error> {
            T::serialize(value, serializer)
        }

        pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
            deserializer: D,
        ) -> Result<Arc<T>, D::Error> {
            T::deserialize(deserializer).map(Arc::new)
        }
    }

    pub mod option {
        use super::*;

        pub fn serialize<S: Serializer, T: Serialize>(
            value: &Option<Arc<T>>,
            serializer: S,
        ) -> Result<S::Ok, S::Error> {
            value.as_deref().serialize(serializer)
        }

        pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
            deserializer: D,
        ) -> Result<Option<Arc<T>>, D::Error> {
            Option::<T>::deserialize(deserializer).map(|value| value.map(Arc::new))
        }
    }
}

impl Checkpoint {
    /// Bytes this checkpoint holds (for history budgets).
    pub fn size_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.state.len() * std::mem::size_of::<f64>()
            + self.metrics.size_bytes()
            + self
                .applied
                .iter()
                .map(|event| std::mem::size_of::<AppliedEvent>() + event.text.len())
                .sum::<usize>()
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
    /// The parameters in force, for scheduled events to apply on top of
    /// (`None` for a flock started from a bare model: then it has no events).
    params: Option<Arc<SimParams>>,
    schedule: Arc<Schedule>,
    /// Scheduled events applied so far (an index into `schedule`).
    events_done: usize,
    applied: Vec<AppliedEvent>,
}

impl Flock {
    /// Starts a flock at a validated scenario's initial state, with its
    /// parameters and its scheduled events.
    pub fn new(scenario: &ValidScenario) -> Result<Self, DomainViolation> {
        Self::from_state(scenario.model.clone(), scenario.initial_state.clone(), 0.0).map(|flock| {
            flock.with_events(
                Arc::new(scenario.scenario.params.clone()),
                scenario.schedule.clone(),
            )
        })
    }

    /// This flock with `params` in force (they must be the ones its model was
    /// validated from) and `schedule`'s events still to come: those before
    /// the flock's time are behind it and skipped, one at its time applies
    /// now (if it cannot, its first step reports why).
    pub fn with_events(mut self, params: Arc<SimParams>, schedule: Arc<Schedule>) -> Self {
        self.events_done = schedule.count_before(self.time_secs);
        self.params = Some(params);
        self.schedule = schedule;
        self.apply_due_events().ok();
        self
    }

    /// Starts a flock at an arbitrary state and time, without events
    /// (add them with [`Flock::with_events`]).
    pub fn from_state(
        model: Model,
        mut state: Vec<f64>,
        time_secs: f64,
    ) -> Result<Self, DomainViolation> {
        model.adapt_state(&mut state, time_secs);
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
            params: None,
            schedule: Arc::default(),
            events_done: 0,
            applied: Vec::new(),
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
            driver: Some(self.integrator.memory()),
            metrics: self.metrics.clone(),
            events_done: self.events_done,
            applied: self.applied.clone(),
            params: self.params.clone(),
            schedule: self.schedule.clone(),
        }
    }

    /// A flock with `model` that continues from `checkpoint` exactly as the
    /// flock it was taken from would, with its metrics so far.
    pub fn restore(model: Model, checkpoint: &Checkpoint) -> Result<Self, DomainViolation> {
        let mut flock = Self::from_state(model, checkpoint.state.clone(), checkpoint.time_secs)?;
        flock.params.clone_from(&checkpoint.params);
        flock.schedule = checkpoint.schedule.clone();
        flock.events_done = checkpoint.events_done;
        flock.applied.clone_from(&checkpoint.applied);
        flock.integrator.resume_with(
            checkpoint.next_step_secs,
            checkpoint.stats,
            checkpoint.driver,
        );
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
            .min(self.until_next_event())
    }

    /// Sim time to the next scheduled event (∞ without one).
    fn until_next_event(&self) -> f64 {
        self.next_event_secs()
            .map_or(f64::INFINITY, |at| (at - self.time_secs).max(0.0))
    }

    /// When the next scheduled event applies, if one is left.
    pub fn next_event_secs(&self) -> Option<f64> {
        self.schedule
            .events
            .get(self.events_done)
            .map(|event| event.at_secs)
    }

    /// The scheduled events applied so far, oldest first.
    pub fn applied_events(&self) -> &[AppliedEvent] {
        &self.applied
    }

    /// Applies every scheduled event due at the current time, in order (see
    /// `sim::events`); the first that cannot apply stops there with why.
    fn apply_due_events(&mut self) -> Result<(), SimError> {
        let schedule = self.schedule.clone();
        while let Some(event) = schedule.events.get(self.events_done) {
            if event.at_secs > self.time_secs {
                break;
            }
            let n = self.model.boid_count;
            let Some(before) = self.params.clone() else {
                return Err(SimError::Event {
                    time_secs: self.time_secs,
                    message:
                        "a scheduled event is due but the flock has no parameters to apply it to"
                            .to_owned(),
                });
            };
            let now = self.time_secs;
            let refused = |reason: String| SimError::Event {
                time_secs: now,
                message: format!(
                    "{}: events[{}] (at = {} s) was refused, so the run stops at t = {now:.3} s: {reason}",
                    schedule.source, event.entry, event.at_secs
                ),
            };
            let (params, model) = event.apply(&before, n).map_err(|problems| {
                refused(format!(
                    "its change is not valid here: {}",
                    problems.headline()
                ))
            })?;
            let lyapunov_before = self.lyapunov();
            self.set_values(Arc::new(params), model)
                .map_err(|why| refused(why.to_string()))?;
            self.events_done += 1;
            self.applied.push(AppliedEvent {
                time_secs: self.time_secs,
                entry: event.entry,
                text: event.describe(&before),
                handover: self.model.leader + 1 != before.leader,
                lyapunov_before,
                lyapunov_after: self.lyapunov(),
            });
        }
        Ok(())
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
        clearances_of(&self.model, self.integrator.workspace())
    }

    /// The smallest wall clearance now: distance to the segment − (half
    /// thickness + r_v) (∞ without walls).
    pub fn wall_clearance(&self) -> f64 {
        self.integrator.workspace().min_wall_clearance
    }

    /// L at the current state.
    pub fn lyapunov(&self) -> f64 {
        self.integrator.workspace().lyapunov
    }

    /// dL/dt at the current state in its two parts: the controls' dissipation
    /// −Σ (δ_i1 v_i² + δ_i2 ω_i²) (− k_ψ (∂L/∂ψ)² with a turning formation),
    /// never positive, and ∂L/∂t, the moving obstacles' share (0 when none moves).
    pub fn lyapunov_rate_parts(&self) -> (f64, f64) {
        let model = self.model();
        let state = self.state();
        let ws = self.evaluation();
        let mut dissipation = 0.0;
        for i in 0..model.boid_count {
            let s = &state[state::BOID_DIM * i..state::BOID_DIM * (i + 1)];
            dissipation -= model.delta1[i] * s[state::V] * s[state::V]
                + model.delta2[i] * s[state::OMEGA] * s[state::OMEGA];
        }
        if let model::Rotation::Formation { rate, .. } = model.rotation {
            dissipation -= rate * ws.f_psi * ws.f_psi;
        }
        if let Some(slide) = &model.slide {
            dissipation += slide.dissipation(ws.slide_gate, ws.f_slide);
        }
        let explicit = if model.moving() { ws.f_tau } else { 0.0 };
        (dissipation, explicit)
    }

    /// The evaluation (gradient, controls σ and η, targets) at the current state.
    pub fn evaluation(&self) -> &Workspace {
        self.integrator.workspace()
    }

    /// The continuous solution over the last accepted step (see
    /// [`dense`]; empty before the first step and after an edit).
    pub fn dense(&self) -> &dense::DenseStep {
        self.integrator.dense()
    }

    /// Forgets the extremes measured so far, to measure them from now on
    /// (a prediction reports the extremes of its future alone).
    pub fn restart_extremes(&mut self) {
        self.metrics
            .restart_extremes(&self.model, &self.state, self.time_secs);
    }

    /// Running metrics.
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    /// Integrator work counters.
    pub fn integrator_stats(&self) -> IntegratorStats {
        self.integrator.stats()
    }

    /// What limited the integrator's steps so far.
    pub fn step_limits(&self) -> &integrate::StepLimits {
        self.integrator.step_limits()
    }

    /// Takes one adaptive step of at most `max_step_secs`. Returns the step taken.
    /// A step that reaches a scheduled event's time is clipped to land on
    /// it exactly, and the event applies before this returns.
    pub fn step(&mut self, max_step_secs: f64) -> Result<f64, SimError> {
        // An event that could not apply is tried again (a live edit may have made room).
        self.apply_due_events()?;
        let event_at = self.next_event_secs();
        let max_step_secs = max_step_secs.min(self.until_next_event());
        let taken = self
            .integrator
            .step(
                &self.model,
                &mut self.state,
                &mut self.time_secs,
                max_step_secs,
            )
            .map_err(|cause| self.explain_stop(cause))?;
        self.last_step_secs = taken;
        self.metrics.observe_step(
            &self.model,
            self.integrator.dense(),
            &self.state,
            self.integrator.workspace(),
            self.time_secs,
        );
        if let Some(at) = event_at
            && self.time_secs >= at - 16.0 * f64::EPSILON * at.abs().max(1.0)
        {
            // Land exactly: the rest is below rounding of t.
            self.time_secs = self.time_secs.max(at);
            self.apply_due_events()?;
        }
        Ok(taken)
    }

    /// The integrator's stop, with the moving obstacle to blame when one is
    /// within 1e-3 of a boid's ring, or the scheme itself when the barrier the
    /// state is at belongs to a boid on its target ([`SimError::Unguarded`]).
    fn explain_stop(&self, cause: IntegrateError) -> SimError {
        let model = &self.model;
        let t = self.time_secs;
        // The moving repeller nearest a boid's ring, with that boid, its speed and the clearance.
        let mut nearest: Option<(model::RepellerKind, usize, f64, f64)> = None;
        for repeller in model
            .repellers_at(t)
            .filter(|repeller| model.motion_of(repeller.kind) != model::Motion::Fixed)
        {
            let [vx, vy] = model.repeller_velocity(repeller.kind, t);
            for i in 0..model.boid_count {
                let x = self.state[state::BOID_DIM * i + state::X];
                let y = self.state[state::BOID_DIM * i + state::Y];
                let clearance = repeller.clearance([x, y]);
                if nearest.as_ref().is_none_or(|(_, _, _, c)| clearance < *c) {
                    nearest = Some((repeller.kind, i, vx.hypot(vy), clearance));
                }
            }
        }
        if let Some((repeller, boid, speed, clearance)) = nearest
            && clearance < 1e-3
        {
            return SimError::Overrun {
                cause: Box::new(cause),
                repeller,
                boid,
                speed,
                clearance,
            };
        }
        // The barrier the accepted state is at, and the weight G of its boids there.
        let near = match &cause {
            IntegrateError::LeftDomain { near, .. } | IntegrateError::StepTooSmall { near, .. } => {
                *near
            }
            _ => None,
        };
        let weights = &self.integrator.workspace().g;
        let weight_of = |i: usize| weights.get(i).copied();
        let unguarded = near.and_then(|near| {
            let weight = match near.barrier {
                Barrier::Boid(j) => weight_of(near.boid)?.max(weight_of(j)?),
                _ => weight_of(near.boid)?,
            };
            (weight < ON_TARGET_WEIGHT).then_some((near.boid, weight))
        });
        match unguarded {
            Some((boid, weight)) => SimError::Unguarded {
                cause: Box::new(cause),
                boid,
                weight,
            },
            None => SimError::Integrate(Box::new(cause)),
        }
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

    /// The parameters in force (`None` for a flock started from a bare model).
    pub fn params(&self) -> Option<&Arc<SimParams>> {
        self.params.as_ref()
    }

    /// Replaces the parameters and their model (a live edit), as
    /// [`Flock::set_model`] does; scheduled events then apply on top of `params`.
    pub fn set_values(&mut self, params: Arc<SimParams>, model: Model) -> Result<(), ModelRefused> {
        self.set_model(model)?;
        self.params = Some(params);
        Ok(())
    }

    /// Replaces the model (a live edit), refusing one for another flock size
    /// or whose domain excludes the current state; then nothing changes. The
    /// parameters in force stay as they were: a flock with scheduled events
    /// takes [`Flock::set_values`].
    pub fn set_model(&mut self, model: Model) -> Result<(), ModelRefused> {
        if model.boid_count != self.model.boid_count {
            return Err(ModelRefused::BoidCount {
                flock: self.model.boid_count,
                model: model.boid_count,
            });
        }
        // Turning on a formation heading adds ψ to the state, turning it off drops it.
        let mut state = self.state.clone();
        model.adapt_state_from(&mut state, Some(&self.model), self.time_secs);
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
