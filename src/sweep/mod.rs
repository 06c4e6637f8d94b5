//! Gain sweeps: every cell of a grid over one to three parameters is a full
//! `simulate` run of the scenario with those values; the rows go to
//! `sweep.csv`, a picture of one metric to `sweep.png`, the best cells and the
//! timing to `summary.json`.
//!
//! How it works: cells are numbered row-major (the last axis fastest) and
//! are independent and deterministic, so a cell gives the same row whatever
//! runs it, and whenever. Cells run over rayon's threads; each row is
//! appended to `sweep.partial.csv` as its cell finishes (one write of a whole
//! line, flushed), so a Ctrl-C, a kill or a Slurm time limit loses no
//! finished cell, and a rerun of the same command resumes ([`shard_dir`]).
//! When every cell is done the rows go to `sweep.csv` in cell order: the same
//! bytes however often the run was stopped. `--shard K/N` runs the cells K,
//! K+N, K+2N…; `merge` joins shards of one sweep (same id: a hash of the
//! scenario, the axes and the times) into the file an unsharded run writes,
//! byte for byte. [`plan`] writes a Slurm array job for one; [`status`] reads
//! how far the shards have got.

pub mod axis;
pub mod background;
pub mod picture;
pub mod plan;
pub mod shard_dir;
pub mod status;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use axis::{Axis, AxisSpec, Spacing};

use crate::quantity::{self as q, Quantity};
use crate::sim::ending::{Ending, STALL_WINDOW_FRACTION, StallWatch};
use crate::sim::metrics::PassageSide;
use crate::sim::{Scenario, ValidScenario};
use crate::simulate::{self, SimulateError, SimulateOptions, Summary};

/// Cells a sweep may have unless `--max-cells` says otherwise.
pub const DEFAULT_MAX_CELLS: usize = 1_000_000;
/// Cells per chunk (rows are written and flushed after each).
const CHUNK: usize = 64;

/// A metric a picture shows and the summary ranks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// When the flock converged (smaller is better).
    ConvergedAt,
    /// The tightest obstacle clearance (larger is better).
    MinObstacleClearance,
    /// The tightest boid clearance (larger is better).
    MinBoidClearance,
    /// The largest |v| (smaller is better).
    MaxAbsV,
    /// The largest |ω| (smaller is better).
    MaxAbsOmega,
    /// The formation error at the end (smaller is better).
    FinalFormationError,
    /// The leader's distance from its target at the end (smaller is better).
    FinalLeaderDistance,
    /// Accepted integrator steps (smaller is cheaper).
    Steps,
}

impl Metric {
    /// Every metric, in CSV order.
    pub const ALL: [Self; 8] = [
        Self::ConvergedAt,
        Self::MinObstacleClearance,
        Self::MinBoidClearance,
        Self::MaxAbsV,
        Self::MaxAbsOmega,
        Self::FinalFormationError,
        Self::FinalLeaderDistance,
        Self::Steps,
    ];

    /// Its CSV column name.
    pub fn name(self) -> &'static str {
        match self {
            Self::ConvergedAt => "converged_at",
            Self::MinObstacleClearance => "min_obstacle_clearance",
            Self::MinBoidClearance => "min_boid_clearance",
            Self::MaxAbsV => "max_abs_v",
            Self::MaxAbsOmega => "max_abs_omega",
            Self::FinalFormationError => "final_formation_error",
            Self::FinalLeaderDistance => "final_leader_distance",
            Self::Steps => "steps",
        }
    }

    /// What it is called and its unit, for a person (`crate::quantity`).
    pub fn quantity(self) -> Quantity {
        match self {
            Self::ConvergedAt => q::CONVERGED_AT,
            Self::MinObstacleClearance => q::MIN_OBSTACLE_CLEARANCE,
            Self::MinBoidClearance => q::MIN_BOID_CLEARANCE,
            Self::MaxAbsV => q::MAX_ABS_V,
            Self::MaxAbsOmega => q::MAX_ABS_OMEGA,
            Self::FinalFormationError => q::FINAL_FORMATION_ERROR,
            Self::FinalLeaderDistance => q::FINAL_LEADER_DISTANCE,
            Self::Steps => q::ACCEPTED_STEPS,
        }
    }

    /// Parses a column name.
    pub fn parse(text: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|metric| metric.name() == text)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|m| m.name()).collect();
                format!(
                    "--metric {text}: no such metric; give one of {}",
                    names.join(", ")
                )
            })
    }

    /// Whether larger values are better.
    pub fn larger_is_better(self) -> bool {
        matches!(self, Self::MinObstacleClearance | Self::MinBoidClearance)
    }

    /// Its value in a row, if it has one.
    pub fn of(self, row: &Row) -> Option<f64> {
        let s = &row.summary;
        let value = match self {
            Self::ConvergedAt => s.converged_at?,
            Self::MinObstacleClearance => s.min_obstacle_clearance?,
            Self::MinBoidClearance => s.min_boid_clearance?,
            Self::MaxAbsV => s.max_abs_v,
            Self::MaxAbsOmega => s.max_abs_omega,
            Self::FinalFormationError => s.final_formation_error,
            Self::FinalLeaderDistance => s.final_leader_distance,
            Self::Steps => s.steps.accepted as f64,
        };
        value.is_finite().then_some(value)
    }
}

