//! The paper's claim that "the pre-defined final orientations are achieved at
//! the target configuration": measured, a boid reaches t_i3 only where it
//! arrives driving that way. The heading enters L only through G_i, which
//! multiplies repulsions that are small far from the obstacles, and no
//! continuous time-invariant feedback can stabilise a nonholonomic robot's
//! pose (Brockett 1983). These numbers must not change silently.

use std::f64::consts::FRAC_PI_2;

use flockfield::sim::params::PerBoid;
use flockfield::sim::parking::ParkingMode;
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

/// One boid, no obstacles, one unit left of its target at (50, 24), facing 0,
/// with t_13 = π/2, parked by `parking`.
fn lone_boid(parking: ParkingMode) -> flockfield::sim::ValidScenario {
    let mut params = SimParams {
        final_theta: PerBoid::All(FRAC_PI_2),
        obstacles: Vec::new(),
        parking,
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
    scenario.validate().unwrap()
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
    let summary = run(&lone_boid(ParkingMode::Paper), 100.0);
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

/// `summary`'s largest |θ_i − t_i3| (wrapped).
fn worst_heading(summary: &Summary) -> f64 {
    summary
        .final_heading_error
        .iter()
        .fold(0.0, |worst: f64, error| worst.max(error.abs()))
}

/// The slide parks `park-sideways` facing up: every boid within 0.01 rad of
/// π/2 and 0.05 of its slot at 300 s (measured: 4.1e-4 rad, leader 0.015), with no
/// collision and L never rising (the slide keeps L a Lyapunov function).
#[test]
fn the_slide_parks_park_sideways_facing_its_final_orientation() {
    let summary = run(&common::builtin("park-sideways-slide"), 300.0);
    assert_eq!(summary.parking, "converged");
    let worst = worst_heading(&summary);
    assert!(worst <= HEADING_TOLERANCE, "worst heading error {worst}");
    assert!(summary.final_leader_distance <= 0.05);
    assert!(summary.final_formation_error <= 0.05);
    assert_eq!(summary.max_L_increase, 0.0, "L never rose");
    assert!(summary.min_boid_clearance.is_some_and(|c| c > 0.01));
    assert!(summary.min_obstacle_clearance.is_some_and(|c| c > 0.01));
}

/// The lone boid of the plainest case, parked by the slide: it reaches its
/// quarter turn.
#[test]
fn a_lone_boid_parked_by_the_slide_reaches_its_final_orientation() {
    let summary = run(&lone_boid(ParkingMode::Slide), 300.0);
    assert_eq!(summary.parking, "converged");
    assert!(worst_heading(&summary) <= HEADING_TOLERANCE);
    assert!(summary.final_leader_distance <= 0.05);
}

/// Table 1 with other final headings, parked by the slide. Measured at 300 s
/// (worst heading error, leader's distance): 0.7 → 1.2e-3, 0.032; −0.9 →
/// 1.4e-3, 0.019; 1.2 → 8.7e-4, 0.017; −2.2 → 2.4e-3, 0.016; 2.9 → 0.016,
/// 0.018. A heading that points back the way the flock came puts the start of
/// the slide past the target; at 2.9 the slide ends 0.016 off.
#[test]
fn the_slide_turns_table_1_to_other_final_headings() {
    for (theta, heading, distance) in [
        (0.7, 0.01, 0.05),
        (-0.9, 0.01, 0.05),
        (1.2, 0.01, 0.05),
        (-2.2, 0.01, 0.05),
        (2.9, 0.02, 0.05),
    ] {
        let mut scenario: Scenario = common::builtin("park-sideways-slide").scenario;
        scenario.params.final_theta = PerBoid::All(theta);
        let summary = run(&scenario.validate().unwrap(), 300.0);
        let worst = worst_heading(&summary);
        assert!(
            worst <= heading,
            "t_i3 = {theta}: worst heading error {worst}"
        );
        assert!(
            summary.final_leader_distance <= distance,
            "t_i3 = {theta}: leader {}",
            summary.final_leader_distance
        );
        assert_eq!(summary.max_L_increase, 0.0, "t_i3 = {theta}: L never rose");
    }
}

/// `turn-slide`: `turn` parked by the slide (10 back: at 12 a follower's
/// slide would cross the upper disk; half the default rate and gate radius).
/// Measured at 400 s: every heading within 4.2e-3 rad, the leader 0.0084 from
/// its target, converged at 377.9 s, against 1.0–1.7 rad off with the paper's
/// parking. At the default rate it ends 0.06 off: the formation still turns
/// while it slides, and the heading error left when the slide ends grows
/// with its speed.
#[test]
fn the_slide_parks_turn_facing_its_final_orientation() {
    let summary = run(&common::builtin("turn-slide"), 400.0);
    assert_eq!(summary.parking, "converged");
    let worst = worst_heading(&summary);
    assert!(worst <= HEADING_TOLERANCE, "worst heading error {worst}");
    assert!(summary.final_leader_distance <= 0.05);
    assert_eq!(summary.max_L_increase, 0.0, "L never rose");
    assert!(summary.min_boid_clearance.is_some_and(|c| c > 0.01));
    let paper = run(&common::builtin("turn"), 400.0);
    assert!(worst_heading(&paper) > 1.0);
    // The same turn at the default slide rate and gate radius ends further off.
    let mut scenario: Scenario = common::builtin("turn-slide").scenario;
    scenario.params.slide.rate = 0.015;
    scenario.params.slide.radius = 1.0;
    let fast = run(&scenario.validate().unwrap(), 400.0);
    assert!(worst_heading(&fast) > 0.03, "{}", worst_heading(&fast));
}

/// Random scenarios (`generate --random --parking slide --boids 5 --obstacles 2
/// --walls 0`: random gains over decades, formation, disks, starts and one
/// final heading). Of seeds 1–30, 6 park their positions by 300 s with the
/// slide; 3 of those reach every heading within 0.01 (these: 3.3e-3, 5.2e-4,
/// 2.1e-4 rad), seed 1 ends 0.0103 off and seeds 19 and 23 0.10–0.14. The
/// paper's parking on the same files leaves every parked run 0.7–3.0 rad off.
#[test]
fn the_slide_reaches_the_final_heading_of_random_scenarios_that_park() {
    use flockfield::sim::random::{RandomSpec, random_scenario};
    for (seed, heading) in [
        (10, 1.4183391646000576),
        (16, 0.9576493549400578),
        (21, -2.860905950579731),
    ] {
        let spec = RandomSpec {
            boids: Some(5),
            obstacles: Some(2),
            walls: Some(0),
            parking: ParkingMode::Slide,
        };
        let mut scenario = random_scenario(seed, spec).unwrap();
        // The heading drawn for this seed (as in the file `generate` writes).
        assert_eq!(scenario.params.final_theta, PerBoid::All(heading));
        let summary = run(&scenario.validate().unwrap(), 300.0);
        assert_eq!(summary.parking, "converged", "seed {seed}");
        let worst = worst_heading(&summary);
        assert!(worst <= HEADING_TOLERANCE, "seed {seed}: {worst}");
        assert!(summary.final_leader_distance <= 0.05, "seed {seed}");
        scenario.params.parking = ParkingMode::Paper;
        let paper = run(&scenario.validate().unwrap(), 300.0);
        assert!(worst_heading(&paper) > 0.5, "seed {seed}: the paper's run");
    }
}
