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
//!   drained under a time budget.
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
pub mod snapshot;

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError};

pub use command::{SPEED_RANGE, SPEED_SLIDER_RANGE, SimCommand};
pub use snapshot::{BoidSnapshot, Clearance, RunMode, SimSnapshot};

use crate::sim::{DomainViolation, Flock, SimParams, ValidScenario};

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
    scenario_params: Arc<SimParams>,
    params: Arc<SimParams>,
    model: Arc<crate::sim::Model>,
    flock: Flock,
    mode: RunMode,
    speed: f64,
    sequence: u64,
    generation: u64,
    step_index: u64,
    steps_per_sec: f64,
    error: Option<String>,
}

/// Default simulation speed (sim-seconds per wall-second).
pub const DEFAULT_SPEED: f64 = 4.0;

impl SimRunner {
    /// A runner at the scenario's initial state, running at [`DEFAULT_SPEED`].
    pub fn new(scenario: ValidScenario) -> Result<Self, DomainViolation> {
        let flock = Flock::new(&scenario)?;
        Ok(Self {
            scenario_params: Arc::new(scenario.scenario.params.clone()),
            params: Arc::new(scenario.scenario.params.clone()),
            model: Arc::new(scenario.model.clone()),
            scenario,
            flock,
            mode: RunMode::Running,
            speed: DEFAULT_SPEED,
            sequence: 0,
            generation: 0,
            step_index: 0,
            steps_per_sec: 0.0,
            error: None,
        })
    }

    /// The flock.
    pub fn flock(&self) -> &Flock {
        &self.flock
    }

    /// Running or paused.
    pub fn mode(&self) -> RunMode {
        self.mode
    }

    /// Applies one command (not `Shutdown`, which the thread handles);
    /// returns the event to show, if any.
    pub fn apply(&mut self, command: SimCommand) -> Option<SimEvent> {
        match command {
            SimCommand::SetParams(params) => self.set_params(*params),
            SimCommand::Pause(paused) => {
                self.mode = if paused {
                    RunMode::Paused
                } else {
                    RunMode::Running
                };
                None
            }
            SimCommand::StepOnce => {
                self.mode = RunMode::Paused;
                match self.flock.step(f64::INFINITY) {
                    Ok(_) => {
                        self.step_index += 1;
                        None
                    }
                    Err(error) => Some(self.stop_on(error.to_string())),
                }
            }
            SimCommand::SetSpeed(speed) => {
                if speed.is_finite() && SPEED_RANGE.contains(&speed) {
                    self.speed = speed;
                    None
                } else {
                    Some(SimEvent::Refused(format!(
                        "speed {speed} is outside {}..={} sim-seconds per second",
                        SPEED_RANGE.start(),
                        SPEED_RANGE.end()
                    )))
                }
            }
            SimCommand::Reset => self.reset(),
            SimCommand::Load(scenario) => match scenario.validate() {
                Ok(valid) => match Flock::new(&valid) {
                    Ok(flock) => {
                        self.scenario_params = Arc::new(valid.scenario.params.clone());
                        self.params = self.scenario_params.clone();
                        self.model = Arc::new(valid.model.clone());
                        self.scenario = valid;
                        self.restart_with(flock);
                        None
                    }
                    Err(violation) => Some(SimEvent::Refused(format!(
                        "the scenario starts outside the domain of L: {violation}"
                    ))),
                },
                Err(problems) => Some(SimEvent::Refused(format!(
                    "the scenario is not valid; nothing changed:\n{problems}"
                ))),
            },
            SimCommand::Shutdown => None,
        }
    }

    fn set_params(&mut self, params: SimParams) -> Option<SimEvent> {
        let model = match params.validate(self.flock.model().boid_count) {
            Ok(model) => model,
            Err(problems) => {
                return Some(SimEvent::Refused(format!(
                    "the edit is not valid; nothing changed:\n{}",
                    problems.prefixed("params.")
                )));
            }
        };
        match self.flock.set_model(model.clone()) {
            Ok(()) => {
                self.params = Arc::new(params);
                self.model = Arc::new(model);
                None
            }
            Err(violation) => Some(SimEvent::Refused(format!(
                "the edit would put the current state outside the domain of L ({violation}); nothing changed"
            ))),
        }
    }

    fn reset(&mut self) -> Option<SimEvent> {
        let current = Flock::from_state(
            (*self.model).clone(),
            self.scenario.initial_state.clone(),
            0.0,
        );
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
        self.generation += 1;
        self.step_index = 0;
        self.error = None;
    }

    fn stop_on(&mut self, message: String) -> SimEvent {
        self.mode = RunMode::Paused;
        self.error = Some(message.clone());
        SimEvent::Error(message)
    }