/// Which cells this run does: every `count`-th from `index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K (0-based).
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Self = Self { index: 0, count: 1 };

    /// Parses `K/N` (0 ≤ K < N).
    pub fn parse(text: &str) -> Result<Self, String> {
        let error = || format!("--shard {text}: give K/N with whole numbers 0 ≤ K < N, like 0/4");
        let (k, n) = text.split_once('/').ok_or_else(error)?;
        let index: usize = k.trim().parse().map_err(|_| error())?;
        let count: usize = n.trim().parse().map_err(|_| error())?;
        if count == 0 || index >= count {
            return Err(error());
        }
        Ok(Self { index, count })
    }
}

/// A sweep to run.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The scenario every cell starts from.
    pub scenario: ValidScenario,
    /// One to three axes.
    pub axes: Vec<Axis>,
    /// Simulated seconds per cell.
    pub t_end_secs: f64,
    /// Metric of the picture.
    pub metric: Metric,
}

/// One cell's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The cell's number (row-major, the last axis fastest).
    pub cell: usize,
    /// The axes' values.
    pub values: Vec<f64>,
    /// What the run came to.
    pub outcome: Ending,
    /// `simulate`'s summary.
    pub summary: Summary,
}

/// What the picture and the summary keep of a row: its cell, outcome and
/// metrics (NaN where a metric has no value), ~80 bytes a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// The cell's number.
    pub cell: usize,
    /// What the run came to.
    pub outcome: Ending,
    /// [`Metric::ALL`]'s values, in order.
    pub metrics: [f64; 8],
}

impl Point {
    /// The compact form of `row`.
    pub fn of(row: &Row) -> Self {
        Self {
            cell: row.cell,
            outcome: row.outcome,
            metrics: Metric::ALL.map(|metric| metric.of(row).unwrap_or(f64::NAN)),
        }
    }

    /// The value of `metric`, if it has one.
    pub fn metric(&self, metric: Metric) -> Option<f64> {
        let index = Metric::ALL.iter().position(|m| *m == metric)?;
        Some(self.metrics[index]).filter(|v| v.is_finite())
    }
}

/// Why a sweep did not run or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// Bad options.
    #[error("{0}")]
    Options(String),
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    File {
        /// The file.
        path: PathBuf,
        /// Why.
        error: String,
    },
    /// The scenario file could not be written or read (its message names it).
    #[error(transparent)]
    Scenario(#[from] crate::config::ConfigError),
    /// Ctrl-C: the finished rows were kept.
    #[error("interrupted after {done} of {total} cells; the finished rows are in {path}")]
    Interrupted {
        /// Cells done.
        done: usize,
        /// Cells this run had.
        total: usize,
        /// Where they are.
        path: PathBuf,
    },
}

fn file_error<E: std::fmt::Display + 'static>(path: &Path, error: E) -> SweepError {
    let hint = (&error as &dyn std::any::Any)
        .downcast_ref::<std::io::Error>()
        .map_or("", crate::io::write_hint);
    SweepError::File {
        path: path.to_owned(),
        error: format!("{error}{hint}"),
    }
}

