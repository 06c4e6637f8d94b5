//! The recorded run: keyframes (the whole state, the parameters in force, t)
//! at a fixed sim-time spacing, and every edit, refused edit and error as a
//! timed event; bounded in memory.
//!
//! How it works: the live simulation takes whole integrator steps (it never
//! clips one to land on a tick), so from any keyframe the same deterministic
//! integrator retraces the run bit for bit. Reaching time t
//! ([`History::replay_to`]) restores the last keyframe at or before t, takes
//! whole steps to each later edit and applies it there (an edit happened
//! between two steps), and lands exactly on t with a last clipped step.
//! Keyframes count against a cap ([`DEFAULT_CAP_BYTES`]): past it the older
//! half of the keyframes is thinned (every other one), never the run's start;
//! edits are never dropped (the replay needs them). A branch ([`History::branch_at`])
//! drops what came after its time and records where it left the old run.

use std::sync::Arc;

use crate::sim::{Checkpoint, Flock, Metrics, Model, SimParams};

/// Sim time between keyframes (s). A keyframe of 10 boids is ~2 KB (the
/// state and the running metrics), so 10 minutes take ~0.6 MB; a scrub
/// replays at most this much sim time (~0.1 ms for 10 boids).
pub const KEYFRAME_SPACING_SECS: f64 = 2.0;
/// Default memory cap of a history (bytes).
pub const DEFAULT_CAP_BYTES: usize = 64 * 1024 * 1024;

/// The whole state at one time, with the values in force.
#[derive(Clone, Debug)]
pub struct Keyframe {
    /// Where the flock was (time, state, integrator, metrics).
    pub checkpoint: Checkpoint,
    /// The parameters in force.
    pub params: Arc<SimParams>,
    /// Their dense model.
    pub model: Arc<Model>,
    /// Edits recorded before this keyframe (the replay applies the later ones).
    pub edits_before: usize,
}

impl Keyframe {
    /// The keyframe of `flock` now, with `params` in force.
    pub fn of(
        flock: &Flock,
        params: Arc<SimParams>,
        model: Arc<Model>,
        edits_before: usize,
    ) -> Self {
        Self {
            checkpoint: flock.checkpoint(),
            params,
            model,
            edits_before,
        }
    }

    /// Its time (s).
    pub fn time_secs(&self) -> f64 {
        self.checkpoint.time_secs
    }

    fn size_bytes(&self) -> usize {
        std::mem::size_of::<Self>() + self.checkpoint.size_bytes()
    }
}

/// What kind of timed event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// An accepted edit of the parameters.
    Edit,
    /// A refused command.
    Refused,
    /// A simulation error (the run stopped).
    Error,
    /// The run continued from here as a new branch (what came after was dropped).
    Branch,
    /// A scheduled event of the scenario applied (`[[events]]`).
    Scheduled,
    /// Leadership passed to another boid (live or scheduled): L is a new function from here.
    Handover,
}

impl EventKind {
    /// Whether L is a new function from this event on (its value may jump).
    pub fn changes_lyapunov(self) -> bool {
        matches!(self, Self::Edit | Self::Scheduled | Self::Handover)
    }
}

/// One timed event of the history.
#[derive(Clone, Debug)]
pub struct TimedEvent {
    /// When (s).
    pub time_secs: f64,
    /// What.
    pub kind: EventKind,
    /// In words.
    pub text: String,
}

/// An accepted edit, kept to replay it.
#[derive(Clone, Debug)]
struct Edit {
    time_secs: f64,
    params: Arc<SimParams>,
    model: Arc<Model>,
}

