//! Every kind of bad scenario is refused with the file, the key, the value and a fix.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use std::path::Path;

use flockfield::config::{self, ConfigError};

const ARROWHEAD: &str = include_str!("../assets/scenarios/arrowhead.toml");

/// Loads `text` from a real file and returns the error message.
fn load_error(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let error = config::load(&path).expect_err("the scenario must be refused");
    let message = error.to_string();
    assert!(
        message.contains("bad.toml"),
        "the message names the file: {message}"
    );
    message
}

/// The arrowhead file with one line replaced (the line must exist).
fn with_line(from: &str, to: &str) -> String {
    assert!(
        ARROWHEAD.contains(from),
        "test setup: {from:?} not in arrowhead.toml"
    );
    ARROWHEAD.replacen(from, to, 1)
}

fn assert_contains(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(message.contains(part), "expected {part:?} in:\n{message}");
    }
}

#[test]
fn unknown_key() {
    let message = load_error(&with_line("alpha = 0.6", "alpah = 0.6"));
    assert_contains(&message, &["unknown field `alpah`", "alpha", "line"]);
}

#[test]
fn wrong_type() {
    let message = load_error(&with_line("v_max = 3.0", "v_max = \"fast\""));
    assert_contains(&message, &["v_max", "invalid type", "line"]);
    let message = load_error(&with_line("beta = 0.01", "beta = \"small\""));
    assert_contains(
        &message,
        &["beta", "one number, a list with one number per boid"],
    );
}

#[test]
fn mismatched_counts() {
    let message = load_error(&with_line(
        "delta1 = { leader = 3.0, followers = 2.0 }",
        "delta1 = [3.0, 2.0, 2.0]",
    ));
    assert_contains(
        &message,
        &["`params.gains.delta1`", "has 3 values", "10 boids"],
    );
    let message = load_error(&with_line("alpha = 0.6", "alpha = [[0.6, 0.6, 0.6]]"));
    assert_contains(
        &message,
        &["`params.gains.alpha`", "has 1 rows", "10 boids"],
    );
    let message = load_error(&with_line(
        "preset = \"arrowhead\"",
        "preset = \"custom\"\noffsets = [[3.0, -3.0], [3.0, 3.0]]",
    ));
    assert_contains(
        &message,
        &["`params.formation.offsets`", "has 2 entries", "9 followers"],
    );
    let message = load_error(&with_line(
        "preset = \"arrowhead\"",
        "preset = \"circle\"\nangles_deg = [0.0, 90.0]",
    ));
    assert_contains(
        &message,
        &["`params.formation.angles_deg`", "2 angles", "9 followers"],
    );
}

#[test]
fn non_positive_gains_and_dimensions() {
    let cases = [
        (
            "alpha = 0.6",
            "alpha = 0.0",
            "`params.gains.alpha` is 0 for boid 1",
        ),
        (
            "gamma = 0.0001",
            "gamma = -1e-4",
            "`params.gains.gamma` is -0.0001",
        ),
        (
            "delta2 = { leader = 3.0, followers = 2.0 }",
            "delta2 = [3.0, 2.0, 2.0, 2.0, 0.0, 2.0, 2.0, 2.0, 2.0, 2.0]",
            "`params.gains.delta2` is 0 for boid 5",
        ),
        ("l1 = 1.6", "l1 = -1.6", "`params.body.l1` is -1.6"),
        ("v_max = 3.0", "v_max = 0.0", "`params.limits.v_max` is 0"),
        (
            "rho_min = 0.14",
            "rho_min = -0.14",
            "`params.limits.rho_min` is -0.14",
        ),
        (
            "radius = 0.5",
            "radius = 0.0",
            "`params.target.radius` is 0",
        ),
        (
            "radius = 1.5",
            "radius = -2.0",
            "`params.obstacles[0].radius` is -2",
        ),
    ];
    for (from, to, expected) in cases {
        let message = load_error(&with_line(from, to));
        assert_contains(&message, &[expected, "must be a finite number > 0"]);
    }
}

