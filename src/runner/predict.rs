//! What-if prediction: the whole future from a state under given values,
//! integrated off the window's thread, latest wins.
//!
//! How it works: [`predict`] restores a flock from a [`Checkpoint`] and takes
//! the same whole integrator steps the live simulation takes (the live run
//! never clips a step to a tick), so a prediction from state S with values P
//! equals the live run continuing from S with P bit for bit. It samples the
//! paths and the plotted series every [`SAMPLE_SECS`], stops when the flock
//! has converged, at the horizon, on an error, when a wall-time budget set for
//! it is spent (by default none: a large flock's prediction goes on in the
//! background until its horizon, publishing its progress; one that ran out of
//! budget says how far it got and diagnoses nothing), or when a newer request
//! cancels it (checked
//! at every step). [`Predictor`] runs it on a thread named `predict`: a
//! request replaces the pending one and cancels the running one; the newest
//! result (and, for long runs, its progress) is published for the window.
//! The outcome says when the flock converges, the tightest approaches and
//! where, the passages, the extremes, and — when the leader stalls short of its
//! target — where, and which term of L holds it there.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use crate::sim::metrics::{Moments, Passage};
use crate::sim::potential::{Pose, boid_terms, field_at};
use crate::sim::state::{BOID_DIM, OMEGA, THETA, V, X, Y};
use crate::sim::{Checkpoint, Flock, Model, SimParams};
use crate::sim::{Ending, StallWatch};

/// Sim time between the samples of a prediction (s).
pub const SAMPLE_SECS: f64 = 0.1;
/// Default horizon: this long past the start, unless the flock converges first (s).
pub const DEFAULT_HORIZON_SECS: f64 = 300.0;
/// Default wall-time budget of one prediction: none (it runs to its horizon
/// in the background, cancelled by a newer request).
pub const DEFAULT_BUDGET: Option<Duration> = None;
/// How often a long prediction publishes its progress.
pub const PROGRESS_EVERY: Duration = Duration::from_millis(60);
/// Sim time kept after convergence, so the path ends at rest (s).
pub const AFTER_CONVERGENCE_SECS: f64 = 2.0;
/// Samples of each per-boid series at most (a large flock keeps fewer).
const BOID_SERIES_BUDGET: usize = 400_000;

/// What to predict.
#[derive(Clone, Debug)]
pub struct PredictionRequest {
    /// Increases with every request; the newest wins.
    pub id: u64,
    /// Where to start.
    pub checkpoint: Checkpoint,
    /// The values in force.
    pub params: Arc<SimParams>,
    /// Their model.
    pub model: Arc<Model>,
    /// How far past the start at most (s).
    pub horizon_secs: f64,
    /// Wall time at most (`None`: until the horizon).
    pub budget: Option<Duration>,
    /// Wall time between progress reports ([`PROGRESS_EVERY`]).
    pub progress_every: Duration,
}

/// Where a prediction is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Still running (a progress report).
    Running,
    /// The run it predicts ended, by the one rule (`sim::ending`): converged
    /// (and rested [`AFTER_CONVERGENCE_SECS`] more), stalled or unfinished
    /// at the horizon, or stopped (its message in [`Prediction::stop`]).
    Ended(Ending),
    /// The wall-time budget ran out first.
    Budget,
    /// A newer request replaced it.
    Cancelled,
}

pub use crate::sim::metrics::Approach;

/// Why the leader stops short of its target.
#[derive(Clone, Debug, PartialEq)]
pub struct Stall {
    /// Where the leader is.
    pub position: [f64; 2],
    /// How far from its target.
    pub distance: f64,
    /// The leader's largest term of L there, in words ("the obstacle term G_1 Σ α_1k/W_1k").
    pub holding_term: String,
    /// That term's value.
    pub holding_value: f64,
    /// The highest value of the leader's own terms of L on the straight way to
    /// its target (with the others where they are), and where.
    pub barrier_value: f64,
    /// Where on that way.
    pub barrier_at: [f64; 2],
    /// L now: no trajectory can climb above it.
    pub lyapunov: f64,
}

