//! the built-in `turn` runs (rotate =
//! "formation"), against the same run with the paper's fixed offsets and
//! with the offsets turned by the leader's heading.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::f64::consts::FRAC_PI_2;

use flockfield::sim::Flock;
use flockfield::sim::model::Rotation;
use flockfield::sim::state::{BOID_DIM, THETA, X, Y};

/// Runs a built-in to `t_end`; returns the flock and L's largest rise between samples.
fn run(name: &str, t_end: f64) -> (Flock, f64) {
    let valid = common::builtin(name);
    let mut flock = Flock::new(&valid).unwrap();
    let mut previous = flock.lyapunov();
    let mut largest_rise: f64 = 0.0;
    let mut t = 0.0;
    while t < t_end {
        t += 1.0;
        flock.advance_to(t).unwrap();
        let l = flock.lyapunov();
        largest_rise = largest_rise.max(l - previous);
        previous = l;
    }
    (flock, largest_rise)
}

/// Largest distance of a follower from its (turned) ghost target.
fn worst_slot_error(flock: &Flock) -> f64 {
    let s = flock.state();
    let ws = flock.evaluation();
    (1..flock.model().boid_count)
        .map(|i| (s[BOID_DIM * i + X] - ws.target_x[i]).hypot(s[BOID_DIM * i + Y] - ws.target_y[i]))
        .fold(0.0, f64::max)
}

#[test]
fn the_formation_turns_by_ninety_degrees_and_converges() {
    let (flock, largest_rise) = run("turn", 260.0);
    let model = flock.model();
    assert!(matches!(model.rotation, Rotation::Formation { .. }));
    let n = model.boid_count;
    let s = flock.state();
    assert_eq!(s.len(), BOID_DIM * n + 1, "ψ is the last state");
    // L never rises (to rounding: the integrator's error, not the scheme's).
    assert!(largest_rise <= 1e-9, "L rose by {largest_rise}");
    assert!(flock.metrics().max_l_increase <= 1e-9);
    let converged = flock.metrics().converged_since.expect("converges");
    assert!(
        (200.0..=225.0).contains(&converged),
        "converged at {converged}"
    );
    // The formation heading went from 0 to π/2: the arrowhead turned 90°.
    let psi = s[BOID_DIM * n];
    assert!((psi - FRAC_PI_2).abs() < 0.01, "ψ = {psi}");
    // Every follower sits in its turned slot.
    assert!(
        worst_slot_error(&flock) < 0.05,
        "{}",
        worst_slot_error(&flock)
    );
    // The slots are the arrowhead turned by ψ: boid 2's (3, −3) behind and
    // right of a leader facing +x is below and right of one facing up.
    let ws = flock.evaluation();
    let leader = [s[X], s[Y]];
    let (sin, cos) = psi.sin_cos();
    let expected = [
        leader[0] - (cos * 3.0 + sin * 3.0),
        leader[1] - (sin * 3.0 - cos * 3.0),
    ];
    assert!((ws.target_x[1] - expected[0]).abs() < 1e-12);
    assert!((ws.target_y[1] - expected[1]).abs() < 1e-12);
    // What the paper's controller leaves alone: a boid's heading term
    // G_i R_i is weak (R_i ≈ 0.01 far from the disks), so the robots park
    // with the headings their approach left them (0.5 rad for the leader
    // here), not at t_i3; see the README and the fixed run below.
    let leader_heading = s[THETA];
    assert!((leader_heading - FRAC_PI_2).abs() > 0.5, "{leader_heading}");
}