impl Sweep {
    /// A sweep of `scenario` over `axes`, refusing more than `max_cells` cells.
    pub fn new(
        scenario: ValidScenario,
        axes: &[AxisSpec],
        t_end_secs: f64,
        metric: Metric,
        max_cells: usize,
    ) -> Result<Self, SweepError> {
        if axes.is_empty() || axes.len() > 3 {
            return Err(SweepError::Options(format!(
                "give one to three --vary axes (got {})",
                axes.len()
            )));
        }
        crate::simulate::check_run_secs("--t-end", t_end_secs).map_err(SweepError::Options)?;
        let boids = scenario.model.boid_count;
        let obstacles = scenario.scenario.params.obstacles.len();
        let axes = axes
            .iter()
            .map(|spec| Axis::resolve(spec, boids, obstacles))
            .collect::<Result<Vec<_>, _>>()
            .map_err(SweepError::Options)?;
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.spec.key == a.spec.key) {
                return Err(SweepError::Options(format!(
                    "--vary {}: the parameter is on two axes",
                    a.spec.key
                )));
            }
        }
        let cells = axes
            .iter()
            .try_fold(1usize, |cells, axis| cells.checked_mul(axis.spec.count))
            .unwrap_or(usize::MAX);
        if cells > max_cells {
            return Err(SweepError::Options(format!(
                "the grid has {cells} cells, over the limit of {max_cells}; use fewer values or raise --max-cells"
            )));
        }
        Ok(Self {
            scenario,
            axes,
            t_end_secs,
            metric,
        })
    }

    /// Cells in the whole grid.
    pub fn cell_count(&self) -> usize {
        self.axes.iter().map(|axis| axis.spec.count).product()
    }

    /// The cells a shard runs: K, K + N, K + 2N, …
    pub fn cells_of(&self, shard: Shard) -> impl Iterator<Item = usize> {
        (shard.index..self.cell_count()).step_by(shard.count.max(1))
    }

    /// The per-axis indices of `cell` (row-major, the last axis fastest).
    pub fn indices(&self, cell: usize) -> Vec<usize> {
        let mut rest = cell;
        let mut indices = vec![0; self.axes.len()];
        for (slot, axis) in indices.iter_mut().zip(&self.axes).rev() {
            *slot = rest % axis.spec.count;
            rest /= axis.spec.count;
        }
        indices
    }

    /// The axes' values of `cell`.
    pub fn values(&self, cell: usize) -> Vec<f64> {
        self.indices(cell)
            .iter()
            .zip(&self.axes)
            .map(|(&k, axis)| axis.value(k))
            .collect()
    }

    /// The scenario of `cell`: the sweep's scenario with the cell's values.
    pub fn cell_scenario(&self, cell: usize) -> Scenario {
        let mut scenario = self.scenario.scenario.clone();
        let boids = self.scenario.model.boid_count;
        for (axis, value) in self.axes.iter().zip(self.values(cell)) {
            axis.apply(&mut scenario.params, value, boids);
        }
        scenario
    }

    /// The `simulate` options a cell runs with: samples every fifth of the
    /// horizon (the stall rule reads the leader's distance at 80 %).
    pub fn simulate_options(&self) -> SimulateOptions {
        SimulateOptions {
            t_end_secs: self.t_end_secs,
            sample_dt_secs: STALL_WINDOW_FRACTION * self.t_end_secs,
            rtol: None,
            atol: None,
            out: None,
            summary: None,
        }
    }

    /// Runs one cell (deterministic: the same cell gives the same row).
    pub fn run_cell(&self, cell: usize) -> Row {
        let values = self.values(cell);
        let scenario = self.cell_scenario(cell);
        let empty = |error: String| Summary {
            scenario: scenario.scene.name.clone(),
            attraction: String::new(),
            method: String::new(),
            t_end: 0.0,
            converged_at: None,
            parking: "not parked".to_owned(),
            final_heading_error: Vec::new(),
            min_obstacle_clearance: None,
            min_wall_clearance: None,
            min_boid_clearance: None,
            max_abs_v: f64::NAN,
            max_abs_omega: f64::NAN,
            L_initial: f64::NAN,
            L_final: f64::NAN,
            max_L_increase: f64::NAN,
            moments: Default::default(),
            max_dL_dt_motion: None,
            final_formation_error: f64::NAN,
            final_leader_distance: f64::NAN,
            passages: Vec::new(),
            routes: Vec::new(),
            steps: Default::default(),
            limited_by: Vec::new(),
            error: Some(error),
            events: Vec::new(),
            final_leader: scenario.params.leader,
            flocks: Vec::new(),
        };
        let valid = match scenario.validate() {
            Ok(valid) => valid,
            Err(problems) => {
                return Row {
                    cell,
                    values,
                    outcome: Ending::Error,
                    summary: empty(format!(
                        "the cell's values are not valid: {}",
                        problems.to_string().replace('\n', "; ")
                    )),
                };
            }
        };
        let options = self.simulate_options();
        let mut watch = StallWatch::new(0.0, self.t_end_secs);
        let result = simulate::run(&valid, &options, |sample| {
            watch.observe(sample.time_secs, sample.formation().1);
        });
        let summary = match result {
            Ok(summary) => summary,
            Err(SimulateError::Stopped { summary, .. }) => *summary,
            Err(error) => empty(error.to_string()),
        };
        let outcome = Ending::decide(
            summary.error.is_some(),
            summary.converged_at.is_some(),
            &watch,
            summary.final_leader_distance,
            valid.model.target_radius,
        );
        Row {
            cell,
            values,
            outcome,
            summary,
        }
    }

    /// The sweep's id: a hash of the scenario (as saved), the axes and the
    /// horizon. Shards of one sweep share it.
    pub fn id(&self) -> String {
        let scenario = toml::to_string(&self.scenario.scenario).unwrap_or_default();
        let axes: Vec<String> = self.axes.iter().map(Axis::spec_text).collect();
        let text = format!("{scenario}\n{}\n{}", axes.join(" "), self.t_end_secs);
        // FNV-1a, 64 bits: stable across builds and machines.
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        for byte in text.bytes() {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
        format!("{hash:016x}")
    }

    /// The CSV header.
    pub fn csv_header(&self) -> String {
        let mut columns: Vec<String> = vec!["cell".to_owned()];
        columns.extend(self.axes.iter().map(|axis| axis.spec.key.clone()));
        columns.extend(
            [
                "outcome",
                "converged_at",
                "min_obstacle_clearance",
                "min_boid_clearance",
                "max_abs_v",
                "max_abs_omega",
                "L_initial",
                "L_final",
                "max_L_increase",
                "final_formation_error",
                "final_leader_distance",
                "passages_left",
                "passages_gap",
                "passages_right",
                "passages_did_not_pass",
                "steps",
                "error",
            ]
            .map(str::to_owned),
        );
        columns.join(",")
    }
}

