//! the paper's figures in one command (`flockfield figures`).
#![allow(clippy::unwrap_used)]

use crate::common;

use std::collections::HashMap;
use std::path::Path;

use crate::common::{Kind, assert_snapshot, builtin, flockfield};
use flockfield::figures::{self, FiguresOptions, draw, signals::Signals, trajectories};

/// The CSV of `simulate --out`: (t, boid) → the row's numbers
/// (x, y, θ, v, ω, σ, η, L), keyed by the exact bits of t.
fn simulate_rows(
    scenario: &str,
    t_end: f64,
    sample_dt: Option<f64>,
    dir: &Path,
) -> HashMap<(u64, usize), [f64; 8]> {
    let csv = dir.join("traj.csv");
    let output = flockfield()
        .args(["simulate", scenario, "--t-end", &t_end.to_string()])
        .args(
            sample_dt
                .map(|dt| ["--sample-dt".to_owned(), dt.to_string()])
                .into_iter()
                .flatten(),
        )
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    let text = std::fs::read_to_string(&csv)
        .unwrap_or_else(|error| panic!("{error}: {}", String::from_utf8_lossy(&output.stderr)));
    let mut rows = HashMap::new();
    for line in text.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let t: f64 = fields[0].parse().unwrap();
        let boid: usize = fields[1].parse().unwrap();
        let mut values = [0.0; 8];
        for (value, field) in values.iter_mut().zip(&fields[2..]) {
            *value = field.parse().unwrap();
        }
        rows.insert((t.to_bits(), boid), values);
    }
    rows
}

#[test]
fn the_plotted_series_are_the_samples_of_simulate_out() {
    let dir = tempfile::tempdir().unwrap();
    // `simulate`'s default sample step on both sides: figures' default is it.
    let rows = simulate_rows("arrowhead", 60.0, None, dir.path());
    let sample_dt = FiguresOptions::default().sample_dt_secs;
    let recording = figures::record(&builtin("arrowhead"), 60.0, sample_dt).unwrap();
    assert_eq!(recording.samples.len(), 601);
    assert_eq!(rows.len(), 601 * 10, "every sample has a CSV row per boid");
    let signals = Signals::of(&recording, 3, 900, None);
    // Each chart's lines, and which CSV column (of which boid) each one plots.
    let leader = 1;
    let follower = 4;
    let checks: [(usize, usize, usize, usize); 9] = [
        (0, 0, leader, 2),   // (a) θ of the leader
        (0, 1, follower, 2), // (a) θ of boid 4
        (1, 0, leader, 5),   // (b) σ of the leader
        (1, 1, leader, 6),   // (b) η of the leader
        (2, 0, leader, 7),   // (c) L
        (3, 0, follower, 3), // (d) v of boid 4
        (3, 1, follower, 4), // (d) ω of boid 4
        (4, 0, follower, 5), // (e) σ of boid 4
        (4, 1, follower, 6), // (e) η of boid 4
    ];
    for (chart, line, boid, column) in checks {
        let plotted = &signals.charts[chart].lines[line];
        assert_eq!(plotted.points.len(), 601, "{}: every sample", plotted.name);
        for (t, value) in &plotted.points {
            let row = rows
                .get(&(t.to_bits(), boid))
                .unwrap_or_else(|| panic!("no CSV row at t = {t} for boid {boid}"));
            assert_eq!(
                *value, row[column],
                "{} at t = {t}: plotted {value}, simulate --out {}",
                plotted.name, row[column]
            );
        }
    }
    // (a) also draws the leader's final orientation (Table 1: t_13 = 0 throughout).
    let target = &signals.charts[0].lines[2];
    assert_eq!(target.name, "leader's t_13");
    assert_eq!(target.points.len(), 601);
    assert!(target.points.iter().all(|(_, value)| *value == 0.0));
    // The panels are samples too: their boids are the CSV's rows at their times.
    for (sample, caption) in figures::panels(&recording, None) {
        let shown = &recording.samples[sample];
        for (index, boid) in shown.boids.iter().enumerate() {
            let row = rows.get(&(shown.t.to_bits(), index + 1)).unwrap();
            assert_eq!([boid.x, boid.y], [row[0], row[1]], "{caption}");
        }
    }
}

