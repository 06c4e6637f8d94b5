//! Runs past the obvious horizon end honestly: every built-in but the
//! thousand-boid swarm runs to 1000 s and ends converged, at the horizon or
//! stalled, never stopped; a flock that converged stays converged and at
//! rest; a run whose clock stops advancing is ended by the watchdog, with
//! what held it; a file that used to crawl for minutes ends in a few thousand
//! steps; a two-boid swarm's stop is the scheme's own, named as such.

use flockfield::invariants::check_scenario;
use flockfield::sim::Ending;
use flockfield::sim::integrate::{IntegrateError, NO_PROGRESS_TRIALS};
use flockfield::sim::parking::ParkingMode;
use flockfield::sim::random::{RandomSpec, random_scenario};
use flockfield::sim::{Flock, SimError};

use crate::common;

/// A random scenario parked by the slide (the tests' seeds, 6 boids).
fn slide_seed(seed: u64) -> flockfield::sim::ValidScenario {
    random_scenario(
        seed,
        RandomSpec {
            boids: Some(6),
            parking: ParkingMode::Slide,
            ..RandomSpec::default()
        },
    )
    .unwrap()
    .validate()
    .unwrap()
}

#[test]
fn every_built_in_but_the_thousand_boid_swarm_runs_to_1000_s_without_a_stop() {
    for builtin in flockfield::config::BUILTIN_SCENARIOS
        .iter()
        .filter(|builtin| builtin.name != "swarm-1000")
    {
        let check = check_scenario(builtin.name, &common::builtin(builtin.name), 1000.0);
        assert!(
            check.violation.is_none() && check.ending != Ending::Error,
            "{}",
            check.describe()
        );
    }
}

/// Bug: `turn-slide` converged at 377.9 s, then stopped at t = 622.2 s ("no
/// step stays inside the domain of L … boid 2 is at the speed limit … |v| =
/// 0.000000"), as did random seed 10 with the slide at 637.9 s: the slide's
/// energy κ_s d² (√(s² + ε²) − ε) was formed by cancellation, so at rest L
/// jumped by κ_s d² ulp(ε) ≈ 7e-16 between states, more than its rounding,
/// and every step was refused for a rise of L.
#[test]
fn bug_a_flock_parked_by_the_slide_stopped_hundreds_of_seconds_after_it_converged() {
    for (name, valid) in [
        ("turn-slide", common::builtin("turn-slide")),
        ("seed 10, slide", slide_seed(10)),
    ] {
        let mut flock = Flock::new(&valid).unwrap();
        let mut converged: Option<(f64, Vec<f64>, f64)> = None;
        let mut checker = flockfield::invariants::StepChecker::new(&flock);
        let mut rose_after = 0.0_f64;
        flock
            .advance_to_with(1000.0, |flock| {
                checker.check(flock);
                match &converged {
                    None => {
                        if let Some(at) = flock.metrics().converged_since {
                            converged = Some((at, flock.state().to_vec(), flock.lyapunov()));
                        }
                    }
                    Some((_, _, lyapunov)) => {
                        rose_after = rose_after.max(flock.lyapunov() - lyapunov)
                    }
                }
            })
            .unwrap_or_else(|stop| panic!("{name}: {stop}"));
        assert_eq!(checker.violation(), None, "{name}");
        let (at, state, _) = converged.unwrap_or_else(|| panic!("{name} never converged"));
        assert!(at < 500.0, "{name}: converged at {at}");
        // Converged once and for all, L never above its value then, and at rest:
        // no boid moves a tenth of the target radius in the 600 s after.
        assert_eq!(flock.metrics().converged_since, Some(at), "{name}");
        assert_eq!(rose_after, 0.0, "{name}: L rose after it converged");
        let moved = (0..flock.model().boid_count)
            .map(|i| {
                let (before, now) = (
                    flockfield::sim::BoidState::read(&state, i).unwrap(),
                    flock.boid(i).unwrap(),
                );
                (now.x - before.x).hypot(now.y - before.y)
            })
            .fold(0.0, f64::max);
        assert!(
            moved < 0.1 * flock.model().target_radius,
            "{name}: a boid moved {moved} after the flock converged"
        );
    }
}

