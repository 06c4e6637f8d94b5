//! Headless rendering: run a scenario in lockstep and write PNG frames without
//! a window, through the same renderer the window uses.
//!
//! How it works: the simulation advances to each frame time (in chunks of at
//! most [`TRAIL_CHUNK_SECS`], so trails stay smooth between sparse frames);
//! the snapshot is extracted, rendered into an offscreen `Rgba8UnormSrgb`
//! texture and read back through a reused, row-padded buffer; a worker thread
//! encodes and writes the PNG while the next frame renders. Frames and
//! `frames.csv` are written under temporary names and renamed.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use crate::io::gif::Palette;
use crate::io::write_atomically;
use crate::render::upsample::FieldScale;
use crate::render::{
    Camera, GpuContext, OFFSCREEN_FORMAT, OffscreenTarget, RenderError, SceneRenderer,
};
use crate::runner::SimRunner;
use crate::scene::{self, FieldMode, Trails, ViewSettings};
use crate::sim::ValidScenario;

/// Longest stretch of simulated time between two trail samples (s).
pub const TRAIL_CHUNK_SECS: f64 = 0.1;
/// Points kept per trail.
pub const TRAIL_CAPACITY: usize = 4096;

/// Options of `flockfield render`, typed: the command line parses its text
/// into these once (`cli::RenderArgs`), and a recording fills them from the
/// window's view.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Output directory for PNG frames and `frames.csv` (created if missing), if any.
    pub out_dir: Option<PathBuf>,
    /// An animated GIF of the same frames, if any.
    pub gif: Option<PathBuf>,
    /// The GIF's palette (default: one palette, only what changed stored).
    pub gif_palette: Palette,
    /// An H.264 MP4 of the same frames, if any.
    pub mp4: Option<PathBuf>,
    /// Simulated duration (s, default: 60).
    pub t_end_secs: f64,
    /// Frames per simulated second (default: 10).
    pub fps: f64,
    /// Frame size in pixels (default: 1280×720).
    pub size: [u32; 2],
    /// What the heat map shows (default: the leader's field, following the lead).
    pub field: FieldChoice,
    /// How frames are drawn: trails, style, colour map, the outside of D(L),
    /// labels, legend, time stamp and colour range (its `field` is set from
    /// [`Self::field`]). Default: trails and time stamp on, the rest as
    /// [`ViewSettings::default`].
    pub view: ViewSettings,
    /// Render only these times (s) instead of every 1/fps.
    pub frame_at: Option<Vec<f64>>,
    /// Draw the prediction from each frame's state (paths and markers).
    pub prediction: bool,
    /// The camera (default: fitted to the scene; a recording's: the window's view).
    pub camera: Option<Camera>,
    /// Simulated seconds per second of the GIF (default: 1; the report's
    /// GIF plays faster).
    pub gif_speed: f64,
    /// How finely the heat map is drawn (default: within the term budget,
    /// every pixel for the paper's scenarios; see `render::upsample`).
    pub field_scale: FieldScale,
    /// The trails the first frame starts with (the window's, for a
    /// recording that begins mid-run; default: none, they grow from t = 0).
    pub trails_before: Option<Trails>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            out_dir: Some(PathBuf::from("frames")),
            gif: None,
            gif_palette: Palette::Global,
            mp4: None,
            t_end_secs: 60.0,
            fps: 10.0,
            size: [1280, 720],
            field: FieldChoice::Leader,
            view: ViewSettings {
                trails: true,
                timestamp: true,
                ..ViewSettings::default()
            },
            frame_at: None,
            field_scale: FieldScale::Auto,
            prediction: false,
            camera: None,
            gif_speed: 1.0,
            trails_before: None,
        }
    }
}

/// What the heat map of a render shows, as `--field` names it: the leader's
/// field (following the lead through a handover), the flock's, one boid's
/// (1-based) or none. The one place where a field mode is text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldChoice {
    /// `leader`: the field of whoever leads.
    Leader,
    /// `flock`: the minimum over the flock.
    Flock,
    /// `off`.
    Off,
    /// `boid:N`, N 1-based.
    Boid(usize),
}

