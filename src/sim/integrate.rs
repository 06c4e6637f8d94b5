//! Adaptive integrators that never leave the domain of L.
//!
//! How it works: three embedded pairs with error control share one driver.
//! - [`Solver::Dopri5`]: explicit Dormand–Prince 5(4) with first-same-as-last
//!   (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.5), local extrapolation.
//! - [`Solver::Rosenbrock`]: the linearly implicit Rosenbrock 2(3) pair of
//!   Shampine & Reichelt, "The MATLAB ODE Suite" (1997), i.e. `ode23s`, L-stable,
//!   with an LU of W = I − h d J per step. The `log` attraction is stiff
//!   (δ/f_4 ≈ 5·10³ /s at t = 0 in Table 1), where the explicit pair would need
//!   steps under 10⁻³ s.
//! - [`Solver::Rodas4`]: Hairer & Wanner's RODAS 4(3), L-stable and stiffly
//!   accurate, six stages and one LU per step (what `auto` gives `log` runs).
//!
//! The Rosenbrock methods' Jacobian is the structured finite difference of
//! [`crate::sim::jacobian`]: about three field evaluations per Jacobian
//! instead of 5 n.
//!
//! A step is rejected and retried four times smaller whenever any stage or the
//! trial state leaves D(L) (some W, V or U ≤ 0); a step is rejected as usual
//! when the weighted RMS error exceeds 1, and halved when L (where it does not
//! depend on t) rises over it by more than its own rounding
//! ([`L_RISE_ROUNDINGS`] × [`l_rounding`]): the error estimate bounds the state's error, which
//! the barrier terms magnify near a contact, so an accepted step could raise L
//! although dL/dt ≤ 0 exactly. A trial that would be accepted but ends
//! closer to a barrier than f64 resolves ([`unresolved`]) is rejected like one
//! outside D(L); where the solution itself runs onto that edge (three steps
//! in a row pressed there, [`EDGE_STEPS`], or steps that make no progress)
//! the run ends there, since a state held at the edge is no longer the
//! solution's. The driver gives up when the step falls below a few ulps of
//! t, saying what shrank it (the error of which entry, L's rise, the barrier
//! a trial crossed), and a watchdog ends a run after [`NO_PROGRESS_TRIALS`]
//! trials without a step of progress ([`IntegrateError::NoProgress`]).

use std::fmt;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::sim::control;
use crate::sim::dense::DenseStep;
use crate::sim::domain::DomainViolation;
use crate::sim::jacobian::FieldJacobian;
use crate::sim::lu::RosenbrockLu;
use crate::sim::method::Solver;
use crate::sim::model::Model;
use crate::sim::potential::Workspace;
use crate::sim::state::BOID_DIM;

/// Largest factor by which one step may grow the next.
const MAX_GROWTH: f64 = 5.0;
/// Smallest factor by which an error rejection shrinks the step.
const MIN_SHRINK: f64 = 0.2;
/// Factor by which a domain rejection shrinks the step.
const DOMAIN_SHRINK: f64 = 0.25;
/// Safety factor on the optimal step.
const SAFETY: f64 = 0.9;
/// First step tried (s); the controller grows it within a few steps.
const FIRST_STEP_SECS: f64 = 1e-4;
/// How many times its rounding estimate ([`l_rounding`]) L may rise over one
/// accepted step: a trial step whose L rises by more is rejected and retried
/// smaller, as for its error. Only where L does not depend on t (no moving
/// obstacle).
pub const L_RISE_ROUNDINGS: f64 = 4.0;

/// Trials in a row without progress after which the driver gives up
/// ([`IntegrateError::NoProgress`]): a run whose clock has stopped advancing
/// ends with why instead of looping (10⁵ trials are ~0.1–10 s of CPU for
/// 10–1000 boids).
pub const NO_PROGRESS_TRIALS: u64 = 100_000;

/// An accepted step shorter than this fraction of max(1 s, |t|) is no
/// progress: at that rate a run needs more than 10⁹ steps per unit of its own
/// time (a step the caller clipped, to land on a time, always counts).
pub const PROGRESS_FRACTION: f64 = 1e-9;

/// How much L computed at `state` may be off by rounding alone (`ws` holds its
/// evaluation there): ε (|L| + Σ_j |∂L/∂y_j| |y_j|), the sum's own rounding and
/// L's sensitivity to the last bit of every state entry. Near a contact the
/// second term dominates by far: a pair 0.002 apart at x ≈ 50 has
/// |∂L/∂x| |x| ≈ 10⁹ L, so two states a few ulps apart can differ in L by more
/// than any step's true decrease, and only a rise beyond this is the
/// integrator's.
///
/// The extra states count like the boids' (∂L/∂ψ ψ, ∂L/∂s s); the clock τ
/// does not, since L is not checked for a rise where it depends on t.
pub fn l_rounding(model: &Model, state: &[f64], ws: &Workspace) -> f64 {
    use crate::sim::state::{BOID_DIM, OMEGA, THETA, V, X, Y};
    let mut sensitivity = ws.lyapunov.abs();
    for i in 0..model.boid_count {
        let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
        sensitivity += (ws.f1[i] * s[X]).abs()
            + (ws.f2[i] * s[Y]).abs()
            + (ws.f3[i] * s[THETA]).abs()
            + (ws.f4[i] * s[V] * s[V]).abs()
            + (ws.f5[i] * s[OMEGA] * s[OMEGA]).abs();
    }
    let entry = |index: Option<usize>| index.and_then(|index| state.get(index)).copied();
    if let Some(psi) = entry(model.psi_index()) {
        sensitivity += (ws.f_psi * psi).abs();
    }
    if let Some(progress) = entry(model.slide_index()) {
        sensitivity += (ws.f_slide * progress).abs();
    }
    f64::EPSILON * sensitivity
}

/// What the driver carries between steps beyond the step size and the
/// counters (part of a checkpoint, so a restored run steps on bit for bit).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriverMemory {
    /// Trials since the last one that made progress ([`NO_PROGRESS_TRIALS`]).
    pub idle_trials: u64,
    /// Accepted steps in a row that had a trial refused for coming closer to a
    /// barrier than f64 resolves ([`EDGE_STEPS`]).
    #[serde(default)]
    pub edge_steps: u32,
}

