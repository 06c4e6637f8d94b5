//! The simulation thread: a handle that runs a [`SimRunner`] on a thread named
//! `sim`, takes [`SimCommand`]s over a bounded channel and publishes the newest
//! [`SimSnapshot`] through a triple buffer.
//!
//! How it works:
//! - UI → sim: a bounded `crossbeam_channel` of commands; the UI never blocks
//!   (a full queue is reported as busy).
//! - sim → render: a latest-wins triple buffer; neither side waits, states in
//!   between are dropped (the renderer only wants the newest).
//! - sim → UI: a bounded channel of [`SimEvent`]s (refused edits, errors),
//!   drained under a time budget; while it is full the thread takes no
//!   command, so every refusal is reported exactly once.
//! - Clock: each tick advances the simulation by wall time × speed, with the
//!   wall time capped and the integrator's work per tick limited to a budget,
//!   so a slow machine slows the simulation down instead of spiralling.
//! - After every publish the injected waker runs (the app passes a repaint
//!   request), so this module knows nothing of windows.
//! - A panic in the thread is caught and reported through the handle and the
//!   events; dropping the handle sends `Shutdown` and joins.
//!
//! [`SimRunner`] alone is the lockstep mode: the same core, no thread, advanced
//! by the caller; headless rendering and the tests use it, so they are deterministic.

pub mod command;
pub mod history;
pub mod predict;
pub mod snapshot;

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError};

pub use command::{SPEED_RANGE, SPEED_SLIDER_RANGE, SimCommand};
pub use history::{EventKind, History, Keyframe, Timeline};
pub use predict::{Prediction, PredictionRequest, Predictor};
pub use snapshot::{
    BoidSnapshot, Clearance, RunMode, RunStatus, SimFrame, SimSnapshot, ValuesInForce,
};

use crate::sim::{DomainViolation, Flock, SimParams, ValidScenario};
use history::EventKind as HistoryEventKind;

/// Something the UI should show.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SimEvent {
    /// A command was refused; nothing changed.
    Refused(String),
    /// The simulation stopped on an error and is paused; reset or edit to go on.
    Error(String),
    /// The simulation thread panicked.
    Crashed(String),
}

impl std::fmt::Display for SimEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Refused(message) => write!(f, "refused: {message}"),
            Self::Error(message) => write!(f, "simulation error: {message}"),
            Self::Crashed(message) => write!(f, "the simulation thread crashed: {message}"),
        }
    }
}

/// Errors of the handle.
#[derive(Debug, thiserror::Error)]
pub enum RunnerError {
    /// The initial state is outside the domain of L.
    #[error("the initial state is outside the domain of L: {0}")]
    Start(#[from] DomainViolation),
    /// The thread could not be started.
    #[error("cannot start the simulation thread: {0}")]
    Spawn(#[from] std::io::Error),
    /// The command queue is full (the thread is behind); try again next frame.
    #[error("the simulation is busy; the command was not sent")]
    Busy,
    /// The thread is gone.
    #[error("the simulation thread has stopped: {0}")]
    Stopped(String),
}

// ---------------------------------------------------------------------------

/// The simulation core shared by the thread and the lockstep mode.
#[derive(Debug)]
pub struct SimRunner {
    scenario: ValidScenario,
    /// The scenario as loaded (its scene, values and events), for the snapshot.
    loaded: Arc<crate::sim::Scenario>,
    scenario_params: Arc<SimParams>,
    params: Arc<SimParams>,
    model: Arc<crate::sim::Model>,
    flock: Flock,
    sequence: u64,
    generation: u64,
    step_index: u64,
    error: Option<String>,
    /// How the live run advances against the wall clock.
    playback: Playback,
    /// The recorded run and where the state shown is in it.
    recording: RecordedRun,
    /// When the next prediction is due.
    predicting: PredictionSchedule,
}

/// How the live run advances: run or pause, speed, the clock it keeps, pacing.
#[derive(Debug)]
struct Playback {
    mode: RunMode,
    speed: f64,
    steps_per_sec: f64,
    /// The share of the speed asked that the live run kept over the last
    /// second (1: it kept up; below: the steps cost more wall time than the
    /// speed allows); `None` paused, or before a second of running.
    kept_speed: Option<f64>,
    /// Where the live run should be by the wall clock (s); whole steps may
    /// end past it, and the next ticks wait until it catches up.
    clock_secs: f64,
    pacing: bool,
    /// When the predicted manoeuvre (split to rejoin) happens, with margins.
    manoeuvre: Option<(f64, f64)>,
}

impl Playback {
    /// Whether pacing slows the run at `t`: inside the live run's manoeuvre
    /// (from the split to the rejoin and its margin) or the predicted one.
    fn paced(&self, t: f64, live: &crate::sim::metrics::Moments) -> bool {
        if !self.pacing {
            return false;
        }
        let live_manoeuvre = live.split_at.is_some_and(|split| {
            t >= split
                && live
                    .rejoined_at
                    .is_none_or(|rejoin| t <= rejoin + PACING_MARGIN_SECS)
        });
        live_manoeuvre
            || self
                .manoeuvre
                .is_some_and(|(from, to)| (from..=to).contains(&t))
    }
}

/// The recorded run: its history, the live end while the user looks at the
/// past (a scrub), the branches, and the timeline built from them.
#[derive(Debug)]
struct RecordedRun {
    history: History,
    /// The live end while the user looks at the past (a scrub).
    head: Option<Keyframe>,
    branch: u64,
    branch_time_secs: f64,
    timeline: Option<Arc<Timeline>>,
}

impl RecordedRun {
    /// The timeline of the recorded run (rebuilt when the history changed).
    fn timeline(&mut self) -> Arc<Timeline> {
        if let Some(timeline) = &self.timeline {
            return timeline.clone();
        }
        let timeline = Arc::new(self.history.timeline());
        self.timeline = Some(timeline.clone());
        timeline
    }

    /// Whether the state shown is in the past (the live end is kept aside).
    fn scrubbed(&self) -> bool {
        self.head.is_some()
    }
}

/// Whether and when the what-if is asked again.
#[derive(Debug)]
struct PredictionSchedule {
    settings: PredictionSettings,
    due: bool,
    /// Past this time the last prediction has nothing more to say: predict again.
    until: f64,
}

/// Presenter pacing: the speed while the flock splits and rejoins, as a fraction.
pub const PACING_FACTOR: f64 = 0.25;
/// Pacing slows down this long before the predicted split and speeds up this
/// long after the rejoin (s).
pub const PACING_MARGIN_SECS: f64 = 2.0;

/// Whether and how far the window predicts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictionSettings {
    /// Predict after every change.
    pub enabled: bool,
    /// How far past the state (s).
    pub horizon_secs: f64,
    /// Wall time at most per prediction (`None`: until the horizon, in the background).
    pub budget: Option<Duration>,
}

impl Default for PredictionSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            horizon_secs: predict::DEFAULT_HORIZON_SECS,
            budget: predict::DEFAULT_BUDGET,
        }
    }
}

