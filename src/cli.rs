//! The command line (clap derive; the doc comments are `--help`). Results go
//! to stdout through `out!`, which ends a command quietly when its reader
//! closed the pipe.

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::app::AppOptions;
use crate::config;
use crate::figures::{self, FiguresOptions, Format};
use crate::headless::{self, FieldChoice, RenderOptions};
use crate::io::gif::Palette;
use crate::render::colormap::Colormap;
use crate::report::{self, ReportOptions};
use crate::scene::{Outside, Style, ViewSettings};
use crate::simulate::{self, SimulateError, SimulateOptions};
use crate::sweep::{AxisSpec, Metric, Shard};

/// Stdout was closed under the command (`flockfield … | head`): the reader
/// has what it wanted, so the command ends quietly ([`run`] returns success).
#[derive(Debug, thiserror::Error)]
#[error("stdout is closed")]
pub struct StdoutClosed;

/// A write to stdout that failed: [`StdoutClosed`] for a closed pipe, else the error.
fn stdout_error(error: std::io::Error) -> anyhow::Error {
    if error.kind() == std::io::ErrorKind::BrokenPipe {
        StdoutClosed.into()
    } else {
        anyhow::Error::new(error).context("writing to stdout")
    }
}

/// `println!` that returns an error instead of panicking when stdout fails
/// (`?` in a function returning `anyhow::Result`).
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*).map_err(stdout_error)?
    }};
}

/// Flocking of car-like robots under the Lyapunov-based control scheme:
/// split/rejoin around obstacles, simulated exactly.
#[derive(Debug, Parser)]
#[command(name = "flockfield", version, about, long_about = None)]
pub struct Cli {
    /// What to do (default: `run` on the built-in arrowhead scenario).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands, each with its arguments as one struct.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Open the live window on a scenario (default: the built-in `arrowhead`).
    Run(RunArgs),
    /// Integrate a scenario, write its trajectory (CSV) and summary (JSON).
    Simulate(SimulateArgs),
    /// Render a scenario headless to PNG frames, an animated GIF and/or an
    /// H.264 MP4 (no window or display needed).
    Render(RenderArgs),
    /// Map the parameter space: every cell of a grid over one to three
    /// parameters is a full `simulate` run; writes DIR/sweep.csv,
    /// DIR/sweep.png (one or two axes) and DIR/summary.json.
    Sweep(SweepArgs),
    /// Join the shards of a sweep (`sweep --shard K/N`, or a planned sweep's
    /// directory) into one.
    SweepMerge(SweepMergeArgs),
    /// How far a sharded or planned sweep has got: cells done per shard and
    /// in all, the pace and the time left (read from its files).
    SweepStatus(SweepStatusArgs),
    /// The paper's figures for a scenario: DIR/trajectories (six panels, like
    /// Figs. 4 and 6), DIR/signals (θ, σ, η, v, ω, L, formation error and
    /// clearances over time, like Figs. 5 and 7) and DIR/summary.md.
    Figures(FiguresArgs),
    /// One run as a self-contained web page, DIR/index.html: the scenario's
    /// parameters, the summary, both figures, a GIF of the run and what
    /// happened when (no network needed to view it).
    Report(ReportArgs),
    /// List the built-in scenarios.
    Scenarios,
    /// Write a swarm of N boids (a lattice, ring, wedge or packed disk, every
    /// boid in its slot, two disks and the target scaled with the flock); or,
    /// with --random, a random scenario from a seed.
    Generate(GenerateArgs),
    /// Run K random scenarios (seeds S, S+1, …) to a horizon, checking every
    /// accepted step (finite, inside the domain of L by more than f64
    /// resolves, L not rising beyond its rounding); print the tally; exit 1 if
    /// any invariant broke. A run the simulation stops counts as broken.
    CheckInvariants(CheckInvariantsArgs),
}

/// `flockfield run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// A scenario file, or a built-in name (`flockfield scenarios` lists them all).
    scenario: Option<PathBuf>,
    /// Close after this many frames (for smoke tests).
    #[arg(long, hide = true)]
    max_frames: Option<u64>,
    /// Predict the whole future after every change (the what-if paths): on or off.
    #[arg(long, default_value_t = OnOff(AppOptions::default().prediction))]
    prediction: OnOff,
    /// Presenter pacing (slower while the flock splits and rejoins): on or off.
    #[arg(long, default_value_t = OnOff(AppOptions::default().pacing))]
    pacing: OnOff,
    /// Start in presentation mode (no panel, status line, timeline or colour bar; P toggles).
    #[arg(long)]
    presentation: bool,
    /// Simulation speed at the start, in sim-seconds per second (0.01 to 1000).
    #[arg(long, default_value_t = AppOptions::default().speed)]
    speed: f64,
    /// Open paused at the start (Space plays).
    #[arg(long)]
    paused: bool,
}