/// Steps in a row pressed against the edge of D(L) that f64 resolves (each
/// with a trial refused there) after which the run ends: the solution itself
/// runs onto that edge, and smaller steps would only slide along it (a state
/// held there is no longer the solution's).
pub const EDGE_STEPS: u32 = 3;

/// Counters of an integrator's work (written as-is into `simulate`'s summary).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub accepted: u64,
    /// Steps rejected for their error estimate.
    pub rejected_error: u64,
    /// Steps rejected because a stage or the trial state left D(L).
    pub rejected_domain: u64,
    /// Steps rejected because Rosenbrock's matrix was singular.
    pub rejected_singular: u64,
    /// Steps rejected because L rose over them by more than its rounding
    /// ([`L_RISE_ROUNDINGS`] × [`l_rounding`]): the integrator's error near a
    /// contact, which its estimate on the state let through.
    #[serde(default)]
    pub rejected_rise: u64,
    /// Evaluations of the vector field.
    pub field_evals: u64,
    /// Jacobians formed (Rosenbrock only).
    pub jacobians: u64,
}

/// What limited the steps: for each trial step whose error was estimated
/// (accepted or rejected), the boid whose scaled error was largest (its error
/// sets the controller's next step), and for each trial that left D(L), the
/// boid and the barrier it reached.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepLimits {
    /// Trials per state block: boid i at i, extra state e (the formation
    /// heading ψ, the clock τ, the slide's progress s, in the state's order) at
    /// n + e.
    pub error_by_boid: Vec<u64>,
    /// Trials that left D(L): (boid, barrier, count), in the order first seen.
    pub domain: Vec<(usize, crate::sim::domain::Barrier, u64)>,
    /// Trials that came closer to a barrier than f64 resolves
    /// ([`Model::unresolved_barrier`]): (boid, barrier, count).
    pub unresolved: Vec<(usize, crate::sim::domain::Barrier, u64)>,
}

impl StepLimits {
    /// Counts a trial whose largest scaled error was at state index `worst`.
    fn note_error(&mut self, model: &Model, worst: usize) {
        let boids = BOID_DIM * model.boid_count;
        let block = if worst < boids {
            worst / BOID_DIM
        } else {
            model.boid_count + (worst - boids)
        };
        if self.error_by_boid.len() <= block {
            self.error_by_boid.resize(block + 1, 0);
        }
        self.error_by_boid[block] += 1;
    }

    fn note_domain(&mut self, violation: &DomainViolation, unresolved: bool) {
        let key = (violation.boid, violation.barrier);
        let list = if unresolved {
            &mut self.unresolved
        } else {
            &mut self.domain
        };
        match list
            .iter_mut()
            .find(|(boid, barrier, _)| (*boid, *barrier) == key)
        {
            Some((_, _, count)) => *count += 1,
            None => list.push((key.0, key.1, 1)),
        }
    }
}

/// Each entry's error over its tolerance, atol + rtol · max(|y0|, |y1|): the
/// terms of the error norm, and what [`StepLimits`] ranks.
fn scaled_errors<'a>(
    model: &'a Model,
    y0: &'a [f64],
    y1: &'a [f64],
    error: &'a [f64],
) -> impl Iterator<Item = f64> + 'a {
    y0.iter().zip(y1).zip(error).map(|((a, b), e)| {
        let scale = model.atol + model.rtol * a.abs().max(b.abs());
        e / scale
    })
}

/// Why the integrator stopped. Every message prints the numbers of the last
/// accepted state (never a rejected trial's), and names a barrier only where
/// that state is near it ([`Model::barrier_near`]).
#[derive(Clone, Debug, PartialEq)]
pub enum IntegrateError {
    /// No step, however small, stays inside D(L).
    LeftDomain {
        /// Time of the last accepted state (s).
        time_secs: f64,
        /// The step at which it gave up (s).
        step_secs: f64,
        /// The barrier the last trial reached (its numbers are the trial's).
        violation: DomainViolation,
        /// Whether that trial stayed inside but closer to the barrier than
        /// f64 resolves ([`Model::unresolved_barrier`]).
        unresolved: bool,
        /// The barrier the accepted state is near, if one is.
        near: Option<DomainViolation>,
    },
    /// Rosenbrock's linear system I − h d J is singular at every step size
    /// tried (the Jacobian has an eigenvalue near 1/(h d)).
    SingularMatrix {
        /// Time of the last accepted state (s).
        time_secs: f64,
        /// The step at which it gave up (s).
        step_secs: f64,
    },
    /// The step fell below the resolution of t without a trial that met the
    /// tolerance and kept L within its rounding.
    StepTooSmall {
        /// Time of the last accepted state (s).
        time_secs: f64,
        /// The step at which it gave up (s).
        step_secs: f64,
        /// What shrank it.
        cause: Shrink,
        /// The barrier the accepted state is near, if one is.
        near: Option<DomainViolation>,
    },
    /// The clock stopped advancing: [`NO_PROGRESS_TRIALS`] trials in a row
    /// without a step of progress ([`PROGRESS_FRACTION`]).
    NoProgress {
        /// Time of the last accepted state (s).
        time_secs: f64,
        /// When the last step of progress ended (s).
        since_secs: f64,
        /// Trials since then.
        trials: u64,
        /// Of which accepted (each too short to count).
        accepted: u64,
        /// The longest of those accepted steps (s; 0 if none).
        largest_step_secs: f64,
        /// Of which rejected: for their error, for L's rise, for leaving D(L)
        /// (or a singular matrix).
        rejected: [u64; 3],
        /// What held the steps back, in words.
        limiter: String,
    },
}

/// What shrank a step below the resolution of t ([`IntegrateError::StepTooSmall`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Shrink {
    /// The error estimate stayed above the tolerance; its largest scaled term
    /// was this state entry's.
    Error {
        /// The entry, in words ("boid 3's v").
        entry: String,
        /// The last trial's error norm (1 is the tolerance).
        norm: f64,
    },
    /// L rose over every trial by more than its rounding allows.
    Rise {
        /// L after the last trial.
        lyapunov: f64,
        /// The most it could be: L at the step's start plus
        /// [`L_RISE_ROUNDINGS`] of its rounding there.
        limit: f64,
        /// L at the step's start.
        start: f64,
    },
}