/// Default simulation speed (sim-seconds per wall-second).
pub const DEFAULT_SPEED: f64 = 4.0;

impl SimRunner {
    /// A runner at the scenario's initial state, running at [`DEFAULT_SPEED`].
    pub fn new(scenario: ValidScenario) -> Result<Self, DomainViolation> {
        let flock = Flock::new(&scenario)?;
        let params = Arc::new(scenario.scenario.params.clone());
        let model = Arc::new(scenario.model.clone());
        let history = History::new(
            Keyframe::of(&flock, params.clone(), model.clone(), 0),
            history::DEFAULT_CAP_BYTES,
        );
        Ok(Self {
            scenario_params: params.clone(),
            params,
            model,
            loaded: Arc::new(scenario.scenario.clone()),
            scenario,
            flock,
            sequence: 0,
            generation: 0,
            step_index: 0,
            error: None,
            playback: Playback {
                mode: RunMode::Running,
                speed: DEFAULT_SPEED,
                steps_per_sec: 0.0,
                kept_speed: None,
                clock_secs: 0.0,
                pacing: false,
                manoeuvre: None,
            },
            recording: RecordedRun {
                history,
                head: None,
                branch: 0,
                branch_time_secs: 0.0,
                timeline: None,
            },
            predicting: PredictionSchedule {
                settings: PredictionSettings::default(),
                due: true,
                until: f64::INFINITY,
            },
        })
    }

    /// The flock.
    pub fn flock(&self) -> &Flock {
        &self.flock
    }

    /// The recorded run.
    pub fn history(&self) -> &History {
        &self.recording.history
    }

    /// Running or paused.
    pub fn mode(&self) -> RunMode {
        self.playback.mode
    }

    /// Whether the state or the values changed since the last prediction
    /// request (and prediction is on); clears the flag.
    pub fn take_prediction_due(&mut self) -> bool {
        if self.flock.time_secs() > self.predicting.until {
            self.predicting.due = true;
        }
        let due = std::mem::take(&mut self.predicting.due) && self.predicting.settings.enabled;
        if due {
            self.predicting.until = self.flock.time_secs() + self.predicting.settings.horizon_secs;
        }
        due
    }

