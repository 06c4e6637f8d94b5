//! the robots, their colours, the styles and the scene's text, on
//! the instance data that `extract` hands the GPU.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use flockfield::render::colormap::Colormap;
use flockfield::render::gpu_data::ShapeKind;
use flockfield::render::text::Align;
use flockfield::runner::{SimRunner, SimSnapshot};
use flockfield::scene::{
    self, FieldMode, MAX_STEERING, Palette, PathOverlay, Robot, Style, Trails, ViewSettings,
    steering_angle,
};
use glam::Vec2;

fn frame_of(snapshot: &SimSnapshot, view: &ViewSettings) -> flockfield::render::FrameData {
    let model = snapshot.values.model.as_deref().unwrap();
    let state = scene::state_of(snapshot);
    let camera = scene::fit_camera(model, &state, [640, 360], view);
    scene::extract(
        snapshot,
        view,
        &camera,
        &Trails::new(16),
        PathOverlay::default(),
        [640, 360],
        [0.0, 4.0],
    )
}

/// The angle of a shape's rotation.
fn angle(rotation: [f32; 2]) -> f32 {
    rotation[1].atan2(rotation[0])
}

#[test]
fn the_front_wheels_turn_by_the_steering_angle_the_state_implies() {
    let l1 = 1.6;
    // (v, ω) → tan φ = l_1 ω / v (model 2.1 as a bicycle with wheelbase l_1).
    for (v, omega) in [
        (1.0, 0.0),
        (1.0, 0.3),
        (0.5, -0.2),
        (-0.8, 0.25),
        (2.0, 1.0),
    ] {
        let phi = steering_angle(v, omega, l1);
        let expected = ((l1 * omega / v) as f32)
            .atan()
            .clamp(-MAX_STEERING, MAX_STEERING);
        assert!(
            (phi - expected).abs() < 1e-6,
            "v {v} ω {omega}: {phi} vs {expected}"
        );
        let theta = 0.7_f32;
        let robot = Robot {
            center: Vec2::new(3.0, -2.0),
            theta,
            steering: phi,
            l1: l1 as f32,
            l2: 1.4,
        };
        let shapes = robot.shapes([200, 100, 50], false, &Palette::of(Style::Dark), 0.05);
        let [rear_left, rear_right, front_left, front_right] = Robot::WHEELS;
        for rear in [rear_left, rear_right] {
            assert!((angle(shapes[rear].rotation) - theta).abs() < 1e-5);
        }
        for front in [front_left, front_right] {
            assert!(
                (angle(shapes[front].rotation) - (theta + phi)).abs() < 1e-5,
                "front wheel at {} for θ + φ = {}",
                angle(shapes[front].rotation),
                theta + phi
            );
        }
        // The wheels sit at the ends of the axles: ±l_1/2 along, ±l_2/2 across.
        let heading = Vec2::from_angle(theta);
        let offset = Vec2::from(shapes[front_left].center) - robot.center;
        assert!((offset.dot(heading) - 0.8).abs() < 1e-5);
        assert!((offset.dot(heading.perp()) - 0.7).abs() < 1e-5);
        // The body is l_1 × l_2.
        let body = &shapes[1];
        assert_eq!(body.half_size, [0.8, 0.7]);
    }
    // Turning on the spot needs φ = ±90°: drawn clamped.
    assert_eq!(steering_angle(0.0, 0.5, l1), MAX_STEERING);
    assert_eq!(steering_angle(0.0, -0.5, l1), -MAX_STEERING);
    assert_eq!(steering_angle(0.0, 0.0, l1), 0.0);
    assert_eq!(steering_angle(f64::NAN, 0.5, l1), 0.0);
}

/// A thousand robots a few pixels long are drawn without their wheels (a
/// pixel or two each, half a CPU rasterizer's frame); ten keep every wheel at
/// the same size of view.
#[test]
fn a_thousand_small_robots_are_drawn_without_wheels_and_ten_keep_theirs() {
    let palette = Palette::of(Style::Dark);
    let robot = Robot {
        center: Vec2::ZERO,
        theta: 0.0,
        steering: 0.0,
        l1: 1.6,
        l2: 1.4,
    };
    let wheel = robot.shapes([0, 0, 0], false, &palette, 0.05)[Robot::WHEELS[0]].color;
    let wheels = |name: &str| {
        let mut runner = SimRunner::new(common::builtin(name)).unwrap();
        let snapshot = runner.snapshot();
        let frame = frame_of(&snapshot, &ViewSettings::default());
        let count = frame.shapes.iter().filter(|s| s.color == wheel).count();
        (count, snapshot.frame.boids.len())
    };
    let (count, boids) = wheels("arrowhead");
    assert_eq!(count, 4 * boids, "every robot of ten has its four wheels");
    let (count, boids) = wheels("swarm-1000");
    assert_eq!(boids, 1000);
    assert_eq!(count, 0, "robots a few pixels long have no wheel quads");
}