#[test]
fn fixed_offsets_converge_unturned_and_leader_heading_offsets_stall() {
    let (fixed, rise) = run("turn-fixed", 200.0);
    assert!(rise <= 1e-9);
    let converged = fixed.metrics().converged_since.expect("fixed converges");
    assert!((150.0..=170.0).contains(&converged), "{converged}");
    // Unturned: boid 2's slot is still (x_1 − 3, y_1 + 3).
    let s = fixed.state();
    let ws = fixed.evaluation();
    assert_eq!(ws.target_x[1], s[X] - 3.0);
    assert_eq!(ws.target_y[1], s[Y] + 3.0);
    // The paper's scheme does not bring the headings to t_i3 either: every
    // boid parks facing the way the flock came in (≈ 1.07 rad), the leader's
    // t_13 being π/2 and the followers' 0.
    for i in 0..fixed.model().boid_count {
        let theta = s[BOID_DIM * i + THETA];
        assert!((theta - 1.07).abs() < 0.02, "boid {} faces {theta}", i + 1);
    }

    // The leader's heading as the rotation: L still never rises, but the
    // followers' errors pull on the leader's heading and the flock stalls
    // short of the target (the independent check: 6.2 away, 120°, L = 19.3).
    let (stalled, rise) = run("turn-leader", 400.0);
    assert!(rise <= 1e-9);
    assert!(stalled.metrics().converged_since.is_none());
    let s = stalled.state();
    let distance = (s[X] - 24.0).hypot(s[Y] - 50.0);
    assert!((5.5..7.0).contains(&distance), "{distance}");
    assert!((s[THETA].to_degrees() - 120.0).abs() < 5.0, "{}", s[THETA]);
    assert!(
        (stalled.lyapunov() - 19.3).abs() < 0.5,
        "{}",
        stalled.lyapunov()
    );
}

#[test]
fn turning_on_live_adds_the_formation_heading_and_off_drops_it() {
    let valid = common::builtin("turn-fixed");
    let mut flock = Flock::new(&valid).unwrap();
    flock.advance_to(5.0).unwrap();
    let n = flock.model().boid_count;
    let heading = flock.state()[THETA];
    let mut params = valid.scenario.params.clone();
    params.formation.rotate = flockfield::sim::params::FormationRotate::Formation;
    let turning = params.validate(n).unwrap();
    flock.set_model(turning).unwrap();
    assert_eq!(flock.state().len(), BOID_DIM * n + 1);
    // ψ starts at the leader's heading: the formation faces where the leader does.
    assert_eq!(flock.state()[BOID_DIM * n], heading);
    flock.advance_to(6.0).unwrap();
    flock.set_model(valid.model.clone()).unwrap();
    assert_eq!(flock.state().len(), BOID_DIM * n);
    flock.advance_to(7.0).unwrap();
}

/// The panel's edit through the simulation thread's runner: turning on,
/// predicting, scrubbing back before the edit and playing on from there.
#[test]
fn a_live_rotate_edit_predicts_scrubs_back_and_branches() {
    use flockfield::runner::{SimCommand, SimRunner};
    let mut runner = SimRunner::new(common::builtin("turn-fixed")).unwrap();
    while runner.flock().time_secs() < 4.0 {
        runner.advance(0.05, None).unwrap();
    }
    let mut params = (**runner.snapshot().values.params.as_ref().unwrap()).clone();
    params.formation.rotate = flockfield::sim::params::FormationRotate::Formation;
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    let n = runner.flock().model().boid_count;
    assert_eq!(runner.flock().state().len(), BOID_DIM * n + 1);
    let prediction = runner.predict_now();
    assert!(prediction.is_final());
    while runner.flock().time_secs() < 8.0 {
        runner.advance(0.05, None).unwrap();
    }
    // Back before the edit: the state there has no ψ, and playing on is a branch.
    assert_eq!(runner.apply(SimCommand::Seek(2.0)), None);
    assert_eq!(runner.apply(SimCommand::StepOnce), None);
    let len = runner.flock().state().len();
    assert!(len == BOID_DIM * n || len == BOID_DIM * n + 1, "{len}");
    runner.advance(1.0, None).unwrap();
    assert!(runner.flock().lyapunov().is_finite());
}