    /// Notes when the newest prediction says the flock splits and rejoins
    /// (for presenter pacing).
    pub fn note_prediction(&mut self, prediction: &Prediction) {
        if !prediction.is_final() {
            return;
        }
        let moments = &prediction.outcome.moments;
        let live = &self.flock.metrics().moments;
        // A split ahead, or the live one still going on (split, not rejoined);
        // a split behind that has rejoined is no reason to slow what follows.
        let live_open = live.split_at.filter(|_| live.rejoined_at.is_none());
        let split = moments.split_at.or(live_open);
        let rejoin = moments.rejoined_at.or(moments.passed_at);
        self.playback.manoeuvre = split.map(|split| {
            (
                split - PACING_MARGIN_SECS,
                rejoin.unwrap_or(prediction.end_secs) + PACING_MARGIN_SECS,
            )
        });
    }

    /// Whether pacing slows the simulation at this moment.
    pub fn paced(&self) -> bool {
        self.playback
            .paced(self.flock.time_secs(), &self.flock.metrics().moments)
    }

    /// The speed the simulation runs at now (pacing included).
    pub fn effective_speed(&self) -> f64 {
        if self.paced() {
            self.playback.speed * PACING_FACTOR
        } else {
            self.playback.speed
        }
    }

    /// The prediction settings.
    pub fn prediction_settings(&self) -> PredictionSettings {
        self.predicting.settings
    }

    /// A prediction request from the state and the values in force now (its id is 0).
    pub fn prediction_request(&self) -> PredictionRequest {
        PredictionRequest {
            id: 0,
            checkpoint: self.flock.checkpoint(),
            params: self.params.clone(),
            model: self.model.clone(),
            horizon_secs: self.predicting.settings.horizon_secs,
            budget: self.predicting.settings.budget,
            progress_every: predict::PROGRESS_EVERY,
        }
    }

    /// Predicts from now, on this thread (lockstep use: headless frames, tests).
    pub fn predict_now(&self) -> Prediction {
        predict::predict(&self.prediction_request(), &|| false, &mut |_| {})
    }

    /// Applies one command (not `Shutdown`, which the thread handles);
    /// returns the event to show, if any.
    pub fn apply(&mut self, command: SimCommand) -> Option<SimEvent> {
        let event = match command {
            SimCommand::SetParams(params) => {
                self.set_params(*params, HistoryEventKind::Edit, "edit".to_owned())
            }
            SimCommand::Handover(boid) => self.handover(boid),
            SimCommand::Pause(paused) => {
                if !paused {
                    self.branch_if_scrubbed();
                }
                self.playback.mode = if paused {
                    RunMode::Paused
                } else {
                    RunMode::Running
                };
                None
            }
            SimCommand::StepOnce => self.step_once(),
            SimCommand::SetSpeed(speed) => {
                if speed.is_finite() && SPEED_RANGE.contains(&speed) {
                    self.playback.speed = speed;
                    None
                } else {
                    Some(SimEvent::Refused(format!(
                        "speed {speed} is outside {}..={} sim-seconds per second",
                        SPEED_RANGE.start(),
                        SPEED_RANGE.end()
                    )))
                }
            }
            SimCommand::Seek(time_secs) => self.seek(time_secs),
            SimCommand::SetPacing(on) => {
                self.playback.pacing = on;
                None
            }
            SimCommand::SetPrediction(settings) => {
                self.predicting.settings = settings;
                self.predicting.due = true;
                None
            }
            SimCommand::Reset => self.reset(),
            SimCommand::Load(scenario) => self.load(*scenario),
            SimCommand::Shutdown => None,
        };
        if let Some(event) = &event {
            let kind = match event {
                SimEvent::Refused(_) => HistoryEventKind::Refused,
                SimEvent::Error(_) | SimEvent::Crashed(_) => HistoryEventKind::Error,
            };
            self.recording
                .history
                .record_event(self.flock.time_secs(), kind, event.to_string());
            self.recording.timeline = None;
        }
        event
    }

    /// One step while paused (a scrubbed timeline branches first).
    fn step_once(&mut self) -> Option<SimEvent> {
        self.branch_if_scrubbed();
        let applied_before = self.flock.applied_events().len();
        self.playback.mode = RunMode::Paused;
        self.predicting.due = true;
        match self.flock.step(f64::INFINITY) {
            Ok(_) => {
                self.step_index += 1;
                self.take_applied_events(applied_before);
                self.recording
                    .history
                    .record_step(&self.flock, &self.params, &self.model);
                self.recording.timeline = None;
                None
            }
            Err(error) => Some(self.stop_on(error.to_string())),
        }
    }

    /// Opens another scenario, from its start; refused if it is not valid.
    fn load(&mut self, scenario: crate::sim::Scenario) -> Option<SimEvent> {
        match scenario.validate() {
            Ok(valid) => match Flock::new(&valid) {
                Ok(flock) => {
                    self.scenario_params = Arc::new(valid.scenario.params.clone());
                    self.params = self.scenario_params.clone();
                    self.model = Arc::new(valid.model.clone());
                    self.loaded = Arc::new(valid.scenario.clone());
                    self.scenario = valid;
                    self.restart_with(flock);
                    None
                }
                Err(violation) => Some(SimEvent::Refused(format!(
                    "the scenario starts outside the domain of L: {violation}"
                ))),
            },
            Err(problems) => Some(SimEvent::Refused(format!(
                "the scenario was not loaded: {}",
                problems.headline()
            ))),
        }
    }