impl Default for RunArgs {
    /// `flockfield` alone: the window on the built-in scenario.
    fn default() -> Self {
        let app = AppOptions::default();
        Self {
            scenario: None,
            max_frames: app.max_frames,
            prediction: OnOff(app.prediction),
            pacing: OnOff(app.pacing),
            presentation: app.presentation,
            speed: app.speed,
            paused: app.paused,
        }
    }
}

impl RunArgs {
    /// The window's options (the speed checked).
    pub fn into_options(self) -> anyhow::Result<(PathBuf, AppOptions)> {
        let speed = self.speed;
        if !(speed.is_finite() && crate::runner::SPEED_RANGE.contains(&speed)) {
            anyhow::bail!(
                "--speed {speed}: give sim-seconds per second from {} to {}",
                crate::runner::SPEED_RANGE.start(),
                crate::runner::SPEED_RANGE.end()
            );
        }
        let path = self
            .scenario
            .unwrap_or_else(|| PathBuf::from(config::DEFAULT_SCENARIO));
        let options = AppOptions {
            max_frames: self.max_frames,
            prediction: self.prediction.0,
            pacing: self.pacing.0,
            presentation: self.presentation,
            speed,
            paused: self.paused,
        };
        Ok((path, options))
    }

    fn run(self) -> anyhow::Result<ExitCode> {
        let (path, options) = self.into_options()?;
        let valid = load_scenario(&path)?;
        crate::app::run(valid, options).with_context(|| {
            format!(
                "running {} (without a display, `flockfield render {} --out DIR` renders frames headless)",
                path.display(),
                path.display()
            )
        })?;
        Ok(ExitCode::SUCCESS)
    }
}

/// `flockfield simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// A scenario file, or a built-in name (`flockfield scenarios` lists them).
    scenario: PathBuf,
    /// Simulated duration in seconds.
    #[arg(long, default_value_t = SimulateOptions::default().t_end_secs, allow_negative_numbers = true)]
    t_end: f64,
    /// Seconds between trajectory samples.
    #[arg(long, default_value_t = SimulateOptions::default().sample_dt_secs, allow_negative_numbers = true)]
    sample_dt: f64,
    /// Trajectory CSV (`t,boid,x,y,theta,v,omega,sigma,eta,L`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Summary JSON (also printed to stdout).
    #[arg(long)]
    summary: Option<PathBuf>,
    /// Relative tolerance of the integrator (default: the scenario's). The local
    /// error allowed is atol + rtol·|y|, so for state values below atol/rtol the
    /// absolute tolerance is the tighter limit: with --rtol 1e-12 and the default
    /// atol 1e-9 that is every value below 1000; give --atol too.
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Absolute tolerance of the integrator (state units; default: the scenario's).
    #[arg(long, allow_negative_numbers = true)]
    atol: Option<f64>,
}

impl SimulateArgs {
    /// The scenario's path and the run's options.
    pub fn into_options(self) -> (PathBuf, SimulateOptions) {
        let options = SimulateOptions {
            t_end_secs: self.t_end,
            sample_dt_secs: self.sample_dt,
            rtol: self.rtol,
            atol: self.atol,
            out: self.out,
            summary: self.summary,
        };
        (self.scenario, options)
    }
}