/// What the timeline shows of a history (published to the UI).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timeline {
    /// The recorded run's start (s).
    pub start_secs: f64,
    /// The recorded run's end: the newest state of the current branch (s).
    pub head_secs: f64,
    /// Times of the keyframes (s), oldest first (shared until they change).
    pub keyframe_times: Arc<Vec<f64>>,
    /// Edits, refusals, errors and branch points, oldest first: (time, kind,
    /// text) (shared until they change).
    pub events: Arc<Vec<(f64, EventKind, String)>>,
    /// The moments of the run up to its end.
    pub moments: crate::sim::metrics::Moments,
    /// When the run converged, if it did.
    pub converged_at: Option<f64>,
    /// Bytes the history holds.
    pub bytes: usize,
    /// Its cap.
    pub cap_bytes: usize,
    /// Older keyframes were thinned to stay within the cap.
    pub thinned: bool,
}

/// A recorded run.
#[derive(Clone, Debug)]
pub struct History {
    spacing_secs: f64,
    cap_bytes: usize,
    keyframes: Vec<Keyframe>,
    edits: Vec<Edit>,
    /// Times where a lockstep run landed with a clipped step (headless
    /// frames); the replay clips there too.
    landings: Vec<f64>,
    events: Vec<TimedEvent>,
    head_secs: f64,
    head_metrics: Metrics,
    bytes: usize,
    thinned: bool,
    /// The timeline's lists as last published; dropped when the keyframes
    /// or the events change, so a tick that only moves the head copies neither.
    published_keyframes: Option<Arc<Vec<f64>>>,
    published_events: Option<Arc<Vec<(f64, EventKind, String)>>>,
}

impl History {
    /// A history starting at `start`.
    pub fn new(start: Keyframe, cap_bytes: usize) -> Self {
        let head_secs = start.time_secs();
        let head_metrics = start.checkpoint.metrics.clone();
        let bytes = start.size_bytes();
        Self {
            spacing_secs: KEYFRAME_SPACING_SECS,
            cap_bytes,
            keyframes: vec![start],
            edits: Vec::new(),
            landings: Vec::new(),
            events: Vec::new(),
            head_secs,
            head_metrics,
            bytes,
            thinned: false,
            published_keyframes: None,
            published_events: None,
        }
    }

    /// The run's start.
    pub fn start(&self) -> &Keyframe {
        &self.keyframes[0]
    }

    /// The recorded span (s).
    pub fn span_secs(&self) -> (f64, f64) {
        (self.start().time_secs(), self.head_secs)
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.bytes
    }

    /// Edits recorded so far.
    pub fn edit_count(&self) -> usize {
        self.edits.len()
    }

    /// The flock advanced (an accepted step); records a keyframe when one is due.
    pub fn record_step(&mut self, flock: &Flock, params: &Arc<SimParams>, model: &Arc<Model>) {
        self.head_secs = flock.time_secs();
        self.head_metrics.clone_from(flock.metrics());
        let last = self
            .keyframes
            .last()
            .map_or(f64::NEG_INFINITY, Keyframe::time_secs);
        if flock.time_secs() >= last + self.spacing_secs {
            let keyframe = Keyframe::of(flock, params.clone(), model.clone(), self.edits.len());
            self.bytes += keyframe.size_bytes();
            self.keyframes.push(keyframe);
            self.published_keyframes = None;
            self.thin();
        }
    }

    /// The flock landed on its time with a clipped step (a lockstep frame):
    /// the time is kept (8 bytes) so the replay clips there too, and a
    /// keyframe is recorded when one is due.
    pub fn record_landing(&mut self, flock: &Flock, params: &Arc<SimParams>, model: &Arc<Model>) {
        if self.landings.last() != Some(&flock.time_secs()) {
            self.landings.push(flock.time_secs());
            self.bytes += std::mem::size_of::<f64>();
        }
        self.record_step(flock, params, model);
    }

    /// An edit was accepted at the flock's current time.
    pub fn record_edit(
        &mut self,
        time_secs: f64,
        params: Arc<SimParams>,
        model: Arc<Model>,
        text: String,
    ) {
        self.record_edit_as(time_secs, params, model, EventKind::Edit, text);
    }