/// Bug: random seed 8 with the slide ran to 265 s in 0.03 s, but to 270 s it
/// did not end in 300 s and printed nothing: at rest its L wobbled by more
/// than its rounding (the slide's energy again), and the steps that were not
/// refused for it were of 1e-6 s.
#[test]
fn bug_a_slide_file_crawled_for_minutes_at_rest() {
    let mut flock = Flock::new(&slide_seed(8)).unwrap();
    flock.advance_to(270.0).unwrap();
    let stats = flock.integrator_stats();
    let trials =
        stats.accepted + stats.rejected_error + stats.rejected_rise + stats.rejected_domain;
    assert!(trials < 20_000, "{stats:?}");
}

/// The watchdog: a run whose steps are held below any progress (here by a
/// largest step of 1e-12 s, which would need 10¹² steps to t = 1 s) ends after
/// [`NO_PROGRESS_TRIALS`] trials with why, never silently.
#[test]
fn a_run_whose_clock_stops_advancing_ends_with_the_no_progress_ending() {
    let mut scenario = flockfield::sim::Scenario::default();
    scenario.params.integrator.max_step_secs = 1e-12;
    let mut flock = Flock::new(&scenario.validate().unwrap()).unwrap();
    let stop = flock.advance_to(1.0).unwrap_err();
    let SimError::Integrate(cause) = &stop else {
        panic!("{stop}");
    };
    let IntegrateError::NoProgress {
        time_secs,
        trials,
        accepted,
        largest_step_secs,
        ..
    } = cause.as_ref()
    else {
        panic!("{stop}");
    };
    assert_eq!(*trials, NO_PROGRESS_TRIALS);
    assert_eq!(*accepted, NO_PROGRESS_TRIALS);
    assert_eq!(*largest_step_secs, 1e-12);
    assert!(*time_secs < 1e-6, "{time_secs}");
    let message = stop.to_string();
    assert!(message.starts_with("no progress at t = "), "{message}");
    assert!(
        message.contains("limited by the largest step allowed, integrator.max_step_secs = 1e-12 s"),
        "{message}"
    );
    let stats = flock.integrator_stats();
    assert_eq!(stats.accepted, NO_PROGRESS_TRIALS, "{stats:?}");
}

/// The paper's scheme weighs every barrier of boid i by G_i (eq. 4.3), which
/// vanishes on its target: a follower that closes on a ghost target moving at
/// the follower's own speed limit reaches that limit in finite time, with L
/// still falling. In a swarm of two it happens after 6.5–7.2 s at either
/// tolerance; the stop says so, with the boid and its G.
#[test]
fn a_two_boid_swarm_stops_where_the_scheme_itself_leaves_its_domain() {
    let swarm = flockfield::sim::swarm::swarm_scenario(flockfield::sim::swarm::SwarmSpec {
        boids: 2,
        layout: flockfield::sim::swarm::SwarmLayout::Lattice,
        seed: 1,
    });
    let valid = swarm.validate().unwrap();
    let mut times = Vec::new();
    for (rtol, atol) in [(1e-6, 1e-9), (1e-10, 1e-13)] {
        let mut model = valid.model.clone();
        (model.rtol, model.atol) = (rtol, atol);
        let mut flock = Flock::from_state(model, valid.initial_state.clone(), 0.0).unwrap();
        let mut lyapunov = flock.lyapunov();
        let stop = flock
            .advance_to_with(300.0, |flock| {
                assert!(flock.lyapunov() <= lyapunov * (1.0 + 1e-12));
                lyapunov = flock.lyapunov();
            })
            .unwrap_err();
        let SimError::Unguarded { boid, weight, .. } = &stop else {
            panic!("{stop}");
        };
        assert_eq!(*boid, 1, "{stop}");
        assert!(*weight < 1e-6, "{stop}");
        let message = stop.to_string();
        assert!(
            message.contains("boid 2 is at the speed limit"),
            "{message}"
        );
        assert!(
            message.contains("the paper's scheme itself leaves its domain"),
            "{message}"
        );
        times.push(flock.time_secs());
    }
    assert!(times.iter().all(|t| (6.0..8.0).contains(t)), "{times:?}");
}