/// Why the last trial of a step was rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rejection {
    /// A domain violation or a singular matrix.
    Failure(TrialFailure),
    /// L rose above the limit (from `start`).
    Rise {
        lyapunov: f64,
        limit: f64,
        start: f64,
    },
    /// The error norm was above 1; its largest term was this state entry's.
    Error { entry: usize, norm: f64 },
}

/// Where the watchdog's count started: the end of the last step of progress
/// (or the restart).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct IdleWindow {
    since_secs: f64,
    /// The counters then.
    stats: IntegratorStats,
    /// The longest step accepted since (each too short to count).
    accepted_largest_secs: f64,
    /// The last trial since that left D(L) or came too near its edge.
    last_failure: Option<TrialFailure>,
}

impl IdleWindow {
    fn at(since_secs: f64, stats: IntegratorStats) -> Self {
        Self {
            since_secs,
            stats,
            accepted_largest_secs: 0.0,
            last_failure: None,
        }
    }

    fn note_step(&mut self, step_secs: f64) {
        self.accepted_largest_secs = self.accepted_largest_secs.max(step_secs);
    }
}

/// Why one trial step failed (the driver retries smaller).
#[derive(Clone, Copy, Debug, PartialEq)]
enum TrialFailure {
    /// A stage or the trial state left D(L).
    Domain(DomainViolation),
    /// The trial state comes closer to the edge of D(L) than f64 resolves
    /// ([`Model::unresolved_barrier`]).
    Unresolved(DomainViolation),
    /// Rosenbrock's matrix W = I − h d J could not be factored.
    Singular,
}

impl From<DomainViolation> for TrialFailure {
    fn from(violation: DomainViolation) -> Self {
        Self::Domain(violation)
    }
}

/// "; the state there: boid 3 is at …" for a barrier the state is near, or
/// "; no barrier is near".
fn near_text(near: &Option<DomainViolation>) -> String {
    match near {
        Some(near) => format!("; the state there: {}", near.describe_approach()),
        None => "; no barrier of D(L) is near the state there".to_owned(),
    }
}

impl fmt::Display for IntegrateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::LeftDomain {
                time_secs,
                step_secs,
                violation,
                unresolved: false,
                near,
            } => write!(
                f,
                "at t = {time_secs:.6} s no step (down to {step_secs:.3e} s) stays inside the domain of L: \
                 every trial from the state there leaves it (the last one where {}){}",
                violation.barrier.reached_by(violation.boid),
                near_text(near)
            ),
            Self::LeftDomain {
                time_secs,
                step_secs,
                violation,
                unresolved: true,
                near,
            } => write!(
                f,
                "at t = {time_secs:.6} s no step (down to {step_secs:.3e} s) keeps the state inside the \
                 domain of L by more than f64 resolves: in the last trial {}, too close for f64 to fix \
                 L's barrier term{}",
                violation.describe_approach(),
                near_text(near)
            ),
            Self::SingularMatrix {
                time_secs,
                step_secs,
            } => write!(
                f,
                "at t = {time_secs:.6} s the Rosenbrock integrator's linear system I − h·d·J is singular \
                 at every step down to {step_secs:.3e} s; try method = \"dopri5\" or a smaller rtol"
            ),
            Self::StepTooSmall {
                time_secs,
                step_secs,
                cause,
                near,
            } => {
                write!(
                    f,
                    "at t = {time_secs:.6} s no step (down to {step_secs:.3e} s) "
                )?;
                match cause {
                    Shrink::Error { entry, norm } if norm.is_finite() => write!(
                        f,
                        "meets the tolerance: the error estimate stays {norm:.3e} times it, its largest term {entry}'s"
                    )?,
                    Shrink::Error { entry, .. } => write!(
                        f,
                        "meets the tolerance: the error estimate is not a number, its largest term {entry}'s"
                    )?,
                    Shrink::Rise {
                        lyapunov,
                        limit,
                        start,
                    } => write!(
                        f,
                        "keeps L from rising beyond its rounding: the last trial raised L from {start:.9e} to \
                         {lyapunov:.9e}, where {L_RISE_ROUNDINGS} roundings allow {:.3e}",
                        limit - start
                    )?,
                }
                f.write_str(&near_text(near))
            }
            Self::NoProgress {
                time_secs,
                since_secs,
                trials,
                accepted,
                largest_step_secs,
                rejected: [error, rise, domain],
                limiter,
            } => write!(
                f,
                "no progress at t = {time_secs:.6} s: {trials} trials since t = {since_secs:.6} s advanced \
                 the clock by {:.3e} s ({accepted} accepted, the longest {largest_step_secs:.3e} s; rejected: \
                 {error} for their error, {rise} for L's rise, {domain} for leaving D(L)), limited by {limiter}",
                time_secs - since_secs
            ),
        }
    }
}

impl std::error::Error for IntegrateError {}

/// An adaptive integrator with its scratch space. The workspace holds the
/// evaluation (L, gradient, controls) of the last accepted state.
#[derive(Clone, Debug)]
pub struct Integrator {
    method: Solver,
    step_secs: f64,
    stats: IntegratorStats,
    limits: StepLimits,
    /// The state index of the last trial's largest scaled error.
    worst_error: usize,
    /// The lowest L since the last restart and the watchdog's count.
    memory: DriverMemory,
    /// Where the watchdog's count started (`None` until the first step after
    /// a restart or a resume, which knows the time).
    idle_since: Option<IdleWindow>,
    ws: Workspace,
    /// f at the current state (FSAL for Dopri5, F0 for Rosenbrock).
    f0: Vec<f64>,
    stages: Vec<Vec<f64>>,
    trial: Vec<f64>,
    next: Vec<f64>,
    jacobian: DMatrix<f64>,
    jacobian_fresh: bool,
    /// Forms `jacobian` (with its own scratch).
    jacobian_former: FieldJacobian,
    /// The continuous solution over the last accepted step.
    dense: DenseStep,
    /// RODAS's two dense-output vectors of the last trial.
    rodas_dense: [Vec<f64>; 2],
    /// The Rosenbrock matrix W, factorised in place (one buffer per run).
    lu: RosenbrockLu,
    /// The Rosenbrock stages k_i and a right-hand side (buffers kept across steps).
    rosenbrock_k: [Vec<f64>; 6],
    rhs: Vec<f64>,
}

