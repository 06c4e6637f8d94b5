//! the built-in `crossing` (a disk crossing the
//! Table 1 flock's path), a disk that runs into the flock faster than the
//! controls can react (the run stops naming it), the paths' checks at load,
//! and dL/dt = −Σ δ v² + ∂L/∂t along a real run.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::path::Path;

use flockfield::config;
use flockfield::sim::Flock;
use flockfield::simulate::{self, SimulateError, SimulateOptions};

/// `crossing` with its moving disk's lines replaced by `disk`, parsed as `name`.
fn crossing_with(name: &str, disk: &str) -> Result<flockfield::sim::ValidScenario, String> {
    let text = config::BUILTIN_SCENARIOS
        .iter()
        .find(|builtin| builtin.name == "crossing")
        .unwrap()
        .text;
    let moving = "x = 30.0\ny = 45.0\nradius = 1.5\nvelocity = [0.0, -1.0]\n";
    assert!(text.contains(moving), "crossing.toml changed");
    config::parse(&text.replace(moving, disk), Path::new(name)).map_err(|e| e.to_string())
}

#[test]
fn crossing_completes_with_clearances_above_zero_but_l_rises() {
    let valid = common::builtin("crossing");
    assert!(valid.model.moving());
    let dir = tempfile::tempdir().unwrap();
    let summary_path = dir.path().join("crossing.json");
    let summary = simulate::run(
        &valid,
        &SimulateOptions {
            t_end_secs: 400.0,
            summary: Some(summary_path.clone()),
            ..SimulateOptions::default()
        },
        |_| {},
    )
    .unwrap();
    // What the file says: the run completed, no barrier stopped it.
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary_path).unwrap()).unwrap();
    assert!(file["error"].is_null(), "{}", file["error"]);
    assert_eq!(file["t_end"], 400.0);
    let clearance = summary.min_obstacle_clearance.unwrap();
    assert!(
        clearance > 0.0 && clearance < 0.1,
        "the closest approach to a disk is {clearance} (the issue's check: 0.03)"
    );
    assert!(summary.min_boid_clearance.unwrap() > 0.0);
    // The flock still parks (the check: t ≈ 178 s).
    let converged = summary.converged_at.expect("converges");
    assert!(
        (170.0..190.0).contains(&converged),
        "converged at {converged}"
    );
    // The paper's guarantee does not hold: the moving disk raises L.
    assert!(
        summary.max_L_increase > 1e-3,
        "L never rose by more than {}",
        summary.max_L_increase
    );
    let rate = summary.max_dL_dt_motion.unwrap();
    assert!(rate > 0.0, "∂L/∂t never positive: {rate}");
    assert_eq!(file["max_dL_dt_motion"], rate);
}

#[test]
fn l_changes_at_minus_the_dissipation_plus_its_time_derivative() {
    // Along a real run through the crossing: the increments of L between
    // accepted steps against the trapezoid of dL/dt = −Σ δ v² + ∂L/∂t. A
    // tight tolerance, so the integrator's own error (rtol × |∇L| × |state|)
    // does not hide a wrong ∂L/∂t.
    let text = config::BUILTIN_SCENARIOS
        .iter()
        .find(|builtin| builtin.name == "crossing")
        .unwrap()
        .text
        .replace("rtol = 1e-6", "rtol = 1e-11")
        .replace("atol = 1e-9", "atol = 1e-12");
    let valid = config::parse(&text, Path::new("crossing-tight.toml")).unwrap();
    let mut flock = Flock::new(&valid).unwrap();
    let mut previous = (
        flock.time_secs(),
        flock.lyapunov(),
        flock.lyapunov_rate_parts(),
    );
    let mut rises_from_motion = 0;
    let mut worst: f64 = 0.0;
    while flock.time_secs() < 60.0 {
        // Short steps, so the trapezoid rule's own error stays small.
        flock.step(0.01).unwrap();
        let now = (
            flock.time_secs(),
            flock.lyapunov(),
            flock.lyapunov_rate_parts(),
        );
        let (t0, l0, (d0, e0)) = previous;
        let (t1, l1, (d1, e1)) = now;
        assert!(d1 <= 0.0, "the controls' part is never positive: {d1}");
        let h = t1 - t0;
        let predicted = 0.5 * h * (d0 + e0 + d1 + e1);
        // Measured against the moving disk's share alone, once the fast
        // start is over: a wrong ∂L/∂t shows as a fraction of itself.
        let share = 0.5 * h * (e0.abs() + e1.abs());
        if t0 >= 10.0 && share > 1e-9 {
            worst = worst.max((l1 - l0 - predicted).abs() / share);
        }
        if l1 > l0 && e1 > -d1 {
            rises_from_motion += 1;
        }
        previous = now;
    }
    assert!(rises_from_motion > 0, "L never rose because of the disk");
    // Measured: 0.019 (the trapezoid's error where the controls' part turns
    // fast); leaving ∂L/∂t out would make it 1, its sign wrong 2.
    assert!(
        worst < 0.05,
        "ΔL differs from ∫ dL/dt by {worst} of ∫ |∂L/∂t|"
    );
}