#[test]
fn each_follower_has_its_colour_on_body_trail_ghost_and_number() {
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario).unwrap();
    let snapshot = runner.snapshot();
    let view = ViewSettings {
        labels: true,
        ..ViewSettings::default()
    };
    let frame = frame_of(&snapshot, &view);
    let palette = Palette::of(Style::Dark);
    let n = snapshot.frame.boids.len();
    let colours: Vec<[u8; 3]> = (0..n).map(|i| palette.boid(i)).collect();
    for (i, a) in colours.iter().enumerate() {
        for b in &colours[..i] {
            assert_ne!(a, b, "two boids share a colour");
        }
    }
    let linear = |rgb: [u8; 3], alpha: f32| flockfield::render::colormap::linear_rgba(rgb, alpha);
    for (i, boid) in snapshot.frame.boids.iter().enumerate() {
        let body = linear(colours[i], 1.0);
        // The body: a world rect at the boid, l_1 × l_2, in its colour.
        assert!(
            frame
                .shapes
                .iter()
                .any(|s| s.shape == ShapeKind::Rect as u32
                    && s.color == body
                    && (s.center[0] - boid.state.x as f32).abs() < 1e-4
                    && (s.center[1] - boid.state.y as f32).abs() < 1e-4),
            "boid {}'s body",
            i + 1
        );
        if i > 0 {
            // Its ghost target, a ring in its colour at the target.
            assert!(
                frame
                    .shapes
                    .iter()
                    .any(|s| s.shape == ShapeKind::Ring as u32
                        && s.color[..3] == body[..3]
                        && (s.center[0] - boid.target[0] as f32).abs() < 1e-4),
                "boid {}'s ghost target",
                i + 1
            );
        }
        // Its number, in its colour.
        let label = frame
            .texts
            .iter()
            .find(|t| t.text == (i + 1).to_string())
            .unwrap();
        assert_eq!(label.color, body);
        assert_eq!(label.align, Align::Left);
    }
}

#[test]
fn styles_colour_maps_and_the_outside_reach_the_shader() {
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario).unwrap();
    let snapshot = runner.snapshot();
    let default = frame_of(&snapshot, &ViewSettings::default());
    let key = default.field_key.unwrap();
    assert_eq!(key.colormap, Colormap::Viridis as u32);
    assert!(!key.hatch, "calm by default: no hatching");
    assert!(!key.paper);
    assert_eq!(default.background, Style::Dark.background());
    let magma = frame_of(
        &snapshot,
        &ViewSettings {
            colormap: Colormap::Magma,
            outside: flockfield::scene::Outside::Hatch,
            ..ViewSettings::default()
        },
    );
    let key = magma.field_key.unwrap();
    assert_eq!(key.colormap, Colormap::Magma as u32);
    assert!(key.hatch && !key.paper);
    let bar = magma
        .shapes
        .iter()
        .find(|s| s.shape == ShapeKind::Colorbar as u32)
        .unwrap();
    assert_eq!(
        bar.payload,
        Colormap::Magma as u32,
        "the bar shows the same map"
    );
    let paper = frame_of(
        &snapshot,
        &ViewSettings {
            style: Style::Paper,
            colormap: Colormap::Magma,
            ..ViewSettings::default()
        },
    );
    let key = paper.field_key.unwrap();
    assert_eq!(key.colormap, Colormap::Paper as u32);
    assert!(key.paper && !key.hatch);
    assert_eq!(paper.background, [1.0, 1.0, 1.0, 1.0]);
}

#[test]
fn the_colour_bar_is_compact_and_says_what_it_shows() {
    let scenario = common::builtin("arrowhead-log");
    let mut runner = SimRunner::new(scenario).unwrap();
    let snapshot = runner.snapshot();
    for (field, whose) in [
        (FieldMode::Boid(0), "the leader's L"),
        (FieldMode::Boid(3), "boid 4's L"),
        (FieldMode::Flock, "min over the flock"),
    ] {
        let frame = frame_of(
            &snapshot,
            &ViewSettings {
                field,
                timestamp: true,
                ..ViewSettings::default()
            },
        );
        let title = frame
            .texts
            .iter()
            .find(|t| t.text.contains("attraction"))
            .unwrap();
        assert!(title.text.starts_with(whose), "{}", title.text);
        assert!(title.text.contains("log attraction"), "{}", title.text);
        assert!(title.text.ends_with("log scale"), "{}", title.text);
        // Decade labels 1 … 1e4 for the range [0, 4].
        for label in ["1", "10", "100", "1e3", "1e4"] {
            assert!(frame.texts.iter().any(|t| t.text == label), "{label}");
        }
        assert!(frame.texts.iter().any(|t| t.text == "t = 0.0 s"));
    }
    // ≤ 6 % of the width at 1280×720.
    let inset = scene::colorbar_inset(Vec2::new(1280.0, 720.0));
    assert!(inset <= 0.06 * 1280.0, "{inset}");
}