impl Integrator {
    /// Prepares to integrate from `state`; fails if it is outside D(L).
    pub fn new(model: &Model, state: &[f64]) -> Result<Self, DomainViolation> {
        let len = state.len();
        let mut integrator = Self {
            method: model.method,
            step_secs: FIRST_STEP_SECS.min(model.max_step_secs),
            stats: IntegratorStats::default(),
            limits: StepLimits::default(),
            worst_error: 0,
            memory: DriverMemory {
                idle_trials: 0,
                edge_steps: 0,
            },
            idle_since: None,
            ws: Workspace::new(model.boid_count),
            f0: vec![0.0; len],
            stages: vec![vec![0.0; len]; 7],
            trial: vec![0.0; len],
            next: vec![0.0; len],
            jacobian: DMatrix::zeros(0, 0),
            jacobian_fresh: false,
            jacobian_former: FieldJacobian::default(),
            dense: DenseStep::default(),
            rodas_dense: [vec![0.0; len], vec![0.0; len]],
            lu: RosenbrockLu::default(),
            rosenbrock_k: std::array::from_fn(|_| Vec::with_capacity(len)),
            rhs: Vec::with_capacity(len),
        };
        integrator.restart(model, state)?;
        Ok(integrator)
    }

    /// Re-evaluates at `state` after the model or the state changed, keeping the step size.
    pub fn restart(&mut self, model: &Model, state: &[f64]) -> Result<(), DomainViolation> {
        let len = state.len();
        if self.f0.len() != len {
            *self = Self {
                f0: vec![0.0; len],
                stages: vec![vec![0.0; len]; 7],
                trial: vec![0.0; len],
                next: vec![0.0; len],
                ws: Workspace::new(model.boid_count),
                rodas_dense: [vec![0.0; len], vec![0.0; len]],
                ..self.clone()
            };
        }
        self.method = model.method;
        self.step_secs = self.step_secs.min(model.max_step_secs);
        self.jacobian_fresh = false;
        // A restart (an edit, an event) starts a new solution: no step to interpolate.
        self.dense.h = 0.0;
        self.stats.field_evals += 1;
        control::derivative(model, state, &mut self.ws, &mut self.f0)?;
        // An edit is progress of its own: the watchdog starts again.
        self.memory = DriverMemory {
            idle_trials: 0,
            edge_steps: 0,
        };
        self.idle_since = None;
        Ok(())
    }

    /// The continuous solution over the last accepted step (empty before the
    /// first and after a restart).
    pub fn dense(&self) -> &DenseStep {
        &self.dense
    }

    /// The evaluation of L, its gradient and the controls at the last accepted state.
    pub fn workspace(&self) -> &Workspace {
        &self.ws
    }

    /// Work counters.
    pub fn stats(&self) -> IntegratorStats {
        self.stats
    }

    /// What limited the steps so far.
    pub fn step_limits(&self) -> &StepLimits {
        &self.limits
    }

    /// The step the controller will try next (s): with the state and the
    /// time, all a restored integrator needs to continue bit for bit.
    pub fn next_step_secs(&self) -> f64 {
        self.step_secs
    }

    /// The driver's memory between steps (for a checkpoint).
    pub fn memory(&self) -> DriverMemory {
        self.memory
    }

    /// Continues with the controller's proposal `step_secs` (ignored unless
    /// finite and > 0), counters `stats` and the driver's `memory` (kept as
    /// the restart left it if `None`), from a checkpoint.
    pub fn resume_with(
        &mut self,
        step_secs: f64,
        stats: IntegratorStats,
        memory: Option<DriverMemory>,
    ) {
        if step_secs.is_finite() && step_secs > 0.0 {
            self.step_secs = step_secs;
        }
        self.stats = stats;
        if let Some(memory) = memory {
            self.memory = memory;
        }
        self.idle_since = None;
    }