#[test]
fn the_prediction_measures_the_approach_to_the_disk_where_it_is() {
    // The window's what-if table: its tightest approach is to the moving
    // disk where it was then, as the run's own metrics measure it.
    let runner = flockfield::runner::SimRunner::new(common::builtin("crossing")).unwrap();
    let prediction = runner.predict_now();
    let approach = prediction.outcome.obstacle_approach.unwrap();
    let mut flock = Flock::new(&common::builtin("crossing")).unwrap();
    flock.advance_to(prediction.end_secs).unwrap();
    let measured = flock.metrics().min_obstacle_clearance;
    // Sampled states, not every step: never tighter than the run's minimum,
    // and close to it (it is 0.14 if the disk is taken where it started).
    assert!(
        approach.clearance >= measured - 1e-12,
        "{} < {measured}",
        approach.clearance
    );
    assert!(
        approach.clearance < measured + 0.05,
        "{} vs {measured}",
        approach.clearance
    );
}

#[test]
fn a_disk_faster_than_the_flock_stops_the_run_naming_it() {
    let valid = crossing_with(
        "hit.toml",
        "x = 9.0\ny = 60.0\nradius = 1.5\nvelocity = [0.0, -10.0]\n",
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hit.csv");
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
    for part in [
        "moving obstacle 3",
        "speed 10.000",
        "faster than the controls",
        "domain of L",
    ] {
        assert!(message.contains(part), "`{part}` missing from: {message}");
    }
    // It stops when the disk reaches the flock (y ≈ 24 + the rings at t ≈ 3.2 s).
    assert!((2.5..4.0).contains(&summary.t_end), "{}", summary.t_end);
    assert_eq!(summary.error.as_deref(), Some(message.as_str()));
    // What was written up to the stop is kept.
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.lines().count() > 10);
}

#[test]
fn a_wall_moves_too_and_one_sweeping_onto_the_flock_stops_the_run_naming_it() {
    let text = config::BUILTIN_SCENARIOS
        .iter()
        .find(|builtin| builtin.name == "crossing")
        .unwrap()
        .text;
    let wall = |velocity: &str| {
        format!(
            "{text}\n[[params.walls]]\nfrom = [5.0, 60.0]\nto = [12.0, 60.0]\nhalf_thickness = 0.25\nvelocity = {velocity}\n"
        )
    };
    // A slow wall drifting down stays clear of the flock for a while and is where its path says.
    let slow = config::parse(&wall("[0.0, -0.2]"), Path::new("wall.toml")).unwrap();
    let mut flock = Flock::new(&slow).unwrap();
    flock.advance_to(10.0).unwrap();
    let (now, velocity) = flock.model().wall_at(0, flock.time_secs()).unwrap();
    assert_eq!(velocity, [0.0, -0.2]);
    assert!(
        (now[1] - 58.0).abs() < 1e-12 && (now[3] - 58.0).abs() < 1e-12,
        "{now:?}"
    );
    // A fast one sweeping onto the start: the run stops naming the wall.
    let fast = config::parse(&wall("[0.0, -10.0]"), Path::new("wall.toml")).unwrap();
    let result = simulate::run(
        &fast,
        &SimulateOptions {
            t_end_secs: 20.0,
            ..SimulateOptions::default()
        },
        |_| {},
    );
    let Err(SimulateError::Stopped { error, .. }) = result else {
        panic!("the run must stop: {result:?}");
    };
    let message = error.to_string();
    assert!(message.contains("moving wall 1"), "{message}");
    assert!(message.contains("speed 10.000"), "{message}");
}

