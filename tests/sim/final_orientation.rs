//! The paper's claim that "the pre-defined final orientations are achieved at
//! the target configuration": measured, a boid reaches t_i3 only where it
//! arrives driving that way. The heading enters L only through G_i, which
//! multiplies repulsions that are small far from the obstacles, and no
//! continuous time-invariant feedback can stabilise a nonholonomic robot's
//! pose (Brockett 1983). These numbers must not change silently.

use std::f64::consts::FRAC_PI_2;

use flockfield::sim::params::PerBoid;
use flockfield::sim::state::BoidState;
use flockfield::sim::{Scenario, SimParams};
use flockfield::simulate::{self, HEADING_TOLERANCE, SimulateOptions, Summary};

use crate::common;

fn run(valid: &flockfield::sim::ValidScenario, t_end_secs: f64) -> Summary {
    simulate::run(
        valid,
        &SimulateOptions {
            t_end_secs,
            ..SimulateOptions::default()
        },
        |_| {},
    )
    .unwrap()
}

#[test]
fn the_paper_scenarios_arrive_facing_their_final_orientation() {
    // Measured at t = 400: Table 1 parks at θ = 0.0047 … 0.0057, Table 2 at −0.0069 … −0.0066.
    for (name, low, high) in [("arrowhead", 0.0045, 0.006), ("circular", -0.0071, -0.0064)] {
        let summary = run(&common::builtin(name), 400.0);
        assert_eq!(summary.parking, "converged", "{name}");
        for error in &summary.final_heading_error {
            assert!(
                (low..=high).contains(error),
                "{name}: final heading error {error}"
            );
            assert!(error.abs() <= HEADING_TOLERANCE);
        }
    }
}

#[test]
fn turn_fixed_parks_every_boid_a_wide_angle_off_its_final_orientation() {
    // The leader's t_13 is π/2 and the followers' 0; every boid parks facing
    // 1.0727 … 1.0738 rad, so the leader is ≈ −0.497 off and the followers ≈ +1.073.
    let summary = run(&common::builtin("turn-fixed"), 400.0);
    assert!(summary.converged_at.is_some(), "turn-fixed parks");
    assert_eq!(summary.parking, "parked, heading not reached");
    let errors = &summary.final_heading_error;
    assert!(
        (errors[0] - (1.0733 - FRAC_PI_2)).abs() < 0.002,
        "leader {}",
        errors[0]
    );
    for error in &errors[1..] {
        assert!((error - 1.0733).abs() < 0.002, "follower {error}");
    }
}

/// Table 1 with every t_i3 = π/2: the flock parks on its slots (converged
/// positions at 174.4 s) facing ≈ −0.067 rad, a quarter turn off.
#[test]
fn park_sideways_parks_on_its_slots_facing_the_way_it_came() {
    let summary = run(&common::builtin("park-sideways"), 300.0);
    assert!(
        summary
            .converged_at
            .is_some_and(|at| (170.0..180.0).contains(&at))
    );
    assert_eq!(summary.parking, "parked, heading not reached");
    for error in &summary.final_heading_error {
        assert!(
            (-1.640..=-1.633).contains(error),
            "final heading error {error}"
        );
    }
}

/// The plainest case: one boid, no obstacles, one unit left of its target,
/// facing 0, with t_13 = π/2. It parks on the target a quarter turn off.
#[test]
fn a_lone_boid_parks_on_its_target_a_quarter_turn_off_its_final_orientation() {
    let mut params = SimParams {
        final_theta: PerBoid::All(FRAC_PI_2),
        obstacles: Vec::new(),
        ..SimParams::default()
    };
    params.target.x = 50.0;
    params.target.y = 24.0;
    let mut scenario = Scenario {
        params,
        ..Scenario::default()
    };
    scenario.scene.boids = vec![BoidState {
        x: 49.0,
        y: 24.0,
        ..BoidState::default()
    }];
    let valid = scenario.validate().unwrap();
    let summary = run(&valid, 100.0);
    let parked = summary.converged_at.expect("it parks");
    assert!(parked < 30.0, "parked at {parked}");
    assert!(
        summary.final_leader_distance < 0.05,
        "{}",
        summary.final_leader_distance
    );
    assert_eq!(summary.parking, "parked, heading not reached");
    let error = summary.final_heading_error[0];
    assert!(
        (error + FRAC_PI_2).abs() < 1e-3,
        "final heading error {error}"
    );
}