impl FieldChoice {
    /// The mode for a scenario of `boid_count` boids (a boid it lacks is refused).
    pub fn mode(self, boid_count: usize) -> Result<FieldMode, String> {
        match self {
            Self::Leader => Ok(FieldMode::Boid(0)),
            Self::Flock => Ok(FieldMode::Flock),
            Self::Off => Ok(FieldMode::Off),
            Self::Boid(number) if (1..=boid_count).contains(&number) => {
                Ok(FieldMode::Boid(number - 1))
            }
            Self::Boid(number) => Err(format!(
                "boid:{number} does not exist: the scenario has boids 1..={boid_count}"
            )),
        }
    }

    /// The choice that draws `mode` (boid 1's field as the leader's, as the window shows it).
    pub fn of(mode: FieldMode) -> Self {
        match mode {
            FieldMode::Off => Self::Off,
            FieldMode::Flock => Self::Flock,
            FieldMode::Boid(0) => Self::Leader,
            FieldMode::Boid(i) => Self::Boid(i + 1),
        }
    }
}

impl std::str::FromStr for FieldChoice {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "leader" => Ok(Self::Leader),
            "flock" => Ok(Self::Flock),
            "off" => Ok(Self::Off),
            _ => text
                .strip_prefix("boid:")
                .and_then(|n| n.parse::<usize>().ok())
                .map(Self::Boid)
                .ok_or_else(|| {
                    format!("unknown field mode `{text}`: use leader, flock, off or boid:N")
                }),
        }
    }
}

impl std::fmt::Display for FieldChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Leader => f.write_str("leader"),
            Self::Flock => f.write_str("flock"),
            Self::Off => f.write_str("off"),
            Self::Boid(number) => write!(f, "boid:{number}"),
        }
    }
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(text: &str) -> Result<[u32; 2], String> {
    let error =
        || format!("--size {text}: expected WIDTHxHEIGHT with positive integers, like 1280x720");
    let (width, height) = text.split_once(['x', 'X']).ok_or_else(error)?;
    let width: u32 = width.trim().parse().map_err(|_| error())?;
    let height: u32 = height.trim().parse().map_err(|_| error())?;
    if width == 0 || height == 0 {
        return Err(error());
    }
    Ok([width, height])
}

/// Errors of headless rendering.
#[derive(Debug, thiserror::Error)]
pub enum HeadlessError {
    /// Bad options.
    #[error("{0}")]
    Options(String),
    /// The GPU side failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A file could not be written.
    #[error("{path}: cannot write: {error}{}", crate::io::write_hint(.error))]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The simulation stopped.
    #[error("the simulation stopped at t = {time_secs:.6} s: {message}")]
    Simulation {
        /// When.
        time_secs: f64,
        /// Why.
        message: String,
    },
}

/// What a headless run did, and where its time went.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderReport {
    /// Frames written.
    pub frames: usize,
    /// The adapter used.
    pub adapter: String,
    /// Wall time of the whole run.
    pub elapsed: Duration,
    /// Time in the simulation.
    pub simulate: Duration,
    /// Time extracting, rendering and reading back (the GPU part).
    pub render: Duration,
    /// Time the render loop waited for the PNG worker (0 when encoding keeps up).
    pub encode_wait: Duration,
}