/// Mean and largest per-channel difference of two RGBA8 images (0–255).
fn differences(a: &[u8], b: &[u8]) -> (f64, u8) {
    let total: u64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| u64::from(x.abs_diff(*y)))
        .sum();
    let largest = a
        .iter()
        .zip(b)
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0);
    (total as f64 / a.len() as f64, largest)
}

#[test]
fn a_lower_resolution_heat_map_shows_the_same_field() {
    use flockfield::render::{OFFSCREEN_FORMAT, OffscreenTarget, SceneRenderer};
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario).unwrap();
    let snapshot = runner.snapshot();
    let view = ViewSettings {
        contours: false,
        trails: false,
        ..ViewSettings::default()
    };
    for (backend, gpu) in common::gpus() {
        let target = OffscreenTarget::new(&gpu, 640, 360, OFFSCREEN_FORMAT).unwrap();
        let mut renderer = SceneRenderer::new(&gpu.device, OFFSCREEN_FORMAT);
        let mut frame = frame_of(&snapshot, &view);
        let full = target.render_and_read(&gpu, &mut renderer, &frame).unwrap();
        let mut previous_mean = 0.0;
        for scale in [2, 4] {
            frame.field_scale = scale;
            let low = target.render_and_read(&gpu, &mut renderer, &frame).unwrap();
            let (mean, _) = differences(&full, &low);
            eprintln!("{backend}: 1/{scale}: mean difference {mean:.3}");
            // Not the full-resolution path, and the same world: only the
            // edges of rings and robots blur.
            assert!(mean > 0.0, "{backend}: 1/{scale} drew every pixel");
            assert!(
                mean < 1.0,
                "{backend}: 1/{scale} differs by {mean} on average"
            );
            assert!(mean > previous_mean, "{backend}: 1/{scale} is no coarser");
            previous_mean = mean;
        }
        // A shifted world would differ far more: the same frame one field step off.
        let mut shifted = frame_of(&snapshot, &view);
        shifted.field_params.world_from_ndc_offset[0] += 2.0;
        let moved = target
            .render_and_read(&gpu, &mut renderer, &shifted)
            .unwrap();
        let shifted_mean = differences(&full, &moved).0;
        eprintln!("{backend}: shifted by 2: mean difference {shifted_mean:.3}");
        assert!(shifted_mean > 2.5 * previous_mean);
    }
}

/// A held frame shows the field an earlier frame of the view drew (the
/// window draws a large flock's field on every k-th frame only): a gain that
/// changes the field alone leaves a held frame's pixels as they were, and the
/// next drawn frame shows the change.
#[test]
fn a_held_frame_shows_the_field_drawn_before_and_the_next_drawn_frame_the_new_one() {
    use flockfield::render::{OFFSCREEN_FORMAT, OffscreenTarget, SceneRenderer};
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let snapshot = runner.snapshot();
    let view = ViewSettings::default();
    for (backend, gpu) in common::gpus() {
        let target = OffscreenTarget::new(&gpu, 640, 360, OFFSCREEN_FORMAT).unwrap();
        let mut renderer = SceneRenderer::new(&gpu.device, OFFSCREEN_FORMAT);
        renderer.keep_field(true);
        let mut before = frame_of(&snapshot, &view);
        before.field_scale = 4;
        let drawn = target
            .render_and_read(&gpu, &mut renderer, &before)
            .unwrap();
        // The same frame but for the field's colour range: only the heat map differs.
        let mut changed = before.clone();
        changed.field_params.log10_range[1] += 1.0;
        changed.field_hold = true;
        let held = target
            .render_and_read(&gpu, &mut renderer, &changed)
            .unwrap();
        assert_eq!(common::changed_pixels(&drawn, &held), 0, "{backend}: held");
        changed.field_hold = false;
        let redrawn = target
            .render_and_read(&gpu, &mut renderer, &changed)
            .unwrap();
        assert!(
            common::changed_pixels(&drawn, &redrawn) > 10_000,
            "{backend}: the new field was not drawn"
        );
        // At every pixel (scale 1) nothing is held.
        let mut full = changed.clone();
        full.field_scale = 1;
        full.field_hold = true;
        let direct = target.render_and_read(&gpu, &mut renderer, &full).unwrap();
        assert!(
            common::changed_pixels(&drawn, &direct) > 10_000,
            "{backend}: scale 1"
        );
    }
}
