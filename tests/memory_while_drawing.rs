//! resident memory stays flat while frames with the heat map are
//! drawn, headless and through the app's offscreen path with egui.
//!
//! On Mesa 22.3 lavapipe every frame used to leak a whole fragment-shader
//! compile (~0.9 MB): see `render::heatmap` for the cause and the workaround.
//! One test runs the phases one after another, so that no other test of this
//! binary allocates at the same time.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

mod common;

use flockfield::app::OffscreenApp;
use flockfield::headless::HeadlessScene;
use flockfield::render::GpuContext;
use flockfield::scene::{FieldMode, ViewSettings};

/// Frames drawn before the baseline is taken (pipelines, caches, allocator pools).
const WARM_UP_FRAMES: usize = 40;
/// Frames drawn after it: enough that a leak of 0.1 MB a frame passes the
/// allowance (the lavapipe leak this guards against was 0.9 MB a frame).
const MEASURED_FRAMES: usize = 120;
/// Growth allowed over the measured frames (a leak of 0.9 MB a frame is 108 MB).
const ALLOWED_GROWTH_KIB: u64 = 8 * 1024;

/// Resident memory of this process (Linux: `VmRSS` of /proc/self/status).
fn resident_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    status
        .lines()
        .find_map(|line| line.strip_prefix("VmRSS:"))
        .and_then(|rest| rest.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap()
}

/// Draws warm-up frames, then measured ones; fails if memory grew more than allowed.
fn assert_flat(label: &str, mut draw_frame: impl FnMut(usize)) {
    for index in 0..WARM_UP_FRAMES {
        draw_frame(index);
    }
    let baseline = resident_kib();
    let mut peak = baseline;
    for index in WARM_UP_FRAMES..WARM_UP_FRAMES + MEASURED_FRAMES {
        draw_frame(index);
        peak = peak.max(resident_kib());
    }
    let growth = peak.saturating_sub(baseline);
    eprintln!(
        "{label}: resident {baseline} KiB after {WARM_UP_FRAMES} frames, peak {peak} KiB over \
         {MEASURED_FRAMES} more (+{growth} KiB, {:.1} KiB a frame)",
        growth as f64 / MEASURED_FRAMES as f64
    );
    assert!(
        growth <= ALLOWED_GROWTH_KIB,
        "{label}: resident memory grew by {growth} KiB over {MEASURED_FRAMES} frames \
         (from {baseline} KiB); at most {ALLOWED_GROWTH_KIB} KiB is allowed"
    );
}

fn headless_phase(gpu: &GpuContext, field: FieldMode) {
    let scenario = common::builtin("arrowhead");
    let view = ViewSettings {
        field,
        ..ViewSettings::default()
    };
    let mut scene = HeadlessScene::new(gpu, &scenario, [160, 96], view).unwrap();
    assert_flat(&format!("headless {field:?}"), |index| {
        scene.advance_to(0.1 * index as f64).unwrap();
        let pixels = scene.render(gpu).unwrap();
        assert_eq!(pixels.len(), 160 * 96 * 4);
    });
}

fn app_phase(gpu: &GpuContext) {
    let scenario = common::builtin("arrowhead");
    let mut app = OffscreenApp::new(gpu, &scenario, [480, 320]).unwrap();
    assert_flat("app with egui", |index| {
        app.advance_to(0.1 * index as f64).unwrap();
        let pixels = app.render(gpu).unwrap();
        assert_eq!(pixels.len(), 480 * 320 * 4);
    });
}

#[test]
fn resident_memory_stays_flat_while_the_heat_map_is_drawn() {
    for (backend, gpu) in common::gpus() {
        eprintln!("backend {backend}: {}", gpu.adapter_description());
        headless_phase(&gpu, FieldMode::Boid(0));
        headless_phase(&gpu, FieldMode::Flock);
        app_phase(&gpu);
    }
}