/// A number for the CSV: the shortest text that reads back to it; empty for none.
fn number(value: Option<f64>) -> String {
    match value {
        Some(v) if v.is_finite() => format!("{v}"),
        _ => String::new(),
    }
}

impl Row {
    /// The CSV line (no newline).
    pub fn csv(&self) -> String {
        let s = &self.summary;
        let count = |side: PassageSide| s.passages.iter().filter(|p| p.side == side).count();
        let mut fields: Vec<String> = vec![self.cell.to_string()];
        fields.extend(self.values.iter().map(|v| number(Some(*v))));
        fields.push(self.outcome.name().to_owned());
        fields.extend(
            [
                s.converged_at,
                s.min_obstacle_clearance,
                s.min_boid_clearance,
                Some(s.max_abs_v),
                Some(s.max_abs_omega),
                Some(s.L_initial),
                Some(s.L_final),
                Some(s.max_L_increase),
                Some(s.final_formation_error),
                Some(s.final_leader_distance),
            ]
            .map(number),
        );
        for side in [
            PassageSide::Left,
            PassageSide::Gap,
            PassageSide::Right,
            PassageSide::DidNotPass,
        ] {
            fields.push(count(side).to_string());
        }
        fields.push(s.steps.accepted.to_string());
        let error = s.error.clone().unwrap_or_default();
        fields.push(if error.contains([',', '"', '\n']) {
            format!("\"{}\"", error.replace('"', "\"\"").replace('\n', " "))
        } else {
            error
        });
        fields.join(",")
    }
}

/// What `summary.json` holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepSummary {
    /// The sweep's id (shards of one sweep share it).
    pub id: String,
    /// The scenario's name.
    pub scenario: String,
    /// The axes as given.
    pub axes: Vec<AxisSpec>,
    /// Simulated seconds per cell.
    pub t_end: f64,
    /// The picture's metric.
    pub metric: Metric,
    /// Cells in the whole grid.
    pub cells: usize,
    /// The shard this directory holds.
    pub shard: Shard,
    /// Cells in this directory.
    pub rows: usize,
    /// Cells per outcome.
    pub outcomes: std::collections::BTreeMap<String, usize>,
    /// The best cell per metric: its number, values and the metric's value.
    pub best: std::collections::BTreeMap<String, Best>,
    /// Wall time (s).
    pub wall_secs: f64,
    /// Cells per second of wall time.
    pub cells_per_sec: f64,
    /// Worker threads.
    pub jobs: usize,
    /// Cells found done in the directory and not run again (a resumed shard).
    #[serde(default)]
    pub resumed: usize,
}

/// The best cell for a metric.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Best {
    /// The cell's number.
    pub cell: usize,
    /// Its axes' values.
    pub values: Vec<f64>,
    /// The metric there.
    pub value: f64,
}