#[test]
fn the_panels_are_the_summary_moments() {
    let dir = tempfile::tempdir().unwrap();
    let summary_path = dir.path().join("summary.json");
    let output = flockfield()
        .args(["simulate", "arrowhead", "--t-end", "300", "--summary"])
        .arg(&summary_path)
        .output()
        .unwrap();
    common::assert_success(&output);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary_path).unwrap()).unwrap();
    let moment = |name: &str| json["moments"][name].as_f64().unwrap();
    let recording = figures::record(&builtin("arrowhead"), 300.0, 0.1).unwrap();
    let panels = figures::panels(&recording, None);
    assert_eq!(panels.len(), 6, "{panels:?}");
    let time = |k: usize| recording.samples[panels[k].0].t;
    let near = |t: f64, moment: f64| (t - moment).abs() <= 0.05 + 1e-9;
    assert_eq!(time(0), 0.0);
    assert!(panels[0].1.ends_with("start"), "{}", panels[0].1);
    assert!(near(time(1), moment("split_at")), "{panels:?}");
    assert!(panels[1].1.ends_with("split"));
    let mid = 0.5 * (moment("split_at") + moment("passed_at"));
    assert!(near(time(2), mid) && panels[2].1.ends_with("mid-passage"));
    // The arrowhead splits before it ever comes within the tolerance: it has
    // no "formed", its first formation is its rejoin.
    assert!(json["moments"]["formed_at"].is_null(), "{json}");
    assert!(near(time(3), moment("rejoined_at")));
    assert!(panels[3].1.ends_with("rejoined"), "{}", panels[3].1);
    assert!(near(time(4), moment("arrived_at")) && panels[4].1.ends_with("arrived"));
    assert_eq!(time(5), 300.0);
    assert!(panels[5].1.ends_with("end"));
    // --at gives the times asked for, in order, each the nearest sample.
    let asked = figures::panels(&recording, Some(&[100.0, 12.34, 0.0]));
    let times: Vec<f64> = asked.iter().map(|(s, _)| recording.samples[*s].t).collect();
    let expected = [0.0, 12.3, 100.0];
    assert!(
        times
            .iter()
            .zip(expected)
            .all(|(t, e)| (t - e).abs() < 1e-9),
        "{times:?}"
    );
}

/// A handover is a panel (before the arrival, which it outranks); without
/// obstacles the spare panels go to the action before the arrival, not to
/// the parking after it.
#[test]
fn events_are_panels_and_spare_panels_go_to_the_action() {
    let handover = figures::record(&builtin("handover"), 300.0, 0.1).unwrap();
    let captions: Vec<String> = figures::panels(&handover, None)
        .into_iter()
        .map(|(_, caption)| caption)
        .collect();
    assert_eq!(captions.len(), 6);
    assert_eq!(captions[4], "(e) t = 200.0 s · handover", "{captions:?}");
    assert!(
        !captions.iter().any(|c| c.contains("arrived")),
        "{captions:?}"
    );

    let merge = figures::record(&builtin("lane-merge"), 300.0, 0.1).unwrap();
    let arrived = merge.summary.moments.arrived_at.unwrap();
    let chosen = figures::panels(&merge, None);
    let times: Vec<f64> = chosen.iter().map(|(s, _)| merge.samples[*s].t).collect();
    assert_eq!(times.len(), 6, "{chosen:?}");
    assert!(chosen[0].1.ends_with("start, formed"), "{chosen:?}");
    assert!(chosen[4].1.ends_with("arrived") && (times[4] - arrived).abs() < 0.051);
    assert!(
        times[1..4].iter().all(|t| *t > 0.0 && *t < arrived),
        "the fillers lie in the merge, before the arrival at {arrived}: {times:?}"
    );
    assert_eq!(times[5], 300.0);
}

/// The two figures of `arrowhead` at a small size.
#[test]
fn golden_figures_of_arrowhead() {
    let recording = figures::record(&builtin("arrowhead"), 300.0, 0.1).unwrap();
    let chosen = figures::panels(&recording, None);
    let figure = trajectories::Trajectories {
        title: "arrowhead".to_owned(),
        note: None,
        warning: false,
        panels: chosen
            .iter()
            .map(|(sample, caption)| trajectories::Panel {
                recording: &recording,
                sample: *sample,
                caption: caption.clone(),
            })
            .collect(),
        columns: 3,
        width: 768,
        bounds: trajectories::Bounds::of(&[&recording]),
    };
    let (width, height, pixels) = draw::rasterize(&figure).unwrap();
    assert_snapshot(
        "figure_trajectories",
        [width, height],
        &pixels,
        Kind::Figure,
    );
    let signals = Signals::of(&recording, 3, 768, None);
    let (width, height, pixels) = draw::rasterize(&signals).unwrap();
    assert_snapshot("figure_signals", [width, height], &pixels, Kind::Figure);
}

