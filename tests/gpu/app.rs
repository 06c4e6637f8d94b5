//! The whole app: an offscreen render (scene + panel + status line) through
//! the window's drawing code, and a smoke test of the real window under Xvfb.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::process::{Command, Stdio};

#[test]
fn app_offscreen_golden() {
    for (backend, gpu) in common::gpus() {
        let scenario = common::builtin("arrowhead");
        let size = [640, 448];
        let pixels = flockfield::app::render_app_offscreen(&gpu, &scenario, 20.0, size).unwrap();
        common::assert_snapshot_on(
            backend,
            "app_arrowhead",
            common::Reference::PerBackend,
            size,
            &pixels,
            common::Kind::Scene,
        );
    }
}

/// An Xvfb server on a free display (1280×800), and its display name; `None`
/// (skip, with a warning) without Xvfb, except under CI.
fn start_xvfb() -> Option<(std::process::Child, String)> {
    // -displayfd: Xvfb picks a free display and writes its number once it accepts connections.
    let xvfb = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1280x800x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let Ok(mut xvfb) = xvfb else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but Xvfb is not installed"
        );
        eprintln!("warning: skipping the window smoke test: no Xvfb");
        return None;
    };
    let mut line = String::new();
    {
        use std::io::BufRead as _;
        let stdout = xvfb.stdout.take().unwrap();
        std::io::BufReader::new(stdout)
            .read_line(&mut line)
            .unwrap();
    }
    let display = format!(":{}", line.trim());
    assert!(display.len() > 1, "Xvfb did not report its display");
    Some((xvfb, display))
}

/// A paused window at rest draws a few frames (egui settling its layout) and
/// then none until something happens: no redraw loop, no timer.
#[test]
fn a_paused_window_at_rest_draws_nothing() {
    if common::gpus().is_empty() {
        return;
    }
    let Some((mut xvfb, display)) = start_xvfb() else {
        return;
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_flockfield"))
        .args(["run", "arrowhead", "--paused", "--prediction", "off"])
        .env("DISPLAY", &display)
        .env("WGPU_BACKEND", "vulkan")
        .env("RUST_LOG", "flockfield::app::window=trace")
        .env_remove("WAYLAND_DISPLAY")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_secs(6));
    child.kill().ok();
    let output = child.wait_with_output().unwrap();
    xvfb.kill().ok();
    xvfb.wait().ok();
    let stderr = String::from_utf8_lossy(&output.stderr);
    let frames = stderr
        .lines()
        .filter(|line| line.contains("redraw: mode"))
        .count();
    assert!(
        stderr.contains("mode Paused"),
        "the window drew no paused frame:\n{stderr}"
    );
    // Drawing on without end would be ~20 frames a second here (120 in 6 s).
    assert!(
        frames <= 12,
        "{frames} frames in 6 s while paused and untouched:\n{stderr}"
    );
}

