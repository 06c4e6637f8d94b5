//! the built-in `lane-merge` (two flocks of five
//! merge into one lane through a funnel of walls, the second falling in
//! behind the first), and the `[[params.flocks]]` format and its errors.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::path::Path;

use flockfield::config;
use flockfield::sim::Flock;
use flockfield::sim::state::{BOID_DIM, X, Y};
use flockfield::simulate::{self, SimulateOptions};

#[test]
fn lane_merge_both_flocks_park_one_behind_the_other_and_l_never_rises() {
    let valid = common::builtin("lane-merge");
    let model = &valid.model;
    assert_eq!(model.flock_count(), 2);
    assert_eq!(model.flocks[1].leader, 5, "boid 6 leads flock 2");
    // `{ leader, followers }` gives both leaders the leader's δ.
    assert_eq!(model.delta1[0], 3.0);
    assert_eq!(model.delta1[5], 3.0);
    assert_eq!(model.delta1[6], 2.0);
    let mut flock = Flock::new(&valid).unwrap();
    let mut previous = flock.lyapunov();
    let mut worst_rise: f64 = 0.0;
    // From when boid 6 (flock 2's leader) is in the one lane, every boid of
    // flock 2 stays behind every boid of flock 1.
    let mut behind_from: Option<f64> = None;
    let mut overtaken_after: Option<f64> = None;
    flock
        .advance_to_with(300.0, |flock| {
            let l = flock.lyapunov();
            worst_rise = worst_rise.max(l - previous);
            previous = l;
            let s = flock.state();
            let x = |i: usize| s[BOID_DIM * i + X];
            let last_of_first = (0..5).map(x).fold(f64::INFINITY, f64::min);
            let first_of_second = (5..10).map(x).fold(f64::NEG_INFINITY, f64::max);
            if x(5) >= 26.0 {
                if first_of_second < last_of_first {
                    behind_from.get_or_insert(flock.time_secs());
                } else if behind_from.is_some() && overtaken_after.is_none() {
                    overtaken_after = Some(flock.time_secs());
                }
            }
        })
        .unwrap();
    assert!(worst_rise <= 1e-9, "L rose by {worst_rise:e} between steps");
    assert!(behind_from.is_some(), "flock 2 never fell in behind");
    assert_eq!(overtaken_after, None, "flock 2 passed a boid of flock 1");
    // Both flocks reached their targets, in their formations.
    let metrics = flock.metrics();
    let converged = metrics.converged_since.expect("both flocks park");
    assert!(
        (95.0..120.0).contains(&converged),
        "converged at {converged}"
    );
    let s = flock.state();
    for head in &model.flocks {
        let i = head.leader;
        let distance =
            (s[BOID_DIM * i + X] - head.target[0]).hypot(s[BOID_DIM * i + Y] - head.target[1]);
        assert!(
            distance < head.target_radius,
            "boid {} is {distance} from its target",
            i + 1
        );
    }
    assert!(metrics.formation_error < 0.1, "{}", metrics.formation_error);
    // Boid 7 sits in its column slot 3 behind boid 6, not behind boid 1.
    assert!((s[BOID_DIM * 5 + X] - 3.0 - s[BOID_DIM * 6 + X]).abs() < 0.1);
    // What the summary says: no collisions with walls or boids.
    let summary = simulate::run(
        &valid,
        &SimulateOptions {
            t_end_secs: 300.0,
            ..SimulateOptions::default()
        },
        |_| {},
    )
    .unwrap();
    assert!(summary.min_boid_clearance.unwrap() > 0.0);
    assert!(summary.min_wall_clearance.unwrap() > 0.0);
    assert!(summary.max_L_increase <= 1e-9);
    assert!(summary.error.is_none());
    // The summary speaks of each flock.
    assert_eq!(summary.flocks.len(), 2);
    assert_eq!(summary.flocks[1].leader, 6);
    assert_eq!(summary.flocks[1].boids, vec![6, 7, 8, 9, 10]);
    assert!(
        summary
            .flocks
            .iter()
            .all(|f| f.arrived && f.formation_error < 0.1)
    );
}

/// Table 1 with `flocks` appended to its `[params]` (before its first table).
fn table_1_with(flocks: &str) -> Result<flockfield::sim::ValidScenario, String> {
    let text = config::BUILTIN_SCENARIOS
        .iter()
        .find(|builtin| builtin.name == "arrowhead")
        .unwrap()
        .text;
    config::parse(&format!("{text}\n{flocks}"), Path::new("flocks.toml")).map_err(|e| e.to_string())
}

