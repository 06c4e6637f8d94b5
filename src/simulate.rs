//! Batch runs: integrate a scenario to `t_end`, write the sampled trajectory as
//! CSV and a JSON summary of the run's metrics.
//!
//! How it works: the flock takes whole steps of the same adaptive integrator
//! the live thread uses; only the last is clipped, to land on `t_end` (and a
//! scheduled event's time is landed on). The rows are read from each step's
//! dense output ([`crate::sim::dense`]) at the sample times, so the run takes
//! the same steps whatever `--sample-dt` is, and its summary, measured by the
//! located observer of [`crate::sim::metrics`] over every step, is the same
//! bit for bit. Output files are written under a temporary name beside the
//! target and renamed when the run ends, so an interrupted run never leaves a
//! half file under the final name; a run that leaves the domain of L keeps
//! the rows it wrote, records the error in the summary and reports it.

use std::io::{BufWriter, Write as _};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::io::write_atomically;
use crate::sim::params::spec::{self, ParamSpec};
use crate::sim::{
    BoidState, Flock, IntegratorStats, Model, Passage, SimError, ValidScenario, Workspace,
};

/// Options of a batch run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateOptions {
    /// Simulated duration (s, default: 300, > 0).
    pub t_end_secs: f64,
    /// Time between CSV samples (s, default: 0.1, > 0).
    pub sample_dt_secs: f64,
    /// Overrides the scenario's relative tolerance.
    pub rtol: Option<f64>,
    /// Overrides the scenario's absolute tolerance.
    pub atol: Option<f64>,
    /// Where to write the trajectory CSV (none: not written).
    pub out: Option<PathBuf>,
    /// Where to write the summary JSON (none: not written).
    pub summary: Option<PathBuf>,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        Self {
            t_end_secs: 300.0,
            sample_dt_secs: 0.1,
            rtol: None,
            atol: None,
            out: None,
            summary: None,
        }
    }
}

/// Header of the trajectory CSV.
pub const CSV_HEADER: &str = "t,boid,x,y,theta,v,omega,sigma,eta,L";

/// The extra states a CSV row carries after [`CSV_HEADER`]'s columns, where
/// the scenario has them: the formation heading ψ (`rotate = "formation"`),
/// the clock τ (a moving obstacle) and the slide's progress s (`parking =
/// "slide"`), so that L can be recomputed from the CSV alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExtraColumn {
    /// ψ (rad).
    Psi,
    /// τ (s).
    Tau,
    /// s (1 at the slide's start, 0 parked).
    Slide,
}

impl ExtraColumn {
    /// The column's name in the header.
    pub fn name(self) -> &'static str {
        match self {
            Self::Psi => "psi",
            Self::Tau => "tau",
            Self::Slide => "s",
        }
    }

    /// The columns of `model`'s extra states, in the state's order.
    pub fn of(model: &Model) -> Vec<Self> {
        [
            (Self::Psi, model.psi_index()),
            (Self::Tau, model.clock_index()),
            (Self::Slide, model.slide_index()),
        ]
        .into_iter()
        .filter_map(|(column, index)| index.map(|_| column))
        .collect()
    }

    /// The column's value in `state` of `model` (`None` where the model has no such state).
    fn value(self, model: &Model, state: &[f64]) -> Option<f64> {
        let index = match self {
            Self::Psi => model.psi_index(),
            Self::Tau => model.clock_index(),
            Self::Slide => model.slide_index(),
        }?;
        state.get(index).copied()
    }
}

/// A flock's route in the summary: where its leader started, the unit vector
/// towards its target, the target, and the obstacles' line across the route.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RouteSummary {
    /// Where the leader started.
    pub origin: [f64; 2],
    /// The unit vector towards the target.
    pub along: [f64; 2],
    /// How far the target was.
    pub length: f64,
    /// The obstacles' line across the route (null without fixed disks).
    pub gate: Option<crate::sim::metrics::Gate>,
}