    /// Hands the lead to `boid` (0-based), as an edit the history replays.
    fn handover(&mut self, boid: usize) -> Option<SimEvent> {
        let n = self.flock.model().boid_count;
        let from = self.params.leader;
        if boid + 1 == from {
            return Some(SimEvent::Refused(format!("boid {from} already leads")));
        }
        match self.params.handed_over(boid, n) {
            Ok(params) => self.set_params(
                params,
                HistoryEventKind::Handover,
                format!("leader: boid {from} → boid {} (live)", boid + 1),
            ),
            Err(problems) => Some(SimEvent::Refused(format!(
                "no handover to boid {}: {}",
                boid + 1,
                problems.prefixed("params.").headline()
            ))),
        }
    }

    /// Brings the runner's values up to the flock's after scheduled events
    /// applied (since `applied_before` of them had), and puts them on the timeline.
    fn take_applied_events(&mut self, applied_before: usize) {
        let applied = self.flock.applied_events();
        if applied.len() <= applied_before {
            return;
        }
        for event in applied.get(applied_before..).unwrap_or_default() {
            let kind = if event.handover {
                HistoryEventKind::Handover
            } else {
                HistoryEventKind::Scheduled
            };
            let text = format!(
                "events[{}]: {} (L {:.4} → {:.4})",
                event.entry, event.text, event.lyapunov_before, event.lyapunov_after
            );
            self.recording
                .history
                .record_event(event.time_secs, kind, text);
        }
        self.model = Arc::new(self.flock.model().clone());
        if let Some(params) = self.flock.params() {
            self.params = params.clone();
        }
        self.recording.timeline = None;
        self.predicting.due = true;
    }

    fn set_params(
        &mut self,
        params: SimParams,
        kind: HistoryEventKind,
        text: String,
    ) -> Option<SimEvent> {
        let model = match params.validate(self.flock.model().boid_count) {
            Ok(model) => model,
            Err(problems) => {
                return Some(SimEvent::Refused(format!(
                    "edit refused, nothing changed: {}",
                    problems.prefixed("params.").headline()
                )));
            }
        };
        // Checked before branching: a refused edit at a scrubbed state changes nothing.
        if let Err(violation) = model.check_domain(self.flock.state()) {
            return Some(SimEvent::Refused(format!(
                "the edit would put the current state outside the domain of L ({violation}); nothing changed"
            )));
        }
        self.branch_if_scrubbed();
        let params = Arc::new(params);
        match self.flock.set_values(params.clone(), model) {
            Ok(()) => {
                self.params = params;
                self.model = Arc::new(self.flock.model().clone());
                self.recording.history.record_edit_as(
                    self.flock.time_secs(),
                    self.params.clone(),
                    self.model.clone(),
                    kind,
                    text,
                );
                self.recording.timeline = None;
                self.predicting.due = true;
                None
            }
            Err(refused) => Some(SimEvent::Refused(format!(
                "the edit would put the current state outside the domain of L ({refused}); nothing changed"
            ))),
        }
    }

    /// Shows the state at `time_secs` (clamped to the recorded span): exactly,
    /// from the nearest keyframe; the simulation pauses there. The live end
    /// is kept, so seeking to it (or past it) goes back there bit for bit.
    fn seek(&mut self, time_secs: f64) -> Option<SimEvent> {
        if !time_secs.is_finite() {
            return Some(SimEvent::Refused(format!(
                "cannot seek to t = {time_secs}: give a finite time"
            )));
        }
        let head = self.recording.head.take().unwrap_or_else(|| {
            Keyframe::of(
                &self.flock,
                self.params.clone(),
                self.model.clone(),
                self.recording.history.edit_count(),
            )
        });
        self.playback.mode = RunMode::Paused;
        self.predicting.due = true;
        self.error = None;
        if time_secs >= head.time_secs() {
            return match Flock::restore((*head.model).clone(), &head.checkpoint) {
                Ok(flock) => {
                    self.flock = flock;
                    self.params = head.params.clone();
                    self.model = head.model.clone();
                    None
                }
                Err(violation) => Some(SimEvent::Error(format!(
                    "cannot return to the live state: {violation}"
                ))),
            };
        }
        match self.recording.history.replay_to(time_secs) {
            Ok((flock, params, model)) => {
                self.flock = flock;
                self.params = params;
                self.model = model;
                self.recording.head = Some(head);
                None
            }
            Err(message) => {
                self.recording.head = Some(head);
                Some(SimEvent::Error(format!(
                    "cannot show t = {time_secs:.3} s: {message}"
                )))
            }
        }
    }

