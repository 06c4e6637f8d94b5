//! Fuzzing the scenario loader and the command line: malformed, huge and random inputs are refused with a message, never a panic or a hang.
//!
//! Two mutation fuzzers driven by a seeded `fastrand` generator, run in the
//! test suite rather than as `cargo fuzz` targets: those would rebuild the
//! whole dependency tree (wgpu, egui, winit) instrumented, under nightly
//! features, a second cold build that CI cannot afford, and their inputs
//! could not be checked by the same `cargo test` a user runs. These are
//! structure-aware instead: they mutate the shipped scenarios (truncation, byte
//! flips, lines deleted, doubled or swapped, numbers replaced by 1e308, -0.0,
//! nan, inf, 10⁶ …, keys renamed, tables nested deep) and build argument
//! vectors from every subcommand's flags and hostile values.
//!
//! - The loader fuzzer parses each input in-process: it must give a scenario
//!   or a `ConfigError` with a message, never a panic; a valid scenario must
//!   then start and take steps without a panic or a NaN. The input being tried
//!   is written to `target/fuzz-current.toml` first, so an abort (which no
//!   test can catch) leaves it behind.
//! - The command-line fuzzer runs the binary (an abort or a stack overflow
//!   kills only the child): it must exit 0, 1 or 2 with a message, within
//!   its time limit.
//!
//! `cargo test --test cli fuzz` runs a small budget (CI); for a long run,
//! `FLOCKFIELD_FUZZ_SECS=1800 FLOCKFIELD_FUZZ_SEED=7 cargo test --test
//! cli fuzz -- --nocapture` runs each fuzzer that long and prints the
//! executions.
#![allow(clippy::unwrap_used, clippy::print_stdout)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use flockfield::config;
use flockfield::sim::Flock;

const SHIPPED: [&str; 11] = [
    include_str!("../../assets/scenarios/arrowhead.toml"),
    include_str!("../../assets/scenarios/arrowhead-log.toml"),
    include_str!("../../assets/scenarios/circular.toml"),
    include_str!("../../assets/scenarios/circular-log.toml"),
    include_str!("../../assets/scenarios/crossing.toml"),
    include_str!("../../assets/scenarios/handover.toml"),
    include_str!("../../assets/scenarios/lane-merge.toml"),
    include_str!("../../assets/scenarios/tunnel.toml"),
    include_str!("../../assets/scenarios/turn.toml"),
    include_str!("../../assets/scenarios/turn-fixed.toml"),
    include_str!("../../assets/scenarios/turn-leader.toml"),
];

/// Numbers no test author types.
const HOSTILE_NUMBERS: [&str; 24] = [
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "5e-324",
    "-0.0",
    "0.0",
    "0",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "1e6",
    "1000000",
    "-1",
    "18446744073709551616",
    "9223372036854775807",
    "-9223372036854775808",
    "1e-300",
    "0x7fffffff",
    "1_000",
    "\"3\"",
    "[]",
];

/// Keys the scenario format knows (and some it does not), for renames and insertions.
const KEYS: [&str; 24] = [
    "x",
    "y",
    "theta",
    "v",
    "omega",
    "radius",
    "spacing",
    "alpha",
    "beta",
    "gamma",
    "delta1",
    "v_max",
    "rho_min",
    "rtol",
    "atol",
    "max_step_secs",
    "leader",
    "at",
    "velocity",
    "orbit",
    "boids",
    "preset",
    "half_thickness",
    "bogus",
];

struct Budget {
    cases: u64,
    until: Option<Instant>,
}

impl Budget {
    /// `cases` by default; `FLOCKFIELD_FUZZ_SECS` seconds when set.
    fn new(cases: u64) -> Self {
        let secs = std::env::var("FLOCKFIELD_FUZZ_SECS")
            .ok()
            .and_then(|s| s.parse::<u64>().ok());
        Budget {
            cases: if secs.is_some() { u64::MAX } else { cases },
            until: secs.map(|s| Instant::now() + Duration::from_secs(s)),
        }
    }

    fn more(&self, done: u64) -> bool {
        done < self.cases && self.until.is_none_or(|until| Instant::now() < until)
    }
}

