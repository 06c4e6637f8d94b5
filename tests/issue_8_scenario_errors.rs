//! Issue 8: a scenario file's key-level problems are all reported at once, in
//! file order with their lines, and a mistyped built-in name gets a hint.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

mod common;

use std::path::Path;

use flockfield::config::{self, ConfigError};

const ARROWHEAD: &str = include_str!("../assets/scenarios/arrowhead.toml");

fn problems_of(text: &str) -> Vec<(Option<usize>, String, String)> {
    match config::parse(text, Path::new("bad.toml")) {
        Err(ConfigError::Invalid { problems, .. }) => problems
            .0
            .into_iter()
            .map(|p| (p.line, p.key, p.message))
            .collect(),
        Err(other) => panic!("expected Invalid, got {other}"),
        Ok(_) => panic!("the scenario must be refused"),
    }
}

fn line_containing(text: &str, needle: &str) -> usize {
    text.lines().position(|line| line.contains(needle)).unwrap() + 1
}

#[test]
fn an_unknown_key_early_and_a_bad_preset_late_are_both_reported_in_file_order() {
    let text = ARROWHEAD
        .replacen(
            "name = \"arrowhead\"",
            "name = \"arrowhead\"\ncolour = \"red\"",
            1,
        )
        .replacen("preset = \"arrowhead\"", "preset = \"arrowhed\"", 1)
        .replacen("alpha = 0.6", "alpah = 0.6", 1);
    let problems = problems_of(&text);
    let keys: Vec<&str> = problems.iter().map(|(_, key, _)| key.as_str()).collect();
    assert_eq!(
        keys,
        [
            "scene.colour",
            "params.formation.preset",
            "params.gains.alpah"
        ],
        "{problems:#?}"
    );
    let lines: Vec<usize> = problems.iter().map(|(line, _, _)| line.unwrap()).collect();
    assert_eq!(
        lines,
        [
            line_containing(&text, "colour = "),
            line_containing(&text, "preset = \"arrowhed\""),
            line_containing(&text, "alpah = "),
        ]
    );
    assert!(problems[0].2.contains("is not a key here"), "{problems:?}");
    assert!(
        problems[1]
            .2
            .contains("got \"arrowhed\" (did you mean \"arrowhead\"?)"),
        "{problems:?}"
    );
}

#[test]
fn a_wrong_count_and_a_boid_at_the_speed_limit_are_both_reported() {
    let text = ARROWHEAD
        .replacen(
            "delta1 = { leader = 3.0, followers = 2.0 }",
            "delta1 = [3.0, 2.0, 2.0]",
            1,
        )
        .replacen(
            "{ x = 8.0, y = 21.0, theta = 0.0, v = 0.5, omega = 0.8 }",
            "{ x = 8.0, y = 21.0, theta = 0.0, v = 3.0, omega = 0.8 }",
            1,
        );
    let problems = problems_of(&text);
    let keys: Vec<&str> = problems.iter().map(|(_, key, _)| key.as_str()).collect();
    assert_eq!(
        keys,
        ["scene.boids[2]", "params.gains.delta1"],
        "file order: the boids come first; {problems:#?}"
    );
    assert!(problems[0].2.contains("|v| = 3.0000 ≥ v_max = 3.0000"));
    assert!(
        problems[1]
            .2
            .contains("has 3 values but the scenario has 10 boids")
    );
    assert_eq!(
        problems[0].0,
        Some(line_containing(&text, "v = 3.0, omega"))
    );
}

#[test]
fn a_start_is_not_blamed_on_a_limit_that_is_itself_invalid() {
    // v_max is invalid: a boid with v = 5 is not reported against the default v_max.
    let text = ARROWHEAD
        .replacen("v_max = 3.0", "v_max = -1.0", 1)
        .replacen(
            "{ x = 8.0, y = 21.0, theta = 0.0, v = 0.5, omega = 0.8 }",
            "{ x = 8.0, y = 21.0, theta = 0.0, v = 5.0, omega = 0.8 }",
            1,
        );
    let problems = problems_of(&text);
    let keys: Vec<&str> = problems.iter().map(|(_, key, _)| key.as_str()).collect();
    assert_eq!(keys, ["params.limits.v_max"], "{problems:#?}");
}

#[test]
fn a_mistyped_builtin_name_names_the_builtins_and_the_nearest() {
    let output = common::flockfield()
        .args(["simulate", "arowhead"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("built-ins: arrowhead, circular, arrowhead-log, circular-log")
            && stderr.contains("did you mean `arrowhead`?"),
        "{stderr}"
    );
    assert_eq!(
        stderr.matches("No such file or directory").count(),
        1,
        "the OS error once: {stderr}"
    );
}