    /// Looking at the past and going on from there: the run continues from
    /// this state as a new branch; what came after it is dropped.
    fn branch_if_scrubbed(&mut self) {
        if self.recording.head.take().is_none() {
            return;
        }
        self.recording.history.branch_at(Keyframe::of(
            &self.flock,
            self.params.clone(),
            self.model.clone(),
            0,
        ));
        self.recording.branch += 1;
        self.recording.branch_time_secs = self.flock.time_secs();
        self.recording.timeline = None;
    }

    fn reset(&mut self) -> Option<SimEvent> {
        let current = Flock::from_state(
            (*self.model).clone(),
            self.scenario.initial_state.clone(),
            0.0,
        )
        .map(|flock| flock.with_events(self.params.clone(), self.scenario.schedule.clone()));
        match current {
            Ok(flock) => {
                self.restart_with(flock);
                None
            }
            Err(violation) => match Flock::new(&self.scenario) {
                Ok(flock) => {
                    self.params = self.scenario_params.clone();
                    self.model = Arc::new(self.scenario.model.clone());
                    self.restart_with(flock);
                    Some(SimEvent::Refused(format!(
                        "the initial state is outside the domain of the edited parameters ({violation}); reset to the scenario's own parameters"
                    )))
                }
                Err(violation) => Some(SimEvent::Error(format!(
                    "cannot reset: the initial state is outside the domain of L ({violation})"
                ))),
            },
        }
    }

    fn restart_with(&mut self, flock: Flock) {
        self.flock = flock;
        self.playback.manoeuvre = None;
        // A new run: the old run's branches are gone with its history.
        self.recording.branch = 0;
        self.recording.branch_time_secs = 0.0;
        self.generation += 1;
        self.step_index = 0;
        self.error = None;
        self.recording.head = None;
        self.recording.history = History::new(
            Keyframe::of(&self.flock, self.params.clone(), self.model.clone(), 0),
            history::DEFAULT_CAP_BYTES,
        );
        self.recording.timeline = None;
        self.predicting.due = true;
    }

    fn stop_on(&mut self, message: String) -> SimEvent {
        self.playback.mode = RunMode::Paused;
        self.error = Some(message.clone());
        SimEvent::Error(message)
    }

    /// Advances the live simulation's clock by `dt_sim_secs` and the flock
    /// to it in whole integrator steps (the last one may end past the clock,
    /// and the next calls take no step until the clock has caught up; no
    /// step is clipped to a tick, so the run does not depend on the ticks and
    /// a prediction or a replay retraces it bit for bit), or less if `budget`
    /// (wall time) runs out first. Returns the accepted steps, or the error
    /// that paused the simulation.
    pub fn advance(&mut self, dt_sim_secs: f64, budget: Option<Duration>) -> Result<u64, SimEvent> {
        if self.error.is_some() || dt_sim_secs.is_nan() || dt_sim_secs <= 0.0 {
            return Ok(0);
        }
        self.branch_if_scrubbed();
        let started = Instant::now();
        let now = self.flock.time_secs();
        // A clock far from the flock (a seek, a reset, a load, a lag) starts
        // over from the flock; one within a step of it keeps the overshoot
        // of the last whole step, so the speed is right on average.
        if !(self.playback.clock_secs >= now - self.model.max_step_secs
            && self.playback.clock_secs <= now)
        {
            self.playback.clock_secs = now;
        }
        self.playback.clock_secs += dt_sim_secs;
        let target = self.playback.clock_secs;
        let mut steps = 0;
        while self.flock.time_secs() < target {
            if let Some(budget) = budget
                && started.elapsed() > budget
            {
                // Lag instead of spiralling: the clock waits for the flock.
                self.playback.clock_secs = self.flock.time_secs();
                break;
            }
            let applied_before = self.flock.applied_events().len();
            match self.flock.step(f64::INFINITY) {
                Ok(_) => {
                    steps += 1;
                    self.take_applied_events(applied_before);
                    self.recording
                        .history
                        .record_step(&self.flock, &self.params, &self.model);
                }
                Err(error) => {
                    self.step_index += steps;
                    let event = self.stop_on(error.to_string());
                    self.recording.history.record_event(
                        self.flock.time_secs(),
                        HistoryEventKind::Error,
                        event.to_string(),
                    );
                    self.recording.timeline = None;
                    return Err(event);
                }
            }
        }
        self.step_index += steps;
        if steps > 0 {
            self.recording.timeline = None;
        }
        Ok(steps)
    }