/// `flockfield render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// A scenario file, or a built-in name (`flockfield scenarios` lists them).
    scenario: PathBuf,
    /// Output directory for frame_00000.png … and frames.csv.
    #[arg(long, required_unless_present_any = ["gif", "mp4"])]
    out: Option<PathBuf>,
    /// An animated GIF of the same frames (played at one sim-second per second).
    #[arg(long)]
    gif: Option<PathBuf>,
    /// The GIF's colours: global (one palette; each frame stores only what changed: small
    /// files) or frame (a palette per frame, every frame whole).
    #[arg(long, default_value_t = RenderOptions::default().gif_palette)]
    gif_palette: Palette,
    /// An H.264 MP4 of the same frames (one sim-second per second; even width and height).
    #[arg(long)]
    mp4: Option<PathBuf>,
    /// Simulated duration in seconds.
    #[arg(long, default_value_t = RenderOptions::default().t_end_secs, allow_negative_numbers = true)]
    t_end: f64,
    /// Frames per simulated second.
    #[arg(long, default_value_t = RenderOptions::default().fps, allow_negative_numbers = true)]
    fps: f64,
    /// Frame size, WIDTHxHEIGHT.
    #[arg(long, default_value_t = FrameSize(RenderOptions::default().size))]
    size: FrameSize,
    /// Heat map: leader, flock, boid:N (1-based) or off.
    #[arg(long, default_value_t = RenderOptions::default().field)]
    field: FieldChoice,
    /// The heat map at 1/N of the width and height (1: every pixel), or auto:
    /// as fine as a budget of field terms allows (every pixel for the paper's
    /// scenarios up to 1920x1080; 1/5 for a thousand boids at 1280x720).
    #[arg(long, default_value_t = RenderOptions::default().field_scale)]
    field_scale: crate::render::upsample::FieldScale,
    /// Trails of past positions: on or off.
    #[arg(long, default_value_t = OnOff(RenderOptions::default().view.trails))]
    trails: OnOff,
    /// The predicted paths and markers (from each frame's state): on or off.
    #[arg(long, default_value_t = OnOff(RenderOptions::default().prediction))]
    prediction: OnOff,
    /// Render only these simulated times (seconds, comma-separated), e.g. 0,20,300.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    frame_at: Option<Vec<f64>>,
    /// dark, or paper (white background, light-grey field, dark lines: for figures).
    #[arg(long, default_value_t = RenderOptions::default().view.style)]
    style: Style,
    /// The heat map's colour map: viridis, magma or inferno.
    #[arg(long, default_value_t = RenderOptions::default().view.colormap)]
    colormap: Colormap,
    /// Outside the domain of L: tint (a faint tint, outlined) or hatch (magenta stripes).
    #[arg(long, default_value_t = RenderOptions::default().view.outside)]
    outside: Outside,
    /// Each boid's number next to it: on or off.
    #[arg(long, default_value_t = OnOff(RenderOptions::default().view.labels))]
    labels: OnOff,
    /// A legend at the bottom left: on or off.
    #[arg(long, default_value_t = OnOff(RenderOptions::default().view.legend))]
    legend: OnOff,
    /// The simulated time at the top left: on or off.
    #[arg(long, default_value_t = OnOff(RenderOptions::default().view.timestamp))]
    timestamp: OnOff,
}

impl RenderArgs {
    /// The scenario's path and the render's options.
    pub fn into_options(self) -> (PathBuf, RenderOptions) {
        let defaults = RenderOptions::default();
        let options = RenderOptions {
            out_dir: self.out,
            gif: self.gif,
            gif_palette: self.gif_palette,
            mp4: self.mp4,
            t_end_secs: self.t_end,
            fps: self.fps,
            size: self.size.0,
            field: self.field,
            field_scale: self.field_scale,
            view: ViewSettings {
                trails: self.trails.0,
                style: self.style,
                colormap: self.colormap,
                outside: self.outside,
                labels: self.labels.0,
                legend: self.legend.0,
                timestamp: self.timestamp.0,
                ..defaults.view
            },
            prediction: self.prediction.0,
            frame_at: self.frame_at,
            ..defaults
        };
        (self.scenario, options)
    }

    fn run(self) -> anyhow::Result<ExitCode> {
        let (scenario, options) = self.into_options();
        let valid = load_scenario(&scenario)?;
        let total = headless::frame_times(&options)?.len();
        let progress = DelayedProgress::new(
            total as u64,
            "{bar:40} {pos}/{len} frames  {per_sec}  [{elapsed_precise} elapsed, {eta} left]",
        );
        let report = headless::run(&valid, &options, |done, _| {
            progress.update(done as u64, None);
        });
        progress.finish();
        let report = report.with_context(|| format!("rendering {}", scenario.display()))?;
        let per_frame =
            |total: Duration| total.as_secs_f64() * 1000.0 / report.frames.max(1) as f64;
        out!(
            "{} frames in {:.2} s ({:.1} frames/s) on {}: simulate {:.1} ms, render+readback {:.1} ms, waiting for the encoders {:.1} ms per frame",
            report.frames,
            report.elapsed.as_secs_f64(),
            report.frames as f64 / report.elapsed.as_secs_f64().max(1e-9),
            report.adapter,
            per_frame(report.simulate),
            per_frame(report.render),
            per_frame(report.encode_wait),
        );
        Ok(ExitCode::SUCCESS)
    }
}