/// A sweep's pace for people: "12 cells/s", "1.5 cells/s", or for cells slower
/// than one a second "4.9 s a cell" (a thousand boids), never "0 cells/s".
pub fn pace_text(cells_per_sec: f64) -> String {
    if !(cells_per_sec.is_finite() && cells_per_sec > 0.0) {
        "no cell yet".to_owned()
    } else if cells_per_sec >= 10.0 {
        format!("{cells_per_sec:.0} cells/s")
    } else if cells_per_sec >= 1.0 {
        format!("{cells_per_sec:.1} cells/s")
    } else {
        format!("{:.1} s a cell", 1.0 / cells_per_sec)
    }
}

/// The best cell per metric (among cells that did not stop on an error;
/// `converged_at` among converged ones).
pub fn best_cells(sweep: &Sweep, points: &[Point]) -> std::collections::BTreeMap<String, Best> {
    let mut best = std::collections::BTreeMap::new();
    for metric in Metric::ALL {
        let candidate = points
            .iter()
            .filter(|point| point.outcome != Ending::Error)
            .filter_map(|point| point.metric(metric).map(|value| (point, value)))
            .reduce(|a, b| {
                let better = if metric.larger_is_better() {
                    b.1 > a.1
                } else {
                    b.1 < a.1
                };
                if better { b } else { a }
            });
        if let Some((row, value)) = candidate {
            best.insert(
                metric.name().to_owned(),
                Best {
                    cell: row.cell,
                    values: sweep.values(row.cell),
                    value,
                },
            );
        }
    }
    best
}

/// Progress of a running sweep (cells done of the run's total).
pub type Progress<'a> = dyn Fn(usize, usize) + 'a;

/// What receives each finished row, on the worker thread that ran it (in
/// any order).
pub type RowSink<'a> = dyn Fn(&Row) -> Result<(), SweepError> + Sync + 'a;

/// Runs `cells` on `jobs` threads, calling `sink` with each row as its cell
/// finishes and `progress` after each chunk of 64 cells; once `stop` is
/// set no further cell starts. Returns the compact points of the cells run.
pub fn run_cells(
    sweep: &Sweep,
    cells: &[usize],
    jobs: usize,
    stop: &AtomicBool,
    progress: &Progress<'_>,
    sink: &RowSink<'_>,
) -> Result<Vec<Point>, SweepError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .thread_name(|i| format!("sweep-{i}"))
        .build()
        .map_err(|error| {
            SweepError::Options(format!("cannot start the worker threads: {error}"))
        })?;
    let mut points: Vec<Point> = Vec::with_capacity(cells.len());
    for chunk in cells.chunks(CHUNK) {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let done: Vec<Option<Point>> = pool.install(|| {
            chunk
                .par_iter()
                .map(|&cell| {
                    if stop.load(Ordering::Relaxed) {
                        return Ok(None);
                    }
                    let row = sweep.run_cell(cell);
                    sink(&row)?;
                    // Only the compact points stay in memory (for the picture and the summary).
                    Ok(Some(Point::of(&row)))
                })
                .collect::<Result<_, SweepError>>()
        })?;
        points.extend(done.into_iter().flatten());
        progress(points.len(), cells.len());
    }
    Ok(points)
}

/// Options of `flockfield sweep`.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Output directory (created).
    pub out_dir: PathBuf,
    /// Worker threads.
    pub jobs: usize,
    /// Which cells.
    pub shard: Shard,
}

