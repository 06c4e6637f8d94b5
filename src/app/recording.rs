//! The window's Record button: a video of the live run, made reproducibly.
//!
//! How it works: Record notes the sim time, the flock's state and the
//! values in force; Stop hands them to a background thread that renders the
//! span between the two headless and in lockstep — `flockfield render` from
//! that state, with the view as it is (the window's pan and zoom, field,
//! style, colour map, numbers, legend) — at [`RECORD_FPS`] frames per sim-second into an MP4 or a GIF
//! (by the file's extension). So a recording is the same file every time,
//! whatever the window's frame rate was; edits made while recording are
//! not in it (it replays the values of the moment Record was pressed).

use crate::app::job::FileJob;
use crate::headless::{self, FieldChoice, RenderOptions};
use crate::render::Camera;
use crate::runner::SimSnapshot;
use crate::scene::ViewSettings;
use crate::sim::{BoidState, Scenario, SceneConfig, SimParams};
use std::path::{Path, PathBuf};

/// Frames per simulated second of a recording.
pub const RECORD_FPS: f64 = 10.0;

/// A recording in progress: where the video goes and what it starts from.
#[derive(Clone, Debug)]
pub struct VideoRecording {
    /// The video file (`.mp4` or `.gif`).
    pub path: PathBuf,
    /// The sim time at Record.
    pub start_secs: f64,
    /// The flock at Record, with the values then in force.
    pub scenario: Scenario,
    /// The window's trails at Record: the video starts with them.
    pub trails: crate::scene::Trails,
}

impl VideoRecording {
    /// Starts from `snapshot` (its state and values) into `path`; refuses a
    /// path that is neither `.mp4` nor `.gif`, or a snapshot without values.
    pub fn start(
        snapshot: &SimSnapshot,
        scene: &SceneConfig,
        trails: &crate::scene::Trails,
        path: &Path,
    ) -> Result<Self, String> {
        video_kind(path)?;
        let params: &SimParams = snapshot
            .values
            .params
            .as_deref()
            .ok_or("the simulation has not reported its values yet: try again")?;
        let boids: Vec<BoidState> = snapshot.frame.boids.iter().map(|boid| boid.state).collect();
        Ok(Self {
            path: path.to_path_buf(),
            start_secs: snapshot.frame.sim_time_secs,
            scenario: Scenario {
                scene: SceneConfig {
                    name: format!("{} (recorded)", scene.name),
                    description: format!(
                        "the state of {} at t = {:.3} s with the values then in force",
                        scene.name, snapshot.frame.sim_time_secs
                    ),
                    boids,
                },
                params: params.clone(),
                events: snapshot
                    .values
                    .schedule
                    .as_ref()
                    .map(|schedule| schedule.specs_after(snapshot.frame.sim_time_secs))
                    .unwrap_or_default(),
            },
            trails: trails.clone(),
        })
    }

    /// What `render` is asked for when the recording stops at `stop_secs`,
    /// for a view `size` pixels large seen through `camera` (`None`: fitted
    /// to the scene).
    pub fn options(
        &self,
        view: &ViewSettings,
        size: [u32; 2],
        stop_secs: f64,
        camera: Option<Camera>,
    ) -> Result<RenderOptions, String> {
        let duration = stop_secs - self.start_secs;
        if duration.is_nan() || duration <= 0.0 {
            return Err("nothing recorded: the simulation did not move while recording".to_owned());
        }
        let is_gif = video_kind(&self.path)? == "gif";
        // H.264 wants even sides; the view's size rounded down.
        let size = [(size[0] & !1).max(16), (size[1] & !1).max(16)];
        Ok(RenderOptions {
            out_dir: None,
            gif: is_gif.then(|| self.path.clone()),
            mp4: (!is_gif).then(|| self.path.clone()),
            t_end_secs: duration,
            fps: RECORD_FPS,
            size,
            field: FieldChoice::of(view.field),
            view: ViewSettings {
                trails: view.trails,
                style: view.style,
                colormap: view.colormap,
                outside: view.outside,
                labels: view.labels,
                legend: view.legend,
                // The video's clock reads the live run's.
                timestamp_offset_secs: self.start_secs,
                field_log10_range: view.field_log10_range,
                ..RenderOptions::default().view
            },
            camera,
            trails_before: view.trails.then(|| self.trails.clone()),
            ..RenderOptions::default()
        })
    }

    /// Stops at `stop_secs`: renders the video on a background thread.
    pub fn finish(
        self,
        view: &ViewSettings,
        size: [u32; 2],
        stop_secs: f64,
        camera: Option<Camera>,
    ) -> Result<FileJob, String> {
        let options = self.options(view, size, stop_secs, camera)?;
        let valid = self
            .scenario
            .validate()
            .map_err(|problems| format!("cannot record from this state:\n{problems}"))?;
        let path = self.path.clone();
        let start_secs = self.start_secs;
        FileJob::spawn(
            "recording",
            format!("recording {}", path.display()),
            move || {
                let report = headless::run(&valid, &options, |_, _| {})
                    .map_err(|error| error.to_string())?;
                Ok(format!(
                    "recorded {}: {} frames, t = {start_secs:.1}–{stop_secs:.1} s",
                    path.display(),
                    report.frames,
                ))
            },
        )
    }
}

/// `mp4` or `gif` from the file's extension, else why not.
fn video_kind(path: &Path) -> Result<&'static str, String> {
    match path
        .extension()
        .and_then(|extension| extension.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("mp4") => Ok("mp4"),
        Some("gif") => Ok("gif"),
        _ => Err(format!(
            "record into a .mp4 or a .gif file, not {}",
            path.display()
        )),
    }
}