impl Stall {
    /// The stall in words.
    pub fn describe(&self) -> String {
        let mut text = format!(
            "the leader stalls at ({:.2}, {:.2}), {:.2} from its target; its largest term of L there is {} = {:.4}",
            self.position[0],
            self.position[1],
            self.distance,
            self.holding_term,
            self.holding_value
        );
        if self.barrier_value > self.lyapunov {
            text.push_str(&format!(
                "; on the way to the target its own terms reach {:.4} at ({:.2}, {:.2}), above L = {:.4}, which cannot increase",
                self.barrier_value, self.barrier_at[0], self.barrier_at[1], self.lyapunov
            ));
        }
        text
    }
}

/// What a prediction says about the run.
#[derive(Clone, Debug, PartialEq)]
pub struct PredictedOutcome {
    /// When the flock converged (s), if it did.
    pub converged_at: Option<f64>,
    /// The moments (split, rejoin, arrival …) in the predicted future.
    pub moments: Moments,
    /// Tightest approach to an obstacle.
    pub obstacle_approach: Option<Approach>,
    /// The tightest approach of a boid to a wall (clearance to its ring).
    pub wall_approach: Option<Approach>,
    /// The scheduled events applied in the predicted future, in order.
    pub events_passed: Vec<crate::sim::AppliedEvent>,
    /// Tightest approach between two boids.
    pub boid_approach: Option<Approach>,
    /// Which way each boid passes the obstacles.
    pub passages: Vec<Passage>,
    /// max |v| (length/s).
    pub max_abs_v: f64,
    /// max |ω| (rad/s).
    pub max_abs_omega: f64,
    /// The leader's distance from its target at the end.
    pub final_leader_distance: f64,
    /// Set when the leader stops short of its target.
    pub stall: Option<Stall>,
}

/// The series a prediction plots (dashed, after the live ones).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PredictedSeries {
    /// Sample times (s).
    pub times: Vec<f64>,
    /// log10 L.
    pub log_lyapunov: Vec<f64>,
    /// Formation error.
    pub formation_error: Vec<f64>,
    /// Per boid: θ, v, ω, σ, η at the sample times (empty for a large flock past the budget).
    pub boids: Vec<[Vec<f64>; 5]>,
}

/// A prediction (or its progress).
#[derive(Clone, Debug)]
pub struct Prediction {
    /// The request it answers.
    pub id: u64,
    /// Where it started (s).
    pub start_secs: f64,
    /// How far it got (s).
    pub end_secs: f64,
    /// Where it is: running, or why it ended.
    pub status: Status,
    /// The integrator's message where the run stops (outside the domain of L).
    pub stop: Option<String>,
    /// Per boid, its position at every sample (leader first).
    pub paths: Vec<Vec<[f32; 2]>>,
    /// The plotted series.
    pub series: PredictedSeries,
    /// What it says.
    pub outcome: PredictedOutcome,
    /// The values it ran under.
    pub params: Arc<SimParams>,
    /// The state it started from (a pinned run saves it as a scenario).
    pub start: Checkpoint,
    /// The scheduled events it ran under (applied at their times).
    pub schedule: Arc<crate::sim::Schedule>,
    /// Where it ended, to continue from (tests compare it with the live run).
    pub end: Checkpoint,
    /// Integrator steps taken.
    pub steps: u64,
    /// Wall time spent.
    pub wall: Duration,
}

impl Prediction {
    /// Where it ends at most under a horizon of `horizon_secs` ([`horizon_end_secs`]).
    pub fn horizon_end_secs(&self, horizon_secs: f64) -> f64 {
        horizon_end_secs(self.start_secs, horizon_secs, last_event_secs(&self.start))
    }

    /// Whether it is done (not a progress report).
    pub fn is_final(&self) -> bool {
        self.status != Status::Running
    }

    /// The index of the first sample at or after `time_secs` (the last one past the end).
    pub fn sample_at(&self, time_secs: f64) -> usize {
        self.series
            .times
            .partition_point(|&t| t < time_secs)
            .min(self.series.times.len().saturating_sub(1))
    }