/// `flockfield sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A scenario file, or a built-in name (`flockfield scenarios` lists them).
    scenario: PathBuf,
    /// An axis, `NAME=FROM:TO:COUNT[:log]` (NAME as in the scenario file:
    /// gains.alpha, limits.v_max, gains.alpha.3 for boid 3, obstacles.1.radius); one to three.
    #[arg(long = "vary", required = true, value_parser = AxisSpec::parse)]
    vary: Vec<AxisSpec>,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// Simulated seconds per cell.
    #[arg(long, default_value_t = 300.0, allow_negative_numbers = true)]
    t_end: f64,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run the cells K, K+N, K+2N, … only (0 ≤ K < N), for batch systems.
    #[arg(long, default_value_t = Shard::ALL)]
    shard: Shard,
    /// The metric of the picture: converged_at, min_obstacle_clearance,
    /// min_boid_clearance, max_abs_v, max_abs_omega, final_formation_error,
    /// final_leader_distance or steps.
    #[arg(long, default_value_t = Metric::ConvergedAt)]
    metric: Metric,
    /// Refuse grids of more cells than this.
    #[arg(long, default_value_t = crate::sweep::DEFAULT_MAX_CELLS)]
    max_cells: usize,
    /// Plan the sweep for a batch system instead of running it: a pilot of
    /// three cells, then OUT/sweep.sbatch (an array of --shards tasks),
    /// OUT/plan.json and OUT/scenario.toml. `slurm` is the one system.
    #[arg(long, value_parser = ["slurm"], conflicts_with = "shard")]
    plan: Option<String>,
    /// Array tasks of the plan.
    #[arg(long, requires = "plan")]
    shards: Option<usize>,
    /// CPUs (worker threads) per array task of the plan.
    #[arg(long, default_value_t = 1, requires = "plan")]
    cpus_per_task: usize,
    /// `#SBATCH --partition` of the plan.
    #[arg(long, requires = "plan")]
    partition: Option<String>,
    /// `#SBATCH --account` of the plan.
    #[arg(long, requires = "plan")]
    account: Option<String>,
}

/// `flockfield sweep-merge`.
#[derive(Debug, Args)]
pub struct SweepMergeArgs {
    /// The shards' directories, or one directory holding them (a planned sweep's).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory (created); default: the one directory given.
    #[arg(long)]
    out: Option<PathBuf>,
}

impl SweepMergeArgs {
    fn run(self) -> anyhow::Result<ExitCode> {
        let out = match (&self.out, self.dirs.as_slice()) {
            (Some(out), _) => out.clone(),
            (None, [dir]) => dir.clone(),
            (None, _) => anyhow::bail!("give --out DIR: where the merged sweep goes"),
        };
        let summary = crate::sweep::merge_dirs(&self.dirs, &out)?;
        out!("merged {} cells into {}", summary.rows, out.display());
        Ok(ExitCode::SUCCESS)
    }
}

/// `flockfield sweep-status`.
#[derive(Debug, Args)]
pub struct SweepStatusArgs {
    /// A planned sweep's directory, or one holding shard directories.
    dir: PathBuf,
}

impl SweepStatusArgs {
    fn run(self) -> anyhow::Result<ExitCode> {
        let status = crate::sweep::status::read(&self.dir)?;
        out!("{}", status.text().trim_end());
        Ok(ExitCode::SUCCESS)
    }
}

/// `flockfield figures`.
#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// A scenario file, or a built-in name (`flockfield scenarios` lists them; not with --paper).
    #[arg(required_unless_present = "paper", conflicts_with = "paper")]
    scenario: Option<PathBuf>,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// png or svg.
    #[arg(long, default_value_t = FiguresOptions::default().format)]
    format: Format,
    /// The paper's four scenarios into DIR/NAME/, and
    /// DIR/log-vs-quadratic: the printed log attraction beside the
    /// quadratic form at the same times.
    #[arg(long)]
    paper: bool,
    /// Simulated duration in seconds.
    #[arg(long, default_value_t = FiguresOptions::default().t_end_secs, allow_negative_numbers = true)]
    t_end: f64,
    /// The panels' times (seconds, comma-separated; default: start, formed,
    /// split, mid-passage, rejoined, end).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    at: Option<Vec<f64>>,
    /// The follower plotted beside the leader (1-based; default: boid 4).
    #[arg(long)]
    follower: Option<usize>,
    /// Width of each figure in pixels.
    #[arg(long, default_value_t = FiguresOptions::default().width)]
    width: u32,
}

impl FiguresArgs {
    /// The figures' options.
    pub fn into_options(&self) -> FiguresOptions {
        FiguresOptions {
            t_end_secs: self.t_end,
            format: self.format,
            width: self.width,
            at: self.at.clone(),
            follower: self.follower,
            ..FiguresOptions::default()
        }
    }
}

