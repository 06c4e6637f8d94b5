//! The paper's figures for any scenario: `flockfield figures`.
//!
//! How it works: [`record()`] runs the scenario through `simulate` (the same
//! samples as `simulate --out`), [`panels`] picks the trajectory panels' times
//! by the rules of the summary's moments (`sim::metrics`), and the figures are
//! drawn with plotters ([`trajectories`], [`signals`]) into memory; only when
//! every file is drawn are they written, each to a temporary name and renamed,
//! so a failure leaves no half-written file.
//!
//! Why plotters and not the window's renderer for the panels: a figure for a
//! paper wants axes with ticks in the scenario's units (the paper's Figs. 4
//! and 6 have them), true vectors in SVG (the renderer's output is pixels) and
//! no GPU (a CI job without Mesa still makes them). The panels take the
//! renderer's paper-style colours, robot geometry and steering angle, so they
//! read like `render --style paper`.

pub mod draw;
pub mod record;
pub mod signals;
pub mod summary_md;
pub mod trajectories;

use std::path::{Path, PathBuf};

use rayon::prelude::*;

pub use draw::Format;
pub use record::{ParkingComparison, SampledRun, record};

use crate::sim::ValidScenario;
use crate::simulate::SimulateError;

/// The paper's four scenarios, in the order `figures --paper` runs them.
pub const PAPER_SCENARIOS: [&str; 4] = ["arrowhead", "circular", "arrowhead-log", "circular-log"];

/// Most panels `--at` may ask for.
pub const MAX_PANELS: usize = 12;
/// Figure widths allowed (pixels).
pub const WIDTH_RANGE: std::ops::RangeInclusive<u32> = 300..=8000;

/// Options of `flockfield figures`.
#[derive(Clone, Debug, PartialEq)]
pub struct FiguresOptions {
    /// Simulated duration (s, default: 300, the paper's).
    pub t_end_secs: f64,
    /// Seconds between samples (default: `simulate`'s, 0.1: the same
    /// samples as `simulate --out` with its defaults).
    pub sample_dt_secs: f64,
    /// PNG or SVG (default: PNG).
    pub format: Format,
    /// Width of each figure in pixels (default: 1800).
    pub width: u32,
    /// The trajectory panels' times (default: start, formed, split,
    /// mid-passage, rejoined, end).
    pub at: Option<Vec<f64>>,
    /// The follower in the signal plots (1-based; default: boid 4, as in the
    /// paper's Figs. 5 and 7, or the last follower of a smaller flock).
    pub follower: Option<usize>,
}

impl Default for FiguresOptions {
    fn default() -> Self {
        Self {
            t_end_secs: 300.0,
            sample_dt_secs: crate::simulate::SimulateOptions::default().sample_dt_secs,
            format: Format::Png,
            width: 1800,
            at: None,
            follower: None,
        }
    }
}