/// The frame times: every 1/fps up to t_end, or the given list (sorted).
pub fn frame_times(options: &RenderOptions) -> Result<Vec<f64>, HeadlessError> {
    if let Some(times) = &options.frame_at {
        if times.is_empty() || times.iter().any(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(HeadlessError::Options(format!(
                "--frame-at {times:?}: give finite times ≥ 0 in seconds, like 0,20,300"
            )));
        }
        if let Some(far) = times.iter().find(|t| **t > crate::simulate::MAX_SIM_SECS) {
            return Err(HeadlessError::Options(format!(
                "--frame-at {far:?}: give times up to {:e} s",
                crate::simulate::MAX_SIM_SECS
            )));
        }
        if times.len() as u64 > crate::simulate::MAX_FRAMES {
            return Err(HeadlessError::Options(format!(
                "--frame-at lists {} times; at most {}",
                times.len(),
                crate::simulate::MAX_FRAMES
            )));
        }
        let mut sorted = times.clone();
        sorted.sort_by(f64::total_cmp);
        return Ok(sorted);
    }
    crate::simulate::check_sim_secs("--t-end", options.t_end_secs)
        .map_err(HeadlessError::Options)?;
    if !(options.fps.is_finite() && options.fps > 0.0) {
        return Err(HeadlessError::Options(format!(
            "--fps is {}; it must be a finite number of frames per simulated second > 0",
            options.fps
        )));
    }
    let frames = options.t_end_secs * options.fps;
    if frames > crate::simulate::MAX_FRAMES as f64 {
        return Err(HeadlessError::Options(format!(
            "--t-end {} at --fps {} asks for {frames:.3e} frames; at most {}: lower --fps or --t-end",
            options.t_end_secs,
            options.fps,
            crate::simulate::MAX_FRAMES
        )));
    }
    let count = (frames * (1.0 + 1e-12)).floor() as usize;
    Ok((0..=count).map(|k| k as f64 / options.fps).collect())
}

/// A scenario running in lockstep with everything needed to draw it offscreen.
pub struct HeadlessScene {
    target: OffscreenTarget,
    renderer: SceneRenderer,
    runner: SimRunner,
    snapshot: crate::runner::SimSnapshot,
    trails: Trails,
    camera: Camera,
    view: ViewSettings,
    range: [f32; 2],
    /// The prediction from the newest state, when asked for.
    prediction: Option<std::sync::Arc<crate::runner::Prediction>>,
    /// The pinned run drawn dimmed (A).
    pinned: Option<std::sync::Arc<crate::runner::Prediction>>,
    /// The field shown is the leader's, whichever boid leads (`--field leader`).
    field_follows_leader: bool,
    /// How finely the heat map is drawn.
    field_scale: FieldScale,
}

impl HeadlessScene {
    /// Sets up a `size` target on `gpu`, the camera fitted to the scene, the
    /// colour range chosen from t = 0 (unless `view` fixes it).
    pub fn new(
        gpu: &GpuContext,
        scenario: &ValidScenario,
        size: [u32; 2],
        view: ViewSettings,
    ) -> Result<Self, HeadlessError> {
        let [width, height] = size;
        let target = OffscreenTarget::new(gpu, width, height, OFFSCREEN_FORMAT)?;
        let renderer = SceneRenderer::new(&gpu.device, OFFSCREEN_FORMAT);
        let mut runner =
            SimRunner::new(scenario.clone()).map_err(|violation| HeadlessError::Simulation {
                time_secs: 0.0,
                message: violation.to_string(),
            })?;
        let snapshot = runner.snapshot();
        let mut trails = Trails::new(TRAIL_CAPACITY);
        trails.record(&snapshot);
        let aspect = width as f32 / height as f32;
        let camera = scene::fit_camera(&scenario.model, &scenario.initial_state, size, &view);
        let range = view
            .field_log10_range
            .unwrap_or_else(|| scene::auto_field_range(&snapshot, view.field, &camera, aspect));
        Ok(Self {
            target,
            renderer,
            runner,
            snapshot,
            trails,
            camera,
            view,
            range,
            prediction: None,
            pinned: None,
            field_follows_leader: false,
            field_scale: FieldScale::Auto,
        })
    }

    /// Starts from `trails` (a window's, ending at the state this scene starts
    /// from): the first frame draws them, and the run extends them.
    pub fn continue_trails(&mut self, trails: &Trails) {
        self.trails = trails.continued_from(&self.snapshot);
    }

    /// How finely the heat map is drawn (default: within the term budget).
    pub fn set_field_scale(&mut self, scale: FieldScale) {
        self.field_scale = scale;
    }

    /// Shows the leader's field, whichever boid leads after a handover
    /// (`--field leader`), or the field `view` names.
    pub fn set_field_follows_leader(&mut self, follows: bool) {
        self.field_follows_leader = follows;
        self.follow_leader_field();
    }

    fn follow_leader_field(&mut self) {
        if self.field_follows_leader {
            self.view.field = FieldMode::Boid(self.snapshot.leader());
        }
    }

