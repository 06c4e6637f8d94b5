//! `flockfield simulate` end to end, through the binary.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use crate::common::flockfield;

#[test]
fn simulate_writes_csv_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("traj.csv");
    let summary = dir.path().join("summary.json");
    let output = flockfield()
        .args([
            "simulate",
            "assets/scenarios/arrowhead.toml",
            "--t-end",
            "300",
            "--sample-dt",
            "0.5",
        ])
        .arg("--out")
        .arg(&csv)
        .arg("--summary")
        .arg(&summary)
        .output()
        .unwrap();
    common::assert_success(&output);

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,boid,x,y,theta,v,omega,sigma,eta,L"));
    let rows: Vec<Vec<f64>> = lines
        .map(|line| {
            line.split(',')
                .map(|field| field.parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(
        rows.len(),
        601 * 10,
        "one row per boid per sample t = 0, 0.5, …, 300"
    );
    assert_eq!(rows[0][..7], [0.0, 1.0, 8.0, 24.0, 0.0, 0.5, 0.8]);
    assert_eq!(rows[9][1], 10.0);
    assert!(
        (rows[0][9] - 979.95888).abs() < 5e-6,
        "L(0) = {}",
        rows[0][9]
    );
    assert_eq!(rows.last().unwrap()[0], 300.0);
    // L is non-increasing along the samples.
    for pair in rows.chunks(10).collect::<Vec<_>>().windows(2) {
        assert!(
            pair[1][0][9] <= pair[0][0][9] * (1.0 + 1e-12),
            "L rose at t = {}",
            pair[1][0][0]
        );
    }

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let stdout: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json, stdout, "the summary file and stdout agree");
    assert_eq!(json["t_end"], 300.0);
    assert!(json["converged_at"].as_f64().unwrap() < 300.0);
    assert!(json["min_obstacle_clearance"].as_f64().unwrap() > 0.0);
    assert!(json["min_boid_clearance"].as_f64().unwrap() > 0.0);
    assert!(json["max_abs_v"].as_f64().unwrap() < 3.0);
    assert!(json["max_abs_omega"].as_f64().unwrap() < 21.428);
    assert_eq!(json["max_L_increase"], 0.0);
    assert!(json["final_formation_error"].as_f64().unwrap() < 0.5);
    assert!(json["final_leader_distance"].as_f64().unwrap() < 0.5);
    let sides: Vec<&str> = json["passages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["side"].as_str().unwrap())
        .collect();
    assert_eq!(sides.len(), 10);
    for side in ["left", "right", "gap"] {
        assert!(sides.contains(&side), "{sides:?}");
    }
    assert!(json["error"].is_null());
    // No temporary files left beside the outputs.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn a_run_that_leaves_the_domain_stops_with_a_message_and_keeps_its_rows() {
    // A boid aimed at an obstacle at nearly full speed with almost no repulsion
    // and a huge attraction across it: no step can stay inside D(L).
    let scenario = common::DOOMED_SCENARIO;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("doomed.toml");
    std::fs::write(&path, scenario).unwrap();
    let csv = dir.path().join("traj.csv");
    let summary = dir.path().join("summary.json");
    let output = flockfield()
        .arg("simulate")
        .arg(&path)
        .args(["--t-end", "10", "--sample-dt", "0.01"])
        .arg("--out")
        .arg(&csv)
        .arg("--summary")
        .arg(&summary)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{stderr}");
    assert!(
        stderr.contains("the simulation stopped at t = "),
        "{stderr}"
    );
    assert!(stderr.contains("inside the domain of L"), "{stderr}");
    assert!(stderr.contains("boid 1"), "{stderr}");
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert!(rows > 1, "the rows written before the stop are kept");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert!(json["error"].as_str().unwrap().contains("boid 1"));
    assert!(json["t_end"].as_f64().unwrap() < 10.0);
}

#[test]
fn bad_input_gives_clear_errors() {
    let output = flockfield()
        .args(["simulate", "no-such-scenario.toml"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("no-such-scenario.toml: cannot read"),
        "{stderr}"
    );

    let output = flockfield()
        .args(["simulate", "arrowhead", "--t-end", "-1"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--t-end is -1"));

    let output = flockfield()
        .args(["simulate", "arrowhead", "--rtol", "0"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--rtol is 0"));

    let output = flockfield()
        .args(["simulate", "arrowhead", "--atol", "0"])
        .output()
        .unwrap();
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("--atol is 0; it must be a finite number > 0"),
        "{stderr}"
    );
}

#[test]
fn atol_overrides_the_files_absolute_tolerance_beside_rtol() {
    use flockfield::simulate::{SimulateOptions, run};
    let scenario = common::builtin("arrowhead");
    let steps = |rtol: Option<f64>, atol: Option<f64>| {
        let options = SimulateOptions {
            t_end_secs: 20.0,
            sample_dt_secs: 20.0,
            rtol,
            atol,
            ..SimulateOptions::default()
        };
        run(&scenario, &options, |_| {}).unwrap().steps.accepted
    };
    let file = steps(None, None);
    let tight_rtol = steps(Some(1e-10), None);
    let both = steps(Some(1e-10), Some(1e-10));
    let looser_atol = steps(Some(1e-10), Some(1e-6));
    assert!(tight_rtol > file, "{tight_rtol} vs {file}");
    // The file's atol 1e-9 limited the rtol 1e-10 run: 1e-10 takes more steps.
    assert!(both > tight_rtol, "{both} vs {tight_rtol}");
    assert!(looser_atol < tight_rtol, "{looser_atol} vs {tight_rtol}");
}

#[test]
fn log_run_reports_the_stall() {
    let output = flockfield()
        .args(["simulate", "arrowhead-log", "--t-end", "60"])
        .output()
        .unwrap();
    common::assert_success(&output);
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["method"], "rodas4");
    assert!(json["converged_at"].is_null());
    assert!(
        json["passages"]
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p["side"] == "did_not_pass")
    );
}

/// `check-invariants --scenario` takes several names after one flag, and
/// refuses the random runs' options beside it rather than ignoring them.
#[test]
fn check_invariants_checks_every_named_scenario_and_refuses_random_options_beside_them() {
    let output = flockfield()
        .args([
            "check-invariants",
            "--scenario",
            "arrowhead",
            "circular",
            "--horizon",
            "5",
        ])
        .output()
        .unwrap();
    common::assert_success(&output);
    // One line a run on stderr (progress), the tally on stdout.
    let runs = String::from_utf8_lossy(&output.stderr);
    assert!(runs.contains("arrowhead: 10 boids"), "{runs}");
    assert!(runs.contains("circular: 10 boids"), "{runs}");
    let tally = String::from_utf8_lossy(&output.stdout);
    assert!(tally.contains("2 scenarios"), "{tally}");
    let refused = flockfield()
        .args([
            "check-invariants",
            "--scenario",
            "arrowhead",
            "--count",
            "3",
        ])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.contains("--count"), "{stderr}");
}

/// The CSV carries a scenario's extra states after the paper's columns —
/// the formation heading ψ, the clock τ of moving obstacles, the slide's
/// progress s — so that L can be recomputed from the CSV alone: every row's
/// state, evaluated again, gives the row's L bit for bit.
#[test]
fn the_csv_carries_the_extra_states_so_l_can_be_recomputed_from_it() {
    use flockfield::sim::potential::{Workspace, evaluate};
    use flockfield::simulate::CSV_HEADER;
    let dir = tempfile::tempdir().unwrap();
    for (name, extras) in [
        ("turn-slide", ",psi,s"),
        ("crossing", ",tau"),
        ("arrowhead", ""),
    ] {
        let csv = dir.path().join(format!("{name}.csv"));
        let output = flockfield()
            .args([
                "simulate",
                name,
                "--t-end",
                "30",
                "--sample-dt",
                "7.5",
                "--out",
            ])
            .arg(&csv)
            .output()
            .unwrap();
        common::assert_success(&output);
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), format!("{CSV_HEADER}{extras}"));
        let model = common::builtin(name).model;
        let n = model.boid_count;
        let rows: Vec<Vec<f64>> = lines
            .map(|line| line.split(',').map(|cell| cell.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 5 * n, "{name}: t = 0, 7.5, …, 30");
        let mut ws = Workspace::new(n);
        for sample in rows.chunks_exact(n) {
            // x, y, θ, v, ω of every boid, then the extra states (the same on every row).
            let mut state: Vec<f64> = sample.iter().flat_map(|row| row[2..7].to_vec()).collect();
            state.extend_from_slice(&sample[0][10..]);
            evaluate(&model, &state, &mut ws).unwrap();
            assert_eq!(ws.lyapunov, sample[0][9], "{name} at t = {}", sample[0][0]);
        }
    }
}

/// `flockfield … | head` ends quietly: a stdout closed by its reader is the
/// end of the output, not a panic.
#[test]
fn a_closed_stdout_ends_a_command_quietly() {
    use std::process::Stdio;
    for args in [
        &["scenarios"][..],
        &["simulate", "arrowhead", "--t-end", "1"],
    ] {
        let mut child = flockfield()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The reader is gone before the command writes a byte.
        drop(child.stdout.take());
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(!stderr.contains("Broken pipe"), "{args:?}: {stderr}");
    }
}

#[test]
fn the_vector_builds_give_the_baseline_csv_and_summary_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    for (name, t_end) in [
        ("arrowhead", "300"),
        ("swarm-100", "100"),
        ("swarm-1000", "3"),
    ] {
        let mut outputs = Vec::new();
        for kernel in ["baseline", "detected"] {
            let csv = dir.path().join(format!("{name}-{kernel}.csv"));
            let mut command = flockfield();
            command
                .args(["simulate", name, "--t-end", t_end, "--out"])
                .arg(&csv);
            if kernel == "baseline" {
                command.env("FLOCKFIELD_PAIR_KERNEL", "baseline");
            } else {
                command.env_remove("FLOCKFIELD_PAIR_KERNEL");
            }
            let output = command.output().unwrap();
            assert!(output.status.success(), "{name} {kernel}");
            outputs.push((std::fs::read(&csv).unwrap(), output.stdout));
        }
        assert!(outputs[0].0 == outputs[1].0, "{name}: the CSVs differ");
        assert!(outputs[0].1 == outputs[1].1, "{name}: the summaries differ");
    }
}