/// Runs a sweep (or its `options.shard`) into `options.out_dir`: `sweep.csv`,
/// `sweep.png` (one or two axes), `summary.json`, resuming the rows a killed
/// or interrupted run of the same sweep and shard left there
/// ([`shard_dir`]). `resumed` is told how many cells were already done
/// before any cell runs. `stop` interrupts it: no further cell starts, and
/// every finished row stays in `sweep.partial.csv` for the next run.
pub fn run(
    sweep: &Sweep,
    options: &SweepOptions,
    stop: &AtomicBool,
    resumed: &dyn Fn(usize, usize),
    progress: &Progress<'_>,
) -> Result<SweepSummary, SweepError> {
    let started = Instant::now();
    let dir = &options.out_dir;
    let shard = options.shard;
    std::fs::create_dir_all(dir).map_err(|e| file_error(dir, e))?;
    let header = sweep.csv_header();
    let on_disk = shard_dir::open(dir, sweep, shard)?;
    let total = sweep.cells_of(shard).count();
    let already = on_disk.lines.len();
    resumed(already, total);
    // The swept scenario beside the rows: a merge (or a person) rebuilds the sweep from it.
    let scenario_path = dir.join(SCENARIO_FILE);
    crate::config::save(&sweep.scenario.scenario, &scenario_path)?;
    shard_dir::write_state(dir, sweep, shard, already)?;
    let remaining: Vec<usize> = sweep
        .cells_of(shard)
        .filter(|cell| !on_disk.lines.contains_key(cell))
        .collect();
    let mut lines = on_disk.lines.clone();
    if !remaining.is_empty() {
        let writer = std::sync::Mutex::new(shard_dir::RowWriter::open(dir, &header, &on_disk)?);
        let new_lines = std::sync::Mutex::new(Vec::new());
        let points = run_cells(
            sweep,
            &remaining,
            options.jobs,
            stop,
            &|done, _| progress(already + done, total),
            &|row| {
                let line = row.csv();
                writer
                    .lock()
                    .map_err(|_| SweepError::Options("a worker thread failed".to_owned()))?
                    .append(&line)?;
                if let Ok(mut new_lines) = new_lines.lock() {
                    new_lines.push((row.cell, line));
                }
                Ok(())
            },
        )?;
        let mut writer = writer
            .into_inner()
            .map_err(|_| SweepError::Options("a worker thread failed".to_owned()))?;
        writer.sync()?;
        if points.len() < remaining.len() {
            return Err(SweepError::Interrupted {
                done: already + points.len(),
                total,
                path: writer.path().to_owned(),
            });
        }
        lines.extend(
            new_lines
                .into_inner()
                .map_err(|_| SweepError::Options("a worker thread failed".to_owned()))?,
        );
    }
    shard_dir::complete(dir, &header, &lines)?;
    // The picture and the summary from the rows as written (the resumed
    // ones and the new alike).
    let columns = PointColumns::of(&header);
    let points: Vec<Point> = lines
        .iter()
        .map(|(cell, line)| columns.parse(*cell, line))
        .collect();
    let run = RunTiming {
        wall: started.elapsed(),
        jobs: options.jobs,
        resumed: already,
    };
    finish(sweep, shard, &points, dir, run)
}

/// How a run of rows went: its wall time, threads, and the cells it found
/// done (the pace counts the cells it ran).
struct RunTiming {
    wall: Duration,
    jobs: usize,
    resumed: usize,
}

/// Writes `sweep.png` and `summary.json` for `rows`.
fn finish(
    sweep: &Sweep,
    shard: Shard,
    rows: &[Point],
    out_dir: &Path,
    run: RunTiming,
) -> Result<SweepSummary, SweepError> {
    let RunTiming {
        wall,
        jobs,
        resumed,
    } = run;
    if sweep.axes.len() <= 2 {
        let path = out_dir.join("sweep.png");
        picture::write(sweep, rows, &path)?;
    }
    let mut outcomes = std::collections::BTreeMap::new();
    for outcome in Ending::ALL {
        outcomes.insert(
            outcome.name().to_owned(),
            rows.iter().filter(|row| row.outcome == outcome).count(),
        );
    }
    let summary = SweepSummary {
        id: sweep.id(),
        scenario: sweep.scenario.scenario.scene.name.clone(),
        axes: sweep.axes.iter().map(|axis| axis.spec.clone()).collect(),
        t_end: sweep.t_end_secs,
        metric: sweep.metric,
        cells: sweep.cell_count(),
        shard,
        rows: rows.len(),
        outcomes,
        best: best_cells(sweep, rows),
        wall_secs: wall.as_secs_f64(),
        cells_per_sec: rows.len().saturating_sub(resumed) as f64 / wall.as_secs_f64().max(1e-9),
        jobs,
        resumed,
    };
    write_summary(out_dir, &summary)?;
    Ok(summary)
}

/// Writes `DIR/summary.json`.
fn write_summary(out_dir: &Path, summary: &SweepSummary) -> Result<(), SweepError> {
    let path = out_dir.join("summary.json");
    let json = serde_json::to_string_pretty(summary).map_err(|e| file_error(&path, e))?;
    crate::io::write_atomically(&path, json.as_bytes()).map_err(|e| file_error(&path, e))
}

