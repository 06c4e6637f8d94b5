//! Files are never lost: `simulate`, `render`, `sweep` and the
//! scenario writer (`generate`, the panel's save) writing to a full disk, a
//! directory that cannot be written, or a path that is a directory: a clear
//! message, a non-zero exit, nothing half-written under the final name and
//! nothing already there overwritten.
//!
//! The full disk is `ulimit -f` (writes past it fail with EFBIG, as a full disk
//! fails with ENOSPC, through the same path; SIGXFSZ is ignored so the write
//! returns the error). The unwritable directory is under /proc, which refuses
//! new files even to root (CI runs as root, where permission bits do not stop
//! a write).
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::Output;

/// Runs flockfield with `args` in `dir`, its file size limited to `limit_kb` KiB.
fn run_limited(dir: &Path, limit_kb: Option<u32>, args: &[&str]) -> Output {
    let binary = env!("CARGO_BIN_EXE_flockfield");
    let limit = limit_kb.map_or(String::new(), |kb| format!("ulimit -f {kb}; "));
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let xdg = dir.join("xdg");
    std::fs::create_dir_all(&xdg).ok();
    std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; {limit}exec '{binary}' {}",
            quoted.join(" ")
        ))
        .current_dir(dir)
        .env_remove("DISPLAY")
        .env("XDG_RUNTIME_DIR", &xdg)
        .output()
        .unwrap()
}

/// The names in `dir` (sorted), the xdg helper left out.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name != "xdg")
        .collect();
    names.sort();
    names
}

fn assert_refused(output: &Output, expected: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    for part in expected {
        assert!(stderr.contains(part), "expected {part:?} in: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn a_full_disk_keeps_the_file_already_there_and_leaves_no_part_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for name in ["run.csv", "run.json", "s.toml", "movie.gif"] {
        std::fs::write(d.join(name), "keep me").unwrap();
    }
    let before = names(d);
    for args in [
        &["simulate", "arrowhead", "--t-end", "20", "--out", "run.csv"][..],
        &[
            "simulate",
            "arrowhead",
            "--t-end",
            "20",
            "--summary",
            "run.json",
            "--sample-dt",
            "0.001",
        ][..],
        &[
            "generate", "--random", "--seed", "3", "--boids", "40", "--out", "s.toml",
        ][..],
        &[
            "render",
            "arrowhead",
            "--t-end",
            "2",
            "--size",
            "160x90",
            "--gif",
            "movie.gif",
        ][..],
    ] {
        let output = run_limited(d, Some(1), args);
        assert_refused(&output, &["disk is full"]);
        assert_eq!(names(d), before, "{args:?} left a file behind");
        for name in ["run.csv", "run.json", "s.toml", "movie.gif"] {
            assert_eq!(
                std::fs::read_to_string(d.join(name)).unwrap(),
                "keep me",
                "{args:?}"
            );
        }
    }
    // Frames into a directory: the ones written are whole; none is half-written.
    let output = run_limited(
        d,
        Some(64),
        &[
            "render",
            "arrowhead",
            "--t-end",
            "30",
            "--size",
            "320x180",
            "--out",
            "frames",
        ],
    );
    assert_refused(&output, &["disk is full"]);
    for name in names(&d.join("frames")) {
        assert!(!name.starts_with('.'), "a temporary file was left: {name}");
        if name.ends_with(".png") {
            let image = image::open(d.join("frames").join(&name));
            assert!(image.is_ok(), "{name} is not a whole PNG");
        }
    }
}

#[test]
fn a_path_that_is_a_directory_is_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("taken")).unwrap();
    std::fs::write(d.join("taken").join("inside.txt"), "keep me").unwrap();
    for args in [
        &["simulate", "arrowhead", "--t-end", "1", "--out", "taken"][..],
        &[
            "simulate",
            "arrowhead",
            "--t-end",
            "1",
            "--summary",
            "taken",
        ][..],
        &["generate", "--boids", "3", "--out", "taken"][..],
        &[
            "render",
            "arrowhead",
            "--t-end",
            "0.2",
            "--size",
            "64x36",
            "--gif",
            "taken",
        ][..],
    ] {
        let output = run_limited(d, None, args);
        assert_refused(&output, &["taken", "is a directory"]);
        assert_eq!(
            names(&d.join("taken")),
            vec!["inside.txt".to_owned()],
            "{args:?}"
        );
    }
}

#[test]
fn a_directory_that_cannot_be_written_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for args in [
        &[
            "simulate",
            "arrowhead",
            "--t-end",
            "1",
            "--out",
            "/proc/self/run.csv",
        ][..],
        &["generate", "--boids", "3", "--out", "/proc/self/s.toml"][..],
        &[
            "render",
            "arrowhead",
            "--t-end",
            "0.2",
            "--size",
            "64x36",
            "--out",
            "/proc/self/frames",
        ][..],
        &[
            "sweep",
            "arrowhead",
            "--vary",
            "gains.alpha=0.3:1:2",
            "--t-end",
            "1",
            "--out",
            "/proc/self/sweep",
        ][..],
    ] {
        let output = run_limited(d, None, args);
        assert_refused(&output, &["/proc/self/"]);
        assert!(!Path::new("/proc/self/run.csv").exists());
    }
    assert!(names(d).is_empty(), "{:?}", names(d));
}

#[test]
fn a_sweep_on_a_full_disk_is_refused_without_a_sweep_csv_or_a_part_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let output = run_limited(
        d,
        Some(1),
        &[
            "sweep",
            "arrowhead",
            "--vary",
            "gains.alpha=0.3:1:4",
            "--t-end",
            "5",
            "--out",
            "sweep",
        ],
    );
    assert_refused(&output, &["disk is full"]);
    let written = names(&d.join("sweep"));
    assert!(!written.contains(&"sweep.csv".to_owned()), "{written:?}");
    assert!(written.iter().all(|n| !n.starts_with('.')), "{written:?}");
}

/// Bug: `simulate --out /dev/null`, run as root, renamed its temporary file
/// over /dev/null and left a regular file there (every later write to
/// /dev/null then filled it, and every read of it returned CSV). A device,
/// pipe or socket is refused now; a FIFO stands in for the device here.
#[test]
fn bug_out_dev_null_replaced_the_device_with_a_regular_file() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let error = flockfield::io::write_atomically(&fifo, b"x").unwrap_err();
    assert!(error.to_string().contains("not a regular file"), "{error}");
    let output = run_limited(
        dir.path(),
        None,
        &[
            "simulate",
            "arrowhead",
            "--t-end",
            "1",
            "--out",
            fifo.to_str().unwrap(),
        ],
    );
    assert_refused(&output, &["not a regular file"]);
    assert!(
        std::fs::metadata(&fifo).unwrap().file_type().is_fifo(),
        "the FIFO was replaced"
    );
    assert_eq!(names(dir.path()), vec!["pipe".to_owned()]);
}