/// What a run produced, as written to the summary JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case)] // `max_L_increase` is the field's documented name.
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// `log` or `quadratic`.
    pub attraction: String,
    /// The integration method used.
    pub method: String,
    /// Time reached (s): the requested end, or where the run stopped.
    pub t_end: f64,
    /// First time from which the leader stays within rt1, the formation error
    /// stays < rt1 and all |v|, |ω| < 1e-3 (null if never): the located root
    /// of the largest of those margins on the continuous solution, not a step
    /// end or a sample. Positions and speeds only: see [`Self::parking`] for
    /// whether the final headings were reached too.
    pub converged_at: Option<f64>,
    /// `converged` (parked, and every boid within [`HEADING_TOLERANCE`] of
    /// its final orientation at `t_end`), `parked, heading not reached`, or
    /// `not parked`.
    pub parking: String,
    /// Per boid, θ_i − t_i3 at `t_end` wrapped to (−π, π] (rad; the target
    /// heading of a follower turns with its formation).
    pub final_heading_error: Vec<f64>,
    /// min over time of centre distance − (ro_k + r_v) (null without
    /// obstacles): the minimum of the continuous solution, located between
    /// steps, so at or below any sampled value.
    pub min_obstacle_clearance: Option<f64>,
    /// min over time of the distance to a wall's segment − (h_k + r_v) (null
    /// without walls): the continuous minimum, likewise.
    pub min_wall_clearance: Option<f64>,
    /// min over time of distance − 2 r_v (null with one boid): the continuous
    /// minimum, likewise.
    pub min_boid_clearance: Option<f64>,
    /// max over time of |v_i|: the continuous maximum.
    pub max_abs_v: f64,
    /// max over time of |ω_i|: the continuous maximum.
    pub max_abs_omega: f64,
    /// L at t = 0.
    pub L_initial: f64,
    /// L at `t_end`.
    pub L_final: f64,
    /// Largest rise of L between consecutive accepted steps.
    pub max_L_increase: f64,
    /// Largest ∂L/∂t over the accepted steps: how fast the moving obstacles
    /// alone raised L (null when no obstacle moves; dL/dt = −Σ δ v² + ∂L/∂t).
    pub max_dL_dt_motion: Option<f64>,
    /// Formation error at `t_end`: max over followers of the distance to the ghost target.
    pub final_formation_error: f64,
    /// Leader's distance from its target centre at `t_end` (the farthest
    /// leader's with several flocks).
    pub final_leader_distance: f64,
    /// Per boid: which way it passed the obstacles, and when it crossed their
    /// line (the located root) and at which y.
    pub passages: Vec<Passage>,
    /// Each flock's route (from its leader's start towards its target) and
    /// the obstacles' line across it, along which the passages and moments
    /// are measured (`sim::metrics`; null for a leader that starts on its
    /// target).
    pub routes: Vec<Option<RouteSummary>>,
    /// When the formation formed, split, passed, rejoined and the leader
    /// arrived (s; null if never): each a root located on the continuous
    /// solution (a crossing's time, the time a distance fell below its
    /// tolerance), by the rules of `sim::metrics` that the timeline, the
    /// what-if prediction and `figures`' panels share.
    pub moments: crate::sim::metrics::Moments,
    /// Integrator work.
    pub steps: IntegratorStats,
    /// What limited the steps, most trials first (at most [`LIMITS_LISTED`]):
    /// the boid whose error estimate was the largest of a trial (it sets the
    /// next step), or the barrier a trial that left D(L) reached.
    pub limited_by: Vec<StepLimit>,
    /// Why the run stopped early (null if it reached `t_end`).
    pub error: Option<String>,
    /// The scheduled events that applied, in order: time, entry, what
    /// changed, L just before and just after (L is a new function after each).
    pub events: Vec<crate::sim::AppliedEvent>,
    /// The boid leading at `t_end` (1-based; flock 1's with several flocks).
    pub final_leader: usize,
    /// With several flocks, each flock at `t_end` (absent with one).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub flocks: Vec<FlockSummary>,
}

/// One flock at the end of a run (a summary with several flocks).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlockSummary {
    /// The flock's number (1-based).
    pub flock: usize,
    /// Its boids (1-based).
    pub boids: Vec<usize>,
    /// Its leader (1-based).
    pub leader: usize,
    /// Its leader's distance from its target centre.
    pub leader_distance: f64,
    /// Whether its leader is within its target's radius.
    pub arrived: bool,
    /// Max over its followers of the distance to their ghost targets.
    pub formation_error: f64,
}