fn seed() -> u64 {
    std::env::var("FLOCKFIELD_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(15)
}

/// Byte offsets of the number tokens in `text`.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        if starts && !after_word {
            let start = i;
            i += 1;
            while i < bytes.len()
                && (bytes[i].is_ascii_digit() || matches!(bytes[i], b'.' | b'e' | b'E' | b'-'))
            {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// One mutation of `text`.
fn mutate(rng: &mut fastrand::Rng, text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match rng.u8(0..10) {
        // Truncated anywhere (at a char boundary).
        0 => {
            let mut cut = rng.usize(0..=text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_owned()
        }
        // A number replaced by a hostile one.
        1..=3 => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_owned();
            }
            let (start, end) = spans[rng.usize(0..spans.len())];
            let value = HOSTILE_NUMBERS[rng.usize(0..HOSTILE_NUMBERS.len())];
            format!("{}{value}{}", &text[..start], &text[end..])
        }
        // A line deleted, doubled or swapped with another.
        4 => {
            let mut lines = lines.clone();
            if !lines.is_empty() {
                let at = rng.usize(0..lines.len());
                match rng.u8(0..3) {
                    0 => {
                        lines.remove(at);
                    }
                    1 => lines.insert(at, lines[at]),
                    _ => {
                        let other = rng.usize(0..lines.len());
                        lines.swap(at, other);
                    }
                }
            }
            lines.join("\n")
        }
        // A key line inserted after a random line (perhaps into the wrong table).
        5 => {
            let mut lines: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            let key = KEYS[rng.usize(0..KEYS.len())];
            let value = HOSTILE_NUMBERS[rng.usize(0..HOSTILE_NUMBERS.len())];
            let at = rng.usize(0..=lines.len());
            lines.insert(at, format!("{key} = {value}"));
            lines.join("\n")
        }
        // A byte flipped (perhaps into invalid UTF-8, read lossily).
        6 => {
            let mut bytes = text.as_bytes().to_vec();
            if !bytes.is_empty() {
                let at = rng.usize(0..bytes.len());
                bytes[at] ^= 1 << rng.u8(0..8);
            }
            String::from_utf8_lossy(&bytes).into_owned()
        }
        // A value nested deep.
        7 => {
            let depth = rng.usize(1..20_000);
            let (open, close) = if rng.bool() {
                ("[", "]")
            } else {
                ("{a = ", "}")
            };
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_owned();
            }
            let (start, end) = spans[rng.usize(0..spans.len())];
            format!(
                "{}{}{}{}{}",
                &text[..start],
                open.repeat(depth),
                &text[start..end],
                close.repeat(depth),
                &text[end..]
            )
        }
        // A table header repeated or renamed.
        8 => {
            let headers: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].starts_with('['))
                .collect();
            let mut lines: Vec<String> = lines.iter().map(|l| (*l).to_owned()).collect();
            if let Some(&at) = headers.get(rng.usize(0..headers.len().max(1))) {
                if rng.bool() {
                    let copy = lines[at].clone();
                    lines.push(copy);
                } else {
                    lines[at] = format!("[{}]", KEYS[rng.usize(0..KEYS.len())]);
                }
            }
            lines.join("\n")
        }
        // Arbitrary bytes.
        _ => {
            let length = rng.usize(0..400);
            let bytes: Vec<u8> = (0..length).map(|_| rng.u8(..)).collect();
            String::from_utf8_lossy(&bytes).into_owned()
        }
    }
}

/// Parses `text`; a valid scenario must start and step without a panic or a NaN.
fn try_input(text: &str) -> Result<bool, String> {
    let outcome = std::panic::catch_unwind(|| match config::parse(text, Path::new("fuzz.toml")) {
        Err(error) => {
            let message = error.to_string();
            if message.trim().is_empty() {
                return Err("an error without a message".to_owned());
            }
            Ok(false)
        }
        Ok(valid) => {
            let Ok(mut flock) = Flock::new(&valid) else {
                return Err("a valid scenario whose start was refused".to_owned());
            };
            for _ in 0..20 {
                if flock.step(0.5).is_err() {
                    break;
                }
                if !flock.lyapunov().is_finite() || flock.state().iter().any(|v| !v.is_finite()) {
                    return Err(format!("a NaN at t = {}", flock.time_secs()));
                }
            }
            Ok(true)
        }
    });
    outcome.unwrap_or_else(|_| Err("a panic".to_owned()))
}