    /// An accepted edit shown as `kind` (a live handover is an edit the replay applies).
    pub fn record_edit_as(
        &mut self,
        time_secs: f64,
        params: Arc<SimParams>,
        model: Arc<Model>,
        kind: EventKind,
        text: String,
    ) {
        self.bytes += std::mem::size_of::<Edit>() + params_size(&params) + text.len();
        self.edits.push(Edit {
            time_secs,
            params,
            model,
        });
        self.push_event(time_secs, kind, text);
        self.thin();
    }

    /// A refused command or an error at `time_secs`.
    pub fn record_event(&mut self, time_secs: f64, kind: EventKind, text: String) {
        self.push_event(time_secs, kind, text);
    }

    fn push_event(&mut self, time_secs: f64, kind: EventKind, text: String) {
        self.bytes += std::mem::size_of::<TimedEvent>() + text.len();
        self.published_events = None;
        self.events.push(TimedEvent {
            time_secs,
            kind,
            text,
        });
    }

    /// Thins the older half of the keyframes (every other one, never the
    /// start) while the history is over its cap.
    fn thin(&mut self) {
        while self.bytes > self.cap_bytes && self.keyframes.len() > 3 {
            let older = self.keyframes.len() / 2;
            let mut index = 0usize;
            let mut freed = 0usize;
            self.published_keyframes = None;
            self.keyframes.retain(|keyframe| {
                let keep = index == 0 || index >= older || index.is_multiple_of(2);
                if !keep {
                    freed += keyframe.size_bytes();
                }
                index += 1;
                keep
            });
            self.bytes = self.bytes.saturating_sub(freed);
            self.thinned = true;
            if freed == 0 {
                break;
            }
        }
    }

    /// Drops what came after `time_secs` (a new branch starts there from
    /// `keyframe`, the state reached there) and records the branch point.
    pub fn branch_at(&mut self, keyframe: Keyframe) {
        let time = keyframe.time_secs();
        let dropped_keyframes: usize = self
            .keyframes
            .iter()
            .filter(|k| k.time_secs() >= time && k.time_secs() > self.start().time_secs())
            .map(Keyframe::size_bytes)
            .sum();
        let start_time = self.start().time_secs();
        self.keyframes
            .retain(|k| k.time_secs() < time || k.time_secs() <= start_time);
        self.edits.retain(|edit| edit.time_secs <= time);
        self.landings.retain(|&landing| landing <= time);
        self.events.retain(|event| event.time_secs <= time);
        self.published_events = None;
        self.bytes = self.bytes.saturating_sub(dropped_keyframes);
        let mut keyframe = keyframe;
        keyframe.edits_before = self.edits.len();
        self.bytes += keyframe.size_bytes();
        self.head_secs = time;
        self.head_metrics.clone_from(&keyframe.checkpoint.metrics);
        self.keyframes.push(keyframe);
        self.published_keyframes = None;
        self.push_event(
            time,
            EventKind::Branch,
            format!("a new branch left the old run at t = {time:.3} s"),
        );
    }