/// Where a final heading is not 0 the headings chart draws the other parking
/// mode's run dashed beside the scenario's own: park-sideways' paper run ends
/// facing the way it came (≈ −0.07), the slide's on its t_i3 = π/2; the
/// paper's scenarios (every t_i3 = 0) get no second run.
#[test]
fn the_headings_chart_draws_both_parking_modes_where_a_final_heading_is_set() {
    let options = FiguresOptions::default();
    let (recording, comparison) =
        figures::record_both_parkings(&builtin("park-sideways"), &options).unwrap();
    let comparison = comparison.expect("park-sideways sets t_i3 = π/2");
    let mut signals = Signals::of(&recording, 3, 900, None);
    signals.compare_parking(&comparison);
    let chart = &signals.charts[0];
    assert_eq!(chart.title, "(a) headings: paper parking, slide dashed");
    let end = |name: &str| {
        let line = chart.lines.iter().find(|line| line.name == name).unwrap();
        assert_eq!(line.points.len(), 3001, "{name}: every sample");
        line.points.last().unwrap().1
    };
    let quarter = std::f64::consts::FRAC_PI_2;
    let off = |theta: f64| flockfield::simulate::heading_error(theta, quarter).abs();
    for boid in ["boid 1 (leader)", "boid 4"] {
        assert!(
            off(end(boid)) > 1.5,
            "{boid}: the paper's run ends {}",
            end(boid)
        );
    }
    for boid in ["boid 1, slide", "boid 4, slide"] {
        assert!(
            off(end(boid)) < 0.01,
            "{boid}: the slide's run ends {}",
            end(boid)
        );
    }
    let dashed: Vec<_> = chart.lines.iter().filter_map(|line| line.dashed).collect();
    assert_eq!(
        dashed,
        [0, 1],
        "each dashed line in its solid line's colour"
    );
    // The image draws them (the dashes change the chart's pixels).
    let (_, _, plain) = draw::rasterize(&Signals::of(&recording, 3, 900, None)).unwrap();
    let (_, _, both) = draw::rasterize(&signals).unwrap();
    assert_ne!(plain, both);

    let paper = builtin("arrowhead");
    let none = figures::record::parking_comparison(&paper, 10.0, 0.1).unwrap();
    assert!(none.is_none(), "every t_i3 = 0: no second run");
}

fn png_size(path: &Path) -> (u32, u32) {
    let (width, height, _) = common::read_png(path);
    (width, height)
}

