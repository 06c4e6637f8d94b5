//! The invariant sweep: random scenarios (`sim::random`) run to a horizon,
//! each accepted step checked (`flockfield check-invariants`, and a test).
//!
//! Checked at every accepted step ([`StepChecker`]): every state entry, σ, η
//! and L finite; the state inside the domain of L (`Model::check_domain`) by
//! more than f64 resolves (`integrate::unresolved`: no barrier within 1024 of
//! its own rounding, where L's barrier term has fewer than three digits); L
//! not above its value at the step before by more than [`L_RISE_ROUNDINGS`]
//! times its rounding there ([`l_rounding`]: ε (|L| + Σ |∂L/∂y_j| |y_j|)).
//! Why that tolerance: the controls make dL/dt = −Σ δ v² ≤ 0 exactly, so a
//! rise is the integrator's error or rounding; the integrator rejects a step
//! on which L rises by more (its error estimate bounds the state's error,
//! which the barriers magnify near a contact), and what is left is the last
//! bit of every state entry. The check is the integrator's own bound in its
//! own arithmetic, end to end (every step of `Flock::advance_to_with`,
//! landings and restarts included). The largest rise above L's lowest value
//! so far is reported too (rounding in the state's updates walks L at rest
//! by a few roundings).
//!
//! A run ends converged, at its horizon (moving or stalled), or stopped by
//! the simulation. A stop is a broken invariant: the scheme promises never to
//! leave D(L). Its message names the barrier the state is at; where the boid
//! of that barrier is on its target the stop is the scheme's own exit
//! ([`RunCheck::scheme_left_domain`], `SimError::Unguarded`: its G_i weighs
//! all its barriers to nothing). Anything else (a panic, a NaN, a state
//! outside D(L) or at its edge, a rise above the tolerance) is a violation too.

use std::time::{Duration, Instant};

use crate::sim::Flock;
pub use crate::sim::integrate::{L_RISE_ROUNDINGS, l_rounding};
use crate::sim::random::{RandomSpec, random_scenario};
use crate::sim::{Ending, StallWatch};

/// One random scenario's check.
#[derive(Clone, Debug)]
pub struct RunCheck {
    /// Its seed.
    pub seed: u64,
    /// The scenario's name, where it is not a random one.
    pub name: Option<String>,
    /// Its number of boids.
    pub boids: usize,
    /// How it ended (by the one rule, `sim::ending`).
    pub ending: Ending,
    /// When it converged, if it did.
    pub converged_at: Option<f64>,
    /// The simulation's own message where it stopped (a named barrier).
    pub stop: Option<String>,
    /// The first invariant it broke, if any.
    pub violation: Option<String>,
    /// Largest rise of L between accepted steps, relative to max(1, L).
    pub worst_l_rise: f64,
    /// Largest rise of L between accepted steps, in roundings of L ([`l_rounding`]).
    pub worst_rise_roundings: f64,
    /// Largest rise of L above its lowest value so far, in roundings of L
    /// there: what the rises add up to (rounding in the state's updates walks
    /// L at rest by a few).
    pub worst_above_floor: f64,
    /// Whether it stopped because the scheme itself left D(L): a boid on its
    /// target, where G_i weighs its barriers to nothing
    /// ([`SimError::Unguarded`](crate::sim::SimError::Unguarded)).
    pub scheme_left_domain: bool,
    /// Accepted steps.
    pub steps: u64,
    /// Wall time of the run.
    pub elapsed: Duration,
}

impl RunCheck {
    /// One line: the seed, the flock, the ending, the steps, the worst rise, the time.
    pub fn describe(&self) -> String {
        let ending = match (self.ending, &self.stop, self.converged_at) {
            (Ending::Error, Some(why), _) => format!("stopped: {why}"),
            (Ending::Error, None, _) => "not run".to_owned(),
            (Ending::Converged, _, Some(at)) => format!("converged at {at:.1} s"),
            (Ending::Stalled, ..) => "at the horizon, stalled".to_owned(),
            _ => "at the horizon, moving".to_owned(),
        };
        let which = self.which();
        format!(
            "{which}: {} boids, {ending}; {} steps, worst L rise {:.2e} ({:.1} roundings; {:.1} above its lowest), {:.2} s{}",
            self.boids,
            self.steps,
            self.worst_l_rise,
            self.worst_rise_roundings,
            self.worst_above_floor,
            self.elapsed.as_secs_f64(),
            self.violation
                .as_ref()
                .map(|why| format!("; VIOLATION: {why}"))
                .unwrap_or_default()
        )
    }
}