    /// Advances to exactly `time_secs` (lockstep: headless frames land on
    /// their times; the last step is clipped, and the history keeps the
    /// landing so a replay clips there too).
    pub fn advance_to(&mut self, time_secs: f64) -> Result<(), SimEvent> {
        if self.error.is_some() || time_secs <= self.flock.time_secs() {
            return Ok(());
        }
        self.branch_if_scrubbed();
        let before = self.flock.integrator_stats().accepted;
        let applied_before = self.flock.applied_events().len();
        let result = self.flock.advance_to(time_secs);
        self.step_index += self.flock.integrator_stats().accepted - before;
        self.take_applied_events(applied_before);
        self.recording
            .history
            .record_landing(&self.flock, &self.params, &self.model);
        self.recording.timeline = None;
        result.map_err(|error| self.stop_on(error.to_string()))
    }

    /// The newest state as a snapshot (and counts a publish).
    pub fn snapshot(&mut self) -> SimSnapshot {
        self.sequence += 1;
        let timeline = self.recording.timeline();
        let flock = &self.flock;
        let evaluation = flock.evaluation();
        let boids = (0..flock.model().boid_count)
            .filter_map(|index| {
                Some(BoidSnapshot {
                    state: flock.boid(index)?,
                    sigma: *evaluation.sigma.get(index)?,
                    eta: *evaluation.eta.get(index)?,
                    target: [
                        *evaluation.target_x.get(index)?,
                        *evaluation.target_y.get(index)?,
                    ],
                })
            })
            .collect();
        SimSnapshot {
            frame: SimFrame {
                sequence: self.sequence,
                generation: self.generation,
                step_index: self.step_index,
                sim_time_secs: flock.time_secs(),
                last_step_secs: flock.last_step_secs(),
                lyapunov: flock.lyapunov(),
                lyapunov_rate: flock.lyapunov_rate_parts(),
                boids,
                extra_state: flock
                    .state()
                    .get(crate::sim::state::BOID_DIM * flock.model().boid_count..)
                    .unwrap_or_default()
                    .to_vec(),
                clearance: {
                    let (obstacle, boid) = flock.clearances();
                    Clearance {
                        obstacle,
                        wall: flock.wall_clearance(),
                        boid,
                    }
                },
                metrics: Some(flock.metrics().clone()),
            },
            values: Arc::new(ValuesInForce {
                model: Some(self.model.clone()),
                params: Some(self.params.clone()),
                schedule: Some(self.scenario.schedule.clone()),
                scenario_params: Some(self.scenario_params.clone()),
                scenario_name: self.scenario.scenario.scene.name.clone(),
                scenario: Some(self.loaded.clone()),
            }),
            status: RunStatus {
                mode: self.playback.mode,
                speed: self.playback.speed,
                steps_per_sec: self.playback.steps_per_sec,
                kept_speed: self.playback.kept_speed,
                error: self.error.clone(),
                timeline: Some(timeline),
                head_secs: self
                    .recording
                    .head
                    .as_ref()
                    .map_or(flock.time_secs(), Keyframe::time_secs),
                scrubbed: self.recording.scrubbed(),
                branch: self.recording.branch,
                branch_time_secs: self.recording.branch_time_secs,
                prediction: None,
                prediction_settings: self.predicting.settings,
                pacing: self.playback.pacing,
                paced: self.paced(),
            },
        }
    }
}

// ---------------------------------------------------------------------------

/// Called by the simulation thread after each publish, and by the prediction
/// thread after each prediction.
pub type Waker = Box<dyn Fn() + Send + Sync>;

/// Capacity of the command queue.
const COMMAND_CAPACITY: usize = 64;
/// Capacity of the event queue. While it is full no command is taken (so no
/// refusal is lost); an error of the run itself beyond it is dropped (the run is
/// paused on it, and the status line shows the snapshot's error anyway).
const EVENT_CAPACITY: usize = 256;
/// Wall time between publishes while running (120 Hz: ahead of a 60 Hz display).
const TICK: Duration = Duration::from_micros(8_333);
/// Wall time between publishes while paused (commands still wake the thread at once).
const PAUSED_TICK: Duration = Duration::from_millis(100);
/// Longest wall interval one tick catches up on; a longer hitch is not replayed.
const MAX_WALL_DT: Duration = Duration::from_millis(100);
/// Integrator work per tick; past it the simulation lags instead of blocking.
const STEP_BUDGET: Duration = Duration::from_millis(6);

