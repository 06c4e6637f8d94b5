//! Regression tests for the bugs hostile inputs (huge, malformed, non-finite) found, each
//! named after its bug, and the random sweep's invariants in CI.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use flockfield::config::{self, ConfigError};
use flockfield::headless::{RenderOptions, frame_times};
use flockfield::invariants::{Tally, check_run};
use flockfield::sim::random::RandomSpec;
use flockfield::simulate::{self, SimulateOptions};

const ARROWHEAD: &str = include_str!("../../assets/scenarios/arrowhead.toml");

fn boids_file(count: usize) -> String {
    let mut text = String::from("[scene]\nboids = [\n");
    for i in 0..count {
        text.push_str(&format!(
            "{{ x = {}.0, y = {}.0 }},\n",
            (i % 1000) * 3,
            (i / 1000) * 3
        ));
    }
    text.push_str("]\n");
    text
}

fn invalid_message(result: Result<flockfield::sim::ValidScenario, ConfigError>) -> String {
    match result {
        Err(ConfigError::Invalid { problems, .. }) => problems.to_string(),
        other => panic!("expected an invalid scenario, got {other:?}"),
    }
}

/// Bug: a file of 10⁵ boids aborted the process asking for 80 GB (β's n × n
/// table was expanded before anything checked n). A million boids (27 MB) is
/// refused before it is read.
#[test]
fn bug_a_million_boids_aborted_on_an_80_gb_allocation() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("million.toml");
    std::fs::write(&path, boids_file(1_000_000)).unwrap();
    match config::load(&path) {
        Err(error @ ConfigError::TooLarge { .. }) => {
            let message = error.to_string();
            assert!(message.contains("million.toml"), "{message}");
            assert!(message.contains("at most 2097152 bytes"), "{message}");
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
    // Below the size cap, the count itself is refused, naming the key and the limit.
    let message = invalid_message(config::parse(&boids_file(1500), Path::new("many.toml")));
    assert!(
        message.contains("`scene.boids` lists 1500 boids; at most 1000"),
        "{message}"
    );
    // A pipe or device that never ends is refused after the cap, not read forever.
    match config::load(Path::new("/dev/zero")) {
        Err(ConfigError::TooLarge { .. }) => {}
        other => panic!("expected TooLarge for /dev/zero, got {other:?}"),
    }
}

/// Bug: `spacing = 1e308` loaded, and the run wrote NaN for σ, η and L at
/// t = 0 before stopping. The start is refused at load.
#[test]
fn bug_spacing_1e308_started_a_run_of_nan() {
    let text = ARROWHEAD.replace("spacing = 3.0", "spacing = 1e308");
    assert_ne!(text, ARROWHEAD);
    let message = invalid_message(config::parse(&text, Path::new("huge.toml")));
    assert!(message.contains("scene.boids["), "{message}");
    assert!(message.contains("overflow"), "{message}");
}

#[test]
fn nan_inf_and_negative_zero_spelled_in_toml_name_the_key() {
    for (value, shown) in [
        ("nan", "NaN"),
        ("inf", "inf"),
        ("-inf", "-inf"),
        ("-0.0", "-0"),
    ] {
        let text = ARROWHEAD.replace("v_max = 3.0", &format!("v_max = {value}"));
        let message = invalid_message(config::parse(&text, Path::new("v.toml")));
        assert!(
            message.contains(&format!("`params.limits.v_max` is {shown}")),
            "{value}: {message}"
        );
    }
}

#[test]
fn deeply_nested_values_are_a_syntax_error_not_a_stack_overflow() {
    for (open, close) in [("[", "]"), ("{a = ", "}")] {
        let text = format!(
            "[scene]\nname = {}1{}\n",
            open.repeat(100_000),
            close.repeat(100_000)
        );
        match config::parse(&text, Path::new("deep.toml")) {
            // Bug (the command-line fuzzer): the message quoted the whole 100 kB line.
            Err(ConfigError::Syntax { message, .. }) => {
                assert!(!message.is_empty());
                assert!(
                    message.lines().all(|l| l.chars().count() < 250),
                    "{message}"
                );
            }
            other => panic!("expected a syntax error, got {other:?}"),
        }
    }
}

#[test]
fn more_than_a_thousand_disks_are_refused_before_the_alpha_table() {
    let mut text = ARROWHEAD.to_owned();
    for k in 0..1001 {
        text.push_str(&format!(
            "\n[[params.obstacles]]\nx = {}.0\ny = -500.0\nradius = 0.5\n",
            k * 2
        ));
    }
    let message = invalid_message(config::parse(&text, Path::new("disks.toml")));
    assert!(message.contains("at most 1000"), "{message}");
}

/// Bugs: `render --t-end 1e308` panicked (capacity overflow), `--fps 1e9`
/// aborted (a list of 6·10¹⁰ frame times), `--frame-at 1e308` and
/// `simulate --sample-dt 1e-300` never ended (the latter filling the disk).
#[test]
fn bug_huge_durations_and_rates_panicked_aborted_or_never_ended() {
    let mut options = RenderOptions {
        t_end_secs: 1e308,
        ..RenderOptions::default()
    };
    let error = frame_times(&options).unwrap_err().to_string();
    assert!(error.contains("--t-end is 1e308"), "{error}");
    options.t_end_secs = 60.0;
    options.fps = 1e9;
    let error = frame_times(&options).unwrap_err().to_string();
    assert!(error.contains("frames; at most 1000000"), "{error}");
    options.fps = 10.0;
    options.frame_at = Some(vec![0.0, 1e308]);
    let error = frame_times(&options).unwrap_err().to_string();
    assert!(error.contains("--frame-at 1e308"), "{error}");

    let scenario = config::builtin("arrowhead").unwrap().unwrap();
    for (t_end, dt, expected) in [
        (1e308, 0.1, "--t-end is 1e308"),
        (1.0, 1e-300, "samples; at most 1000000"),
    ] {
        let options = SimulateOptions {
            t_end_secs: t_end,
            sample_dt_secs: dt,
            ..SimulateOptions::default()
        };
        let error = simulate::run(&scenario, &options, |_| {})
            .unwrap_err()
            .to_string();
        assert!(error.contains(expected), "{error}");
    }
}

/// Bug: `generate --boids 18446744073709551615` aborted on a capacity overflow.
#[test]
fn bug_generate_with_a_huge_boid_count_aborted() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["generate", "--boids", "18446744073709551615"],
        vec!["generate", "--random", "--boids", "5000"],
        vec!["generate", "--random", "--obstacles", "100000000"],
    ] {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_flockfield"))
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("g.toml"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("give 1..=1000") || stderr.contains("give 0..=1000"),
            "{stderr}"
        );
        assert!(!dir.path().join("g.toml").exists());
    }
}