/// The swept scenario's file in a sweep's directory.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// Joins the shards of one sweep into `out_dir` (the `sweep.csv` an
/// unsharded run writes, its picture and summary). Each of `dirs` is a shard's
/// directory or one that holds them (a plan's: its `shard_K`); the sweep is
/// rebuilt from the first shard's files. Refuses shards of different sweeps,
/// repeated or missing shards, and incomplete ones (naming their missing
/// cells).
pub fn merge_dirs(dirs: &[PathBuf], out_dir: &Path) -> Result<SweepSummary, SweepError> {
    let mut shards = Vec::new();
    for dir in dirs {
        if !dir.is_dir() {
            return Err(SweepError::Options(format!(
                "{}: no such directory (give a shard's directory, or a planned sweep's)",
                dir.display()
            )));
        }
        let found = shard_dir::find_shards(dir)?;
        if found.is_empty() {
            return Err(SweepError::Options(format!(
                "{}: no shard here (no shard.json, and no subdirectory with one)",
                dir.display()
            )));
        }
        shards.extend(found);
    }
    let first = shards
        .first()
        .ok_or_else(|| SweepError::Options("give the shards' directories to merge".to_owned()))?;
    let sweep = shard_dir::sweep_of(first)?;
    merge(&sweep, &shards, out_dir)
}

/// Joins the shard directories `dirs` of `sweep` into `out_dir`.
pub fn merge(sweep: &Sweep, dirs: &[PathBuf], out_dir: &Path) -> Result<SweepSummary, SweepError> {
    let started = Instant::now();
    let shards = shards_of(sweep, dirs)?;
    let lines = rows_of(sweep, &shards)?;
    let header = sweep.csv_header();
    std::fs::create_dir_all(out_dir).map_err(|e| file_error(out_dir, e))?;
    let mut csv = header.clone();
    csv.push('\n');
    for (_, line) in &lines {
        csv.push_str(line);
        csv.push('\n');
    }
    let csv_path = out_dir.join("sweep.csv");
    crate::io::write_atomically(&csv_path, csv.as_bytes()).map_err(|e| file_error(&csv_path, e))?;
    // The picture and the summary need the rows as numbers: run nothing, parse them.
    let columns = PointColumns::of(&header);
    let rows: Vec<Point> = lines
        .iter()
        .map(|(cell, line)| columns.parse(*cell, line))
        .collect();
    let run = RunTiming {
        wall: started.elapsed(),
        jobs: 1,
        resumed: 0,
    };
    finish(sweep, Shard::ALL, &rows, out_dir, run)
}

/// The points of the rows finished so far in `dir` (a planned sweep's, one
/// holding shard directories, a shard's or a merged sweep's), complete
/// shards and partial ones alike.
pub fn points_in(dir: &Path, sweep: &Sweep) -> Result<Vec<Point>, SweepError> {
    let header = sweep.csv_header();
    let columns = PointColumns::of(&header);
    // The shards' rows (a merged sweep's own `sweep.csv` when it has none).
    let shards = shard_dir::find_shards(dir)?;
    let mut points = Vec::new();
    for shard in shards {
        let rows = shard_dir::read_rows(&shard, &header)?;
        points.extend(
            rows.lines
                .iter()
                .map(|(cell, line)| columns.parse(*cell, line)),
        );
    }
    points.retain(|point| point.cell < sweep.cell_count());
    Ok(points)
}

/// The id, axes and shard a shard's directory says it holds: its
/// `shard.json`, or an older shard's `summary.json`.
fn shard_identity(dir: &Path) -> Result<(String, Vec<AxisSpec>, Shard), SweepError> {
    if let Some(state) = shard_dir::read_state(dir)? {
        return Ok((state.id, state.axes, state.shard));
    }
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| file_error(&path, e))?;
    let summary: SweepSummary = serde_json::from_str(&text).map_err(|e| file_error(&path, e))?;
    Ok((summary.id, summary.axes, summary.shard))
}

/// Each directory's shard, checked: of this sweep (its id), none twice, all
/// of one split, none missing.
fn shards_of(sweep: &Sweep, dirs: &[PathBuf]) -> Result<Vec<(Shard, PathBuf)>, SweepError> {
    let id = sweep.id();
    let mut shards: Vec<(Shard, PathBuf)> = Vec::new();
    for dir in dirs {
        let (shard_id, axes, shard) = shard_identity(dir)?;
        if shard_id != id {
            return Err(SweepError::Options(format!(
                "{}: shard of another sweep (id {shard_id}, axes {}); this sweep is {id} ({})",
                dir.display(),
                axes.iter()
                    .map(AxisSpec::to_string)
                    .collect::<Vec<_>>()
                    .join(" "),
                sweep
                    .axes
                    .iter()
                    .map(Axis::spec_text)
                    .collect::<Vec<_>>()
                    .join(" ")
            )));
        }
        if let Some((_, other)) = shards.iter().find(|(s, _)| *s == shard) {
            return Err(SweepError::Options(format!(
                "{} and {} are the same shard {}/{}",
                other.display(),
                dir.display(),
                shard.index,
                shard.count
            )));
        }
        shards.push((shard, dir.clone()));
    }
    let count = shards.first().map_or(1, |(s, _)| s.count);
    if let Some((s, dir)) = shards.iter().find(|(s, _)| s.count != count) {
        return Err(SweepError::Options(format!(
            "{}: shard {}/{} of a split into {} shards; the others are of {count}",
            dir.display(),
            s.index,
            s.count,
            s.count
        )));
    }
    let missing: Vec<String> = (0..count)
        .filter(|k| !shards.iter().any(|(s, _)| s.index == *k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Options(format!(
            "shards missing: {} (give every shard's directory; a shard not started yet has none)",
            missing.join(", ")
        )));
    }
    shards.sort_by_key(|(shard, _)| shard.index);
    Ok(shards)
}