/// Each flock at the flock's current state (empty with one flock).
pub fn flock_summaries(flock: &crate::sim::Flock) -> Vec<FlockSummary> {
    use crate::sim::state::{BOID_DIM, X, Y};
    let model = flock.model();
    if model.flock_count() <= 1 {
        return Vec::new();
    }
    let state = flock.state();
    let ws = flock.evaluation();
    let miss = |i: usize| {
        (state[BOID_DIM * i + X] - ws.target_x[i]).hypot(state[BOID_DIM * i + Y] - ws.target_y[i])
    };
    model
        .flocks
        .iter()
        .enumerate()
        .map(|(f, head)| {
            let members: Vec<usize> = (0..model.boid_count)
                .filter(|i| model.flock_index(*i) == f)
                .collect();
            let leader_distance = miss(head.leader);
            FlockSummary {
                flock: f + 1,
                boids: members.iter().map(|i| i + 1).collect(),
                leader: head.leader + 1,
                leader_distance,
                arrived: leader_distance < head.target_radius,
                formation_error: members
                    .iter()
                    .filter(|i| **i != head.leader)
                    .map(|i| miss(*i))
                    .fold(0.0, f64::max),
            }
        })
        .collect()
}

/// Why a batch run failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// Bad options.
    #[error("{0}")]
    Options(String),
    /// The initial state is outside D(L) (validation should have caught it).
    #[error("the initial state is outside the domain of L: {0}")]
    Start(#[from] crate::sim::DomainViolation),
    /// The run left the domain of L; what was written so far is kept.
    #[error("the simulation stopped: {error}")]
    Stopped {
        /// Why.
        error: SimError,
        /// The summary up to that point (also written to the summary file).
        summary: Box<Summary>,
    },
    /// The summary could not be turned into JSON.
    #[error("cannot write the summary as JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// An output file could not be written.
    #[error("{path}: cannot write: {error}{}", crate::io::write_hint(.error))]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// Runs a scenario; `progress` is called with the flock after each sample
/// (t = 0, DT, 2·DT, …, and the state where a run stopped): at the states of
/// the CSV's rows.
///
/// The longest simulated time any command runs ([`MAX_SIM_SECS`]) and the
/// most samples ([`MAX_SAMPLES`]) or frames ([`MAX_FRAMES`]) it writes bound a
/// typo (`--t-end 1e308`, `--sample-dt 1e-300`) to an error instead of a run
/// that never ends or a file that fills the disk.
pub fn run(
    scenario: &ValidScenario,
    options: &SimulateOptions,
    mut progress: impl FnMut(&RunSample<'_>),
) -> Result<Summary, SimulateError> {
    let mut flock = flock_for(scenario, options)?;
    let initial_lyapunov = flock.lyapunov();

    let mut csv = match &options.out {
        Some(path) => Some(CsvWriter::create(path, flock.model())?),
        None => None,
    };
    let samples = options.t_end_secs / options.sample_dt_secs;
    if samples > MAX_SAMPLES as f64 {
        return Err(SimulateError::Options(format!(
            "--t-end {} with --sample-dt {} asks for {samples:.3e} samples; at most {MAX_SAMPLES}: make --sample-dt larger",
            options.t_end_secs, options.sample_dt_secs
        )));
    }
    let sample_count = (samples * (1.0 + 1e-12)).floor() as u64;
    let mut sampler = Sampler::new(options.sample_dt_secs, options.t_end_secs, sample_count);
    let mut emit = |sample: &RunSample<'_>| -> Result<(), SimulateError> {
        if let Some(csv) = csv.as_mut() {
            csv.write_sample(sample)?;
        }
        progress(sample);
        Ok(())
    };
    sampler.emit_through(&flock, &mut emit)?;
    // Whole steps: only the last is clipped to land on t_end, so the run is
    // the same whatever the sampling (rows come from each step's dense output).
    let mut stop = None;
    while options.t_end_secs - flock.time_secs()
        > 16.0 * f64::EPSILON * options.t_end_secs.abs().max(1.0)
    {
        if let Err(error) = flock.step(options.t_end_secs - flock.time_secs()) {
            // The state where it stopped (an event's time, the last accepted step) is a row too.
            sampler.emit_stop(&flock, &mut emit)?;
            stop = Some(error);
            break;
        }
        sampler.emit_through(&flock, &mut emit)?;
    }
    if stop.is_none() {
        // Lands exactly on t_end (the rest is below the rounding of t).
        flock.advance_to(options.t_end_secs).ok();
        sampler.emit_through(&flock, &mut emit)?;
    }
    if let Some(csv) = csv {
        csv.finish()?;
    }

    let summary = summarize(scenario, &flock, initial_lyapunov, stop.as_ref());
    if let Some(path) = &options.summary {
        let json = serde_json::to_string_pretty(&summary)?;
        write_atomically(path, json.as_bytes()).map_err(|error| SimulateError::Write {
            path: path.clone(),
            error,
        })?;
    }
    match stop {
        Some(error) => Err(SimulateError::Stopped {
            error,
            summary: Box::new(summary),
        }),
        None => Ok(summary),
    }
}

/// The run's flock, its options checked: the duration, the sampling, and
/// `--rtol`/`--atol` written into the parameters (so that a scheduled event
/// keeps them) and validated with them.
fn flock_for(scenario: &ValidScenario, options: &SimulateOptions) -> Result<Flock, SimulateError> {
    check_run_secs("--t-end", options.t_end_secs).map_err(SimulateError::Options)?;
    if !(options.sample_dt_secs.is_finite() && options.sample_dt_secs > 0.0) {
        return Err(SimulateError::Options(format!(
            "--sample-dt is {}; it must be a finite number of seconds > 0",
            options.sample_dt_secs
        )));
    }
    let mut model = scenario.model.clone();
    let mut params = scenario.scenario.params.clone();
    type Field = fn(&mut crate::sim::SimParams) -> &mut f64;
    let overrides: [(&str, Option<f64>, &ParamSpec, Field); 2] = [
        ("--rtol", options.rtol, &spec::RTOL, |p| {
            &mut p.integrator.rtol
        }),
        ("--atol", options.atol, &spec::ATOL, |p| {
            &mut p.integrator.atol
        }),
    ];
    for (flag, value, spec, field) in overrides {
        let Some(value) = value else { continue };
        if !spec.valid.accepts(value) {
            return Err(SimulateError::Options(format!(
                "{flag} is {value}; it must be {}",
                spec.valid.describe()
            )));
        }
        // Through the parameters, so that a scheduled event keeps it.
        *field(&mut params) = value;
    }
    if options.rtol.is_some() || options.atol.is_some() {
        model = params
            .validate(model.boid_count)
            .map_err(|problems| SimulateError::Options(format!("--rtol/--atol: {problems}")))?;
    }
    let flock = Flock::from_state(model, scenario.initial_state.clone(), 0.0)?
        .with_events(std::sync::Arc::new(params), scenario.schedule.clone());
    Ok(flock)
}

/// How near its final orientation t_i3 a parked boid must face for the run to
/// count as converged (rad).
pub const HEADING_TOLERANCE: f64 = 0.01;

/// θ − target wrapped to (−π, π].
pub fn heading_error(theta: f64, target: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = (theta - target).rem_euclid(TAU);
    if wrapped > PI { wrapped - TAU } else { wrapped }
}

/// The run's parking in words, and each boid's final heading error.
fn parking(flock: &Flock) -> (String, Vec<f64>) {
    let evaluation = flock.evaluation();
    let errors: Vec<f64> = (0..flock.model().boid_count)
        .map(|i| {
            let theta = flock.state()[crate::sim::state::BOID_DIM * i + crate::sim::state::THETA];
            heading_error(theta, evaluation.target_theta[i])
        })
        .collect();
    let words = if flock.metrics().converged_since.is_none() {
        "not parked"
    } else if errors.iter().all(|error| error.abs() <= HEADING_TOLERANCE) {
        "converged"
    } else {
        "parked, heading not reached"
    };
    (words.to_owned(), errors)
}

fn summarize(
    scenario: &ValidScenario,
    flock: &Flock,
    initial_lyapunov: f64,
    stop: Option<&SimError>,
) -> Summary {
    let metrics = flock.metrics();
    let finite = |value: f64| value.is_finite().then_some(value);
    let (parking, final_heading_error) = parking(flock);
    Summary {
        scenario: scenario.scenario.scene.name.clone(),
        attraction: flock.model().attraction.name().to_owned(),
        method: flock.model().method.name().to_owned(),
        t_end: flock.time_secs(),
        converged_at: metrics.converged_since,
        parking,
        final_heading_error,
        min_obstacle_clearance: finite(metrics.min_obstacle_clearance),
        min_wall_clearance: finite(metrics.min_wall_clearance),
        min_boid_clearance: finite(metrics.min_boid_clearance),
        max_abs_v: metrics.max_abs_v,
        max_abs_omega: metrics.max_abs_omega,
        L_initial: initial_lyapunov,
        L_final: flock.lyapunov(),
        max_L_increase: metrics.max_l_increase,
        max_dL_dt_motion: flock
            .model()
            .moving()
            .then_some(metrics.max_l_rate_from_motion),
        final_formation_error: metrics.formation_error,
        final_leader_distance: metrics.leader_distance,
        passages: metrics.passages.clone(),
        routes: metrics
            .routes
            .iter()
            .map(|route| {
                route.map(|route| RouteSummary {
                    origin: route.origin,
                    along: route.along,
                    length: route.length,
                    gate: crate::sim::metrics::Gate::across(&route, flock.model()),
                })
            })
            .collect(),
        moments: metrics.moments,
        steps: flock.integrator_stats(),
        limited_by: limited_by(flock.step_limits(), flock.model()),
        error: stop.map(ToString::to_string),
        events: flock.applied_events().to_vec(),
        final_leader: flock.model().leader + 1,
        flocks: flock_summaries(flock),
    }
}

// ---------------------------------------------------------------------------

/// How many of the step limits the summary lists.
pub const LIMITS_LISTED: usize = 8;

/// One entry of [`Summary::limited_by`].
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct StepLimit {
    /// What limited them: "boid 17's error", "boids 3 and 8 overlap", …
    pub what: String,
    /// Trial steps it limited.
    pub trials: u64,
}

/// The step limits of a run, most trials first.
fn limited_by(limits: &crate::sim::integrate::StepLimits, model: &Model) -> Vec<StepLimit> {
    let errors = limits
        .error_by_boid
        .iter()
        .enumerate()
        .map(|(block, trials)| StepLimit {
            what: block_name(model, block),
            trials: *trials,
        });
    let domain = limits
        .domain
        .iter()
        .map(|(boid, barrier, trials)| StepLimit {
            what: format!("a trial where {}", barrier.reached_by(*boid)),
            trials: *trials,
        });
    let mut all: Vec<StepLimit> = errors
        .chain(domain)
        .filter(|limit| limit.trials > 0)
        .collect();
    // Stable: ties keep boid order, then the barriers in the order first seen.
    all.sort_by_key(|limit| std::cmp::Reverse(limit.trials));
    all.truncate(LIMITS_LISTED);
    all
}

/// The name of state block `block` of [`StepLimits`](crate::sim::integrate::StepLimits):
/// a boid's five numbers, or one extra state by what it is.
fn block_name(model: &Model, block: usize) -> String {
    if block < model.boid_count {
        return format!("boid {}'s error", block + 1);
    }
    let index = crate::sim::state::BOID_DIM * model.boid_count + (block - model.boid_count);
    format!("{}'s error", model.state_entry_name(index))
}

/// One row of a run: the state at a sample time and its evaluation. A sample
/// on a step's end is that state; one inside a step is read from the step's
/// dense output (and the field evaluated there, apart from the integration),
/// so sampling never changes the steps a run takes.
pub struct RunSample<'a> {
    /// The sample time (s).
    pub time_secs: f64,
    /// The model in force.
    pub model: &'a Model,
    /// The state there.
    pub state: &'a [f64],
    /// L, its gradient and the controls there (`None` where the field could
    /// not be evaluated: a state read inside a step that grazes a barrier).
    pub evaluation: Option<&'a Workspace>,
}