#[test]
fn a_path_that_cannot_be_followed_is_refused_at_load() {
    let cases = [
        (
            "x = 30.0\ny = 45.0\nradius = 1.5\nvelocity = [0.0, -1.0]\norbit = { centre = [30.0, 40.0], radius = 5.0, period = 20.0 }\n",
            "obstacles[2].orbit",
            "not both",
        ),
        (
            "x = 30.0\ny = 45.0\nradius = 1.5\norbit = { centre = [30.0, 40.0], radius = 4.0, period = 20.0 }\n",
            "obstacles[2].orbit.radius",
            "set radius = 5",
        ),
        (
            "x = 30.0\ny = 45.0\nradius = 1.5\norbit = { centre = [30.0, 40.0], radius = 5.0, period = 0.0 }\n",
            "obstacles[2].orbit.period",
            "time of one turn",
        ),
        (
            "x = 30.0\ny = 45.0\nradius = 1.5\nbounce_to = [30.0, 5.0]\n",
            "obstacles[2].bounce_to",
            "needs a `velocity`",
        ),
        (
            "x = 30.0\ny = 45.0\nradius = 1.5\nvelocity = [1.0, 0.0]\nbounce_to = [30.0, 5.0]\n",
            "obstacles[2].velocity",
            "velocity = [0.000000, -1.000000]",
        ),
        (
            "x = 30.0\ny = 45.0\nradius = 1.5\nvelocity = [0.0, -1.0]\nspeed = 2.0\n",
            "speed",
            "",
        ),
    ];
    for (disk, key, fix) in cases {
        let error = crossing_with("paths.toml", disk).unwrap_err();
        assert!(error.contains("paths.toml"), "{error}");
        assert!(error.contains(key), "`{key}` missing from: {error}");
        assert!(error.contains(fix), "`{fix}` missing from: {error}");
    }
    // A proper orbit and a proper bounce load, run, and are where their paths say.
    for (disk, expected) in [
        // Clockwise from the top: a quarter turn every 10 s, at t = 30 the left.
        (
            "x = 30.0\ny = 45.0\nradius = 1.5\norbit = { centre = [30.0, 40.0], radius = 5.0, period = -40.0 }\n",
            [25.0, 40.0],
        ),
        // Down 9 in 9 s, back up: at t = 30 it has gone 30 = 18 + 12, so 3 up from the bottom.
        (
            "x = 30.0\ny = 45.0\nradius = 1.5\nvelocity = [0.0, -1.0]\nbounce_to = [30.0, 36.0]\n",
            [30.0, 39.0],
        ),
    ] {
        let valid = crossing_with("paths.toml", disk).unwrap();
        let mut flock = Flock::new(&valid).unwrap();
        flock.advance_to(30.0).unwrap();
        let (o, _) = flock.model().obstacle_at(2, flock.time_secs()).unwrap();
        assert!(
            (o[0] - expected[0]).abs() < 1e-9 && (o[1] - expected[1]).abs() < 1e-9,
            "{o:?} vs {expected:?}"
        );
    }
}

/// Every repeller is measured one way: a disk's clearance is the centre
/// distance less ro + r_v, a wall's the distance to its segment less h + r_v.
#[test]
fn a_repellers_clearance_is_the_distance_to_its_ring_for_disks_and_walls() {
    use flockfield::sim::model::RepellerKind;
    let valid = crate::common::builtin("tunnel");
    let model = &valid.model;
    let p = [21.0, 23.5];
    let mut kinds = 0;
    for repeller in model.repellers_at(0.0) {
        let expected = match repeller.kind {
            RepellerKind::Disk(k) => {
                let [x, y, radius] = model.obstacles[k];
                (p[0] - x).hypot(p[1] - y) - (radius + model.protective_radius)
            }
            RepellerKind::Wall(k) => {
                let wall = model.walls[k];
                let [dx, dy] = flockfield::sim::wall::offset(&wall, p);
                dx.hypot(dy) - (wall[4] + model.protective_radius)
            }
        };
        assert!(
            (repeller.clearance(p) - expected).abs() < 1e-12,
            "{:?}: {} vs {expected}",
            repeller.kind,
            repeller.clearance(p)
        );
        kinds += 1;
    }
    assert!(kinds >= 2, "tunnel has its walls");
}