/// Up to ten cells of `cells`, and how many there are: "3, 7, 11 (3 cells)".
fn cells_text(cells: &[usize]) -> String {
    let shown: Vec<String> = cells.iter().take(10).map(usize::to_string).collect();
    let more = if cells.len() > 10 { ", …" } else { "" };
    format!("{}{more} ({} cells)", shown.join(", "), cells.len())
}

/// Every shard's rows, back in cell order, checked to be the sweep's cells
/// exactly once; an incomplete shard is refused with its missing cells.
fn rows_of(sweep: &Sweep, shards: &[(Shard, PathBuf)]) -> Result<Vec<(usize, String)>, SweepError> {
    let mut lines: Vec<(usize, String)> = Vec::with_capacity(sweep.cell_count());
    let header = sweep.csv_header();
    let mut incomplete = Vec::new();
    for (shard, dir) in shards {
        let rows = shard_dir::read_rows(dir, &header)?;
        let missing: Vec<usize> = sweep
            .cells_of(*shard)
            .filter(|cell| !rows.lines.contains_key(cell))
            .collect();
        if !rows.complete || !missing.is_empty() {
            incomplete.push(format!(
                "shard {}/{} ({}) has {} of {} cells; missing: {}",
                shard.index,
                shard.count,
                dir.display(),
                rows.lines.len(),
                sweep.cells_of(*shard).count(),
                cells_text(&missing)
            ));
            continue;
        }
        lines.extend(rows.lines);
    }
    if !incomplete.is_empty() {
        return Err(SweepError::Options(format!(
            "{}\nrun those shards again with the same command (each resumes where it \
             stopped; a planned sweep: sbatch --array=K DIR/sweep.sbatch)",
            incomplete.join("\n")
        )));
    }
    lines.sort_by_key(|(cell, _)| *cell);
    if lines.len() != sweep.cell_count()
        || lines.iter().enumerate().any(|(i, (cell, _))| i != *cell)
    {
        return Err(SweepError::Options(format!(
            "the shards hold {} rows for {} cells; a shard is incomplete",
            lines.len(),
            sweep.cell_count()
        )));
    }
    Ok(lines)
}

/// Where the picture's and the summary's numbers are in a row, found by
/// name in the sweep's header.
struct PointColumns {
    outcome: Option<usize>,
    metrics: [Option<usize>; 8],
}

impl PointColumns {
    fn of(header: &str) -> Self {
        let column = |name: &str| header.split(',').position(|c| c == name);
        Self {
            outcome: column("outcome"),
            metrics: Metric::ALL.map(|metric| column(metric.name())),
        }
    }

    /// The point of a CSV line.
    fn parse(&self, cell: usize, line: &str) -> Point {
        let fields: Vec<&str> = line.split(',').collect();
        let field = |index: Option<usize>| index.and_then(|i| fields.get(i).copied());
        let outcome = Ending::ALL
            .into_iter()
            .find(|outcome| field(self.outcome) == Some(outcome.name()))
            .unwrap_or(Ending::Error);
        Point {
            cell,
            outcome,
            metrics: self.metrics.map(|index| {
                field(index)
                    .and_then(|f| f.parse::<f64>().ok())
                    .unwrap_or(f64::NAN)
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::pace_text;

    #[test]
    fn a_slow_sweep_reads_as_seconds_a_cell_not_zero_cells_a_second() {
        assert_eq!(pace_text(218.6), "219 cells/s");
        assert_eq!(pace_text(1.5), "1.5 cells/s");
        assert_eq!(pace_text(0.2035), "4.9 s a cell");
        assert_eq!(pace_text(0.0), "no cell yet");
        assert_eq!(pace_text(f64::NAN), "no cell yet");
    }
}