/// `flockfield report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A scenario file, or a built-in name (`flockfield scenarios` lists them).
    scenario: PathBuf,
    /// Output directory (created).
    #[arg(long)]
    out: PathBuf,
    /// Simulated duration in seconds.
    #[arg(long, default_value_t = ReportOptions::default().t_end_secs, allow_negative_numbers = true)]
    t_end: f64,
    /// Width of the figures in pixels.
    #[arg(long, default_value_t = ReportOptions::default().width)]
    width: u32,
    /// The GIF of the run (needs a GPU adapter; lavapipe will do): on or off.
    #[arg(long, default_value_t = OnOff(ReportOptions::default().gif))]
    gif: OnOff,
    /// The GIF's size, WIDTHxHEIGHT.
    #[arg(long, default_value_t = FrameSize(ReportOptions::default().gif_size))]
    gif_size: FrameSize,
    /// The GIF's frames, spread over the run.
    #[arg(long, default_value_t = ReportOptions::default().gif_frames)]
    gif_frames: u32,
}

impl ReportArgs {
    /// The report's options.
    pub fn into_options(&self) -> ReportOptions {
        ReportOptions {
            t_end_secs: self.t_end,
            width: self.width,
            gif: self.gif.0,
            gif_size: self.gif_size.0,
            gif_frames: self.gif_frames,
        }
    }

    fn run(self) -> anyhow::Result<ExitCode> {
        let options = self.into_options();
        let (scenario, out) = (self.scenario, self.out);
        let valid = load_scenario(&scenario)?;
        let started = Instant::now();
        let outcome = report::run(&valid, &scenario.display().to_string(), &options, &out)
            .with_context(|| format!("report of {} into {}", scenario.display(), out.display()))?;
        if let Some(why) = &outcome.no_animation
            && options.gif
        {
            log::warn!("{}: no GIF in the report: {why}", scenario.display());
        }
        out!(
            "wrote {} ({} files) in {:.2} s",
            outcome.page.display(),
            outcome.files.len(),
            started.elapsed().as_secs_f64()
        );
        if let Some(why) = outcome.recording.stop() {
            log::error!(
                "{}: the simulation stopped at t = {:.6} s: {why}; the report shows the run up to then",
                scenario.display(),
                outcome.recording.end_secs()
            );
            return Ok(ExitCode::from(2));
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// `--layout`'s values in `--help` and its errors: the layouts by name.
impl clap::ValueEnum for crate::sim::swarm::SwarmLayout {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()))
    }
}

/// `flockfield generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Number of boids (≥ 1; with --random: default 1–50 at random).
    #[arg(long)]
    boids: Option<usize>,
    /// A random scenario instead (random gains over decades, formation,
    /// disks, walls, headings and speeds; every start inside the domain of L).
    #[arg(long)]
    random: bool,
    /// The seed of --random and of --layout packed (the same seed gives the same file).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// With --random: number of disks (default 0–10 at random).
    #[arg(long)]
    obstacles: Option<usize>,
    /// With --random: number of walls (default 0–3 at random).
    #[arg(long)]
    walls: Option<usize>,
    /// The followers' layout (not with --random): every boid starts in its
    /// slot, neighbours r_v apart edge to edge at rest, the disks and the
    /// target scaled with the flock.
    #[arg(long, default_value_t = crate::sim::swarm::SwarmLayout::Lattice)]
    layout: crate::sim::swarm::SwarmLayout,
    /// With --random: how the flock parks (`slide` also draws a final heading).
    #[arg(long, default_value = "paper", value_parser = parse_parking)]
    parking: crate::sim::parking::ParkingMode,
    /// The scenario file to write.
    #[arg(long)]
    out: PathBuf,
}

impl GenerateArgs {
    fn run(self) -> anyhow::Result<ExitCode> {
        let (scenario, what) = if self.random {
            let spec = crate::sim::random::RandomSpec {
                boids: self.boids,
                obstacles: self.obstacles,
                walls: self.walls,
                parking: self.parking,
            };
            let scenario =
                crate::sim::random::random_scenario(self.seed, spec).map_err(anyhow::Error::msg)?;
            let what = format!(
                "random, seed {}, {} boids",
                self.seed,
                scenario.scene.boids.len()
            );
            (scenario, what)
        } else {
            let Some(boids) = self.boids else {
                anyhow::bail!("--boids is missing; give the number of boids (or --random)");
            };
            crate::sim::params::check_boid_count("--boids", boids).map_err(anyhow::Error::msg)?;
            let spec = crate::sim::swarm::SwarmSpec {
                boids,
                layout: self.layout,
                seed: self.seed,
            };
            (
                crate::sim::swarm::swarm_scenario(spec),
                format!("{boids} boids, {}", self.layout),
            )
        };
        scenario.validate().map_err(|problems| {
            anyhow::anyhow!(
                "the generated scenario is not valid: {}",
                problems.headline()
            )
        })?;
        config::save(&scenario, &self.out)?;
        out!("wrote {} ({what})", self.out.display());
        Ok(ExitCode::SUCCESS)
    }
}