#[test]
fn window_opens_renders_and_closes_under_xvfb() {
    let backends: Vec<&str> = common::gpus().into_iter().map(|(name, _)| name).collect();
    if backends.is_empty() {
        return;
    }
    let Some((mut xvfb, display)) = start_xvfb() else {
        return;
    };
    let mut failures = Vec::new();
    for backend in backends {
        let output = Command::new(env!("CARGO_BIN_EXE_flockfield"))
            .args(["run", "arrowhead", "--max-frames", "15"])
            .env("DISPLAY", &display)
            .env("WGPU_BACKEND", backend)
            .env("RUST_LOG", "info")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        let ok = output.status.success()
            && stderr.contains("closing after 15 frames")
            && !stderr.contains("panicked")
            && !stderr.contains("rejected the drawing commands");
        if !ok {
            failures.push(format!("{backend}: {}\n{stderr}", output.status));
        }
    }
    xvfb.kill().ok();
    xvfb.wait().ok();
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn an_obstacle_reachs_at_the_boundary() {
    let scenario = common::builtin("arrowhead");
    let params = scenario.scenario.params.clone();
    let state = scenario.initial_state.clone();
    // Drag obstacle 1 from (25, 28) onto the leader at (8, 24).
    let position = flockfield::sim::reach::obstacle_reach(&params, &state, 0, [8.0, 24.0]).unwrap();
    let mut moved = params.clone();
    [moved.obstacles[0].x, moved.obstacles[0].y] = position;
    let model = moved.validate(10).unwrap();
    model
        .check_domain(&state)
        .expect("the stopped position is inside the domain");
    // It stopped at the margin outside a boid's ring, and it moved towards the cursor.
    let ring = model.obstacle_rings[0];
    let clearance = state
        .chunks_exact(5)
        .map(|boid| (boid[0] - position[0]).hypot(boid[1] - position[1]) - ring)
        .fold(f64::INFINITY, f64::min);
    let margin = flockfield::sim::reach::REACH_MARGIN;
    assert!(
        (margin..margin + 1e-6).contains(&clearance),
        "clearance {clearance}"
    );
    assert!(position[0] < 25.0 && position[0] > 8.0, "{position:?}");
    // A drag to a free spot goes all the way.
    let free = flockfield::sim::reach::obstacle_reach(&params, &state, 0, [30.0, 40.0]).unwrap();
    assert_eq!(free, [30.0, 40.0]);
}

/// Bug: Render PNG wrote the window's 1280×800 with the panel's area left
/// blank: it writes the scene's own view, the part of the window the scene
/// is shown in, at that part's size, pixel for pixel as the window draws it.
#[test]
fn bug_render_png_wrote_the_whole_window_with_the_panel_area_blank() {
    use flockfield::render::{OFFSCREEN_FORMAT, OffscreenTarget, SceneRenderer, ScreenRect};
    use flockfield::scene::{self, PathOverlay, Trails, ViewSettings};
    let scenario = common::builtin("arrowhead");
    let mut runner = flockfield::runner::SimRunner::new(scenario).unwrap();
    let snapshot = runner.snapshot();
    let size = [640, 400];
    // The window's scene area right of a 330-point panel, above a 90-point status line and timeline.
    let area = ScreenRect {
        min: glam::Vec2::new(330.0, 0.0),
        max: glam::Vec2::new(640.0, 310.0),
    };
    let view = ViewSettings {
        chrome_area: Some(area),
        ..ViewSettings::default()
    };
    let model = snapshot.values.model.as_deref().unwrap();
    let camera = scene::fit_camera(model, &scene::state_of(&snapshot), size, &view);
    let frame = scene::extract(
        &snapshot,
        &view,
        &camera,
        &Trails::new(16),
        PathOverlay::default(),
        size,
        [0.0, 4.0],
    );
    let dir = tempfile::tempdir().unwrap();
    for (backend, gpu) in common::gpus() {
        let path = dir.path().join(format!("{backend}.png"));
        let written =
            flockfield::app::offscreen::screenshot(&gpu, &frame, size, area, &path).unwrap();
        assert_eq!(written, [310, 310], "{backend}");
        let png = image::open(&path).unwrap().to_rgba8();
        assert_eq!(png.dimensions(), (310, 310), "{backend}");
        // The same pixels as the window's scene area.
        let target = OffscreenTarget::new(&gpu, size[0], size[1], OFFSCREEN_FORMAT).unwrap();
        let mut renderer = SceneRenderer::new(&gpu.device, OFFSCREEN_FORMAT);
        let full = target.render_and_read(&gpu, &mut renderer, &frame).unwrap();
        let expected = flockfield::app::offscreen::crop_rgba(&full, size, [330, 0, 310, 310]);
        assert!(
            png.as_raw() == &expected,
            "{backend}: not the scene area's pixels"
        );
        // No blank column: the heat map is under every one.
        let background = png.get_pixel(0, 0).0;
        let blank_columns = (0..310)
            .filter(|&x| (0..310).all(|y| png.get_pixel(x, y).0 == background))
            .count();
        assert_eq!(blank_columns, 0, "{backend}");
    }
}