/// Errors of `figures` and `report`.
#[derive(Debug, thiserror::Error)]
pub enum FiguresError {
    /// Bad options.
    #[error("{0}")]
    Options(String),
    /// The simulation could not start or run.
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    /// A scenario could not be loaded.
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    /// Drawing failed.
    #[error("{0}")]
    Draw(String),
    /// A file could not be written.
    #[error("{path}: cannot write: {error}{}", crate::io::write_hint(.error))]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// A file drawn in memory, not yet written.
#[derive(Clone, Debug)]
pub struct DrawnFile {
    /// Its name in the output folder.
    pub name: String,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// The trajectory panels chosen: (sample index, caption) each, in time order.
pub type Panels = Vec<(usize, String)>;

/// One run drawn in memory: the run, its panels and its files.
type Drawn = (SampledRun, Panels, Vec<DrawnFile>);

/// What `figures` made for one scenario.
#[derive(Clone, Debug)]
pub struct FigureSet {
    /// The run drawn.
    pub recording: SampledRun,
    /// The panels' sample indices and captions.
    pub panels: Panels,
    /// The files, written.
    pub files: Vec<PathBuf>,
}

/// Checks the options that do not depend on the scenario.
pub fn check_options(options: &FiguresOptions) -> Result<(), FiguresError> {
    crate::simulate::check_run_secs("--t-end", options.t_end_secs)
        .map_err(FiguresError::Options)?;
    if !WIDTH_RANGE.contains(&options.width) {
        return Err(FiguresError::Options(format!(
            "--width is {}; give {} to {} pixels",
            options.width,
            WIDTH_RANGE.start(),
            WIDTH_RANGE.end()
        )));
    }
    if let Some(times) = &options.at {
        if times.is_empty() || times.len() > MAX_PANELS {
            return Err(FiguresError::Options(format!(
                "--at has {} times; give 1 to {MAX_PANELS}",
                times.len()
            )));
        }
        if let Some(bad) = times
            .iter()
            .find(|t| !(t.is_finite() && (0.0..=options.t_end_secs).contains(*t)))
        {
            return Err(FiguresError::Options(format!(
                "--at {bad}: every time must lie in 0..={} (the --t-end)",
                options.t_end_secs
            )));
        }
    }
    Ok(())
}

/// Panels `figures` draws by default.
pub const DEFAULT_PANELS: usize = 6;

/// Past the run's last action (the leader's arrival) a gap between panels
/// counts this much per second when a spare panel is placed: the flock is
/// parking there, and a panel in the action says more.
const QUIET_WEIGHT: f64 = 0.1;

/// The trajectory panels: (sample index, caption), in time order.
///
/// With `at`, those times. By default [`DEFAULT_PANELS`] panels chosen from
/// the summary's moments and events: the start and the end (or the stop)
/// always, then the split, mid-passage (halfway from the split to the last
/// boid's crossing), rejoined, formed, each scheduled event (a handover) and
/// the leader's arrival, in that order of preference. Moments on the same
/// sample share a panel. Spare panels go to the middle of the longest gap,
/// a gap after the arrival counting a tenth, captioned with their time
/// alone. Each time is the nearest sample's.
pub fn panels(recording: &SampledRun, at: Option<&[f64]>) -> Panels {
    let end = recording.end_secs();
    let chosen: Panels = match at {
        Some(times) => {
            let mut indices: Vec<usize> = times
                .iter()
                .map(|t| recording.nearest(t.min(end)))
                .collect();
            indices.sort_unstable();
            indices
                .into_iter()
                .map(|index| (index, String::new()))
                .collect()
        }
        None => default_panels(recording),
    };
    chosen
        .into_iter()
        .enumerate()
        .map(|(k, (index, name))| {
            let shown = recording.time_of(index);
            let letter = char::from(b'a' + (k % 26) as u8);
            let caption = if name.is_empty() {
                format!("({letter}) t = {}", draw::secs(shown))
            } else {
                format!("({letter}) t = {} · {name}", draw::secs(shown))
            };
            (index, caption)
        })
        .collect()
}

fn default_panels(recording: &SampledRun) -> Panels {
    let end = recording.end_secs();
    let moments = recording.moments();
    let mut merged = merged_moments(recording, story_moments(recording));
    while merged.len() > DEFAULT_PANELS {
        let Some(drop) = (0..merged.len())
            .filter(|&k| merged.get(k).is_some_and(|m| m.2 > 0))
            .max_by_key(|&k| (merged.get(k).map_or(0, |m| m.2), k))
        else {
            break;
        };
        merged.remove(drop);
    }
    fill_busy_gaps(recording, &mut merged, moments.arrived_at.unwrap_or(end));
    merged
        .into_iter()
        .map(|(index, name, _)| (index, name))
        .collect()
}

/// The run's moments worth a panel, in time order: (time, name, preference: 0
/// always kept, larger dropped first).
fn story_moments(recording: &SampledRun) -> Vec<(f64, String, u8)> {
    let end = recording.end_secs();
    let moments = recording.moments();
    let last = if recording.stop().is_some() {
        "stopped"
    } else {
        "end"
    };
    // (time, name, preference: 0 always kept, larger dropped first).
    // In the story's order, so that names sharing a sample read in it.
    let mut candidates: Vec<(f64, String, u8)> = vec![(0.0, "start".to_owned(), 0)];
    let mid = match (moments.split_at, moments.passed_at) {
        (Some(split), Some(passed)) => Some(0.5 * (split + passed)),
        _ => None,
    };
    for (t, name, preference) in [
        (moments.formed_at, "formed", 3),
        (moments.split_at, "split", 1),
        (mid, "mid-passage", 1),
        (moments.rejoined_at, "rejoined", 2),
        (moments.arrived_at, "arrived", 5),
    ] {
        if let Some(t) = t {
            candidates.push((t, name.to_owned(), preference));
        }
    }
    for event in &recording.summary.events {
        let name = if event.handover { "handover" } else { "event" };
        candidates.push((event.time_secs, name.to_owned(), 4));
    }
    candidates.push((end, last.to_owned(), 0));
    candidates.retain(|(t, _, _)| (0.0..=end).contains(t));
    // Stable: ties keep the story's order.
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    candidates
}

/// One panel a sample, its names joined (moments on the same sample, such as
/// a rejoin and the arrival): (sample index, names, the strongest preference).
fn merged_moments(
    recording: &SampledRun,
    candidates: Vec<(f64, String, u8)>,
) -> Vec<(usize, String, u8)> {
    let mut merged: Vec<(usize, String, u8)> = Vec::with_capacity(candidates.len());
    for (t, name, preference) in candidates {
        let index = recording.nearest(t);
        match merged.last_mut() {
            Some((last, names, kept)) if *last == index => {
                names.push_str(", ");
                names.push_str(&name);
                *kept = (*kept).min(preference);
            }
            _ => merged.push((index, name, preference)),
        }
    }
    merged
}

/// Fills the panels up to [`DEFAULT_PANELS`], each new one in the middle of the
/// widest gap, the time after `quiet` (the arrival) weighing less.
fn fill_busy_gaps(recording: &SampledRun, merged: &mut Vec<(usize, String, u8)>, quiet: f64) {
    let weight = |from: f64, to: f64| {
        let busy = (to.min(quiet) - from).max(0.0);
        let calm = (to - from.max(quiet)).max(0.0);
        busy + QUIET_WEIGHT * calm
    };
    while merged.len() < DEFAULT_PANELS {
        let gaps = (1..merged.len()).filter_map(|k| {
            let before = recording.time_of(merged.get(k - 1)?.0);
            let after = recording.time_of(merged.get(k)?.0);
            Some((k, before, after, weight(before, after)))
        });
        let Some((k, before, after, _)) = gaps.max_by(|a, b| a.3.total_cmp(&b.3)) else {
            break;
        };
        // The middle of the busy part of the gap.
        let to = if before < quiet {
            after.min(quiet)
        } else {
            after
        };
        let index = recording.nearest(0.5 * (before + to));
        if merged.iter().any(|m| m.0 == index) {
            break;
        }
        merged.insert(k, (index, String::new(), 6));
    }
}

/// The follower shown in the signal plots (0-based), checked.
pub fn follower(recording: &SampledRun, asked: Option<usize>) -> Result<usize, FiguresError> {
    let count = recording
        .samples
        .first()
        .map_or(0, |sample| sample.boids.len());
    let leader = recording.samples.first().map_or(0, |sample| sample.leader);
    pick_follower(count, leader, asked)
}

/// [`follower`] for a flock of `count` boids led by `leader` (0-based).
pub fn pick_follower(
    count: usize,
    leader: usize,
    asked: Option<usize>,
) -> Result<usize, FiguresError> {
    match asked {
        Some(number) if (1..=count).contains(&number) => Ok(number - 1),
        Some(number) => Err(FiguresError::Options(format!(
            "--follower {number}: the scenario has boids 1 to {count}"
        ))),
        None if count > 3 && leader != 3 => Ok(3),
        None => Ok((0..count).rev().find(|&i| i != leader).unwrap_or(leader)),
    }
}

/// The line a figure shows under its title when the run stopped early.
pub fn stop_note(recording: &SampledRun) -> Option<String> {
    recording.stop().map(|why| {
        let mut why = why.replace('\n', " ");
        if why.chars().count() > 160 {
            why = why.chars().take(157).collect::<String>() + "…";
        }
        format!(
            "The run stopped at t = {:.3} s (shown up to there): {why}",
            recording.end_secs()
        )
    })
}

/// The two figures of `recording` in each of `formats`, and the summary
/// table, drawn in memory (the panels and series are chosen once).
pub fn draw_all(
    recording: &SampledRun,
    comparison: Option<&ParkingComparison>,
    options: &FiguresOptions,
    formats: &[Format],
) -> Result<(Panels, Vec<DrawnFile>), FiguresError> {
    let chosen = panels(recording, options.at.as_deref());
    let follower = follower(recording, options.follower)?;
    let note = stop_note(recording);
    let figure = trajectories::Trajectories {
        title: format!(
            "{}: the flock at {} times ({} attraction; paths so far, robots to scale)",
            recording.name,
            chosen.len(),
            recording.summary.attraction
        ),
        warning: note.is_some(),
        note: note.clone(),
        panels: chosen
            .iter()
            .map(|(sample, caption)| trajectories::Panel {
                recording,
                sample: *sample,
                caption: caption.clone(),
            })
            .collect(),
        columns: 3,
        width: options.width,
        bounds: trajectories::Bounds::of(&[recording]),
    };
    let mut signals = signals::Signals::of(recording, follower, options.width, note);
    if let Some(comparison) = comparison {
        signals.compare_parking(comparison);
    }
    let mut files = Vec::with_capacity(2 * formats.len() + 1);
    for &format in formats {
        let extension = format.extension();
        let (trajectories, signals) = rayon::join(
            || draw::encode(&figure, format),
            || draw::encode(&signals, format),
        );
        files.push(DrawnFile {
            name: format!("trajectories.{extension}"),
            bytes: trajectories.map_err(FiguresError::Draw)?,
        });
        files.push(DrawnFile {
            name: format!("signals.{extension}"),
            bytes: signals.map_err(FiguresError::Draw)?,
        });
    }
    files.push(DrawnFile {
        name: "summary.md".to_owned(),
        bytes: summary_md::markdown(&recording.summary).into_bytes(),
    });
    Ok((chosen, files))
}

/// Creates `dir` and checks that a file can be written in it, before any work.
pub fn prepare_dir(dir: &Path) -> Result<(), FiguresError> {
    let write_error = |error| FiguresError::Write {
        path: dir.to_owned(),
        error,
    };
    std::fs::create_dir_all(dir).map_err(write_error)?;
    let probe = dir.join(".flockfield-write-check");
    crate::io::temporary_beside(&probe, ".part").map_err(write_error)?;
    Ok(())
}

/// Writes `files` into `dir`, each atomically.
pub fn write_files(dir: &Path, files: &[DrawnFile]) -> Result<Vec<PathBuf>, FiguresError> {
    files
        .iter()
        .map(|file| {
            let path = dir.join(&file.name);
            crate::io::write_atomically(&path, &file.bytes).map_err(|error| {
                FiguresError::Write {
                    path: path.clone(),
                    error,
                }
            })?;
            Ok(path)
        })
        .collect()
}

/// The scenario's run and, where a final heading is not 0, the other parking
/// mode's beside it ([`record::parking_comparison`]), the two on both cores.
pub fn record_both_parkings(
    scenario: &ValidScenario,
    options: &FiguresOptions,
) -> Result<(SampledRun, Option<ParkingComparison>), FiguresError> {
    let (t_end, dt) = (options.t_end_secs, options.sample_dt_secs);
    let (recording, comparison) = rayon::join(
        || record(scenario, t_end, dt),
        || record::parking_comparison(scenario, t_end, dt),
    );
    Ok((recording?, comparison?))
}

/// `flockfield figures SCENARIO --out DIR`: records, draws, then writes.
pub fn run(
    scenario: &ValidScenario,
    options: &FiguresOptions,
    dir: &Path,
) -> Result<FigureSet, FiguresError> {
    check_options(options)?;
    pick_follower(
        scenario.model.boid_count,
        scenario.model.leader,
        options.follower,
    )?;
    prepare_dir(dir)?;
    let (recording, comparison) = record_both_parkings(scenario, options)?;
    let (panels, drawn) = draw_all(&recording, comparison.as_ref(), options, &[options.format])?;
    let files = write_files(dir, &drawn)?;
    Ok(FigureSet {
        recording,
        panels,
        files,
    })
}

/// `flockfield figures --paper --out DIR`: the four scenarios into
/// `DIR/NAME/`, and `DIR/log-vs-quadratic.EXT`, the printed log
/// attraction beside the quadratic form at the quadratic runs' panel times.
pub fn run_paper(
    options: &FiguresOptions,
    dir: &Path,
) -> Result<(Vec<FigureSet>, PathBuf), FiguresError> {
    check_options(options)?;
    if options.at.is_some() || options.follower.is_some() {
        return Err(FiguresError::Options(
            "--paper chooses the panels and the follower itself; leave out --at and --follower"
                .to_owned(),
        ));
    }
    prepare_dir(dir)?;
    let drawn: Vec<Drawn> = PAPER_SCENARIOS
        .par_iter()
        .map(|name| {
            let scenario = crate::config::builtin(name)
                .ok_or_else(|| FiguresError::Options(format!("no built-in scenario `{name}`")))??;
            let recording = record(&scenario, options.t_end_secs, options.sample_dt_secs)?;
            let (panels, files) = draw_all(&recording, None, options, &[options.format])?;
            Ok((recording, panels, files))
        })
        .collect::<Result<_, FiguresError>>()?;
    let comparison = comparison(&drawn, options)?;
    let mut outcomes = Vec::with_capacity(drawn.len());
    for ((recording, panels, files), name) in drawn.into_iter().zip(PAPER_SCENARIOS) {
        let sub = dir.join(name);
        std::fs::create_dir_all(&sub).map_err(|error| FiguresError::Write {
            path: sub.clone(),
            error,
        })?;
        let files = write_files(&sub, &files)?;
        outcomes.push(FigureSet {
            recording,
            panels,
            files,
        });
    }
    let path = write_files(dir, std::slice::from_ref(&comparison))?
        .pop()
        .unwrap_or_else(|| dir.join(&comparison.name));
    Ok((outcomes, path))
}

/// The log/quadratic side-by-side: rows arrowhead-log, arrowhead,
/// circular-log, circular; columns the quadratic run's panel times.
fn comparison(drawn: &[Drawn], options: &FiguresOptions) -> Result<DrawnFile, FiguresError> {
    let find = |name: &str| {
        drawn
            .iter()
            .find(|(recording, _, _)| recording.name == name)
            .ok_or_else(|| FiguresError::Options(format!("the paper run `{name}` is missing")))
    };
    let mut panels = Vec::new();
    let mut reach = Vec::new();
    for (log, quadratic) in [("arrowhead-log", "arrowhead"), ("circular-log", "circular")] {
        let (log_run, _, _) = find(log)?;
        let (quadratic_run, quadratic_panels, _) = find(quadratic)?;
        for run in [log_run, quadratic_run] {
            for (sample, caption) in quadratic_panels {
                let index = run.nearest(quadratic_run.time_of(*sample));
                let shown = run.time_of(index);
                let moment = caption
                    .split(" · ")
                    .nth(1)
                    .map_or(String::new(), |name| format!(" ({name})"));
                panels.push(trajectories::Panel {
                    recording: run,
                    sample: index,
                    caption: format!("{} · t = {}{moment}", run.name, draw::secs(shown)),
                });
            }
            let leader_x = run
                .samples
                .iter()
                .filter_map(|s| s.boids.get(s.leader).map(|b| b.x))
                .fold(f64::NEG_INFINITY, f64::max);
            reach.push(format!("{} {leader_x:.1}", run.name));
        }
    }
    let columns = find("arrowhead")?.1.len().max(1);
    let recordings: Vec<&SampledRun> = drawn.iter().map(|(recording, _, _)| recording).collect();
    let figure = trajectories::Trajectories {
        title: "The printed log attraction (rows 1 and 3) and the quadratic form (rows 2 and 4), \
                Tables 1 and 2's gains, at the quadratic runs' panel times"
            .to_owned(),
        note: Some(format!("The leader's largest x: {}", reach.join(", "))),
        warning: false,
        panels,
        columns,
        width: options.width.max(330 * columns as u32),
        bounds: trajectories::Bounds::of(&recordings),
    };
    let extension = options.format.extension();
    Ok(DrawnFile {
        name: format!("log-vs-quadratic.{extension}"),
        bytes: draw::encode(&figure, options.format).map_err(FiguresError::Draw)?,
    })
}