impl RunSample<'_> {
    /// Boid `index` (0-based).
    pub fn boid(&self, index: usize) -> Option<BoidState> {
        BoidState::read(self.state, index)
    }

    /// (σ, η) of boid `index`, NaN without an evaluation.
    pub fn controls(&self, index: usize) -> (f64, f64) {
        self.evaluation.map_or((f64::NAN, f64::NAN), |ws| {
            (
                ws.sigma.get(index).copied().unwrap_or(f64::NAN),
                ws.eta.get(index).copied().unwrap_or(f64::NAN),
            )
        })
    }

    /// Boid `index`'s target heading there: its final orientation t_i3 (turned
    /// with its formation), NaN without an evaluation.
    pub fn target_heading(&self, index: usize) -> f64 {
        self.evaluation.map_or(f64::NAN, |ws| {
            ws.target_theta.get(index).copied().unwrap_or(f64::NAN)
        })
    }

    /// L there.
    pub fn lyapunov(&self) -> f64 {
        self.evaluation.map_or(f64::NAN, |ws| ws.lyapunov)
    }

    /// The smallest (obstacle, boid) clearances there (∞ when there is
    /// nothing to clear).
    pub fn clearances(&self) -> (f64, f64) {
        self.evaluation.map_or((f64::NAN, f64::NAN), |ws| {
            crate::sim::clearances_of(self.model, ws)
        })
    }

    /// The formation error and the leader's distance from its target there.
    pub fn formation(&self) -> (f64, f64) {
        crate::sim::metrics::formation_of(self.model, self.state)
    }
}