    // A numerical kernel, long on purpose: one adaptive step with its error control,
    // domain and rise rejections (each branch reads the stage state in place).
    /// Takes one accepted step from `(t, state)` of at most `max_step_secs`,
    /// updating both in place. Returns the step taken (s).
    pub fn step(
        &mut self,
        model: &Model,
        state: &mut [f64],
        time_secs: &mut f64,
        max_step_secs: f64,
    ) -> Result<f64, IntegrateError> {
        let limit = max_step_secs.min(model.max_step_secs);
        if limit <= 16.0 * f64::EPSILON * time_secs.abs().max(1.0) {
            // Below the resolution of t: only the clock moves (a caller landing on a time).
            *time_secs += limit.max(0.0);
            return Ok(limit.max(0.0));
        }
        // The caller clipped the step (to land on a time): no sign of trouble.
        let clipped_by_caller = max_step_secs < model.max_step_secs;
        if self.memory.idle_trials == 0 || self.idle_since.is_none() {
            self.idle_since = Some(IdleWindow::at(*time_secs, self.stats));
        }
        let mut last_rejection = None;
        let mut rejected = false;
        // Whether a trial of this step was refused for the edge that f64 resolves.
        let mut pressed = false;
        // L at the state the step starts from (the workspace holds its evaluation), and
        // the most it may rise: where L does not depend on t, dL/dt = −Σ δ v² ≤ 0 exactly.
        let start_lyapunov = self.ws.lyapunov;
        let rise_limit = (!model.moving())
            .then(|| start_lyapunov + L_RISE_ROUNDINGS * l_rounding(model, state, &self.ws));
        loop {
            let h = self.step_secs.min(limit);
            let h_min = 16.0 * f64::EPSILON * time_secs.abs().max(1.0);
            if h < h_min {
                return Err(self.gave_up(model, state, *time_secs, h, last_rejection));
            }
            self.memory.idle_trials += 1;
            if self.memory.idle_trials > NO_PROGRESS_TRIALS {
                return Err(self.no_progress(model, *time_secs, last_rejection));
            }
            let attempt = match self.method {
                Solver::Rosenbrock => self.try_rosenbrock(model, state, h),
                Solver::Rodas4 => self.try_rodas4(model, state, h),
                Solver::Dopri5 => self.try_dopri5(model, state, h).map_err(TrialFailure::from),
            }
            .and_then(|error| {
                // A trial it would accept must end resolvably inside D(L).
                let acceptable = error.is_finite() && error <= 1.0;
                match acceptable.then(|| unresolved(model, &self.next, &self.ws)) {
                    Some(Some(violation)) => Err(TrialFailure::Unresolved(violation)),
                    _ => Ok(error),
                }
            });
            match &attempt {
                Err(TrialFailure::Domain(violation)) => self.limits.note_domain(violation, false),
                Err(TrialFailure::Unresolved(violation)) => {
                    self.limits.note_domain(violation, true);
                }
                Ok(error) if error.is_finite() => {
                    self.limits.note_error(model, self.worst_error);
                }
                _ => {}
            }
            match attempt {
                Err(failure) => {
                    if matches!(failure, TrialFailure::Singular) {
                        self.stats.rejected_singular += 1;
                    } else {
                        self.stats.rejected_domain += 1;
                    }
                    if let TrialFailure::Unresolved(_) = failure
                        && (h < PROGRESS_FRACTION * time_secs.abs().max(1.0)
                            || self.memory.edge_steps + 1 >= EDGE_STEPS)
                    {
                        // The solution itself runs onto the edge that f64 resolves: smaller
                        // steps would only creep towards it (the trials of a Zeno approach)
                        // or slide along it, so the run ends here, at the edge.
                        return Err(self.gave_up(
                            model,
                            state,
                            *time_secs,
                            h,
                            Some(Rejection::Failure(failure)),
                        ));
                    }
                    pressed |= matches!(failure, TrialFailure::Unresolved(_));
                    if let Some(window) = &mut self.idle_since {
                        window.last_failure = Some(failure);
                    }
                    last_rejection = Some(Rejection::Failure(failure));
                    rejected = true;
                    self.step_secs = h * DOMAIN_SHRINK;
                }
                Ok(error)
                    if error.is_finite()
                        && error <= 1.0
                        && (!self.ws.lyapunov.is_finite()
                            || rise_limit.is_some_and(|limit| self.ws.lyapunov > limit)) =>
                {
                    // Within the tolerances but L rose (or overflowed): the step is too
                    // long for the barriers' curvature here. Halve it (the error estimate
                    // says nothing of how much shorter it must be).
                    self.stats.rejected_rise += 1;
                    last_rejection = Some(Rejection::Rise {
                        lyapunov: self.ws.lyapunov,
                        limit: rise_limit.unwrap_or(f64::INFINITY),
                        start: start_lyapunov,
                    });
                    self.step_secs = h * 0.5;
                    rejected = true;
                }
                Ok(error) if error.is_finite() && error <= 1.0 => {
                    let (order, grow) = (self.method.error_order(), MAX_GROWTH);
                    // No growth right after a rejection (Hairer's rule).
                    let max_factor = if rejected { 1.0 } else { grow };
                    let factor = if error == 0.0 {
                        max_factor
                    } else {
                        (SAFETY * error.powf(-1.0 / order)).clamp(MIN_SHRINK, max_factor)
                    };
                    // A step clipped by the caller must not shrink the controller's proposal.
                    self.step_secs = (h * factor).max(if h < self.step_secs {
                        self.step_secs
                    } else {
                        0.0
                    });
                    self.dense.record(
                        *time_secs,
                        h,
                        [state, &self.next],
                        [&self.f0, &self.stages[6]],
                    );
                    match self.method {
                        Solver::Dopri5 => {
                            dopri5_dense_r5(&self.stages, h, self.dense.dopri5_r5());
                        }
                        Solver::Rodas4 => {
                            let [c2, c3] = self.dense.rodas_c2_c3();
                            c2.clone_from(&self.rodas_dense[0]);
                            c3.clone_from(&self.rodas_dense[1]);
                        }
                        Solver::Rosenbrock => {}
                    }
                    state.copy_from_slice(&self.next);
                    self.f0.copy_from_slice(&self.stages[6]);
                    self.jacobian_fresh = false;
                    if (clipped_by_caller && h == max_step_secs)
                        || h >= PROGRESS_FRACTION * time_secs.abs().max(1.0)
                    {
                        self.memory.idle_trials = 0;
                    } else if let Some(window) = &mut self.idle_since {
                        window.note_step(h);
                    }
                    self.memory.edge_steps = if pressed {
                        self.memory.edge_steps + 1
                    } else {
                        0
                    };
                    *time_secs += h;
                    self.stats.accepted += 1;
                    return Ok(h);
                }
                Ok(error) => {
                    self.stats.rejected_error += 1;
                    let order = self.method.error_order();
                    let factor = if error.is_finite() {
                        (SAFETY * error.powf(-1.0 / order)).clamp(MIN_SHRINK, 1.0)
                    } else {
                        MIN_SHRINK
                    };
                    last_rejection = Some(Rejection::Error {
                        entry: self.worst_error,
                        norm: error,
                    });
                    self.step_secs = h * factor;
                    rejected = true;
                }
            }
        }
    }