#[test]
fn figures_writes_png_or_svg_and_summary_md() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let output = flockfield()
        .args([
            "figures",
            "arrowhead",
            "--t-end",
            "60",
            "--width",
            "900",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    common::assert_success(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("(b) t = 12.4 s · split"), "{stdout}");
    assert_eq!(png_size(&out.join("trajectories.png")).0, 900);
    assert_eq!(png_size(&out.join("signals.png")).0, 900);
    let markdown = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(markdown.contains("| L(0) | 979.9589 |"), "{markdown}");
    assert!(markdown.contains("| split at | 12.40711 s |"), "{markdown}");
    assert!(markdown.contains("## Passages"));

    let svg_out = dir.path().join("svg");
    let output = flockfield()
        .args([
            "figures",
            "arrowhead",
            "--t-end",
            "60",
            "--format",
            "svg",
            "--out",
        ])
        .arg(&svg_out)
        .output()
        .unwrap();
    common::assert_success(&output);
    let svg = std::fs::read_to_string(svg_out.join("trajectories.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
    assert!(
        svg.contains("<text") && svg.contains("split"),
        "text stays text"
    );
    assert!(svg.trim_end().ends_with("</svg>"));
    let signals = std::fs::read_to_string(svg_out.join("signals.svg")).unwrap();
    assert!(signals.contains("Lyapunov function") && signals.contains("<polyline"));
    let leftovers: Vec<_> = std::fs::read_dir(&svg_out)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.contains(".part") || name.contains("write-check"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn figures_paper_makes_the_four_scenarios_and_the_comparison() {
    let dir = tempfile::tempdir().unwrap();
    let output = flockfield()
        .args(["figures", "--paper", "--width", "900", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_success(&output);
    for name in figures::PAPER_SCENARIOS {
        for file in ["trajectories.png", "signals.png", "summary.md"] {
            assert!(dir.path().join(name).join(file).is_file(), "{name}/{file}");
        }
    }
    let (width, height) = png_size(&dir.path().join("log-vs-quadratic.png"));
    assert_eq!(width, 6 * 330, "six columns");
    assert!(height > 4 * 100, "four rows: {height}");
    // The finding the comparison shows: same gains, same times; the printed
    // log form stalls before the disks (x = 25), the quadratic reaches x = 50.
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("log-vs-quadratic.png"), "{stdout}");
    for (log, quadratic) in [("arrowhead-log", "arrowhead"), ("circular-log", "circular")] {
        let reach = |name: &str| {
            let recording = figures::record(&builtin(name), 300.0, 0.1).unwrap();
            recording
                .samples
                .iter()
                .map(|s| s.boids[s.leader].x)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        assert!(reach(log) < 12.0, "{log}");
        assert!(reach(quadratic) > 49.0, "{quadratic}");
    }
}

#[test]
fn a_run_that_stops_is_drawn_up_to_the_stop_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("doomed.toml");
    std::fs::write(&scenario, common::DOOMED_SCENARIO).unwrap();
    let out = dir.path().join("figs");
    let output = flockfield()
        .arg("figures")
        .arg(&scenario)
        .args(["--t-end", "10", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("the simulation stopped at t = 0.645943"),
        "{stderr}"
    );
    assert!(
        stderr.contains("the figures show the run up to then"),
        "{stderr}"
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains("stopped"));
    for file in ["trajectories.png", "signals.png"] {
        let (width, _) = png_size(&out.join(file));
        assert_eq!(width, 1800, "{file} is whole");
    }
    let markdown = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        markdown.contains("| stopped early | moving obstacle 1 (speed 12.000) runs into the flock")
            && markdown.contains("; at t = 0.645943 s no step"),
        "{markdown}"
    );

    let valid = flockfield::config::parse(common::DOOMED_SCENARIO, &scenario).unwrap();
    let recording = figures::record(&valid, 10.0, 0.1).unwrap();
    let note = figures::stop_note(&recording).unwrap();
    assert!(note.starts_with("The run stopped at t = 0.646 s"), "{note}");
    assert!(
        note.contains("moving obstacle 1 (speed 12.000) runs into the flock"),
        "{note}"
    );
    let panels = figures::panels(&recording, None);
    assert!(panels.last().unwrap().1.ends_with("stopped"), "{panels:?}");
    assert_eq!(
        recording.samples[panels.last().unwrap().0].t,
        recording.end_secs()
    );
    // The target at x = 1e6 is left out of the panels' bounds.
    let bounds = trajectories::Bounds::of(&[&recording]);
    assert!(bounds.x[1] < 20.0, "{bounds:?}");
}

#[test]
fn bad_input_gives_a_clear_message_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let run = |args: &[&str]| {
        let output = flockfield()
            .arg("figures")
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(!output.status.success());
        String::from_utf8_lossy(&output.stderr).into_owned()
    };
    for (args, message) in [
        (
            &["arrowhead", "--format", "jpg"][..],
            "unknown --format `jpg`: use png or svg",
        ),
        (
            &["arrowhead", "--at", "0,400"],
            "--at 400: every time must lie in 0..=300",
        ),
        (
            &["arrowhead", "--follower", "11"],
            "--follower 11: the scenario has boids 1 to 10",
        ),
        (
            &["arrowhead", "--width", "20"],
            "--width is 20; give 300 to 8000 pixels",
        ),
        (&["arrowhead", "--t-end", "-1"], "--t-end is -1"),
        (&["--paper", "--at", "1"], "leave out --at and --follower"),
    ] {
        let stderr = run(args);
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
    assert!(
        !out.exists(),
        "every refusal comes before any file or folder"
    );

    // An --out that cannot be a folder, or that cannot be written.
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    for (target, message) in [
        (file.join("sub"), "a-file/sub: cannot write"),
        ("/proc/self".into(), "/proc/self: cannot write"),
    ] {
        let output = flockfield()
            .args(["figures", "arrowhead", "--out"])
            .arg(&target)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success());
        assert!(stderr.contains(message), "{stderr}");
    }
}
