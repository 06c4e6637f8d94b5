//! Every kind of bad scenario is refused with the file, the key, the value and a fix.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use std::path::Path;

use flockfield::config::{self, ConfigError};

const ARROWHEAD: &str = include_str!("../../assets/scenarios/arrowhead.toml");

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
    assert_contains(
        &message,
        &[
            "`params.gains.alpah` is not a key here (did you mean \"alpha\"?)",
            "line",
        ],
    );
}

#[test]
fn wrong_type() {
    let message = load_error(&with_line("v_max = 3.0", "v_max = \"fast\""));
    assert_contains(
        &message,
        &["v_max` must be a number; got the string \"fast\"", "line"],
    );
    let message = load_error(&with_line("beta = 0.01", "beta = \"small\""));
    assert_contains(
        &message,
        &[
            "beta` must be one number for every boid, a list with one number per boid",
            "got the string \"small\"",
        ],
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
            "`params.gains.alpha` is 0 (one value for every pair)",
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

/// Bug: a negative scalar β was reported "for boid 1, column 2", an entry
/// the file does not have: a scalar's error names the scalar.
#[test]
fn bug_a_scalar_gain_was_reported_as_one_entry_of_its_table() {
    let message = load_error(&with_line("beta = 0.01", "beta = -0.01"));
    assert_contains(
        &message,
        &[
            "`params.gains.beta` is -0.01 (one value for every pair)",
            "must be",
        ],
    );
    assert!(!message.contains("column"), "{message}");
    assert!(!message.contains("for boid"), "{message}");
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

/// A two-boid flock led by boid 2, with `line` added to `[params]`.
fn two_boids_led_by_boid_2(line: &str) -> String {
    format!(
        r#"[scene]
name = "two"
boids = [
    {{ x = 0.0, y = 0.0, theta = 0.0, v = 0.0, omega = 0.0 }},
    {{ x = 0.0, y = 5.0, theta = 0.0, v = 0.0, omega = 0.0 }},
]
[params]
leader = 2
obstacles = []
{line}
"#
    )
}

/// The model's expanded values of one per-boid key.
type ValuesOf = fn(&flockfield::sim::Model) -> Vec<f64>;

/// The per-boid keys, the table they sit in, and the model's values of each.
const PER_BOID_KEYS: [(&str, &str, ValuesOf); 3] = [
    ("final_theta", "", |m| m.final_theta.clone()),
    ("delta1", "[params.gains]\n", |m| m.delta1.clone()),
    ("delta2", "[params.gains]\n", |m| m.delta2.clone()),
];

#[test]
fn a_list_of_two_is_one_value_per_boid_and_the_pair_is_only_a_table() {
    for (key, table, values_of) in PER_BOID_KEYS {
        let listed = two_boids_led_by_boid_2(&format!("{table}{key} = [5.0, 2.5]"));
        let model = config::parse(&listed, Path::new("two.toml")).unwrap().model;
        assert_eq!(values_of(&model), [5.0, 2.5], "{key} as a list");
        let pair = two_boids_led_by_boid_2(&format!(
            "{table}{key} = {{ leader = 5.0, followers = 2.5 }}"
        ));
        let model = config::parse(&pair, Path::new("two.toml")).unwrap().model;
        assert_eq!(
            values_of(&model),
            [2.5, 5.0],
            "{key} as a pair: boid 2 leads"
        );
    }
}

#[test]
fn a_per_boid_list_with_the_wrong_count_is_refused() {
    for (key, line) in [
        ("final_theta", "final_theta = 0.0"),
        ("delta1", "delta1 = { leader = 3.0, followers = 2.0 }"),
        ("delta2", "delta2 = { leader = 3.0, followers = 2.0 }"),
    ] {
        let message = load_error(&with_line(line, &format!("{key} = [5.0, 2.5]")));
        assert_contains(
            &message,
            &[
                &format!("{key}` has 2 values but the scenario has 10 boids"),
                "exactly 10",
            ],
        );
    }
}

#[test]
fn another_flocks_slots_go_to_its_boids_in_the_listed_order() {
    let text = include_str!("../../assets/scenarios/lane-merge.toml");
    let listed = "boids = [6, 7, 8, 9, 10]";
    assert!(text.contains(listed), "test setup");
    let unsorted = text.replace(listed, "boids = [8, 6, 10, 7, 9]");
    let model = config::parse(&unsorted, Path::new("lane-merge.toml"))
        .unwrap()
        .model;
    let sorted = config::parse(text, Path::new("lane-merge.toml"))
        .unwrap()
        .model;
    // Flock 2 is a column led by boid 6: its followers take the slots 3, 6,
    // 9, 12 behind it in the order the list names them.
    for (boid, slot) in [(8, 1.0), (10, 2.0), (7, 3.0), (9, 4.0)] {
        assert_eq!(model.offsets[boid - 1], [3.0 * slot, 0.0], "boid {boid}");
    }
    for (boid, slot) in [(7, 1.0), (8, 2.0), (9, 3.0), (10, 4.0)] {
        assert_eq!(sorted.offsets[boid - 1], [3.0 * slot, 0.0], "boid {boid}");
    }
}

#[test]
fn every_wrongly_shaped_value_is_refused_in_words_on_the_first_line() {
    let cases = [
        (
            "attraction = \"quadratic\"",
            "attraction = 3",
            "must be one of \"quadratic\", \"log\" (a name in quotes); got 3",
        ),
        (
            "attraction = \"quadratic\"",
            "attraction = \"cubic\"",
            "must be one of \"log\", \"quadratic\"; got \"cubic\"",
        ),
        (
            "method = \"auto\"",
            "method = \"dopri\"",
            "got \"dopri\" (did you mean \"dopri5\"?)",
        ),
        (
            "method = \"auto\"",
            "method = 5",
            "must be one of \"auto\", \"dopri5\", \"rosenbrock\", \"rodas4\"",
        ),
        (
            "preset = \"arrowhead\"",
            "preset = true",
            "must be one of \"arrowhead\", \"circle\"",
        ),
        (
            "preset = \"arrowhead\"",
            "preset = \"circle\"\nrotate = \"spin\"",
            "must be one of \"fixed\", \"formation\", \"leader_heading\"; got \"spin\"",
        ),
        (
            "beta = 0.01",
            "beta = \"small\"",
            "got the string \"small\"",
        ),
        (
            "beta = 0.01",
            "beta = { a = 1 }",
            "a list with one row (a list of numbers) per boid; got a table",
        ),
        (
            "beta = 0.01",
            "beta = [[0.01], 0.01]",
            "this list mixes numbers and rows",
        ),
        (
            "alpha = 0.6",
            "alpha = [0.6, \"x\"]",
            "element 2 is the string \"x\"",
        ),
        (
            "gamma = 0.0001",
            "gamma = [[1e-4, true]]",
            "element 1 is a row whose element 2 is the boolean true, not a number",
        ),
        (
            "delta1 = { leader = 3.0, followers = 2.0 }",
            "delta1 = true",
            "or a table { leader = …, followers = … }; got the boolean true",
        ),
        (
            "delta1 = { leader = 3.0, followers = 2.0 }",
            "delta1 = { leader = 3.0 }",
            "needs `followers` too",
        ),
        (
            "delta1 = { leader = 3.0, followers = 2.0 }",
            "delta1 = { leader = 3.0, follower = 2.0 }",
            "has `follower`, which is not one of its two keys, `leader` and `followers`",
        ),
        (
            "final_theta = 0.0",
            "final_theta = \"north\"",
            "got the string \"north\"",
        ),
        (
            "final_theta = 0.0",
            "final_theta = [0.0, [1.0]]",
            "element 2 is a list",
        ),
        (
            "v_max = 3.0",
            "v_max = [3.0]",
            "must be a number; got a list",
        ),
    ];
    for (from, to, expected) in cases {
        let message = load_error(&with_line(from, to));
        let first_line = message.lines().next().unwrap();
        assert_contains(first_line, &[expected, "line "]);
        for jargon in [
            "untagged",
            "variant",
            "wanted",
            "invalid type",
            "expected f64",
            "struct",
        ] {
            assert!(!message.contains(jargon), "{jargon:?} in {message}");
        }
    }
}

#[test]
fn a_file_without_obstacles_or_boids_takes_table_1s_and_says_so() {
    let text = "[params]\nleader = 1\n";
    let valid = config::parse(text, Path::new("short.toml")).unwrap();
    assert_eq!(valid.model.obstacles.len(), 2);
    assert_eq!(valid.model.boid_count, 10);
    assert_eq!(
        valid.defaults_taken,
        [
            "no `scene.boids`: using Table 1's ten boids; list the boids' start states to fly others",
            "no `params.obstacles`: using Table 1's two disks; write `obstacles = []` for none",
        ]
    );
    let written = config::parse(ARROWHEAD, Path::new("arrowhead.toml")).unwrap();
    assert!(written.defaults_taken.is_empty());
    // A problem with a defaulted value says it is the default.
    let message = load_error(
        &two_boids_led_by_boid_2("[params.gains]\nalpha = [[0.6], [0.6]]")
            .replace("obstacles = []\n", ""),
    );
    assert_contains(
        &message,
        &[
            "needs 2 (one per obstacle)",
            "(no `params.obstacles`: using Table 1's two disks",
        ],
    );
}

/// A file's key-level problems are all reported at once, in file order with
/// their lines, and a mistyped built-in name gets a hint.
mod every_problem_at_once {
    use crate::common;

    use std::path::Path;

    use flockfield::config::{self, ConfigError};

    use super::ARROWHEAD;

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
}
