//! the window's Record button renders the recorded span
//! reproducibly (headless, lockstep, from the state at Record).

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use flockfield::app::recording::{RECORD_FPS, VideoRecording};
use flockfield::runner::SimRunner;
use flockfield::scene::{self, PathOverlay, Style, Trails, ViewSettings};

#[test]
fn a_recording_asks_render_for_the_span_and_the_view() {
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario.clone()).unwrap();
    runner.advance_to(3.0).unwrap();
    let snapshot = runner.snapshot();
    let scene = scenario.scenario.scene.clone();
    // Only video files.
    let error = VideoRecording::start(&snapshot, &scene, &Trails::default(), "clip.avi".as_ref())
        .unwrap_err();
    assert!(error.contains(".mp4 or a .gif"), "{error}");
    let recording =
        VideoRecording::start(&snapshot, &scene, &Trails::default(), "clip.mp4".as_ref()).unwrap();
    assert_eq!(recording.start_secs, snapshot.frame.sim_time_secs);
    // The flock as it was at Record.
    for (boid, recorded) in snapshot
        .frame
        .boids
        .iter()
        .zip(&recording.scenario.scene.boids)
    {
        assert_eq!(boid.state, *recorded);
    }
    let view = ViewSettings {
        style: Style::Paper,
        labels: true,
        field_log10_range: Some([0.5, 3.5]),
        ..ViewSettings::default()
    };
    let camera = flockfield::render::Camera {
        center: glam::Vec2::new(10.0, 20.0),
        half_height: 7.0,
    };
    let options = recording
        .options(&view, [801, 599], 5.0, Some(camera))
        .unwrap();
    assert_eq!(options.camera, Some(camera), "the window's view");
    assert_eq!(
        options.view.field_log10_range,
        Some([0.5, 3.5]),
        "the window's colours"
    );
    assert_eq!(options.mp4.as_deref(), Some("clip.mp4".as_ref()));
    assert!(options.gif.is_none() && options.out_dir.is_none());
    assert_eq!(options.size, [800, 598], "even sides for H.264");
    assert!((options.t_end_secs - (5.0 - snapshot.frame.sim_time_secs)).abs() < 1e-12);
    assert_eq!(options.fps, RECORD_FPS);
    assert_eq!(options.view.style, Style::Paper);
    assert!(options.view.labels && options.view.timestamp);
    assert_eq!(
        options.view.timestamp_offset_secs,
        snapshot.frame.sim_time_secs
    );
    assert_eq!(options.field, flockfield::headless::FieldChoice::Leader);
    let error = recording
        .options(&view, [640, 360], snapshot.frame.sim_time_secs, None)
        .unwrap_err();
    assert!(error.contains("nothing recorded"), "{error}");
    let gif =
        VideoRecording::start(&snapshot, &scene, &Trails::default(), "clip.GIF".as_ref()).unwrap();
    let options = gif.options(&view, [640, 360], 5.0, None).unwrap();
    assert!(options.gif.is_some() && options.mp4.is_none());
}

#[test]
fn stop_renders_the_same_video_every_time() {
    if common::gpu().is_none() {
        return;
    }
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario.clone()).unwrap();
    runner.advance_to(2.0).unwrap();
    let snapshot = runner.snapshot();
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for name in ["first.mp4", "second.mp4"] {
        let path = dir.path().join(name);
        let recording = VideoRecording::start(
            &snapshot,
            &scenario.scenario.scene,
            &Trails::default(),
            &path,
        )
        .unwrap();
        let mut job = recording
            .finish(
                &ViewSettings::default(),
                [160, 90],
                snapshot.frame.sim_time_secs + 1.0,
                None,
            )
            .unwrap();
        let message = loop {
            if let Some(result) = job.poll() {
                break result.unwrap();
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        // 1 s at 10 frames per sim-second: frames at 0, 0.1, …, 1.0.
        assert!(message.contains("11 frames"), "{message}");
        files.push(std::fs::read(&path).unwrap());
    }
    assert!(files[0].len() > 1000);
    assert_eq!(files[0], files[1], "a recording is reproducible");
}

/// Bug: Record drew no trails although the window showed them: the video
/// starts with the window's trails at Record and extends them.
#[test]
fn bug_a_recording_started_without_the_windows_trails() {
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario.clone()).unwrap();
    let mut trails = Trails::new(flockfield::headless::TRAIL_CAPACITY);
    while runner.flock().time_secs() < 30.0 {
        runner.advance(0.1, None).unwrap();
        trails.record(&runner.snapshot());
    }
    let snapshot = runner.snapshot();
    let window_points: Vec<usize> = (0..10).map(|i| trails.points(i).count()).collect();
    assert!(window_points.iter().all(|&n| n > 10), "{window_points:?}");
    let recording = VideoRecording::start(
        &snapshot,
        &scenario.scenario.scene,
        &trails,
        "clip.mp4".as_ref(),
    )
    .unwrap();
    let options = recording
        .options(&ViewSettings::default(), [640, 360], 33.0, None)
        .unwrap();
    let before = options
        .trails_before
        .clone()
        .expect("the window's trails go with it");
    // The video's run starts at its own t = 0 from the state at Record.
    let valid = recording.scenario.validate().unwrap();
    let mut video = SimRunner::new(valid).unwrap();
    let mut continued = before.continued_from(&video.snapshot());
    let first: Vec<usize> = (0..10).map(|i| continued.points(i).count()).collect();
    assert_eq!(
        first, window_points,
        "the first frame draws the window's trails"
    );
    let view = ViewSettings::default();
    let first_snapshot = video.snapshot();
    let model = first_snapshot.values.model.as_deref().unwrap();
    let camera = scene::fit_camera(model, &scene::state_of(&first_snapshot), [640, 360], &view);
    let shapes = |trails: &Trails| {
        scene::extract(
            &first_snapshot,
            &view,
            &camera,
            trails,
            PathOverlay::default(),
            [640, 360],
            [0.0, 4.0],
        )
        .shapes
        .len()
    };
    let mut fresh = Trails::new(flockfield::headless::TRAIL_CAPACITY);
    fresh.record(&first_snapshot);
    assert!(
        shapes(&continued) >= shapes(&fresh) + window_points.iter().sum::<usize>() - 10,
        "the trails are drawn"
    );
    // And the run extends them.
    video.advance_to(3.0).unwrap();
    continued.record(&video.snapshot());
    let later: usize = (0..10).map(|i| continued.points(i).count()).sum();
    assert!(later > first.iter().sum::<usize>(), "{later}");
}