    /// Where boid `index` is at sample `sample`.
    pub fn position(&self, index: usize, sample: usize) -> Option<[f32; 2]> {
        self.paths.get(index)?.get(sample).copied()
    }

    /// The flock's centroid at sample `sample`.
    pub fn centroid(&self, sample: usize) -> Option<[f32; 2]> {
        let points: Vec<[f32; 2]> = self
            .paths
            .iter()
            .filter_map(|path| path.get(sample).copied())
            .collect();
        if points.is_empty() {
            return None;
        }
        let count = points.len() as f32;
        let sum = points
            .iter()
            .fold([0.0, 0.0], |sum, p| [sum[0] + p[0], sum[1] + p[1]]);
        Some([sum[0] / count, sum[1] / count])
    }

    /// A line about how far it got: `converged 41.2 s ahead`, `predicting…
    /// 120.0 s ahead so far (850 ms, 9000 steps)`. Final ones leave the wall
    /// time to [`Prediction::cost_text`] (it differs run to run).
    pub fn progress_text(&self, now_secs: f64) -> String {
        let span = self.end_secs - self.start_secs;
        // Times are absolute, and "from now" is measured from the live time
        // `now_secs`, so the text stays true while the run plays on.
        let from_now = |t: f64| {
            if t <= now_secs {
                "reached".to_owned()
            } else {
                format!("in {:.1} s", t - now_secs)
            }
        };
        match self.status {
            Status::Running => format!(
                "predicting… to t = {:.1} s so far ({})",
                self.end_secs,
                self.cost_text()
            ),
            Status::Ended(Ending::Converged) => match self.outcome.converged_at {
                Some(t) if t < self.start_secs => {
                    format!("already converged (since t = {t:.1} s)")
                }
                Some(t) => format!("converged at t = {t:.1} s ({})", from_now(t)),
                None => format!(
                    "converged by t = {:.1} s ({})",
                    self.end_secs,
                    from_now(self.end_secs)
                ),
            },
            Status::Ended(Ending::Stalled | Ending::Unfinished) => format!(
                "not converged within the horizon ({span:.0} s, to t = {:.1} s)",
                self.end_secs
            ),
            Status::Budget => format!(
                "the time budget ran out at t = {:.1} s ({span:.1} s ahead of its start)",
                self.end_secs
            ),
            Status::Ended(Ending::Error) => format!(
                "stops at t = {:.1} s ({}): {}",
                self.end_secs,
                from_now(self.end_secs),
                self.stop.as_deref().unwrap_or("outside the domain of L")
            ),
            Status::Cancelled => "replaced by a newer prediction".to_owned(),
        }
    }

    /// What it cost: `6 ms, 413 steps`.
    pub fn cost_text(&self) -> String {
        format!(
            "{:.0} ms, {} steps",
            self.wall.as_secs_f64() * 1e3,
            self.steps
        )
    }
}

impl Prediction {
    /// A prediction from `request` that has not moved: no paths, no outcome yet.
    fn empty(request: &PredictionRequest, status: Status, started: Instant) -> Self {
        let start_secs = request.checkpoint.time_secs;
        Self {
            id: request.id,
            start_secs,
            end_secs: start_secs,
            status,
            stop: None,
            paths: vec![Vec::new(); request.model.boid_count],
            series: PredictedSeries::default(),
            outcome: PredictedOutcome {
                converged_at: None,
                moments: Moments::default(),
                obstacle_approach: None,
                wall_approach: None,
                events_passed: Vec::new(),
                boid_approach: None,
                passages: Vec::new(),
                max_abs_v: 0.0,
                max_abs_omega: 0.0,
                final_leader_distance: f64::NAN,
                stall: None,
            },
            params: request.params.clone(),
            start: request.checkpoint.clone(),
            schedule: request.checkpoint.schedule.clone(),
            end: request.checkpoint.clone(),
            steps: 0,
            wall: started.elapsed(),
        }
    }
}