#[test]
fn a_second_flock_is_read_from_the_file_and_its_errors_are_named() {
    let two = "[[params.flocks]]\nboids = [6, 7, 8, 9, 10]\nleader = 6\ntarget = { x = 40.0, y = 10.0, radius = 0.5 }\nformation = { preset = \"column\", spacing = 3.0 }\n";
    let valid = table_1_with(two).unwrap();
    let model = &valid.model;
    assert_eq!(model.flock_count(), 2);
    assert_eq!(model.flock_of, vec![0, 0, 0, 0, 0, 1, 1, 1, 1, 1]);
    // Flock 1's five are the arrowhead's first four slots around boid 1.
    assert_eq!(model.offsets[1], [3.0, -3.0]);
    // Flock 2's followers are a column behind boid 6, in the order named.
    assert_eq!(model.offsets[6], [3.0, 0.0]);
    assert_eq!(model.offsets[9], [12.0, 0.0]);
    assert!(model.is_leader(5) && !model.is_leader(6));
    // One flock is today's format: the same model.
    let one = table_1_with("").unwrap();
    assert_eq!(one.model.flock_count(), 1);
    assert_eq!(one.model.flock_of, vec![0; 10]);

    let cases = [
        (
            "[[params.flocks]]\nboids = [6, 7]\nleader = 8\ntarget = { x = 40.0, y = 10.0, radius = 0.5 }\n",
            "flocks[0].leader",
            "not one of the flock's boids",
        ),
        (
            "[[params.flocks]]\nboids = [6, 12]\nleader = 6\ntarget = { x = 40.0, y = 10.0, radius = 0.5 }\n",
            "flocks[0].boids",
            "boids 1..=10",
        ),
        (
            "[[params.flocks]]\nboids = [1, 6]\nleader = 6\ntarget = { x = 40.0, y = 10.0, radius = 0.5 }\n",
            "flocks[0].boids",
            "flock 1's leader",
        ),
        (
            "[[params.flocks]]\nboids = [6, 7]\nleader = 6\ntarget = { x = 40.0, y = 10.0, radius = 0.5 }\n\
             [[params.flocks]]\nboids = [7, 8]\nleader = 8\ntarget = { x = 40.0, y = 40.0, radius = 0.5 }\n",
            "flocks[1].boids",
            "already in flock 2",
        ),
        (
            "[[params.flocks]]\nboids = [6, 7]\nleader = 6\ntarget = { x = 40.0, y = 10.0, radius = -1.0 }\n",
            "flocks[0].target.radius",
            "",
        ),
        (
            "[[params.flocks]]\nboids = [6, 7]\nleader = 6\ntarget = { x = 40.0, y = 10.0, radius = 0.5 }\ncolour = 3\n",
            "colour",
            "",
        ),
    ];
    for (flocks, key, why) in cases {
        let error = table_1_with(flocks).unwrap_err();
        assert!(error.contains("flocks.toml"), "{error}");
        assert!(error.contains(key), "`{key}` missing from: {error}");
        assert!(error.contains(why), "`{why}` missing from: {error}");
    }
}

#[test]
fn turning_and_handing_over_are_refused_with_several_flocks() {
    let two = "[[params.flocks]]\nboids = [6, 7, 8, 9, 10]\nleader = 6\ntarget = { x = 40.0, y = 10.0, radius = 0.5 }\n";
    let valid = table_1_with(two).unwrap();
    let mut params = valid.scenario.params.clone();
    params.formation.rotate = flockfield::sim::params::FormationRotate::Formation;
    let problems = params.validate(10).unwrap_err().to_string();
    assert!(problems.contains("formation.rotate"), "{problems}");
    assert!(problems.contains("one flock"), "{problems}");
    let refused = valid
        .scenario
        .params
        .handed_over(2, 10)
        .unwrap_err()
        .to_string();
    assert!(refused.contains("2 flocks"), "{refused}");
}

#[test]
fn one_flock_is_the_n_equals_1_case_of_several() {
    for builtin in config::BUILTIN_SCENARIOS {
        let valid = common::builtin(builtin.name);
        let model = &valid.model;
        let head = model.flocks.first().unwrap_or_else(|| {
            panic!("{}: a validated model lists at least flock 1", builtin.name)
        });
        assert_eq!(
            (head.leader, head.target, head.target_radius),
            (model.leader, model.target, model.target_radius),
            "{}: flock 1 is the leader, target and radius the model copies out",
            builtin.name
        );
        assert_eq!(model.flock_count(), model.flocks.len(), "{}", builtin.name);
        for i in 0..model.boid_count {
            let own = model.flocks[model.flock_index(i)];
            assert_eq!(model.head_of(i), own, "{}: boid {}", builtin.name, i + 1);
        }
    }
}

/// The slide's one progress s moves every target, so it parks one flock: with
/// several, a flock still on its way when the slide has run would park
/// without its heading. It is refused, with why and what to use instead.
#[test]
fn the_slide_parks_one_flock_and_is_refused_with_several() {
    let mut scenario = common::builtin("lane-merge").scenario;
    scenario.params.parking = flockfield::sim::parking::ParkingMode::Slide;
    let problems = scenario.validate().unwrap_err().to_string();
    assert!(
        problems.contains("params.parking")
            && problems.contains("is \"slide\" with 2 flocks; the slide parks one flock")
            && problems.contains("use parking = \"paper\" with several flocks"),
        "{problems}"
    );
}