    /// Predicts from the newest state (as the window does after a change);
    /// the frames draw it until the next call or advance.
    pub fn predict(&mut self) -> &crate::runner::Prediction {
        let prediction = std::sync::Arc::new(self.runner.predict_now());
        self.snapshot.status.prediction = Some(prediction.clone());
        self.prediction.insert(prediction)
    }

    /// Draws `pinned` dimmed beside the prediction (A/B).
    pub fn set_pinned(&mut self, pinned: Option<std::sync::Arc<crate::runner::Prediction>>) {
        self.pinned = pinned;
    }

    /// The prediction drawn now, if any.
    pub fn prediction(&self) -> Option<&std::sync::Arc<crate::runner::Prediction>> {
        self.prediction.as_ref()
    }

    /// Replaces the camera (e.g. to leave room for a panel).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// Simulated time of the newest state.
    pub fn time_secs(&self) -> f64 {
        self.snapshot.frame.sim_time_secs
    }

    /// The newest snapshot.
    pub fn snapshot(&self) -> &crate::runner::SimSnapshot {
        &self.snapshot
    }

    /// Advances the simulation to `t` (no-op if already there).
    pub fn advance_to(&mut self, t: f64) -> Result<(), HeadlessError> {
        while self.runner.flock().time_secs() < t {
            let next = (self.runner.flock().time_secs() + TRAIL_CHUNK_SECS).min(t);
            self.runner
                .advance_to(next)
                .map_err(|event| HeadlessError::Simulation {
                    time_secs: self.runner.flock().time_secs(),
                    message: event.to_string(),
                })?;
            self.prediction = None;
            self.snapshot = self.runner.snapshot();
            self.trails.record(&self.snapshot);
            self.follow_leader_field();
        }
        Ok(())
    }

    /// The frame of the newest state.
    pub fn frame(&self) -> crate::render::FrameData {
        let mut frame = scene::extract(
            &self.snapshot,
            &self.view,
            &self.camera,
            &self.trails,
            scene::PathOverlay {
                prediction: self.prediction.as_deref(),
                pinned: self.pinned.as_deref(),
            },
            self.target.size(),
            self.range,
        );
        let terms = frame.field_key.map_or(0, |key| key.terms_per_pixel());
        frame.field_scale = self.field_scale.resolve(self.target.size(), terms);
        frame
    }

    /// Renders the newest state and reads it back as RGBA8 (sRGB) pixels.
    pub fn render(&mut self, gpu: &GpuContext) -> Result<Vec<u8>, HeadlessError> {
        let frame = self.frame();
        Ok(self
            .target
            .render_and_read(gpu, &mut self.renderer, &frame)?)
    }

    /// Renders the newest state on `gpu`, another adapter than the scene's
    /// own (a backend comparison: one run, simulated once, drawn by each),
    /// into a target of the same size made for it; RGBA8 (sRGB) pixels.
    pub fn render_on(&self, gpu: &GpuContext) -> Result<Vec<u8>, HeadlessError> {
        let [width, height] = self.target.size();
        let target = OffscreenTarget::new(gpu, width, height, OFFSCREEN_FORMAT)?;
        let mut renderer = SceneRenderer::new(&gpu.device, OFFSCREEN_FORMAT);
        Ok(target.render_and_read(gpu, &mut renderer, &self.frame())?)
    }
}

/// A frame for the PNG worker.
struct EncodeJob {
    path: PathBuf,
    width: u32,
    height: u32,
    pixels: Vec<u8>,
}