/// The live simulation on its own thread.
pub struct SimHandle {
    predictions: predict::PredictionOutput,
    commands: Sender<SimCommand>,
    events: Receiver<SimEvent>,
    snapshots: triple_buffer::Output<SimSnapshot>,
    crash: Arc<Mutex<Option<String>>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl SimHandle {
    /// Starts the thread named `sim` on a scenario. `waker` runs after each publish.
    pub fn spawn(scenario: ValidScenario, waker: Waker) -> Result<Self, RunnerError> {
        let mut runner = SimRunner::new(scenario)?;
        let (command_tx, command_rx) = crossbeam_channel::bounded(COMMAND_CAPACITY);
        let (event_tx, event_rx) = crossbeam_channel::bounded(EVENT_CAPACITY);
        let (input, output) = triple_buffer::triple_buffer(&runner.snapshot());
        let crash = Arc::new(Mutex::new(None));
        let thread_crash = crash.clone();
        let waker: Arc<Waker> = Arc::new(waker);
        let prediction_waker = waker.clone();
        let predictor = Predictor::spawn(Box::new(move || prediction_waker()))?;
        let predictions = predictor.output();
        let thread = std::thread::Builder::new()
            .name("sim".to_owned())
            .spawn(move || {
                let crash_events = event_tx.clone();
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
                    sim_loop(runner, predictor, command_rx, event_tx, input, &waker);
                }));
                if let Err(payload) = result {
                    let message = panic_message(payload.as_ref());
                    if let Ok(mut slot) = thread_crash.lock() {
                        *slot = Some(message.clone());
                    }
                    crash_events.try_send(SimEvent::Crashed(message)).ok();
                }
            })?;
        Ok(Self {
            predictions,
            commands: command_tx,
            events: event_rx,
            snapshots: output,
            crash,
            thread: Some(thread),
        })
    }

    /// Sends a command without blocking.
    pub fn send(&self, command: SimCommand) -> Result<(), RunnerError> {
        match self.commands.try_send(command) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(_)) => Err(RunnerError::Busy),
            Err(TrySendError::Disconnected(_)) => Err(RunnerError::Stopped(
                self.crashed().unwrap_or_else(|| "it exited".to_owned()),
            )),
        }
    }

    /// The newest published snapshot.
    pub fn latest(&mut self) -> &SimSnapshot {
        self.snapshots.read()
    }

    /// The newest prediction (or its progress), as soon as it is published.
    pub fn prediction(&self) -> Option<Arc<Prediction>> {
        self.predictions.latest()
    }

    /// The prediction thread's work counters.
    pub fn prediction_stats(&self) -> &predict::PredictorStats {
        self.predictions.stats()
    }

    /// Events received so far, for at most `budget` of wall time.
    pub fn drain_events(&self, budget: Duration) -> Vec<SimEvent> {
        let started = Instant::now();
        let mut events = Vec::new();
        while started.elapsed() < budget {
            match self.events.try_recv() {
                Ok(event) => events.push(event),
                Err(_) => break,
            }
        }
        events
    }

    /// The panic message, if the thread panicked.
    pub fn crashed(&self) -> Option<String> {
        self.crash.lock().ok().and_then(|slot| slot.clone())
    }

    /// Sends `Shutdown` and joins the thread; returns the panic message if it had crashed.
    pub fn shutdown(mut self) -> Option<String> {
        self.stop()
    }

    fn stop(&mut self) -> Option<String> {
        // Nobody will read the events now: discard them, so a thread waiting for
        // room in the event queue takes its commands again and reaches Shutdown.
        while self.events.try_recv().is_ok() {}
        // A full queue still drains within a tick; wait for room.
        self.commands
            .send_timeout(SimCommand::Shutdown, Duration::from_secs(1))
            .ok();
        if let Some(thread) = self.thread.take()
            && let Err(payload) = thread.join()
        {
            return Some(panic_message(payload.as_ref()));
        }
        self.crashed()
    }
}