/// The sample times of a run and the rows due after each step.
struct Sampler {
    dt_secs: f64,
    t_end_secs: f64,
    count: u64,
    next: u64,
    last_secs: f64,
    state: Vec<f64>,
    rates: Vec<f64>,
    ws: Option<Workspace>,
}

impl Sampler {
    fn new(dt_secs: f64, t_end_secs: f64, count: u64) -> Self {
        Self {
            dt_secs,
            t_end_secs,
            count,
            next: 0,
            last_secs: f64::NEG_INFINITY,
            state: Vec::new(),
            rates: Vec::new(),
            ws: None,
        }
    }

    fn time(&self, k: u64) -> f64 {
        if k == 0 {
            0.0
        } else {
            (k as f64 * self.dt_secs).min(self.t_end_secs)
        }
    }

    /// Emits every row due up to the flock's time: on the step's end, the
    /// state itself; inside the step, its dense output.
    fn emit_through(
        &mut self,
        flock: &Flock,
        emit: &mut impl FnMut(&RunSample<'_>) -> Result<(), SimulateError>,
    ) -> Result<(), SimulateError> {
        let now = flock.time_secs();
        let rounding = 16.0 * f64::EPSILON * now.abs().max(1.0);
        let dense = flock.dense();
        while self.next <= self.count {
            let t = self.time(self.next);
            if t > now + rounding {
                break;
            }
            self.next += 1;
            let inside = t < now - rounding && !dense.is_empty() && dense.t1() == now;
            if inside {
                dense.state_at(dense.theta_of(t), &mut self.state);
                let model = flock.model();
                let ws = self
                    .ws
                    .get_or_insert_with(|| Workspace::new(model.boid_count));
                self.rates.resize(self.state.len(), 0.0);
                let evaluated =
                    crate::sim::control::derivative(model, &self.state, ws, &mut self.rates)
                        .is_ok();
                emit(&RunSample {
                    time_secs: t,
                    model,
                    state: &self.state,
                    evaluation: evaluated.then_some(&*ws),
                })?;
            } else {
                emit(&RunSample {
                    time_secs: t,
                    model: flock.model(),
                    state: flock.state(),
                    evaluation: Some(flock.evaluation()),
                })?;
            }
            self.last_secs = t;
        }
        Ok(())
    }

    /// Emits the state a run stopped at, unless a row is already there.
    fn emit_stop(
        &mut self,
        flock: &Flock,
        emit: &mut impl FnMut(&RunSample<'_>) -> Result<(), SimulateError>,
    ) -> Result<(), SimulateError> {
        self.emit_through(flock, emit)?;
        if flock.time_secs() > self.last_secs {
            emit(&RunSample {
                time_secs: flock.time_secs(),
                model: flock.model(),
                state: flock.state(),
                evaluation: Some(flock.evaluation()),
            })?;
            self.last_secs = flock.time_secs();
        }
        Ok(())
    }
}

/// The trajectory CSV, written to a temporary file and renamed at the end.
///
/// The rows are formatted and written on a thread of their own while the
/// run goes on (a float's shortest decimal costs about as much as the
/// integration of a 100-boid swarm): each sample's numbers travel there
/// whole, so the file is the same byte for byte.
struct CsvWriter {
    path: PathBuf,
    /// The channel of samples to the writer thread, and the thread, which
    /// hands the file back at the end (`None` once it is stopped).
    writer: Option<(
        crossbeam_channel::Sender<CsvSample>,
        std::thread::JoinHandle<std::io::Result<CsvFile>>,
    )>,
    /// The extra states after the first columns.
    extras: Vec<ExtraColumn>,
}

/// The CSV's temporary file, buffered.
type CsvFile = BufWriter<tempfile::NamedTempFile>;

/// Samples in flight to the writer thread at most (then the run waits).
const CSV_SAMPLES_IN_FLIGHT: usize = 64;

/// One sample's numbers, owned, for the writer thread.
struct CsvSample {
    time_secs: f64,
    lyapunov: f64,
    /// The extra columns' values (`None`: a live edit took the state away).
    extras: Vec<Option<f64>>,
    /// (1-based boid, x, y, θ, v, ω, σ, η) per row.
    boids: Vec<(usize, [f64; 7])>,
}

impl CsvSample {
    /// Appends the sample's rows: `t,boid,x,y,theta,v,omega,sigma,eta,L` and
    /// the extras, each number in Rust's shortest round-trip decimal. t, L and
    /// the extras are the same on every row of a sample, so they are
    /// formatted once.
    fn write_to(&self, text: &mut String) {
        use std::fmt::Write as _;
        text.clear();
        let mut tail = String::new();
        // Writing to a String cannot fail.
        let _ = write!(tail, "{}", self.lyapunov);
        for value in &self.extras {
            match value {
                Some(value) => {
                    let _ = write!(tail, ",{value}");
                }
                None => tail.push(','),
            }
        }
        let mut time = String::new();
        let _ = write!(time, "{}", self.time_secs);
        for (boid, [x, y, theta, v, omega, sigma, eta]) in &self.boids {
            let _ = writeln!(
                text,
                "{time},{boid},{x},{y},{theta},{v},{omega},{sigma},{eta},{tail}"
            );
        }
    }
}

impl CsvWriter {
    /// A CSV for a run of `model`: [`CSV_HEADER`], then its [`ExtraColumn`]s.
    fn create(path: &Path, model: &Model) -> Result<Self, SimulateError> {
        let write_error = |error| SimulateError::Write {
            path: path.to_owned(),
            error,
        };
        let temp = crate::io::temporary_beside(path, ".csv.part").map_err(write_error)?;
        let mut file = BufWriter::new(temp);
        let extras = ExtraColumn::of(model);
        let names: String = extras
            .iter()
            .map(|column| format!(",{}", column.name()))
            .collect();
        writeln!(file, "{CSV_HEADER}{names}").map_err(write_error)?;
        let (rows, receiver) = crossbeam_channel::bounded::<CsvSample>(CSV_SAMPLES_IN_FLIGHT);
        let writer = std::thread::Builder::new()
            .name("csv writer".to_owned())
            .spawn(move || {
                let mut text = String::new();
                for sample in receiver {
                    sample.write_to(&mut text);
                    file.write_all(text.as_bytes())?;
                }
                Ok(file)
            })
            .map_err(write_error)?;
        Ok(Self {
            path: path.to_owned(),
            writer: Some((rows, writer)),
            extras,
        })
    }

    fn write_sample(&mut self, sample: &RunSample<'_>) -> Result<(), SimulateError> {
        let boids = (0..sample.model.boid_count)
            .filter_map(|index| {
                let boid = sample.boid(index)?;
                let (sigma, eta) = sample.controls(index);
                Some((
                    index + 1,
                    [boid.x, boid.y, boid.theta, boid.v, boid.omega, sigma, eta],
                ))
            })
            .collect();
        let rows = CsvSample {
            time_secs: sample.time_secs,
            lyapunov: sample.lyapunov(),
            extras: self
                .extras
                .iter()
                .map(|column| column.value(sample.model, sample.state))
                .collect(),
            boids,
        };
        let sent = self
            .writer
            .as_ref()
            .is_some_and(|(channel, _)| channel.send(rows).is_ok());
        if !sent {
            // The writer stopped: its error says why.
            return Err(match self.stop_writer() {
                Err(error) => error,
                Ok(_) => self.write_error(std::io::Error::other("the CSV writer stopped")),
            });
        }
        Ok(())
    }

    /// The error of a failed write of this CSV.
    fn write_error(&self, error: std::io::Error) -> SimulateError {
        SimulateError::Write {
            path: self.path.clone(),
            error,
        }
    }

    /// Closes the channel and takes the file back from the writer thread.
    fn stop_writer(&mut self) -> Result<CsvFile, SimulateError> {
        let Some((rows, writer)) = self.writer.take() else {
            return Err(self.write_error(std::io::Error::other("the CSV writer already stopped")));
        };
        drop(rows);
        match writer.join() {
            Ok(result) => result.map_err(|error| self.write_error(error)),
            Err(_) => {
                Err(self.write_error(std::io::Error::other("the CSV writer thread panicked")))
            }
        }
    }

    fn finish(mut self) -> Result<(), SimulateError> {
        let file = self.stop_writer()?;
        let temp = file
            .into_inner()
            .map_err(|error| self.write_error(error.into_error()))?;
        temp.persist(&self.path)
            .map_err(|error| self.write_error(error.error))?;
        Ok(())
    }
}

impl Drop for CsvWriter {
    /// A run that ends early waits for its writer, so the temporary file is
    /// gone when the error is reported.
    fn drop(&mut self) {
        // The run's own error is the one reported.
        let _ = self.stop_writer();
    }
}

/// Longest simulated time a command runs (s): 11.6 days, ~3 300 times the
/// paper's 300 s. Beyond it a run takes days of wall time (the step is at most
/// `max_step_secs`), and a typo such as `--t-end 1e308` would never end.
pub const MAX_SIM_SECS: f64 = 1e6;
/// Most samples `simulate` writes (one CSV row per boid each).
pub const MAX_SAMPLES: u64 = 1_000_000;
/// Most frames `render` draws (27 hours of video at 10 frames/s).
pub const MAX_FRAMES: u64 = 1_000_000;

/// Refuses a run's length (`--t-end`) that is not finite, not > 0 or beyond
/// [`MAX_SIM_SECS`], naming `flag`: the check of `simulate`, `sweep` and
/// `figures`.
pub fn check_run_secs(flag: &str, secs: f64) -> Result<(), String> {
    if !(secs.is_finite() && secs > 0.0) {
        return Err(format!(
            "{flag} is {secs}; it must be a finite number of seconds > 0"
        ));
    }
    check_sim_secs(flag, secs)
}

/// Refuses a simulated time that is not finite, negative or beyond
/// [`MAX_SIM_SECS`], naming `flag`.
pub fn check_sim_secs(flag: &str, secs: f64) -> Result<(), String> {
    if secs.is_finite() && (0.0..=MAX_SIM_SECS).contains(&secs) {
        Ok(())
    } else {
        Err(format!(
            "{flag} is {secs:?}; give finite simulated seconds, 0..={MAX_SIM_SECS:e}"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::block_name;

    fn model(name: &str) -> crate::sim::Model {
        let valid = crate::config::builtin(name)
            .expect("a built-in")
            .expect("valid");
        crate::sim::Flock::new(&valid)
            .expect("starts")
            .model()
            .clone()
    }

    #[test]
    fn a_step_limit_names_the_extra_state_that_set_it() {
        // turn-slide: ψ at 5 n, then the slide's s; crossing: the clock τ.
        let turn = model("turn-slide");
        let n = turn.boid_count;
        assert_eq!(block_name(&turn, 0), "boid 1's error");
        assert_eq!(block_name(&turn, n - 1), format!("boid {n}'s error"));
        assert_eq!(block_name(&turn, n), "the formation heading ψ's error");
        assert_eq!(block_name(&turn, n + 1), "the slide's progress s's error");
        let crossing = model("crossing");
        assert_eq!(
            block_name(&crossing, crossing.boid_count),
            "the clock τ's error"
        );
        let parked = model("park-sideways-slide");
        assert_eq!(
            block_name(&parked, parked.boid_count),
            "the slide's progress s's error",
            "no ψ here, so the first extra state is the slide's"
        );
    }
}