/// Renders a scenario to `DIR/frame_00000.png …` and `DIR/frames.csv`;
/// `progress(done, total)` is called after each frame.
pub fn run(
    scenario: &ValidScenario,
    options: &RenderOptions,
    mut progress: impl FnMut(usize, usize),
) -> Result<RenderReport, HeadlessError> {
    let started = Instant::now();
    let field = options
        .field
        .mode(scenario.model.boid_count)
        .map_err(HeadlessError::Options)?;
    let times = frame_times(options)?;
    check_outputs(options)?;
    if let Some(dir) = &options.out_dir {
        std::fs::create_dir_all(dir).map_err(|error| HeadlessError::Write {
            path: dir.clone(),
            error,
        })?;
    }
    let gpu = GpuContext::headless()?;
    let view = ViewSettings {
        field,
        ..options.view.clone()
    };
    let mut scene = HeadlessScene::new(&gpu, scenario, options.size, view)?;
    scene.set_field_scale(options.field_scale);
    scene.set_field_follows_leader(options.field == FieldChoice::Leader);
    if let Some(camera) = options.camera {
        scene.set_camera(camera);
    }
    if let Some(trails) = &options.trails_before {
        scene.continue_trails(trails);
    }
    let mut report = RenderReport {
        adapter: gpu.adapter_description(),
        ..RenderReport::default()
    };
    let encoders = Encoders::start(options)?;
    let mut csv = String::from("frame,t\n");
    let mut failure = None;
    for (index, &t) in times.iter().enumerate() {
        let sim_started = Instant::now();
        let advanced = scene.advance_to(t);
        report.simulate += sim_started.elapsed();
        if let Err(error) = advanced {
            failure = Some(error);
            break;
        }
        if options.prediction {
            scene.predict();
        }
        let render_started = Instant::now();
        let pixels = scene.render(&gpu)?;
        report.render += render_started.elapsed();
        let wait_started = Instant::now();
        if !encoders.send(index, pixels, options) {
            break;
        }
        report.encode_wait += wait_started.elapsed();
        csv.push_str(&format!("{index},{}\n", scene.time_secs()));
        report.frames = index + 1;
        progress(index + 1, times.len());
    }
    encoders.finish()?;
    if let Some(dir) = &options.out_dir {
        let csv_path = dir.join("frames.csv");
        write_atomically(&csv_path, csv.as_bytes()).map_err(|error| HeadlessError::Write {
            path: csv_path,
            error,
        })?;
    }
    report.elapsed = started.elapsed();
    match failure {
        Some(error) => Err(error),
        None => Ok(report),
    }
}

/// What `render` may write, checked before anything is: at least one
/// output, an MP4's even size, a GIF's speed.
fn check_outputs(options: &RenderOptions) -> Result<(), HeadlessError> {
    if options.out_dir.is_none() && options.gif.is_none() && options.mp4.is_none() {
        return Err(HeadlessError::Options(
            "nothing to write: give --out DIR for PNG frames, --gif FILE or --mp4 FILE for a video, or several"
                .to_owned(),
        ));
    }
    if options.mp4.is_some() {
        crate::io::mp4::check_size(options.size)
            .map_err(|message| HeadlessError::Options(format!("--mp4: {message}")))?;
    }
    if options.gif.is_some() && !(options.gif_speed.is_finite() && options.gif_speed > 0.0) {
        return Err(HeadlessError::Options(format!(
            "the GIF's speed is {}; give simulated seconds per second > 0",
            options.gif_speed
        )));
    }
    Ok(())
}

/// A worker thread that encodes frames, and the channel that feeds it.
type Encoder = (
    crossbeam_channel::Sender<EncodeJob>,
    std::thread::JoinHandle<Result<(), HeadlessError>>,
);

/// A worker's job: encode every frame the channel brings into the video at
/// `path` with `write`, the path named in its error.
fn video_work(
    path: PathBuf,
    jobs: crossbeam_channel::Receiver<EncodeJob>,
    write: impl FnOnce(&std::path::Path, &mut dyn Iterator<Item = Vec<u8>>) -> std::io::Result<()>
    + Send
    + 'static,
) -> Box<dyn FnOnce() -> Result<(), HeadlessError> + Send> {
    Box::new(move || {
        let mut frames = jobs.into_iter().map(|job| job.pixels);
        write(&path, &mut frames).map_err(|error| HeadlessError::Write { path, error })
    })
}

/// The encoders a render writes through, each on its own thread: PNG
/// frames, a GIF, an MP4.
struct Encoders {
    png: Option<Encoder>,
    gif: Option<Encoder>,
    mp4: Option<Encoder>,
}