impl Drop for SimHandle {
    fn drop(&mut self) {
        if let Some(message) = self.stop() {
            log::error!("the simulation thread had crashed: {message}");
        }
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(text) = payload.downcast_ref::<&str>() {
        (*text).to_owned()
    } else if let Some(text) = payload.downcast_ref::<String>() {
        text.clone()
    } else {
        "unknown panic".to_owned()
    }
}

fn sim_loop(
    mut runner: SimRunner,
    mut predictor: Predictor,
    commands: Receiver<SimCommand>,
    events: Sender<SimEvent>,
    mut snapshots: triple_buffer::Input<SimSnapshot>,
    waker: &Waker,
) {
    let mut last_tick = Instant::now();
    let mut pending: Option<SimCommand> = None;
    let mut rate = StepRate::new();
    let mut predicting = true;
    // What the window last got: while paused, nothing new is published (and
    // the window is not woken) until something in it changes.
    let mut published = Published::default();
    loop {
        let Some(applied) = apply_commands(&mut runner, &commands, &events, &mut pending) else {
            return;
        };
        // The state or the values changed: predict from here (the newest request wins).
        if runner.take_prediction_due() {
            let request = runner.prediction_request();
            predictor.request(
                request.checkpoint,
                request.params,
                request.model,
                request.horizon_secs,
                request.budget,
            );
            predicting = true;
        } else if predicting && !runner.prediction_settings().enabled {
            // Turned off: stop what runs and clear what was shown, once.
            predictor.cancel();
            predicting = false;
        }
        if let Some(prediction) = predictor.latest() {
            runner.note_prediction(&prediction);
        }

        let now = Instant::now();
        let wall_dt = (now - last_tick).min(MAX_WALL_DT);
        // What the speed asks for the whole wall time since the last tick
        // (a lag the clamp above drops is still time the run fell behind).
        let asked_secs = (now - last_tick).as_secs_f64() * runner.effective_speed();
        last_tick = now;
        let running = runner.mode() == RunMode::Running;
        if running {
            let before = runner.flock.time_secs();
            match runner.advance(
                wall_dt.as_secs_f64() * runner.effective_speed(),
                Some(STEP_BUDGET),
            ) {
                Ok(steps) => rate.steps += steps,
                Err(event) => {
                    events.try_send(event).ok();
                }
            }
            rate.asked_secs += asked_secs;
            rate.advanced_secs += runner.flock.time_secs() - before;
        }
        rate.update(&mut runner, running);
        let now_published = Published::of(&runner);
        if running || applied > 0 || now_published != published {
            snapshots.write(runner.snapshot());
            waker();
            published = now_published;
        }

        let tick = if running { TICK } else { PAUSED_TICK };
        let wait = tick.saturating_sub(last_tick.elapsed());
        if pending.is_some() {
            // A command waits for room in the event queue: take no other.
            std::thread::sleep(wait);
        } else {
            match commands.recv_timeout(wait) {
                Ok(command) => pending = Some(command),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return,
            }
        }
    }
}

/// Applies the commands waiting (the pending one first); how many, or `None` when
/// the thread should end (Shutdown, or the window is gone).
///
/// Every refusal must reach the UI: while the event queue is full (the UI is
/// behind), no more commands are taken (a pending one waits); the command queue
/// then fills and `send` reports Busy instead of a refusal being lost.
fn apply_commands(
    runner: &mut SimRunner,
    commands: &Receiver<SimCommand>,
    events: &Sender<SimEvent>,
    pending: &mut Option<SimCommand>,
) -> Option<usize> {
    let mut applied = 0;
    while !events.is_full() {
        let command = match pending.take() {
            Some(command) => command,
            None => match commands.try_recv() {
                Ok(command) => command,
                Err(crossbeam_channel::TryRecvError::Empty) => break,
                Err(crossbeam_channel::TryRecvError::Disconnected) => return None,
            },
        };
        if command == SimCommand::Shutdown {
            return None;
        }
        if let Some(event) = runner.apply(command) {
            events.try_send(event).ok();
        }
        applied += 1;
    }
    Some(applied)
}

/// Integration steps per second of wall time, and the share of the speed
/// kept, over windows of a second.
struct StepRate {
    window_start: Instant,
    steps: u64,
    /// Sim time the speed asked for in this window (s).
    asked_secs: f64,
    /// Sim time the live run advanced in this window (s).
    advanced_secs: f64,
}

impl StepRate {
    fn new() -> Self {
        Self {
            window_start: Instant::now(),
            steps: 0,
            asked_secs: 0.0,
            advanced_secs: 0.0,
        }
    }

    /// Publishes the rate into `runner` once a second has passed. Paused, the
    /// rate is zero at once and the window restarts: a pause changes what is
    /// published once, not again when a window that held steps closes later.
    fn update(&mut self, runner: &mut SimRunner, running: bool) {
        if !running {
            runner.playback.steps_per_sec = 0.0;
            runner.playback.kept_speed = None;
            *self = Self::new();
            return;
        }
        let window = self.window_start.elapsed();
        if window >= Duration::from_secs(1) {
            runner.playback.steps_per_sec = self.steps as f64 / window.as_secs_f64();
            // Whole steps end past the clock or short of it by up to a step: a
            // window is behind only by what a step cannot explain.
            let slack = runner.model.max_step_secs;
            runner.playback.kept_speed = (self.asked_secs > 0.0)
                .then(|| ((self.advanced_secs + slack) / self.asked_secs).min(1.0));
            *self = Self::new();
        }
    }
}

/// What a paused runner can change without a command: the pacing flag after a
/// prediction, an error (the step rate falls to zero with the pause itself).
/// Equal: nothing to publish.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Published {
    steps_per_sec: f64,
    kept_speed: Option<f64>,
    paced: bool,
    time_secs: f64,
    stopped: bool,
}

impl Published {
    fn of(runner: &SimRunner) -> Self {
        Self {
            steps_per_sec: runner.playback.steps_per_sec,
            kept_speed: runner.playback.kept_speed,
            paced: runner.paced(),
            time_secs: runner.flock.time_secs(),
            stopped: runner.error.is_some(),
        }
    }
}