/// `flockfield check-invariants`.
#[derive(Debug, Args)]
pub struct CheckInvariantsArgs {
    /// How many scenarios.
    #[arg(long, default_value_t = 100)]
    count: u64,
    /// The first seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulated seconds per run. At the default, 100 random seeds take
    /// about 3–8 min of CPU per parking mode on this project's 2-core test
    /// machine (the runs share the cores); a single built-in well under a
    /// second, swarm-100 about 2 s.
    #[arg(long, default_value_t = 1000.0)]
    horizon: f64,
    /// Check these scenarios (files or built-in names, e.g. swarm-100)
    /// instead of random ones.
    #[arg(long, num_args = 1.., conflicts_with_all = ["count", "seed", "parking"])]
    scenario: Vec<PathBuf>,
    /// How the random scenarios park: `slide` draws a final heading too and
    /// slides every target into its slot (see `parking` in the README).
    #[arg(long, default_value = "paper", value_parser = parse_parking)]
    parking: crate::sim::parking::ParkingMode,
}

/// `paper` or `slide`.
fn parse_parking(text: &str) -> Result<crate::sim::parking::ParkingMode, String> {
    crate::sim::parking::ParkingMode::ALL
        .into_iter()
        .find(|mode| mode.name() == text)
        .ok_or_else(|| format!("is {text:?}; give paper or slide"))
}

impl CheckInvariantsArgs {
    fn run(self) -> anyhow::Result<ExitCode> {
        let horizon = self.horizon;
        if !(horizon.is_finite() && horizon > 0.0) {
            anyhow::bail!("--horizon is {horizon}; give the simulated seconds per run, > 0");
        }
        crate::simulate::check_sim_secs("--horizon", horizon).map_err(anyhow::Error::msg)?;
        let mut tally = crate::invariants::Tally::default();
        for path in &self.scenario {
            let valid = load_scenario(path)?;
            let check =
                crate::invariants::check_scenario(&path.display().to_string(), &valid, horizon);
            eprintln!("{}", check.describe());
            tally.add(&check);
        }
        let count = if self.scenario.is_empty() {
            self.count
        } else {
            0
        };
        let spec = crate::sim::random::RandomSpec {
            parking: self.parking,
            ..crate::sim::random::RandomSpec::default()
        };
        let seeds = self.seed..self.seed.saturating_add(count);
        for check in crate::invariants::check_seeds(seeds, spec, horizon, |check| {
            eprintln!("{}", check.describe());
        }) {
            tally.add(&check);
        }
        out!("{}", tally.describe().trim_end_matches('\n'));
        Ok(if tally.violations.is_empty() {
            ExitCode::SUCCESS
        } else {
            ExitCode::FAILURE
        })
    }
}

/// `WIDTHxHEIGHT` on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSize(pub [u32; 2]);

impl std::fmt::Display for FrameSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.0[0], self.0[1])
    }
}

impl std::str::FromStr for FrameSize {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        headless::parse_size(text).map(Self)
    }
}

/// `on` or `off` on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OnOff(pub bool);

impl std::fmt::Display for OnOff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0 { "on" } else { "off" })
    }
}

impl std::str::FromStr for OnOff {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "on" => Ok(Self(true)),
            "off" => Ok(Self(false)),
            _ => Err(format!("`{text}`: use on or off")),
        }
    }
}

/// Options the command line reads through the type's own parser and whose
/// default it shows by the type's own name.
macro_rules! read_by_name {
    ($($ty:ty => $name:expr),* $(,)?) => {$(
        impl std::str::FromStr for $ty {
            type Err = String;

            fn from_str(text: &str) -> Result<Self, String> {
                <$ty>::parse(text)
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}", $name(*self))
            }
        }
    )*};
}

read_by_name!(
    Style => Style::name,
    Outside => Outside::name,
    Colormap => Colormap::name,
    Palette => Palette::name,
    Format => Format::extension,
    Metric => Metric::name,
    Shard => |shard: Shard| format!("{}/{}", shard.index, shard.count),
);

/// Runs the parsed command line: one dispatch, each subcommand's arguments
/// run themselves.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match dispatch(cli) {
        Err(error) if error.downcast_ref::<StdoutClosed>().is_some() => Ok(ExitCode::SUCCESS),
        result => result,
    }
}