impl Encoders {
    /// Starts the worker of every output `options` names.
    fn start(options: &RenderOptions) -> Result<Self, HeadlessError> {
        let [width, height] = options.size;
        let spawn_error = |error| HeadlessError::Write {
            path: options
                .out_dir
                .clone()
                .or_else(|| options.gif.clone())
                .or_else(|| options.mp4.clone())
                .unwrap_or_default(),
            error,
        };
        let spawn = |name: &str, work: Box<dyn FnOnce() -> Result<(), HeadlessError> + Send>| {
            std::thread::Builder::new()
                .name(name.to_owned())
                .spawn(work)
                .map_err(spawn_error)
        };
        let png = match &options.out_dir {
            Some(_) => {
                let (jobs, worker_jobs) = crossbeam_channel::bounded::<EncodeJob>(2);
                let work = Box::new(move || -> Result<(), HeadlessError> {
                    for job in worker_jobs {
                        crate::io::png::write_rgba(&job.path, job.width, job.height, &job.pixels)
                            .map_err(|error| HeadlessError::Write {
                            path: job.path,
                            error,
                        })?;
                    }
                    Ok(())
                });
                Some((jobs, spawn("png-encoder", work)?))
            }
            None => None,
        };
        let gif = match &options.gif {
            Some(path) => {
                let (jobs, worker_jobs) = crossbeam_channel::bounded::<EncodeJob>(2);
                let (path, palette) = (path.clone(), options.gif_palette);
                // Frames play at `gif_speed` simulated seconds per second.
                let delay_cs = (100.0 / (options.fps * options.gif_speed))
                    .round()
                    .clamp(2.0, 65_535.0) as u16;
                let work = video_work(path, worker_jobs, move |path, frames| {
                    crate::io::gif::write_frames(path, [width, height], delay_cs, palette, frames)
                });
                Some((jobs, spawn("gif-encoder", work)?))
            }
            None => None,
        };
        let mp4 = match &options.mp4 {
            Some(path) => {
                let (jobs, worker_jobs) = crossbeam_channel::bounded::<EncodeJob>(2);
                let (path, fps) = (path.clone(), options.fps);
                let work = video_work(path, worker_jobs, move |path, frames| {
                    crate::io::mp4::write_frames(path, [width, height], fps, frames)
                });
                Some((jobs, spawn("mp4-encoder", work)?))
            }
            None => None,
        };
        Ok(Self { png, gif, mp4 })
    }

    /// Hands frame `index` to every encoder: the videos first, a copy each
    /// while another encoder still needs it. `false`: a worker stopped (on an
    /// error, reported by [`Self::finish`]).
    fn send(&self, index: usize, pixels: Vec<u8>, options: &RenderOptions) -> bool {
        let [width, height] = options.size;
        let mut stopped = false;
        let mut pixels = Some(pixels);
        let videos = [&self.mp4, &self.gif];
        let mut still_needed =
            videos.into_iter().flatten().count() + usize::from(self.png.is_some());
        for (jobs, _) in videos.into_iter().flatten() {
            still_needed -= 1;
            let pixels = if still_needed > 0 {
                pixels.clone()
            } else {
                pixels.take()
            };
            let job = EncodeJob {
                path: PathBuf::new(),
                width,
                height,
                pixels: pixels.unwrap_or_default(),
            };
            stopped |= jobs.send(job).is_err();
        }
        if let (Some((jobs, _)), Some(dir)) = (&self.png, &options.out_dir) {
            let job = EncodeJob {
                path: dir.join(format!("frame_{index:05}.png")),
                width,
                height,
                pixels: pixels.take().unwrap_or_default(),
            };
            stopped |= jobs.send(job).is_err();
        }
        !stopped
    }

    /// Closes the channels and waits for every worker: its first error, if any.
    fn finish(self) -> Result<(), HeadlessError> {
        for (name, worker) in [("PNG", self.png), ("GIF", self.gif), ("MP4", self.mp4)] {
            let Some((jobs, worker)) = worker else {
                continue;
            };
            drop(jobs);
            match worker.join() {
                Ok(result) => result?,
                Err(_) => {
                    return Err(HeadlessError::Options(format!(
                        "the {name} encoder thread panicked"
                    )));
                }
            }
        }
        Ok(())
    }
}
