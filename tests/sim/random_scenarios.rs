//! random scenarios from a seed (`generate --random`), the
//! same file for the same seed, every start inside the domain of L.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use std::process::Command;

use flockfield::config;

fn generate(dir: &std::path::Path, name: &str, args: &[&str]) -> std::path::PathBuf {
    let out = dir.join(name);
    let status = Command::new(env!("CARGO_BIN_EXE_flockfield"))
        .args(["generate", "--random", "--out"])
        .arg(&out)
        .args(args)
        .status()
        .unwrap();
    assert!(status.success());
    out
}

#[test]
fn generate_random_writes_the_same_loadable_file_for_the_same_seed() {
    let dir = tempfile::tempdir().unwrap();
    let a = generate(dir.path(), "a.toml", &["--seed", "17"]);
    let b = generate(dir.path(), "b.toml", &["--seed", "17"]);
    let c = generate(dir.path(), "c.toml", &["--seed", "18"]);
    let text = std::fs::read_to_string(&a).unwrap();
    assert_eq!(text, std::fs::read_to_string(&b).unwrap());
    assert_ne!(text, std::fs::read_to_string(&c).unwrap());
    // It loads like any scenario and starts inside the domain of L.
    let valid = config::load(&a).unwrap();
    valid.model.check_domain(&valid.initial_state).unwrap();
    // The sizes asked for.
    let sized = generate(
        dir.path(),
        "sized.toml",
        &[
            "--seed",
            "3",
            "--boids",
            "50",
            "--obstacles",
            "10",
            "--walls",
            "2",
        ],
    );
    let valid = config::load(&sized).unwrap();
    assert_eq!(valid.model.boid_count, 50);
    assert_eq!(valid.model.obstacle_count(), 10);
    assert_eq!(valid.model.wall_count(), 2);
    // Without --random, --boids is still required.
    let output = Command::new(env!("CARGO_BIN_EXE_flockfield"))
        .args(["generate", "--out"])
        .arg(dir.path().join("x.toml"))
        .output()
        .unwrap();
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--boids"));
}