/// When the last scheduled event still ahead of `checkpoint` happens (−∞ if none): a
/// prediction meets every one, and the convergence after the last.
/// Where a prediction from `start_secs` ends at most: `horizon_secs` past the
/// later of its start and the last scheduled event ahead (`last_event_secs`),
/// so a run with a handover at 200 s is predicted to the convergence after it.
pub fn horizon_end_secs(start_secs: f64, horizon_secs: f64, last_event_secs: f64) -> f64 {
    start_secs.max(last_event_secs) + horizon_secs
}

fn last_event_secs(checkpoint: &Checkpoint) -> f64 {
    checkpoint
        .schedule
        .events
        .get(checkpoint.events_done..)
        .unwrap_or_default()
        .iter()
        .map(|event| event.at_secs)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Predicts from `request`. `cancelled` is asked at every step; `progress`
/// gets a copy every `request.progress_every` of wall time.
pub fn predict(
    request: &PredictionRequest,
    cancelled: &dyn Fn() -> bool,
    progress: &mut dyn FnMut(&Prediction),
) -> Prediction {
    let started = Instant::now();
    let model = &request.model;
    let n = model.boid_count;
    let start_secs = request.checkpoint.time_secs;
    let empty = |status| Prediction::empty(request, status, started);
    let mut flock = match Flock::restore((**model).clone(), &request.checkpoint) {
        Ok(flock) => flock,
        Err(violation) => {
            let mut stopped = empty(Status::Ended(Ending::Error));
            stopped.stop = Some(violation.to_string());
            return stopped;
        }
    };
    let mut prediction = empty(Status::Running);
    // The moments already behind the start are not predicted ones.
    let moments_before = flock.metrics().moments;
    // A prediction meets every scheduled event ahead, and the convergence after the last.
    let last_event_secs = last_event_secs(&request.checkpoint);
    let horizon_end = horizon_end_secs(start_secs, request.horizon_secs, last_event_secs);
    let keep_boid_series =
        n * 5 * (((horizon_end - start_secs) / SAMPLE_SECS) as usize + 1) <= BOID_SERIES_BUDGET;
    if keep_boid_series {
        prediction.series.boids = vec![Default::default(); n];
    }
    let mut sampler = Sampler::new(start_secs);
    let mut watch = StallWatch::new(start_secs, horizon_end);
    // The extremes of the predicted future alone (the run's so far are behind it).
    flock.restart_extremes();
    sampler.sample(&flock, &mut prediction);
    let mut last_progress = Instant::now();
    let mut converged_until: Option<f64> = None;
    let events_before = flock.applied_events().len();
    let status = loop {
        if cancelled() {
            break Status::Cancelled;
        }
        if flock.time_secs() >= horizon_end {
            let metrics = flock.metrics();
            let distance = metrics.leader_distance;
            break Status::Ended(Ending::decide(
                false,
                false,
                &watch,
                distance,
                model.target_radius,
            ));
        }
        if request
            .budget
            .is_some_and(|budget| started.elapsed() > budget)
        {
            break Status::Budget;
        }
        if let Some(until) = converged_until
            && flock.time_secs() >= until
        {
            break Status::Ended(Ending::Converged);
        }
        if let Err(error) = flock.step(f64::INFINITY) {
            prediction.stop = Some(error.to_string());
            break Status::Ended(Ending::Error);
        }
        watch.observe(flock.time_secs(), flock.metrics().leader_distance);
        prediction.steps += 1;
        if converged_until.is_none()
            && flock.time_secs() > last_event_secs
            && let Some(since) = flock.metrics().converged_since
        {
            converged_until = Some(since.max(last_event_secs) + AFTER_CONVERGENCE_SECS);
        }
        sampler.sample(&flock, &mut prediction);
        if last_progress.elapsed() >= request.progress_every {
            last_progress = Instant::now();
            finish(&mut prediction, &flock, &moments_before, started);
            progress(&prediction);
        }
    };
    sampler.sample_now(&flock, &mut prediction);
    finish(&mut prediction, &flock, &moments_before, started);
    prediction.outcome.events_passed = flock
        .applied_events()
        .get(events_before..)
        .unwrap_or_default()
        .to_vec();
    // A stall is judged over the whole horizon only: a prediction cut short by its
    // budget diagnoses nothing it did not reach.
    prediction.outcome.stall = match status {
        Status::Ended(Ending::Stalled) => stall_of(&flock, flock.model()),
        _ => None,
    };
    prediction.status = status;
    prediction
}

/// Fills in how far the prediction got and its outcome so far.
fn finish(prediction: &mut Prediction, flock: &Flock, before: &Moments, started: Instant) {
    let metrics = flock.metrics();
    prediction.end_secs = flock.time_secs();
    prediction.end = flock.checkpoint();
    prediction.wall = started.elapsed();
    let outcome = &mut prediction.outcome;
    outcome.converged_at = metrics.converged_since;
    // The moments that happen in the predicted future (not those before its start).
    let after = |now: Option<f64>, then: Option<f64>| if then.is_some() { None } else { now };
    outcome.moments = Moments {
        formed_at: after(metrics.moments.formed_at, before.formed_at),
        split_at: after(metrics.moments.split_at, before.split_at),
        passed_at: after(metrics.moments.passed_at, before.passed_at),
        rejoined_at: after(metrics.moments.rejoined_at, before.rejoined_at),
        arrived_at: after(metrics.moments.arrived_at, before.arrived_at),
    };
    outcome.passages.clone_from(&metrics.passages);
    outcome.final_leader_distance = metrics.leader_distance;
    // The located extremes (the continuous solution's, between steps).
    outcome.obstacle_approach = metrics.obstacle_approach;
    outcome.wall_approach = metrics.wall_approach;
    outcome.boid_approach = metrics.boid_approach;
    outcome.max_abs_v = metrics.max_abs_v;
    outcome.max_abs_omega = metrics.max_abs_omega;
}

/// Takes a sample every [`SAMPLE_SECS`].
struct Sampler {
    next_secs: f64,
}

impl Sampler {
    fn new(start_secs: f64) -> Self {
        Self {
            next_secs: start_secs,
        }
    }

    fn sample(&mut self, flock: &Flock, prediction: &mut Prediction) {
        if flock.time_secs() >= self.next_secs {
            self.sample_now(flock, prediction);
            self.next_secs = flock.time_secs() + SAMPLE_SECS;
        }
    }

    fn sample_now(&mut self, flock: &Flock, prediction: &mut Prediction) {
        let state = flock.state();
        let evaluation = flock.evaluation();
        let t = flock.time_secs();
        if prediction.series.times.last() == Some(&t) {
            return;
        }
        prediction.series.times.push(t);
        prediction
            .series
            .log_lyapunov
            .push(flock.lyapunov().max(1e-300).log10());
        prediction
            .series
            .formation_error
            .push(flock.metrics().formation_error);
        for (i, boid) in state.chunks_exact(BOID_DIM).enumerate() {
            if let Some(path) = prediction.paths.get_mut(i) {
                path.push([boid[X] as f32, boid[Y] as f32]);
            }
            if let Some(series) = prediction.series.boids.get_mut(i) {
                let sigma = evaluation.sigma.get(i).copied().unwrap_or(f64::NAN);
                let eta = evaluation.eta.get(i).copied().unwrap_or(f64::NAN);
                for (values, value) in
                    series
                        .iter_mut()
                        .zip([boid[THETA], boid[V], boid[OMEGA], sigma, eta])
                {
                    values.push(value);
                }
            }
        }
    }
}

/// Why the leader of `flock` stalled (by the one stall rule, `sim::ending`)
/// where it ended: its largest term of L there, and the barrier on its way.
fn stall_of(flock: &Flock, model: &Model) -> Option<Stall> {
    let lead = model.leader;
    let now = flock.metrics().leader_distance;
    let state = flock.state();
    let leader = state.get(BOID_DIM * lead..BOID_DIM * (lead + 1))?;
    let pose = Pose {
        position: [leader[X], leader[Y]],
        heading_error: leader[THETA] - model.leader_final_theta(),
        v: leader[V],
        omega: leader[OMEGA],
    };
    let own = boid_terms(model, state, lead, pose)?;
    let w = model.wall_count();
    let l = lead + 1;
    let terms = [
        (format!("the attraction H_N,{l}"), own.attraction),
        (
            if w == 0 {
                format!("the obstacle term G_{l} Σ_k α_{l}k/W_{l}k")
            } else {
                format!(
                    "the obstacle and wall term G_{l} (Σ_k α_{l}k/W_{l}k + Σ_k α_wall,{l}k/W_{l}k)"
                )
            },
            own.g * own.sums.obstacles(),
        ),
        (
            format!("the boid term G_{l} Σ_j β_{l}j/V_{l}j"),
            own.g * own.sums.boids,
        ),
        (
            format!("the speed-limit term G_{l} Σ_s γ_{l}s/U_{l}s"),
            own.g * own.speeds,
        ),
    ];
    let (holding_term, holding_value) = terms.into_iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    let (barrier_value, barrier_at) = barrier_on_the_way(model, state, [leader[X], leader[Y]]);
    Some(Stall {
        position: [leader[X], leader[Y]],
        distance: now,
        holding_term,
        holding_value,
        barrier_value,
        barrier_at,
        lyapunov: flock.lyapunov(),
    })
}

/// The highest of the leader's own terms of L along the straight way from `from` to
/// its target, and where it is (infinite inside a ring).
fn barrier_on_the_way(model: &Model, state: &[f64], from: [f64; 2]) -> (f64, [f64; 2]) {
    let lead = model.leader;
    let (mut barrier_value, mut barrier_at) = (f64::NEG_INFINITY, from);
    const PROBES: usize = 400;
    for index in 0..=PROBES {
        let f = index as f64 / PROBES as f64;
        let p = [
            from[0] + f * (model.target[0] - from[0]),
            from[1] + f * (model.target[1] - from[1]),
        ];
        match field_at(model, state, lead, p) {
            Some(value) if value > barrier_value => {
                barrier_value = value;
                barrier_at = p;
            }
            Some(_) => {}
            None => {
                // Inside a ring: an infinite barrier.
                barrier_value = f64::INFINITY;
                barrier_at = p;
                break;
            }
        }
    }
    (barrier_value, barrier_at)
}

// ---------------------------------------------------------------------------

/// Work counters of a [`Predictor`] (for tests and the status line).
#[derive(Debug, Default)]
pub struct PredictorStats {
    /// Predictions started.
    pub started: AtomicU64,
    /// Predictions cancelled by a newer request.
    pub cancelled: AtomicU64,
    /// Predictions that ran to their end.
    pub finished: AtomicU64,
    /// Predictions published (final or progress).
    pub published: AtomicU64,
}

/// The pending request and whether the thread should stop.
#[derive(Default)]
struct Inbox {
    request: Option<PredictionRequest>,
    stop: bool,
}

/// Shared between the handle and the thread.
struct Shared {
    inbox: Mutex<Inbox>,
    wake: Condvar,
    newest: AtomicU64,
    output: Mutex<Option<Arc<Prediction>>>,
    stats: PredictorStats,
}

/// Called after every publish (the window asks for a repaint).
pub type PredictionWaker = Box<dyn Fn() + Send>;

/// Where the newest prediction is published: the window reads it from here
/// at once (not through the simulation's next snapshot, which may be 100 ms
/// away while paused).
#[derive(Clone)]
pub struct PredictionOutput {
    shared: Arc<Shared>,
}

impl PredictionOutput {
    /// The newest published prediction (or progress), if any.
    pub fn latest(&self) -> Option<Arc<Prediction>> {
        self.shared
            .output
            .lock()
            .ok()
            .and_then(|output| output.clone())
    }

    /// Work counters.
    pub fn stats(&self) -> &PredictorStats {
        &self.shared.stats
    }
}

/// The predictor thread: the newest request wins, the window never waits.
pub struct Predictor {
    shared: Arc<Shared>,
    next_id: u64,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Predictor {
    /// Starts the thread named `predict`; `waker` runs after each publish.
    pub fn spawn(waker: PredictionWaker) -> std::io::Result<Self> {
        let shared = Arc::new(Shared {
            inbox: Mutex::new(Inbox::default()),
            wake: Condvar::new(),
            newest: AtomicU64::new(0),
            output: Mutex::new(None),
            stats: PredictorStats::default(),
        });
        let thread_shared = shared.clone();
        let thread = std::thread::Builder::new()
            .name("predict".to_owned())
            .spawn(move || worker(&thread_shared, &waker))?;
        Ok(Self {
            shared,
            next_id: 0,
            thread: Some(thread),
        })
    }

    /// Asks for a prediction from `checkpoint` under `params`/`model`; it
    /// replaces any pending request and cancels the running one. Returns its id.
    pub fn request(
        &mut self,
        checkpoint: Checkpoint,
        params: Arc<SimParams>,
        model: Arc<Model>,
        horizon_secs: f64,
        budget: Option<Duration>,
    ) -> u64 {
        self.next_id += 1;
        let id = self.next_id;
        self.shared.newest.store(id, Ordering::SeqCst);
        if let Ok(mut inbox) = self.shared.inbox.lock() {
            inbox.request = Some(PredictionRequest {
                id,
                checkpoint,
                params,
                model,
                horizon_secs,
                budget,
                progress_every: PROGRESS_EVERY,
            });
        }
        self.shared.wake.notify_one();
        id
    }

    /// Cancels whatever runs or waits (prediction turned off).
    pub fn cancel(&mut self) {
        self.next_id += 1;
        self.shared.newest.store(self.next_id, Ordering::SeqCst);
        if let Ok(mut inbox) = self.shared.inbox.lock() {
            inbox.request = None;
        }
        if let Ok(mut output) = self.shared.output.lock() {
            *output = None;
        }
    }

    /// The newest published prediction (or progress), if any.
    pub fn latest(&self) -> Option<Arc<Prediction>> {
        self.output().latest()
    }

    /// Where its predictions are published.
    pub fn output(&self) -> PredictionOutput {
        PredictionOutput {
            shared: self.shared.clone(),
        }
    }

    /// Work counters.
    pub fn stats(&self) -> &PredictorStats {
        &self.shared.stats
    }
}

impl Drop for Predictor {
    fn drop(&mut self) {
        self.shared.newest.store(u64::MAX, Ordering::SeqCst);
        if let Ok(mut inbox) = self.shared.inbox.lock() {
            inbox.stop = true;
        }
        self.shared.wake.notify_one();
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            log::error!("the prediction thread panicked");
        }
    }
}

fn worker(shared: &Shared, waker: &PredictionWaker) {
    loop {
        let request = {
            let Ok(mut inbox) = shared.inbox.lock() else {
                return;
            };
            loop {
                if inbox.stop {
                    return;
                }
                if let Some(request) = inbox.request.take() {
                    break request;
                }
                inbox = match shared.wake.wait(inbox) {
                    Ok(inbox) => inbox,
                    Err(_) => return,
                };
            }
        };
        if request.id != shared.newest.load(Ordering::SeqCst) {
            continue;
        }
        shared.stats.started.fetch_add(1, Ordering::Relaxed);
        let id = request.id;
        let cancelled = || shared.newest.load(Ordering::Relaxed) != id;
        let publish = |prediction: &Prediction| {
            if shared.newest.load(Ordering::SeqCst) == prediction.id
                && let Ok(mut output) = shared.output.lock()
            {
                *output = Some(Arc::new(prediction.clone()));
                shared.stats.published.fetch_add(1, Ordering::Relaxed);
                drop(output);
                waker();
            }
        };
        let mut progress = |prediction: &Prediction| publish(prediction);
        let prediction = predict(&request, &cancelled, &mut progress);
        if prediction.status == Status::Cancelled {
            shared.stats.cancelled.fetch_add(1, Ordering::Relaxed);
            continue;
        }
        shared.stats.finished.fetch_add(1, Ordering::Relaxed);
        publish(&prediction);
    }
}
