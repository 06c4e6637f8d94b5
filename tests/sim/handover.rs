//! the built-in
//! `handover` run, events in file order and exactly on their time, an event
//! refused at its time, a typo refused at load, events and branches of the
//! recorded run, and the live handover of the window.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::path::Path;

use flockfield::config;
use flockfield::runner::{EventKind, SimCommand, SimEvent, SimRunner};
use flockfield::sim::Flock;
use flockfield::simulate::{self, SimulateError, SimulateOptions};

/// Table 1 (`arrowhead`) with `events` appended, parsed as the file `name`.
fn with_events(name: &str, events: &str) -> flockfield::sim::ValidScenario {
    let text = config::BUILTIN_SCENARIOS
        .iter()
        .find(|builtin| builtin.name == "arrowhead")
        .unwrap()
        .text;
    config::parse(&format!("{text}\n{events}"), Path::new(name)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_flock_re_forms_around_the_new_leader_and_parks_again() {
    let valid = common::builtin("handover");
    let mut flock = Flock::new(&valid).unwrap();
    // L along every accepted step: non-increasing except at the handover.
    let mut previous = flock.lyapunov();
    let mut worst_rise: f64 = 0.0;
    let mut jump = None;
    let mut peak_error_after: f64 = 0.0;
    let mut below_half_from = None;
    flock
        .advance_to_with(400.0, |flock| {
            let l = flock.lyapunov();
            let t = flock.time_secs();
            if jump.is_none() && !flock.applied_events().is_empty() {
                jump = Some((t, previous, l));
            } else {
                worst_rise = worst_rise.max(l - previous);
            }
            previous = l;
            if t > 200.0 {
                let error = flock.metrics().formation_error;
                peak_error_after = peak_error_after.max(error);
                if error >= 0.5 {
                    below_half_from = None;
                } else if below_half_from.is_none() {
                    below_half_from = Some(t);
                }
            }
        })
        .unwrap();
    // The handover applied exactly at t = 200: L jumps from ~0 to ~18.3.
    let (at, before, after) = jump.unwrap();
    assert_eq!(at, 200.0, "the integrator lands on the event's time");
    assert!(before < 1e-3, "parked before the handover: L = {before}");
    assert!(
        (15.0..22.0).contains(&after),
        "L after the handover = {after}"
    );
    assert!(worst_rise <= 1e-9, "L rose by {worst_rise:e} between steps");
    // The formation error about boid 5 (the metric follows the leader).
    assert_eq!(flock.model().leader, 4);
    assert!(
        (0.5..1.0).contains(&peak_error_after),
        "the re-formation error peaks at {peak_error_after}"
    );
    let below = below_half_from.unwrap();
    let converged = flock.metrics().converged_since.unwrap();
    assert!(
        below < converged && below < 230.0,
        "below 0.5 from {below} s, converged at {converged} s"
    );
    assert!(
        (300.0..350.0).contains(&converged),
        "converges again at {converged} s"
    );
    assert!(flock.metrics().leader_distance < valid.model.target_radius);
    // The summary lists the event.
    let summary = simulate::run(
        &valid,
        &SimulateOptions {
            t_end_secs: 400.0,
            ..SimulateOptions::default()
        },
        |_| {},
    )
    .unwrap();
    assert_eq!(summary.events.len(), 1);
    let event = &summary.events[0];
    assert_eq!(event.time_secs, 200.0);
    assert!(event.handover);
    assert_eq!(event.text, "leader: boid 1 → boid 5");
    assert_eq!(summary.final_leader, 5);
    let summary_converged = summary.converged_at.unwrap();
    assert!(
        (summary_converged - converged).abs() < 1.0,
        "simulate says {summary_converged} s"
    );
    assert_eq!(summary.max_L_increase, 0.0);
}

#[test]
fn events_at_one_time_apply_in_file_order_exactly_at_that_time() {
    let valid = with_events(
        "order.toml",
        "[[events]]\nat = 5.0\ntarget = { x = 30.0 }\n\n\
         [[events]]\nat = 2.5\ngains = { beta = 0.02 }\n\n\
         [[events]]\nat = 5.0\ntarget = { x = 40.0 }\n",
    );
    let mut flock = Flock::new(&valid).unwrap();
    flock.advance_to(6.0).unwrap();
    let applied = flock.applied_events();
    let order: Vec<(f64, usize)> = applied.iter().map(|e| (e.time_secs, e.entry)).collect();
    assert_eq!(order, vec![(2.5, 1), (5.0, 0), (5.0, 2)]);
    // The later entry wins: the target is the third entry's.
    assert_eq!(flock.model().target, [40.0, 24.0]);
    assert_eq!(
        flock.params().unwrap().gains.beta,
        flockfield::sim::params::PerPair::All(0.02)
    );
    // L is a new function at a target change; each event records its before and after.
    assert_ne!(applied[1].lyapunov_after, applied[1].lyapunov_before);
}

#[test]
fn an_event_that_would_leave_the_domain_stops_the_run_at_its_time() {
    // At t = 10 the boids move faster than 0.2: a limit of 0.2 puts them outside D(L).
    let valid = with_events(
        "slow.toml",
        "[[events]]\nat = 10.0\nlimits = { v_max = 0.2 }\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    let result = simulate::run(
        &valid,
        &SimulateOptions {
            t_end_secs: 20.0,
            out: Some(out.clone()),
            ..SimulateOptions::default()
        },
        |_| {},
    );
    let Err(SimulateError::Stopped { error, summary }) = result else {
        panic!("the run must stop: {result:?}");
    };
    let message = error.to_string();
    for part in ["slow.toml", "events[0]", "at = 10", "t = 10.000", "speed"] {
        assert!(message.contains(part), "`{part}` missing from: {message}");
    }
    assert_eq!(summary.t_end, 10.0);
    assert!(summary.events.is_empty());
    // What was written up to the stop is kept.
    let csv = std::fs::read_to_string(&out).unwrap();
    let last = csv.lines().last().unwrap();
    assert!(last.starts_with("10,"), "the CSV ends at t = 10: {last}");
}

#[test]
fn an_unknown_key_or_a_missing_boid_in_an_event_is_refused_at_load() {
    let text = config::BUILTIN_SCENARIOS
        .iter()
        .find(|builtin| builtin.name == "arrowhead")
        .unwrap()
        .text;
    let bad = format!(
        "{text}\n[[events]]\nat = 3.0\ngains = {{ betta = 0.1 }}\n\n[[events]]\nat = 4.0\nleader = 12\n"
    );
    let error = config::parse(&bad, Path::new("typo.toml"))
        .unwrap_err()
        .to_string();
    for part in [
        "typo.toml",
        "events[0]",
        "betta",
        "events[1].leader",
        "1..=10",
    ] {
        assert!(error.contains(part), "`{part}` missing from: {error}");
    }
}

#[test]
fn a_branch_before_an_event_meets_it_again_and_one_after_it_does_not() {
    let valid = with_events(
        "branch.toml",
        "[[events]]\nat = 3.0\ntarget = { x = 40.0 }\n",
    );
    let mut runner = SimRunner::new(valid).unwrap();
    runner.advance_to(5.0).unwrap();
    let target_x =
        |runner: &mut SimRunner| runner.snapshot().values.params.clone().unwrap().target.x;
    assert_eq!(target_x(&mut runner), 40.0);
    let scheduled = |runner: &mut SimRunner| {
        runner
            .snapshot()
            .status
            .timeline
            .unwrap()
            .events
            .iter()
            .filter(|(_, kind, _)| *kind == EventKind::Scheduled)
            .map(|(t, _, _)| *t)
            .collect::<Vec<f64>>()
    };
    assert_eq!(scheduled(&mut runner), vec![3.0]);
    // Back before the event: its values are not in force there.
    assert_eq!(runner.apply(SimCommand::Seek(2.0)), None);
    assert_eq!(target_x(&mut runner), 50.0);
    // Going on from there is a new branch, and it meets the event again.
    runner.advance_to(4.0).unwrap();
    assert_eq!(target_x(&mut runner), 40.0);
    assert_eq!(scheduled(&mut runner), vec![3.0]);
    assert_eq!(runner.flock().applied_events().len(), 1);
    // A branch after the event: the event is behind it and does not apply twice.
    assert_eq!(runner.apply(SimCommand::Seek(3.5)), None);
    assert_eq!(target_x(&mut runner), 40.0);
    runner.advance_to(6.0).unwrap();
    assert_eq!(runner.flock().applied_events().len(), 1);
    assert_eq!(scheduled(&mut runner), vec![3.0]);
    // Reset: the run starts over and meets it again.
    assert_eq!(runner.apply(SimCommand::Reset), None);
    runner.advance_to(3.5).unwrap();
    assert_eq!(runner.flock().applied_events().len(), 1);
    assert_eq!(scheduled(&mut runner), vec![3.0]);
}

#[test]
fn a_live_handover_is_an_edit_the_timeline_shows_and_the_replay_keeps() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    runner.advance_to(30.0).unwrap();
    let l_before = runner.flock().lyapunov();
    assert_eq!(runner.apply(SimCommand::Handover(4)), None);
    let snapshot = runner.snapshot();
    assert_eq!(snapshot.values.params.as_ref().unwrap().leader, 5);
    assert_eq!(snapshot.leader(), 4);
    assert_ne!(runner.flock().lyapunov(), l_before, "L is a new function");
    let events = snapshot.status.timeline.unwrap().events.clone();
    let (t, kind, text) = events.last().unwrap();
    assert_eq!((*t, *kind), (30.0, EventKind::Handover));
    assert_eq!(text, "leader: boid 1 → boid 5 (live)");
    // Asking again is refused: boid 5 leads.
    assert!(matches!(
        runner.apply(SimCommand::Handover(4)),
        Some(SimEvent::Refused(message)) if message.contains("boid 5 already leads")
    ));
    // A boid that is not there.
    assert!(matches!(
        runner.apply(SimCommand::Handover(10)),
        Some(SimEvent::Refused(message)) if message.contains("1..=10")
    ));
    runner.advance_to(40.0).unwrap();
    let live = runner.flock().state().to_vec();
    // Back before it: boid 1 leads; forward again past it: boid 5, bit for bit.
    assert_eq!(runner.apply(SimCommand::Seek(20.0)), None);
    assert_eq!(runner.snapshot().leader(), 0);
    assert_eq!(runner.apply(SimCommand::Seek(40.0)), None);
    assert_eq!(runner.snapshot().leader(), 4);
    assert_eq!(runner.flock().state(), live.as_slice());
    // Replayed from the history between keyframes: the same state again.
    let (replayed, params, _) = runner.history().replay_to(39.0).unwrap();
    assert_eq!(params.leader, 5);
    assert_eq!(replayed.model().leader, 4);
}