    /// Why the step fell below the resolution of t, from the last rejection
    /// (a domain or a singular matrix if any trial of the step met one).
    fn gave_up(
        &self,
        model: &Model,
        state: &[f64],
        time_secs: f64,
        step_secs: f64,
        last: Option<Rejection>,
    ) -> IntegrateError {
        let near = model.barrier_near(state);
        match last {
            Some(Rejection::Failure(
                failure @ (TrialFailure::Domain(violation) | TrialFailure::Unresolved(violation)),
            )) => IntegrateError::LeftDomain {
                time_secs,
                step_secs,
                violation,
                unresolved: matches!(failure, TrialFailure::Unresolved(_)),
                near,
            },
            Some(Rejection::Failure(TrialFailure::Singular)) => IntegrateError::SingularMatrix {
                time_secs,
                step_secs,
            },
            Some(Rejection::Rise {
                lyapunov,
                limit,
                start,
            }) => IntegrateError::StepTooSmall {
                time_secs,
                step_secs,
                cause: Shrink::Rise {
                    lyapunov,
                    limit,
                    start,
                },
                near,
            },
            Some(Rejection::Error { entry, norm }) => IntegrateError::StepTooSmall {
                time_secs,
                step_secs,
                cause: Shrink::Error {
                    entry: model.state_entry_name(entry),
                    norm,
                },
                near,
            },
            None => IntegrateError::StepTooSmall {
                time_secs,
                step_secs,
                cause: Shrink::Error {
                    entry: model.state_entry_name(self.worst_error),
                    norm: f64::NAN,
                },
                near,
            },
        }
    }

    /// The watchdog's ending: [`NO_PROGRESS_TRIALS`] trials since the last
    /// step of progress, with what held the steps back.
    fn no_progress(
        &self,
        model: &Model,
        time_secs: f64,
        last: Option<Rejection>,
    ) -> IntegrateError {
        let window = self
            .idle_since
            .unwrap_or_else(|| IdleWindow::at(time_secs, self.stats));
        let counted = |now: u64, then: u64| now.saturating_sub(then);
        let (before, now) = (window.stats, self.stats);
        let rejected = [
            counted(now.rejected_error, before.rejected_error),
            counted(now.rejected_rise, before.rejected_rise),
            counted(
                now.rejected_domain + now.rejected_singular,
                before.rejected_domain + before.rejected_singular,
            ),
        ];
        // What was rejected most since the last progress (the last of each kind).
        let most = if rejected[2] >= rejected[0].max(rejected[1]) && rejected[2] > 0 {
            window.last_failure.map(Rejection::Failure).or(last)
        } else if rejected[1] > rejected[0] {
            Some(Rejection::Rise {
                lyapunov: f64::NAN,
                limit: f64::NAN,
                start: f64::NAN,
            })
        } else {
            last
        };
        let limiter = if window.accepted_largest_secs >= model.max_step_secs {
            format!(
                "the largest step allowed, integrator.max_step_secs = {:e} s",
                model.max_step_secs
            )
        } else {
            match most {
                Some(Rejection::Rise { .. }) => "L's rise over each trial".to_owned(),
                Some(Rejection::Error { entry, .. }) => {
                    format!("the error of {}", model.state_entry_name(entry))
                }
                Some(Rejection::Failure(TrialFailure::Domain(violation))) => {
                    format!(
                        "trials where {}",
                        violation.barrier.reached_by(violation.boid)
                    )
                }
                Some(Rejection::Failure(TrialFailure::Unresolved(violation))) => format!(
                    "trials closer than f64 resolves where {}",
                    violation.describe_approach()
                ),
                Some(Rejection::Failure(TrialFailure::Singular)) => {
                    "a singular Rosenbrock matrix".to_owned()
                }
                None => format!("the error of {}", model.state_entry_name(self.worst_error)),
            }
        };
        IntegrateError::NoProgress {
            time_secs,
            since_secs: window.since_secs,
            trials: NO_PROGRESS_TRIALS,
            accepted: counted(now.accepted, before.accepted),
            largest_step_secs: window.accepted_largest_secs,
            rejected,
            limiter,
        }
    }

    /// Weighted RMS norm of `error` against the tolerances at `y0` and `y1`;
    /// keeps the index of the largest scaled error (the first of equals) for
    /// [`StepLimits`], from the same pass.
    fn error_norm(&mut self, model: &Model, y0: &[f64]) -> f64 {
        let mut worst = (0, -1.0);
        let sum: f64 = scaled_errors(model, y0, &self.next, &self.trial)
            .enumerate()
            .map(|(index, scaled)| {
                let size = scaled.abs();
                if size > worst.1 {
                    worst = (index, size);
                }
                scaled.powi(2)
            })
            .sum();
        self.worst_error = worst.0;
        (sum / self.trial.len().max(1) as f64).sqrt()
    }

    fn eval(
        &mut self,
        model: &Model,
        state_index: Option<usize>,
        out_index: usize,
    ) -> Result<(), DomainViolation> {
        self.stats.field_evals += 1;
        let input = match state_index {
            None => &self.trial,
            Some(_) => &self.next,
        };
        control::derivative(model, input, &mut self.ws, &mut self.stages[out_index])
    }