/// Runs the command `cli` names.
fn dispatch(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli
        .command
        .unwrap_or_else(|| Command::Run(RunArgs::default()))
    {
        Command::Run(args) => args.run(),
        Command::Simulate(args) => {
            let (path, options) = args.into_options();
            simulate_command(path, options)
        }
        Command::Render(args) => args.run(),
        Command::Sweep(args) => sweep_command(args),
        Command::SweepMerge(args) => args.run(),
        Command::SweepStatus(args) => args.run(),
        Command::Figures(args) => {
            let options = args.into_options();
            figures_command(args.scenario, args.paper, &options, &args.out)
        }
        Command::Report(args) => args.run(),
        Command::Generate(args) => args.run(),
        Command::CheckInvariants(args) => args.run(),
        Command::Scenarios => {
            for builtin in config::BUILTIN_SCENARIOS {
                let description = config::builtin(builtin.name)
                    .and_then(Result::ok)
                    .map(|valid| valid.scenario.scene.description)
                    .unwrap_or_default();
                out!("{:<14} {description}", builtin.name);
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn simulate_command(path: PathBuf, options: SimulateOptions) -> anyhow::Result<ExitCode> {
    // On a worker of rayon's pool: a large flock's pair rows then run on this
    // thread and one other, not on two others while this one sleeps (each
    // evaluation woke two threads; measured: swarm-1000 to 300 s ran faster).
    rayon::join(move || simulate_here(path, options), || ()).0
}

fn simulate_here(path: PathBuf, options: SimulateOptions) -> anyhow::Result<ExitCode> {
    let scenario = load_scenario(&path)?;
    // Positions in milliseconds of simulated time.
    let progress = DelayedProgress::new(
        (options.t_end_secs * 1000.0) as u64,
        "{bar:40} {msg} sim-s  [{elapsed_precise} elapsed, {eta} left]",
    );
    let result = simulate::run(&scenario, &options, |sample| {
        let t = sample.time_secs;
        progress.update((t * 1000.0) as u64, Some(format!("{t:.1}")));
    });
    progress.finish();
    match result {
        Ok(summary) => {
            out!(
                "{}",
                serde_json::to_string_pretty(&summary).context("summary to JSON")?
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(SimulateError::Stopped { error, summary }) => {
            out!(
                "{}",
                serde_json::to_string_pretty(&summary).context("summary to JSON")?
            );
            log::error!(
                "{}: the simulation stopped at t = {:.6} s: {error}; the files keep what was written up to then",
                path.display(),
                summary.t_end
            );
            Ok(ExitCode::from(2))
        }
        Err(error) => Err(error).with_context(|| format!("simulating {}", path.display())),
    }
}

fn figures_command(
    scenario: Option<PathBuf>,
    paper: bool,
    options: &FiguresOptions,
    out: &std::path::Path,
) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let (outcomes, extra) = if paper {
        let (outcomes, comparison) = figures::run_paper(options, out)
            .with_context(|| format!("figures --paper into {}", out.display()))?;
        (outcomes, Some(comparison))
    } else {
        let path = scenario.unwrap_or_else(|| PathBuf::from(config::DEFAULT_SCENARIO));
        let valid = load_scenario(&path)?;
        let outcome = figures::run(&valid, options, out)
            .with_context(|| format!("figures of {}", path.display()))?;
        (vec![outcome], None)
    };
    let mut stopped = false;
    for outcome in &outcomes {
        let recording = &outcome.recording;
        let times: Vec<&str> = outcome
            .panels
            .iter()
            .map(|(_, caption)| caption.as_str())
            .collect();
        out!("{}: panels {}", recording.name, times.join(", "));
        for file in &outcome.files {
            out!("  wrote {}", file.display());
        }
        if let Some(why) = recording.stop() {
            stopped = true;
            log::error!(
                "{}: the simulation stopped at t = {:.6} s: {why}; the figures show the run up to then",
                recording.name,
                recording.end_secs()
            );
        }
    }
    if let Some(path) = extra {
        out!("wrote {}", path.display());
    }
    out!("in {:.2} s", started.elapsed().as_secs_f64());
    Ok(if stopped {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}

fn sweep_command(args: SweepArgs) -> anyhow::Result<ExitCode> {
    use crate::sweep::{self, Sweep, SweepError, SweepOptions};
    let scenario = load_scenario(&args.scenario)?;
    let jobs = match args.jobs {
        Some(0) => anyhow::bail!("--jobs 0: give at least 1 worker thread"),
        Some(jobs) => jobs,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let (out, shard) = (args.out.clone(), args.shard);
    let sweep = Sweep::new(
        scenario,
        &args.vary,
        args.t_end,
        args.metric,
        args.max_cells,
    )?;
    if args.plan.is_some() {
        return plan_command(&sweep, &out, &args);
    }
    let total = sweep.cells_of(shard).count();
    let progress = DelayedProgress::new(
        total as u64,
        "{bar:40} {pos}/{len} cells  {per_sec}  [{elapsed_precise} elapsed, {eta} left]",
    );
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let handler_stop = stop.clone();
    if let Err(error) = ctrlc::set_handler(move || {
        handler_stop.store(true, std::sync::atomic::Ordering::SeqCst);
    }) {
        log::warn!("Ctrl-C will not keep the finished rows: {error}");
    }
    let options = SweepOptions {
        out_dir: out.clone(),
        jobs,
        shard,
    };
    let resumed = |done: usize, total: usize| {
        if done > 0 {
            log::info!(
                "resuming {}: {done} of {total} cells already done",
                out.display()
            );
        }
    };
    let result = sweep::run(&sweep, &options, &stop, &resumed, &|done, _| {
        progress.update(done as u64, None);
    });
    progress.finish();
    match result {
        Ok(summary) => {
            out!(
                "{} cells in {:.2} s ({} on {jobs} threads) into {}: {}",
                summary.rows,
                summary.wall_secs,
                crate::sweep::pace_text(summary.cells_per_sec),
                out.display(),
                summary
                    .outcomes
                    .iter()
                    .map(|(outcome, count)| format!("{count} {outcome}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(error @ SweepError::Interrupted { .. }) => {
            log::error!("{error}");
            Ok(ExitCode::from(130))
        }
        Err(error) => Err(error.into()),
    }
}

/// `flockfield sweep … --plan slurm`: the pilot, the estimate, the files.
fn plan_command(
    sweep: &crate::sweep::Sweep,
    out: &std::path::Path,
    args: &SweepArgs,
) -> anyhow::Result<ExitCode> {
    use crate::sweep::plan::{self, PlanOptions};
    let Some(shards) = args.shards else {
        anyhow::bail!("--plan slurm: give --shards N, the number of array tasks");
    };
    let binary = std::env::current_exe()
        .map_err(|error| anyhow::anyhow!("cannot tell where this flockfield is: {error}"))?;
    let options = PlanOptions {
        dir: out.to_owned(),
        shards,
        cpus_per_task: args.cpus_per_task,
        partition: args.partition.clone(),
        account: args.account.clone(),
        binary,
    };
    let plan = plan::write(sweep, &options)?;
    let dir = out.canonicalize().unwrap_or_else(|_| out.to_owned());
    out!(
        "planned {} cells in {} shards of ≤ {} cells into {}",
        plan.cells,
        plan.shards,
        plan.cells.div_ceil(plan.shards),
        dir.display()
    );
    out!(
        "pilot of cells {:?}: {:.3} s a cell at most, {:.3} s on average (one core)",
        plan.pilot_cells,
        plan.secs_per_cell_max,
        plan.secs_per_cell_mean
    );
    out!(
        "estimate: {:.3} core-hours in all; a shard ≈ {} on {} CPUs; --time {}",
        plan.core_hours,
        crate::sweep::status::duration_text(plan.shard_wall_secs),
        plan.cpus_per_task,
        plan::slurm_time(plan.time_limit_secs)
    );
    out!("submit:   sbatch {}", dir.join(plan::SBATCH_FILE).display());
    out!("progress: flockfield sweep-status {}", dir.display());
    out!("merge:    flockfield sweep-merge {}", dir.display());
    Ok(ExitCode::SUCCESS)
}

/// A progress bar on stderr (the one builder of `simulate` and `render`) that
/// appears only when stderr is a terminal and the run has lasted more than a second.
struct DelayedProgress {
    bar: ProgressBar,
    started: Instant,
    terminal: bool,
    shown: std::cell::Cell<bool>,
}

impl DelayedProgress {
    const DELAY: Duration = Duration::from_secs(1);

    /// A bar of `length` steps drawn with indicatif's `template`.
    fn new(length: u64, template: &str) -> Self {
        let bar = ProgressBar::with_draw_target(Some(length), ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style);
        }
        Self {
            bar,
            started: Instant::now(),
            terminal: std::io::stderr().is_terminal(),
            shown: std::cell::Cell::new(false),
        }
    }

    /// Moves to `position`, with `message` as the template's `{msg}`.
    fn update(&self, position: u64, message: Option<String>) {
        if self.terminal && !self.shown.get() && self.started.elapsed() > Self::DELAY {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown.set(true);
        }
        self.bar.set_position(position);
        if let (true, Some(message)) = (self.shown.get(), message) {
            self.bar.set_message(message);
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Loads a scenario file or built-in name, saying on stderr which list-valued
/// keys the file left out and took from Table 1.
fn load_scenario(path: &std::path::Path) -> Result<crate::sim::ValidScenario, config::ConfigError> {
    let valid = config::load(path)?;
    for note in &valid.defaults_taken {
        log::warn!("{}: {note}", path.display());
    }
    Ok(valid)
}