    /// Advances the simulation by `dt_sim_secs` of simulated time, or less if
    /// `budget` (wall time) runs out first. Returns the accepted steps, or the
    /// error that paused the simulation.
    pub fn advance(&mut self, dt_sim_secs: f64, budget: Option<Duration>) -> Result<u64, SimEvent> {
        if self.error.is_some() || dt_sim_secs.is_nan() || dt_sim_secs <= 0.0 {
            return Ok(0);
        }
        let started = Instant::now();
        let target = self.flock.time_secs() + dt_sim_secs;
        let mut steps = 0;
        while self.flock.time_secs() < target {
            if let Some(budget) = budget
                && started.elapsed() > budget
            {
                break;
            }
            let remaining = target - self.flock.time_secs();
            if remaining <= 16.0 * f64::EPSILON * target.abs().max(1.0) {
                // Below the resolution of t: land exactly on the target.
                if let Err(error) = self.flock.advance_to(target) {
                    return Err(self.stop_on(error.to_string()));
                }
                break;
            }
            match self.flock.step(remaining) {
                Ok(_) => steps += 1,
                Err(error) => {
                    self.step_index += steps;
                    return Err(self.stop_on(error.to_string()));
                }
            }
        }
        self.step_index += steps;
        Ok(steps)
    }

    /// The newest state as a snapshot (and counts a publish).
    pub fn snapshot(&mut self) -> SimSnapshot {
        self.sequence += 1;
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
            sequence: self.sequence,
            generation: self.generation,
            step_index: self.step_index,
            sim_time_secs: flock.time_secs(),
            last_step_secs: flock.last_step_secs(),
            mode: self.mode,
            speed: self.speed,
            steps_per_sec: self.steps_per_sec,
            lyapunov: flock.lyapunov(),
            boids,
            model: Some(self.model.clone()),
            params: Some(self.params.clone()),
            scenario_params: Some(self.scenario_params.clone()),
            clearance: {
                let (obstacle, boid) = flock.clearances();
                Clearance { obstacle, boid }
            },
            scenario_name: self.scenario.scenario.scene.name.clone(),
            metrics: Some(flock.metrics().clone()),
            error: self.error.clone(),
        }
    }
}

// ---------------------------------------------------------------------------

/// Called by the simulation thread after each publish.
pub type Waker = Box<dyn Fn() + Send>;

/// Capacity of the command queue.
const COMMAND_CAPACITY: usize = 64;
/// Capacity of the event queue; events beyond it are dropped (the UI is behind).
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
        let thread = std::thread::Builder::new()
            .name("sim".to_owned())
            .spawn(move || {
                let crash_events = event_tx.clone();
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
                    sim_loop(runner, command_rx, event_tx, input, waker);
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
    commands: Receiver<SimCommand>,
    events: Sender<SimEvent>,
    mut snapshots: triple_buffer::Input<SimSnapshot>,
    waker: Waker,
) {
    let mut last_tick = Instant::now();
    let mut pending: Option<SimCommand> = None;
    let mut rate_window_start = Instant::now();
    let mut rate_window_steps = 0u64;
    loop {
        // Commands first, so an edit applies before the next step.
        loop {
            let command = match pending.take() {
                Some(command) => command,
                None => match commands.try_recv() {
                    Ok(command) => command,
                    Err(crossbeam_channel::TryRecvError::Empty) => break,
                    Err(crossbeam_channel::TryRecvError::Disconnected) => return,
                },
            };
            if command == SimCommand::Shutdown {
                return;
            }
            if let Some(event) = runner.apply(command) {
                events.try_send(event).ok();
            }
        }

        let now = Instant::now();
        let wall_dt = (now - last_tick).min(MAX_WALL_DT);
        last_tick = now;
        if runner.mode() == RunMode::Running {
            match runner.advance(wall_dt.as_secs_f64() * runner.speed, Some(STEP_BUDGET)) {
                Ok(steps) => rate_window_steps += steps,
                Err(event) => {
                    events.try_send(event).ok();
                }
            }
        }
        let window = rate_window_start.elapsed();
        if window >= Duration::from_secs(1) {
            runner.steps_per_sec = rate_window_steps as f64 / window.as_secs_f64();
            rate_window_start = Instant::now();
            rate_window_steps = 0;
        }
        snapshots.write(runner.snapshot());
        waker();

        let tick = if runner.mode() == RunMode::Running {
            TICK
        } else {
            PAUSED_TICK
        };
        let wait = tick.saturating_sub(last_tick.elapsed());
        match commands.recv_timeout(wait) {
            Ok(command) => pending = Some(command),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return,
        }
    }
}