    /// One Dormand–Prince trial of size h; leaves the 5th-order state in `next`
    /// and f(next) in `stages[6]`; returns the error norm.
    fn try_dopri5(&mut self, model: &Model, y: &[f64], h: f64) -> Result<f64, DomainViolation> {
        const C: [[f64; 6]; 6] = [
            [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
            [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
            [
                19372.0 / 6561.0,
                -25360.0 / 2187.0,
                64448.0 / 6561.0,
                -212.0 / 729.0,
                0.0,
                0.0,
            ],
            [
                9017.0 / 3168.0,
                -355.0 / 33.0,
                46732.0 / 5247.0,
                49.0 / 176.0,
                -5103.0 / 18656.0,
                0.0,
            ],
            [
                35.0 / 384.0,
                0.0,
                500.0 / 1113.0,
                125.0 / 192.0,
                -2187.0 / 6784.0,
                11.0 / 84.0,
            ],
        ];
        const E: [f64; 7] = [
            71.0 / 57600.0,
            0.0,
            -71.0 / 16695.0,
            71.0 / 1920.0,
            -17253.0 / 339200.0,
            22.0 / 525.0,
            -1.0 / 40.0,
        ];
        self.stages[0].copy_from_slice(&self.f0);
        for (stage, row) in C.iter().enumerate() {
            // Stage `stage + 1` from stages 0..=stage.
            let target_is_next = stage == 5;
            {
                let (done, _) = self.stages.split_at(stage + 1);
                let out = if target_is_next {
                    &mut self.next
                } else {
                    &mut self.trial
                };
                for (index, value) in out.iter_mut().enumerate() {
                    let mut sum = 0.0;
                    for (coefficient, k) in row.iter().zip(done) {
                        sum += coefficient * k[index];
                    }
                    *value = y[index] + h * sum;
                }
            }
            self.eval(model, target_is_next.then_some(0), stage + 1)?;
        }
        let len = y.len();
        for index in 0..len {
            let mut sum = 0.0;
            for (coefficient, k) in E.iter().zip(&self.stages) {
                sum += coefficient * k[index];
            }
            self.trial[index] = h * sum;
        }
        Ok(self.error_norm(model, y))
    }

    /// One Rosenbrock 2(3) trial of size h; leaves the 2nd-order state in
    /// `next` and f(next) in `stages[6]`; returns the error norm.
    fn try_rosenbrock(&mut self, model: &Model, y: &[f64], h: f64) -> Result<f64, TrialFailure> {
        let d = 1.0 / (2.0 + std::f64::consts::SQRT_2);
        let e32 = 6.0 + std::f64::consts::SQRT_2;
        let len = y.len();
        if !self.jacobian_fresh {
            self.form_jacobian(model, y)?;
        }
        self.lu
            .factor(&self.jacobian, -h * d, 1.0, model.boid_count);
        let [k1, _, _, f0, _, _] = &mut self.rosenbrock_k;
        f0.clone_from(&self.f0);
        if !self.lu.solve(f0, k1) {
            return Err(TrialFailure::Singular);
        }
        for index in 0..len {
            self.trial[index] = y[index] + 0.5 * h * k1[index];
        }
        self.eval(model, None, 1)?;
        let [k1, k2, _, _, f1, _] = &mut self.rosenbrock_k;
        f1.clone_from(&self.stages[1]);
        self.rhs.clear();
        self.rhs
            .extend(f1.iter().zip(k1.iter()).map(|(f, k)| f - k));
        if !self.lu.solve(&self.rhs, k2) {
            return Err(TrialFailure::Singular);
        }
        for (k, k1) in k2.iter_mut().zip(k1.iter()) {
            *k += k1;
        }
        for index in 0..len {
            self.next[index] = y[index] + h * k2[index];
        }
        self.eval(model, Some(0), 6)?;
        let [k1, k2, k3, f0, f1, _] = &mut self.rosenbrock_k;
        let f2 = &self.stages[6];
        self.rhs.clear();
        self.rhs.extend((0..len).map(|index| {
            f2[index] - e32 * (k2[index] - f1[index]) - 2.0 * (k1[index] - f0[index])
        }));
        if !self.lu.solve(&self.rhs, k3) {
            return Err(TrialFailure::Singular);
        }
        for index in 0..len {
            self.trial[index] = h / 6.0 * (k1[index] - 2.0 * k2[index] + k3[index]);
        }
        Ok(self.error_norm(model, y))
    }

    // A numerical kernel, long on purpose: RODAS's six stages over one LU, written out
    // as Hairer & Wanner's rodas.f does.
    /// One RODAS 4(3) trial of size h (Hairer & Wanner, *Solving ODEs II*,
    /// VI.4, the coefficients of their `rodas.f`; autonomous field, so no
    /// ∂f/∂t terms): stages (I/(γh) − J) k_i = f(y + Σ a_ij k_j) + Σ (c_ij/h) k_j,
    /// y₁ = y + a5·k + k5 + k6 (stiffly accurate), error k6. Leaves y₁ in
    /// `next` and f(y₁) in `stages[6]`; returns the error norm.
    fn try_rodas4(&mut self, model: &Model, y: &[f64], h: f64) -> Result<f64, TrialFailure> {
        const GAMMA: f64 = 0.25;
        const A: [[f64; 4]; 4] = [
            [1.544, 0.0, 0.0, 0.0],
            [0.946_678_528_081_582_6, 0.255_701_169_898_328_4, 0.0, 0.0],
            [
                3.314_825_187_068_521,
                2.896_124_015_972_201,
                0.998_641_913_997_781_7,
                0.0,
            ],
            [
                1.221_224_509_226_641,
                6.019_134_481_288_629,
                12.537_083_329_320_87,
                -0.687_886_036_105_895,
            ],
        ];
        const C: [[f64; 5]; 5] = [
            [-5.6688, 0.0, 0.0, 0.0, 0.0],
            [
                -2.430_093_356_833_875,
                -0.206_359_915_709_191_5,
                0.0,
                0.0,
                0.0,
            ],
            [
                -0.107_352_905_815_137_5,
                -9.594_562_251_023_355,
                -20.470_286_148_096_16,
                0.0,
                0.0,
            ],
            [
                7.496_443_313_967_647,
                -10.246_804_314_643_52,
                -33.999_903_528_199_05,
                11.708_908_932_061_6,
                0.0,
            ],
            [
                8.083_246_795_921_522,
                -7.981_132_988_064_893,
                -31.521_594_328_743_71,
                16.319_305_431_231_36,
                -6.058_818_238_834_054,
            ],
        ];
        let len = y.len();
        if !self.jacobian_fresh {
            self.form_jacobian(model, y)?;
        }
        self.lu
            .factor(&self.jacobian, -1.0, 1.0 / (GAMMA * h), model.boid_count);
        let mut k = std::mem::take(&mut self.rosenbrock_k);
        let result = self.rodas_stages(model, y, h, &mut k, &A, &C);
        self.rosenbrock_k = k;
        result?;
        let k = &self.rosenbrock_k;
        for ((next, trial), k6) in self.next.iter_mut().zip(self.trial.iter_mut()).zip(&k[5]) {
            *next = *trial + k6;
            *trial = *k6;
        }
        // The continuous extension's stage combinations (`rodas.f`'s D coefficients).
        const D: [[f64; 5]; 2] = [
            [
                10.126_235_083_445_86,
                -7.487_995_877_610_167,
                -34.800_918_615_557_47,
                -7.992_771_707_568_823,
                1.025_137_723_295_662,
            ],
            [
                -0.676_280_339_280_125_3,
                6.087_714_651_680_015,
                16.430_843_208_924_78,
                24.767_225_114_183_86,
                -6.594_389_125_716_872,
            ],
        ];
        for (out, d) in self.rodas_dense.iter_mut().zip(D) {
            out.resize(len, 0.0);
            for (index, value) in out.iter_mut().enumerate() {
                *value = d.iter().zip(k).map(|(c, k)| c * k[index]).sum();
            }
        }
        self.eval(model, Some(0), 6)?;
        Ok(self.error_norm(model, y))
    }

    /// RODAS's six stages k_1 … k_6 over the factorised W (into `k`).
    fn rodas_stages(
        &mut self,
        model: &Model,
        y: &[f64],
        h: f64,
        k: &mut [Vec<f64>],
        a: &[[f64; 4]; 4],
        c: &[[f64; 5]; 5],
    ) -> Result<(), TrialFailure> {
        let len = y.len();
        if !self.lu.solve(&self.f0, &mut k[0]) {
            return Err(TrialFailure::Singular);
        }
        for stage in 1..6 {
            // The stage's state: y + Σ a_ij k_j; the last stage adds k5 to stage 5's state.
            let row = &a[(stage - 1).min(3)];
            for index in 0..len {
                let mut value = y[index];
                for (j, coefficient) in row.iter().enumerate().take(stage.min(4)) {
                    value += coefficient * k[j][index];
                }
                if stage == 5 {
                    value += k[4][index];
                }
                self.trial[index] = value;
            }
            self.eval(model, None, 1)?;
            let c = &c[stage - 1];
            self.rhs.clear();
            self.rhs.extend((0..len).map(|index| {
                let mut value = self.stages[1][index];
                for (j, coefficient) in c.iter().enumerate().take(stage) {
                    value += coefficient / h * k[j][index];
                }
                value
            }));
            if !self.lu.solve(&self.rhs, &mut k[stage]) {
                return Err(TrialFailure::Singular);
            }
        }
        Ok(())
    }

    /// The Jacobian of the vector field at `y` (stays valid until `y`
    /// changes), by the structured forward difference of
    /// [`FieldJacobian`](crate::sim::jacobian::FieldJacobian): each column
    /// f(y + δ e_j) − f(y) over δ, δ the square root of ε times |y_j| (at least
    /// 1e-3 of it), stepping away from a barrier when the forward point leaves
    /// D(L), with only what y_j touches evaluated again.
    fn form_jacobian(&mut self, model: &Model, y: &[f64]) -> Result<(), DomainViolation> {
        let before = self.jacobian_former.full_evaluations();
        let result = self.jacobian_former.form(model, y, &mut self.jacobian);
        self.stats.field_evals += self.jacobian_former.full_evaluations() - before;
        result?;
        self.stats.jacobians += 1;
        self.jacobian_fresh = true;
        Ok(())
    }
}

/// The barrier a trial's end `state` (evaluated in `ws`) comes closer to
/// than f64 resolves, if any ([`Model::unresolved_barrier`]). Cheap on the
/// way: the speeds and turn rates exactly (O(n)), the distances through the
/// evaluation's smallest clearances against a bound of their rounding at the
/// coordinates in play; the whole scan (O(n²)) only when one is suspect.
pub fn unresolved(model: &Model, state: &[f64], ws: &Workspace) -> Option<DomainViolation> {
    use crate::sim::domain::{RESOLUTION_FACTOR, limit_rounding};
    use crate::sim::state::{OMEGA, V, X, Y};
    let mut reach: f64 = 0.0;
    for s in state.chunks_exact(BOID_DIM).take(model.boid_count) {
        for (quantity, limit) in [(s[V], model.v_max), (s[OMEGA], model.omega_max)] {
            let value = 0.5 * (limit * limit - quantity * quantity);
            if value <= RESOLUTION_FACTOR * limit_rounding(quantity, limit) {
                return model.unresolved_barrier(state);
            }
        }
        reach = reach.max(s[X].abs() + s[Y].abs());
    }
    // A clearance c of a ring r has W ≈ r c and a rounding below
    // ε (2 r² + r (|p|₁ + |o|₁)) (`barrier_rounding`): resolved once
    // c ≥ F ε (2 r + |p|₁ + |o|₁). Twice that bound screens.
    let suspect = |clearance: f64, ring: f64, other_reach: f64| {
        clearance < 2.0 * RESOLUTION_FACTOR * f64::EPSILON * (2.0 * ring + reach + other_reach)
    };
    let (mut ring, mut other_reach): (f64, f64) = (0.0, 0.0);
    for repeller in model.repellers_at(model.time_of(state)) {
        ring = ring.max(repeller.ring);
        let [ax, ay, bx, by] = repeller.segment;
        other_reach = other_reach.max((ax.abs() + ay.abs()).max(bx.abs() + by.abs()));
    }
    let two_rv = 2.0 * model.protective_radius;
    let (_, pair_clearance) = crate::sim::clearances_of(model, ws);
    if suspect(
        ws.min_obstacle_clearance.min(ws.min_wall_clearance),
        ring,
        other_reach,
    ) || suspect(pair_clearance, two_rv, reach)
    {
        return model.unresolved_barrier(state);
    }
    None
}

/// Dormand–Prince's fifth dense-output vector h Σ d_i k_i (`contd5`'s
/// `rcont5`, Hairer's `dopri5.f`) from the stages k_1…k_7 of the accepted
/// trial, into `out`.
fn dopri5_dense_r5(stages: &[Vec<f64>], h: f64, out: &mut Vec<f64>) {
    const D: [f64; 7] = [
        -12_715_105_075.0 / 11_282_082_432.0,
        0.0,
        87_487_479_700.0 / 32_700_410_799.0,
        -10_690_763_975.0 / 1_880_347_072.0,
        701_980_252_875.0 / 199_316_789_632.0,
        -1_453_857_185.0 / 822_651_844.0,
        69_997_945.0 / 29_380_423.0,
    ];
    out.clear();
    out.extend(stages[0].iter().map(|k| h * D[0] * k));
    for (coefficient, stage) in D.iter().zip(stages).skip(2) {
        let scaled = h * coefficient;
        for (value, k) in out.iter_mut().zip(stage) {
            *value += scaled * k;
        }
    }
}