/// Runs the random scenario of `seed` to `horizon_secs`, checking every step.
pub fn check_run(seed: u64, spec: RandomSpec, horizon_secs: f64) -> RunCheck {
    timed(RunCheck::empty(seed), || run(seed, spec, horizon_secs))
}

/// The random scenarios of `seeds`, each run to `horizon_secs` and checked
/// ([`check_run`]), on rayon's threads; `done` sees each in seed order as
/// soon as it and every seed before it are done. Returns them in seed order.
pub fn check_seeds(
    seeds: std::ops::Range<u64>,
    spec: RandomSpec,
    horizon_secs: f64,
    done: impl Fn(&RunCheck) + Sync,
) -> Vec<RunCheck> {
    use rayon::prelude::*;
    use std::collections::BTreeMap;
    use std::sync::Mutex;
    let first = seeds.start;
    // Finished runs waiting for an earlier seed, and the next seed to hand on.
    let waiting = Mutex::new((BTreeMap::new(), first));
    let checks: Vec<RunCheck> = seeds
        .into_par_iter()
        .map(|seed| {
            let check = check_run(seed, spec, horizon_secs);
            if let Ok(mut guard) = waiting.lock() {
                let (pending, next) = &mut *guard;
                pending.insert(seed, check.clone());
                while let Some(ready) = pending.remove(next) {
                    done(&ready);
                    *next += 1;
                }
            }
            check
        })
        .collect();
    checks
}

/// Runs a given scenario (a built-in, a swarm) to `horizon_secs`, checking
/// every step as [`check_run`] does; `name` names it in the line.
pub fn check_scenario(
    name: &str,
    valid: &crate::sim::ValidScenario,
    horizon_secs: f64,
) -> RunCheck {
    let empty = RunCheck {
        name: Some(name.to_owned()),
        ..RunCheck::empty(0)
    };
    timed(empty.clone(), || run_valid(empty, valid, horizon_secs))
}

/// `check()`'s result with its wall time; a panic is a violation of `empty`'s run.
fn timed(empty: RunCheck, check: impl FnOnce() -> RunCheck + std::panic::UnwindSafe) -> RunCheck {
    let started = Instant::now();
    let mut check = std::panic::catch_unwind(check).unwrap_or_else(|panic| {
        let why = panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(ToString::to_string))
            .unwrap_or_else(|| "a panic".to_owned());
        RunCheck {
            violation: Some(format!("panicked: {why}")),
            ..empty
        }
    });
    check.elapsed = started.elapsed();
    check
}

fn run(seed: u64, spec: RandomSpec, horizon_secs: f64) -> RunCheck {
    let mut check = RunCheck::empty(seed);
    let valid =
        match random_scenario(seed, spec).and_then(|s| s.validate().map_err(|p| p.to_string())) {
            Ok(valid) => valid,
            Err(why) => {
                check.violation = Some(format!("no valid scenario: {why}"));
                return check;
            }
        };
    run_valid(check, &valid, horizon_secs)
}

/// The checked run of a validated scenario, into `check`.
fn run_valid(
    mut check: RunCheck,
    valid: &crate::sim::ValidScenario,
    horizon_secs: f64,
) -> RunCheck {
    check.boids = valid.model.boid_count;
    let mut flock = match Flock::new(valid) {
        Ok(flock) => flock,
        Err(why) => {
            check.violation = Some(format!("the start was refused: {why}"));
            return check;
        }
    };
    let mut steps = StepChecker::new(&flock);
    let mut watch = StallWatch::new(flock.time_secs(), horizon_secs);
    let result = flock.advance_to_with(horizon_secs, |flock| {
        steps.check(flock);
        watch.observe(flock.time_secs(), flock.metrics().leader_distance);
    });
    check.steps = steps.steps;
    check.worst_l_rise = steps.worst;
    check.worst_rise_roundings = steps.worst_roundings;
    check.violation = steps.violation;
    check.worst_above_floor = steps.worst_above_floor;
    if let Err(stop) = &result {
        let message = stop.to_string();
        check.scheme_left_domain = matches!(stop, crate::sim::SimError::Unguarded { .. });
        // A run that cannot go on broke the scheme's promise (it never leaves
        // D(L)) or f64's: either way not a pass. Its message must say where.
        if check.violation.is_none() {
            check.violation = Some(if message.contains("t = ") {
                format!("stopped: {message}")
            } else {
                format!("an unexplained stop: {message}")
            });
        }
        check.stop = Some(message);
    }
    let metrics = flock.metrics();
    check.converged_at = metrics.converged_since;
    check.ending = Ending::decide(
        result.is_err(),
        check.converged_at.is_some(),
        &watch,
        metrics.leader_distance,
        flock.model().target_radius,
    );
    check
}