    /// The flock at exactly `time_secs` (clamped to the recorded span), with
    /// the parameters in force there: from the last keyframe at or before it,
    /// the same steps the live run took, each later edit where it happened,
    /// then a last clipped step onto the time.
    pub fn replay_to(&self, time_secs: f64) -> Result<(Flock, Arc<SimParams>, Arc<Model>), String> {
        let (start, head) = self.span_secs();
        let time_secs = time_secs.clamp(start, head);
        let index = self
            .keyframes
            .partition_point(|keyframe| keyframe.time_secs() <= time_secs)
            .saturating_sub(1);
        let keyframe = &self.keyframes[index];
        let mut flock = Flock::restore((*keyframe.model).clone(), &keyframe.checkpoint).map_err(
            |violation| {
                format!(
                    "cannot restore the keyframe at t = {:.3} s: {violation}",
                    keyframe.time_secs()
                )
            },
        )?;
        let mut params = keyframe.params.clone();
        let mut model = keyframe.model.clone();
        // The stops after the keyframe, in time order: each lockstep landing,
        // then each edit where it happened (a landing first at equal times).
        let from = keyframe.time_secs();
        let landings = self
            .landings
            .iter()
            .filter(|&&t| t > from && t <= time_secs)
            .map(|&t| (t, None));
        let edits = self
            .edits
            .iter()
            .skip(keyframe.edits_before)
            .take_while(|edit| edit.time_secs <= time_secs)
            .map(|edit| (edit.time_secs, Some(edit)));
        let mut stops: Vec<(f64, Option<&Edit>)> = landings.chain(edits).collect();
        stops.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.is_some().cmp(&b.1.is_some())));
        for (stop, edit) in stops {
            let Some(edit) = edit else {
                // A landing: the lockstep run's own `advance_to`, clipped the same way.
                flock.advance_to(stop).map_err(|error| error.to_string())?;
                continue;
            };
            retrace_to(&mut flock, stop)?;
            flock
                .set_values(edit.params.clone(), (*edit.model).clone())
                .map_err(|refused| {
                    format!(
                        "the edit at t = {:.3} s no longer applies: {refused}",
                        edit.time_secs
                    )
                })?;
            params = edit.params.clone();
            model = edit.model.clone();
        }
        retrace_to(&mut flock, time_secs)?;
        if flock.applied_events().len() != keyframe.checkpoint.applied.len() {
            // Scheduled events applied on the way: their values are in force.
            model = Arc::new(flock.model().clone());
            if let Some(in_force) = flock.params() {
                params = in_force.clone();
            }
        }
        Ok((flock, params, model))
    }

    /// What the timeline shows.
    pub fn timeline(&mut self) -> Timeline {
        let keyframe_times = self
            .published_keyframes
            .get_or_insert_with(|| {
                Arc::new(self.keyframes.iter().map(Keyframe::time_secs).collect())
            })
            .clone();
        let events = &self.events;
        let events = self
            .published_events
            .get_or_insert_with(|| {
                Arc::new(
                    events
                        .iter()
                        .map(|event| (event.time_secs, event.kind, event.text.clone()))
                        .collect(),
                )
            })
            .clone();
        Timeline {
            start_secs: self.start().time_secs(),
            head_secs: self.head_secs,
            keyframe_times,
            events,
            moments: self.head_metrics.moments,
            converged_at: self.head_metrics.converged_since,
            bytes: self.bytes,
            cap_bytes: self.cap_bytes,
            thinned: self.thinned,
        }
    }
}

/// Advances `flock` to `time_secs` as the recorded run did: its whole steps
/// while they stay within the time (the sum t + h computed as the live step
/// computed it, so a step that landed on the time lands there again), then
/// one clipped step.
fn retrace_to(flock: &mut Flock, time_secs: f64) -> Result<(), String> {
    while flock.time_secs() < time_secs {
        if flock.time_secs() + flock.next_step_secs() <= time_secs {
            flock
                .step(f64::INFINITY)
                .map_err(|error| error.to_string())?;
        } else {
            flock
                .advance_to(time_secs)
                .map_err(|error| error.to_string())?;
        }
    }
    Ok(())
}

/// Rough bytes of a parameter set (its tables).
fn params_size(params: &SimParams) -> usize {
    use crate::sim::params::PerPair;
    let table = |gain: &PerPair| match gain {
        PerPair::All(_) => 0,
        PerPair::PerBoid(values) => values.len() * 8,
        PerPair::Each(rows) => rows.iter().map(|row| row.len() * 8).sum(),
    };
    std::mem::size_of::<SimParams>()
        + params.obstacles.len() * std::mem::size_of::<crate::sim::params::Obstacle>()
        + table(&params.gains.alpha)
        + table(&params.gains.beta)
        + table(&params.gains.gamma)
        + params.formation.offsets.len() * 16
}