fn current_input_file() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-current.toml")
}

#[test]
fn fuzzed_scenario_files_are_refused_with_a_message_or_run() {
    let budget = Budget::new(3000);
    let mut rng = fastrand::Rng::with_seed(seed());
    let started = Instant::now();
    let (mut executions, mut valid, mut slowest) = (0u64, 0u64, (Duration::ZERO, String::new()));
    let mut failures = Vec::new();
    let keep_current = std::env::var_os("FLOCKFIELD_FUZZ_SECS").is_some();
    while budget.more(executions) {
        let base = SHIPPED[rng.usize(0..SHIPPED.len())];
        let mut text = base.to_owned();
        for _ in 0..rng.usize(1..4) {
            text = mutate(&mut rng, &text);
        }
        if keep_current {
            std::fs::write(current_input_file(), &text).unwrap();
        }
        let began = Instant::now();
        match try_input(&text) {
            Ok(true) => valid += 1,
            Ok(false) => {}
            Err(why) => failures.push((why, text.chars().take(2000).collect::<String>())),
        }
        let took = began.elapsed();
        if took > slowest.0 {
            slowest = (took, text.chars().take(300).collect());
        }
        executions += 1;
    }
    println!(
        "loader fuzz: {executions} executions in {:.1} s ({valid} valid scenarios), {} failures; slowest {:.3} s",
        started.elapsed().as_secs_f64(),
        failures.len(),
        slowest.0.as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "{} inputs failed; the first: {}\n---\n{}",
        failures.len(),
        failures[0].0,
        failures[0].1
    );
    assert!(
        valid > 0 && valid < executions,
        "the mutations should give both valid and invalid files ({valid} of {executions})"
    );
}

/// Every subcommand with its flags, for the argument fuzzer.
const SUBCOMMANDS: [(&str, &[&str]); 8] = [
    (
        "simulate",
        &["--t-end", "--sample-dt", "--out", "--summary"],
    ),
    (
        "render",
        &[
            "--out",
            "--t-end",
            "--fps",
            "--size",
            "--field",
            "--frame-at",
            "--style",
            "--gif",
            "--mp4",
            "--labels",
            "--trails",
        ],
    ),
    (
        "generate",
        &[
            "--boids",
            "--random",
            "--seed",
            "--obstacles",
            "--walls",
            "--out",
        ],
    ),
    ("check-invariants", &["--count", "--seed", "--horizon"]),
    (
        "sweep",
        &[
            "--vary",
            "--out",
            "--t-end",
            "--jobs",
            "--shard",
            "--metric",
            "--max-cells",
        ],
    ),
    ("sweep-merge", &["--out"]),
    ("scenarios", &[]),
    ("run", &["--speed", "--prediction", "--pacing"]),
];

/// Values for flags: hostile numbers, sizes, modes, paths (`{dir}` is a fresh directory).
const VALUES: [&str; 34] = [
    "0",
    "-0.0",
    "1",
    "0.3",
    "2",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "1e-300",
    "-1",
    "2e6",
    "1e9",
    "18446744073709551616",
    "abc",
    "",
    "0x0",
    "8x8",
    "64x36",
    "99999999999x2",
    "100000x100000",
    "boid:0",
    "boid:1",
    "boid:99999999999999999999",
    "flock",
    "on",
    "off",
    "0,1e308",
    "alpha=0:1:3",
    "alpha=1:0:0",
    "beta=1e-300:1e308:2:log",
    "{dir}/out.csv",
    "{dir}",
    "/proc/flockfield/x",
];

/// Values for `--fps`: refused ones and small valid ones.
const RATES: [&str; 10] = [
    "0", "-1", "-0.0", "nan", "inf", "1e9", "1e308", "1e-300", "10", "abc",
];

const SCENARIO_ARGS: [&str; 5] = ["arrowhead", "circular", "nosuch", "{dir}", "{dir}/s.toml"];