impl RunCheck {
    /// The run's name: "seed 7", or the scenario's.
    pub fn which(&self) -> String {
        match &self.name {
            Some(name) => name.clone(),
            None => format!("seed {}", self.seed),
        }
    }

    /// Nothing checked yet for `seed`.
    fn empty(seed: u64) -> Self {
        Self {
            seed,
            name: None,
            boids: 0,
            ending: Ending::Error,
            converged_at: None,
            stop: None,
            violation: None,
            worst_l_rise: 0.0,
            worst_rise_roundings: 0.0,
            worst_above_floor: 0.0,
            scheme_left_domain: false,
            steps: 0,
            elapsed: Duration::ZERO,
        }
    }
}

/// The invariants checked at every accepted step, and what they found: feed
/// it every state a run accepts ([`StepChecker::check`]), then read
/// [`StepChecker::violation`].
pub struct StepChecker {
    /// L at the step before and its rounding there.
    previous: f64,
    previous_rounding: f64,
    /// The lowest L since the start (or the last scheduled event), for the
    /// largest rise above it (reported, not a violation: rounding in the
    /// state's updates walks L at rest by a few roundings).
    floor: f64,
    /// Events applied when the floor was set (an event changes L).
    events_seen: usize,
    violation: Option<String>,
    worst: f64,
    worst_roundings: f64,
    /// The largest rise of L above its lowest value so far, in roundings there.
    worst_above_floor: f64,
    steps: u64,
}

impl StepChecker {
    /// A checker of the run that starts at `flock`'s state.
    pub fn new(flock: &Flock) -> Self {
        Self {
            previous: flock.lyapunov(),
            previous_rounding: l_rounding(flock.model(), flock.state(), flock.evaluation()),
            floor: flock.lyapunov(),
            events_seen: flock.applied_events().len(),
            violation: None,
            worst: 0.0,
            worst_roundings: 0.0,
            worst_above_floor: 0.0,
            steps: 0,
        }
    }

    /// One accepted step: finite, inside D(L) by more than f64 resolves
    /// ([`Model::unresolved_barrier`](crate::sim::Model::unresolved_barrier)),
    /// L not above its value at the step before by more than
    /// [`L_RISE_ROUNDINGS`] of its rounding there. The first violation is kept.
    pub fn check(&mut self, flock: &Flock) {
        self.steps += 1;
        if self.violation.is_some() {
            return;
        }
        let state = flock.state();
        let ws = flock.evaluation();
        let t = flock.time_secs();
        let l = flock.lyapunov();
        if !state.iter().all(|v| v.is_finite())
            || !l.is_finite()
            || !ws.sigma.iter().chain(&ws.eta).all(|v| v.is_finite())
        {
            self.violation = Some(format!("a NaN or infinity at t = {t}"));
            return;
        }
        if let Err(outside) = flock.model().check_domain(state) {
            self.violation = Some(format!(
                "an accepted state outside D(L) at t = {t}: {outside}"
            ));
            return;
        }
        if let Some(edge) = crate::sim::integrate::unresolved(flock.model(), state, ws) {
            self.violation = Some(format!(
                "an accepted state at the edge of D(L) to f64's resolution at t = {t}: {}",
                edge.describe_approach()
            ));
            return;
        }
        let rounding = l_rounding(flock.model(), state, ws);
        if flock.applied_events().len() != self.events_seen || flock.model().moving() {
            // L jumps with an event's edit, and depends on t where an obstacle moves.
            self.events_seen = flock.applied_events().len();
            self.floor = l;
        } else {
            let rise = (l - self.previous) / self.previous.abs().max(1.0);
            let roundings = (l - self.previous) / self.previous_rounding.max(f64::MIN_POSITIVE);
            self.worst = self.worst.max(rise);
            self.worst_roundings = self.worst_roundings.max(roundings);
            self.worst_above_floor = self
                .worst_above_floor
                .max((l - self.floor) / rounding.max(f64::MIN_POSITIVE));
            // The integrator's own bound, in its own arithmetic (a rise of 4.1 roundings
            // can be within it by the rounding of the bound itself).
            if l > self.previous + L_RISE_ROUNDINGS * self.previous_rounding {
                self.violation = Some(format!(
                    "L rose by {:.3e} ({rise:.3e} of max(1, L), {roundings:.1} roundings) at t = {t}",
                    l - self.previous
                ));
            }
            self.floor = self.floor.min(l);
        }
        self.previous = l;
        self.previous_rounding = rounding;
    }