#[test]
fn beta_diagonal_is_ignored_but_off_diagonal_checked() {
    let mut rows: Vec<String> = Vec::new();
    for i in 0..10 {
        let row: Vec<&str> = (0..10)
            .map(|j| if i == j { "0.0" } else { "0.01" })
            .collect();
        rows.push(format!("[{}]", row.join(", ")));
    }
    let table = format!("beta = [{}]", rows.join(", "));
    config::parse(&with_line("beta = 0.01", &table), Path::new("diag.toml"))
        .expect("a zero diagonal is fine");
    let bad = table.replacen("[0.0, 0.01", "[0.0, -0.01", 1);
    let message = load_error(&with_line("beta = 0.01", &bad));
    assert_contains(
        &message,
        &["`params.gains.beta` is -0.01 for boid 1, column 2"],
    );
}

#[test]
fn boid_inside_an_obstacle_ring() {
    let message = load_error(&with_line(
        "{ x = 8.0, y = 30.0, theta = 0.0, v = 0.5, omega = 0.8 }",
        "{ x = 24.0, y = 26.0, theta = 0.0, v = 0.5, omega = 0.8 }",
    ));
    assert_contains(
        &message,
        &[
            "`scene.boids[3]`",
            "boid 4 at x = 24, y = 26",
            "inside the avoidance ring of obstacle 1",
            "move boid 4 or obstacle 1",
        ],
    );
}

#[test]
fn overlapping_boids() {
    let message = load_error(&with_line(
        "{ x = 8.0, y = 27.0, theta = 0.0, v = 0.5, omega = 0.8 }",
        "{ x = 8.0, y = 25.0, theta = 0.0, v = 0.5, omega = 0.8 }",
    ));
    assert_contains(
        &message,
        &[
            "boids 1 and 2 overlap",
            "distance 1.0000 < 2 r_v = 2.3431",
            "more than 2 r_v",
        ],
    );
}

#[test]
fn speed_and_turn_rate_at_their_limits() {
    let message = load_error(&with_line(
        "{ x = 8.0, y = 21.0, theta = 0.0, v = 0.5, omega = 0.8 }",
        "{ x = 8.0, y = 21.0, theta = 0.0, v = -3.0, omega = 0.8 }",
    ));
    assert_contains(
        &message,
        &[
            "`scene.boids[2]`",
            "|v| = 3.0000 ≥ v_max = 3.0000",
            "below v_max",
        ],
    );
    let message = load_error(&with_line(
        "{ x = 8.0, y = 21.0, theta = 0.0, v = 0.5, omega = 0.8 }",
        "{ x = 8.0, y = 21.0, theta = 0.0, v = 0.5, omega = 21.5 }",
    ));
    assert_contains(&message, &["|ω| = 21.5000 ≥ ω_max", "21.4286"]);
}

#[test]
fn every_problem_is_listed_at_once() {
    let text = with_line("alpha = 0.6", "alpha = -1.0").replacen("l2 = 1.4", "l2 = 0.0", 1);
    let message = load_error(&text);
    assert_contains(&message, &["`params.gains.alpha`", "`params.body.l2`"]);
}

#[test]
fn missing_file_and_empty_flock() {
    let error = config::load(Path::new("/nonexistent/scenario.toml")).unwrap_err();
    assert!(matches!(error, ConfigError::Read { .. }), "{error}");
    assert!(
        error
            .to_string()
            .contains("/nonexistent/scenario.toml: cannot read")
    );
    let message = load_error("[scene]\nboids = []\n");
    assert_contains(&message, &["`scene.boids` is empty"]);
}

#[test]
fn builtin_names_load_without_a_file() {
    let valid = config::load(Path::new("circular")).unwrap();
    assert_eq!(valid.scenario.scene.name, "circular");
}

#[test]
fn saved_scenarios_round_trip_exactly() {
    let dir = tempfile::tempdir().unwrap();
    for builtin in config::BUILTIN_SCENARIOS {
        let valid = config::parse(builtin.text, Path::new(builtin.name)).unwrap();
        let path = dir.path().join(format!("{}.toml", builtin.name));
        config::save(&valid.scenario, &path).unwrap();
        let again = config::load(&path).unwrap();
        assert_eq!(again.scenario, valid.scenario);
        assert_eq!(again.model, valid.model);
        assert_eq!(again.initial_state, valid.initial_state);
    }
}