#[test]
fn fuzzed_command_lines_exit_with_a_message() {
    let budget = Budget::new(120);
    let mut rng = fastrand::Rng::with_seed(seed() ^ 0x5eed);
    // FLOCKFIELD_FUZZ_BIN runs another build (e.g. an older one, to see what it finds).
    let binary = std::env::var("FLOCKFIELD_FUZZ_BIN")
        .unwrap_or_else(|_| env!("CARGO_BIN_EXE_flockfield").to_owned());
    let xdg = tempfile::tempdir().unwrap();
    let started = Instant::now();
    let (mut executions, mut successes) = (0u64, 0u64);
    let mut failures = Vec::new();
    let mut slowest = (Duration::ZERO, String::new());
    while budget.more(executions) {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("s.toml"), mutate(&mut rng, SHIPPED[0])).unwrap();
        let fill = |value: &str| value.replace("{dir}", &dir.path().display().to_string());
        let (name, flags) = SUBCOMMANDS[rng.usize(0..SUBCOMMANDS.len())];
        let mut args = vec![name.to_owned()];
        if rng.u8(0..4) > 0 && name != "scenarios" && name != "check-invariants" {
            args.push(fill(SCENARIO_ARGS[rng.usize(0..SCENARIO_ARGS.len())]));
        }
        for _ in 0..rng.usize(0..5) {
            if flags.is_empty() || rng.u8(0..10) == 0 {
                args.push(fill(VALUES[rng.usize(0..VALUES.len())]));
                continue;
            }
            let flag = flags[rng.usize(0..flags.len())];
            args.push(flag.to_owned());
            // A rate gets hostile rates or small ones: `--fps 2e6` for 0.3 s is 600 000
            // valid frames, real work and not a refusal (the first long run timed out on it).
            let value = if flag == "--fps" {
                RATES[rng.usize(0..RATES.len())]
            } else {
                VALUES[rng.usize(0..VALUES.len())]
            };
            args.push(fill(value));
        }
        // Runs stay short: a valid command line does real work, so cap it.
        if name == "check-invariants" {
            args.extend([
                "--count".into(),
                "1".into(),
                "--horizon".into(),
                "0.5".into(),
            ]);
        }
        if matches!(name, "simulate" | "render" | "sweep") && !args.iter().any(|a| a == "--t-end") {
            args.extend(["--t-end".into(), "0.3".into()]);
        }
        if name == "render" && !args.iter().any(|a| a == "--size") {
            args.extend(["--size".into(), "32x18".into()]);
        }
        let began = Instant::now();
        let mut child = Command::new(&binary)
            .args(&args)
            .current_dir(dir.path())
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .env("XDG_RUNTIME_DIR", xdg.path())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Read stderr while it runs: a child blocked on a full pipe is not a hang of its own.
        let mut pipe = child.stderr.take().unwrap();
        let reader = std::thread::Builder::new()
            .name("fuzz-stderr".into())
            .spawn(move || {
                use std::io::Read as _;
                let mut stderr = String::new();
                pipe.read_to_string(&mut stderr).ok();
                stderr
            })
            .unwrap();
        let limit = Duration::from_secs(60);
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break Some(status);
            }
            if began.elapsed() > limit {
                child.kill().ok();
                child.wait().ok();
                break None;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let took = began.elapsed();
        let stderr = reader.join().unwrap_or_default();
        let verdict = match status {
            None => Some(format!("still running after {} s", limit.as_secs())),
            Some(status) => match status.code() {
                Some(0) => {
                    successes += 1;
                    None
                }
                Some(1 | 2) if stderr.contains("panicked") => Some("a panic".to_owned()),
                Some(1 | 2) if stderr.trim().is_empty() => {
                    Some("failed without a message".to_owned())
                }
                Some(1 | 2) => None,
                other => Some(format!("exit status {other:?} (crashed)")),
            },
        };
        if let Some(why) = verdict {
            let tail: String = stderr
                .chars()
                .rev()
                .take(600)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect();
            failures.push(format!("{why}: flockfield {}\n{tail}", shell_words(&args)));
        }
        if took > slowest.0 {
            slowest = (took, shell_words(&args));
        }
        executions += 1;
    }
    println!(
        "command-line fuzz: {executions} executions in {:.1} s ({successes} exited 0), {} failures; slowest {:.2} s: flockfield {}",
        started.elapsed().as_secs_f64(),
        failures.len(),
        slowest.0.as_secs_f64(),
        slowest.1
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

fn shell_words(args: &[String]) -> String {
    args.iter()
        .map(|a| {
            if a.is_empty() || a.contains(' ') {
                format!("'{a}'")
            } else {
                a.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}
