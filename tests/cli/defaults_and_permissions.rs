//! defaults follow the flock's size wherever they are made, and
//! every written file gets a normally created file's permissions.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::path::Path;

use flockfield::config;
use flockfield::sim::params::Obstacle;

/// A scenario file with `n` boids in a column and no gains at all (every default).
fn scenario_without_gains(n: usize) -> String {
    let boids: Vec<String> = (0..n)
        .map(|i| format!("{{ x = {}, y = 24.0 }}", 8.0 - 3.0 * i as f64))
        .collect();
    format!(
        "[scene]\nname = \"n{n}\"\nboids = [{}]\n\n[params.formation]\npreset = \"column\"\n",
        boids.join(", ")
    )
}

#[test]
fn the_default_delta_follows_the_flock_size() {
    for n in [1, 2, 10, 37] {
        let valid = config::parse(&scenario_without_gains(n), Path::new("n.toml"))
            .unwrap_or_else(|error| panic!("{n} boids: {error}"));
        let model = &valid.model;
        assert_eq!(model.delta1.len(), n);
        assert_eq!(model.delta1[0], 3.0, "{n} boids: the leader's δ1");
        assert!(model.delta1[1..].iter().all(|&d| d == 2.0), "{n} boids");
        assert_eq!(model.delta2, model.delta1, "{n} boids");
    }
}

#[test]
fn generate_writes_a_valid_flock_of_any_size() {
    let dir = tempfile::tempdir().unwrap();
    for n in [1, 2, 37] {
        let path = dir.path().join(format!("g{n}.toml"));
        let output = common::flockfield()
            .args(["generate", "--boids", &n.to_string(), "--out"])
            .arg(&path)
            .output()
            .unwrap();
        common::assert_success(&output);
        let valid = config::load(&path).unwrap();
        assert_eq!(valid.model.boid_count, n);
    }
}

#[test]
fn adding_and_removing_obstacles_keeps_the_default_gains_valid() {
    let valid = common::builtin("arrowhead");
    let mut params = valid.scenario.params.clone();
    params.obstacles.push(Obstacle::fixed(40.0, 35.0, 1.0));
    let model = params.validate(10).unwrap();
    assert_eq!(model.alpha.len(), 10 * 3, "α covers the new obstacle");
    params.obstacles.clear();
    let model = params.validate(10).unwrap();
    assert!(model.alpha.is_empty());
}

/// The mode a file created the ordinary way gets here (0666 less the umask).
#[cfg(unix)]
fn normal_mode(dir: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt as _;
    let probe = dir.join("probe");
    std::fs::write(&probe, b"").unwrap();
    std::fs::metadata(&probe).unwrap().permissions().mode() & 0o777
}

#[cfg(unix)]
fn mode_of(path: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::metadata(path).unwrap().permissions().mode() & 0o777
}

#[cfg(unix)]
#[test]
fn written_files_are_not_private() {
    let dir = tempfile::tempdir().unwrap();
    let expected = normal_mode(dir.path());
    assert_ne!(expected, 0o600, "this test needs a umask that is not 077");
    // Save.
    let saved = dir.path().join("saved.toml");
    config::save(&common::builtin("arrowhead").scenario, &saved).unwrap();
    assert_eq!(mode_of(&saved), expected, "save");
    // simulate's CSV and summary.
    let (csv, summary) = (dir.path().join("t.csv"), dir.path().join("s.json"));
    let output = common::flockfield()
        .args(["simulate", "arrowhead", "--t-end", "1", "--out"])
        .arg(&csv)
        .arg("--summary")
        .arg(&summary)
        .output()
        .unwrap();
    common::assert_success(&output);
    assert_eq!(mode_of(&csv), expected, "simulate --out");
    assert_eq!(mode_of(&summary), expected, "simulate --summary");
    // A PNG.
    let png = dir.path().join("frame.png");
    flockfield::io::png::write_rgba(&png, 2, 1, &[0; 8]).unwrap();
    assert_eq!(mode_of(&png), expected, "PNG");
}