    /// The first invariant broken so far, in words.
    pub fn violation(&self) -> Option<&str> {
        self.violation.as_deref()
    }
}

/// The tally of a sweep.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// Runs checked.
    pub runs: usize,
    /// Converged.
    pub converged: usize,
    /// At the horizon, still moving.
    pub horizon: usize,
    /// At the horizon, stalled.
    pub stalled: usize,
    /// Stopped by the simulation (each a violation too).
    pub stopped: usize,
    /// Of those, stopped where the scheme itself left D(L) (a boid on its target).
    pub scheme_left_domain: usize,
    /// The runs that broke an invariant: the run ("seed 7", a name) and what.
    pub violations: Vec<(String, String)>,
    /// Largest relative rise of L between steps, and its run.
    pub worst_l_rise: (f64, String),
    /// Largest rise of L between steps in roundings of L, and its run.
    pub worst_rise_roundings: (f64, String),
    /// Largest rise of L above its lowest value so far in roundings, and its run.
    pub worst_above_floor: (f64, String),
    /// Slowest run: its wall time, the run and its boids.
    pub slowest: (Duration, String, usize),
}

impl Tally {
    /// Folds in one run.
    pub fn add(&mut self, check: &RunCheck) {
        self.runs += 1;
        match check.ending {
            Ending::Converged => self.converged += 1,
            Ending::Unfinished => self.horizon += 1,
            Ending::Stalled => self.stalled += 1,
            Ending::Error => self.stopped += 1,
        }
        self.scheme_left_domain += usize::from(check.scheme_left_domain);
        if let Some(why) = &check.violation {
            self.violations.push((check.which(), why.clone()));
        }
        if check.worst_l_rise > self.worst_l_rise.0 {
            self.worst_l_rise = (check.worst_l_rise, check.which());
        }
        if check.worst_rise_roundings > self.worst_rise_roundings.0 {
            self.worst_rise_roundings = (check.worst_rise_roundings, check.which());
        }
        if check.worst_above_floor > self.worst_above_floor.0 {
            self.worst_above_floor = (check.worst_above_floor, check.which());
        }
        if check.elapsed > self.slowest.0 {
            self.slowest = (check.elapsed, check.which(), check.boids);
        }
    }

    /// The tally in words, one line per figure.
    pub fn describe(&self) -> String {
        let mut text = format!(
            "{} scenarios: {} converged, {} at the horizon still moving, {} stalled, {} stopped by the simulation (a violation each; {} where the paper's scheme itself leaves D(L): a boid on its target, whose barriers G_i weighs to nothing)\n",
            self.runs,
            self.converged,
            self.horizon,
            self.stalled,
            self.stopped,
            self.scheme_left_domain,
        );
        if self.worst_l_rise.0 > 0.0 || self.worst_rise_roundings.0 > 0.0 {
            text.push_str(&format!(
                "worst rise of L between accepted steps: {:.2e} of max(1, L) ({}); {:.1} roundings of L ({}; tolerance {L_RISE_ROUNDINGS})\n",
                self.worst_l_rise.0,
                self.worst_l_rise.1,
                self.worst_rise_roundings.0,
                self.worst_rise_roundings.1,
            ));
            text.push_str(&format!(
                "largest rise of L above its lowest value so far: {:.1} roundings ({})\n",
                self.worst_above_floor.0, self.worst_above_floor.1,
            ));
        } else {
            text.push_str("L never rose between accepted steps (in any run)\n");
        }
        text.push_str(&format!(
            "slowest run: {:.2} s ({}, {} boids)\n",
            self.slowest.0.as_secs_f64(),
            self.slowest.1,
            self.slowest.2,
        ));
        if self.violations.is_empty() {
            text.push_str("no invariant broken\n");
        } else {
            for (which, why) in &self.violations {
                text.push_str(&format!("VIOLATION {which}: {why}\n"));
            }
            text.push_str(&format!(
                "{} of {} runs broke an invariant\n",
                self.violations.len(),
                self.runs
            ));
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tally_where_l_never_rose_names_no_seed_for_the_worst_rise() {
        let tally = Tally {
            runs: 3,
            stalled: 3,
            ..Tally::default()
        };
        let text = tally.describe();
        assert!(
            text.contains("L never rose between accepted steps"),
            "{text}"
        );
        assert!(!text.contains("worst rise"), "{text}");
        let risen = Tally {
            worst_l_rise: (2e-3, "seed 7".to_owned()),
            worst_rise_roundings: (1.5, "seed 7".to_owned()),
            ..tally
        };
        let text = risen.describe();
        assert!(text.contains("2.00e-3 of max(1, L) (seed 7)"), "{text}");
    }
}