/// Bug: in 10 of 30 random scenarios L rose between accepted steps, by up to
/// 5.0e-3 of itself (seed 29: a boid pair 0.002 apart): the error control
/// bounds the state's error, which the barriers magnify near a contact. The
/// integrator now rejects such a step; what is left is L's rounding.
#[test]
fn bug_l_rose_by_5e_3_between_accepted_steps_near_a_contact() {
    let check = check_run(29, RandomSpec::default(), 60.0);
    assert_eq!(check.violation, None);
    assert!(check.worst_l_rise < 1e-5, "{}", check.describe());
    assert!(check.steps > 1000, "{}", check.describe());
}

/// The invariant sweep of CI: random scenarios to a horizon, every accepted
/// step checked (finite, inside D(L), L not rising beyond its rounding, a named
/// stop); `flockfield check-invariants` runs any number of them.
#[test]
fn random_scenarios_keep_the_invariants() {
    let mut tally = Tally::default();
    for seed in 100..116 {
        let check = check_run(seed, RandomSpec::default(), 20.0);
        tally.add(&check);
        if let Some(why) = &check.stop {
            assert!(why.contains("boid") && why.contains("t = "), "{why}");
        }
    }
    assert!(tally.violations.is_empty(), "{}", tally.describe());
    assert_eq!(tally.runs, 16);
    assert_eq!(
        tally.converged + tally.horizon + tally.stalled + tally.stopped,
        16,
        "{}",
        tally.describe()
    );
}
