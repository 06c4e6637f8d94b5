//! The heat map on the GPU equals the CPU field function of the simulation core.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

mod common;

use flockfield::headless::HeadlessScene;
use flockfield::render::heatmap::RAW_FORMAT;
use flockfield::render::{FieldMode, OffscreenTarget, SceneRenderer, ViewSettings};
use flockfield::sim::params::PerPair;
use flockfield::sim::potential::{field_at, flock_field_at};
use flockfield::sim::state::BOID_DIM;

const SIZE: [u32; 2] = [256, 144];

/// Renders the raw field of `scene` and compares every pixel with the CPU twin.
fn compare(
    gpu: &flockfield::render::GpuContext,
    scenario: &flockfield::sim::ValidScenario,
    t: f64,
    mode: FieldMode,
) {
    let view = ViewSettings {
        field: mode,
        ..ViewSettings::default()
    };
    let mut scene = HeadlessScene::new(gpu, scenario, SIZE, view).unwrap();
    scene.advance_to(t).unwrap();
    let frame = scene.frame();
    let target = OffscreenTarget::new(gpu, SIZE[0], SIZE[1], RAW_FORMAT).unwrap();
    let mut renderer = SceneRenderer::new(&gpu.device, flockfield::render::OFFSCREEN_FORMAT);
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
    renderer.render_raw_field(&gpu.device, &gpu.queue, &mut encoder, target.view(), &frame);
    target.copy_to_readback(&mut encoder);
    gpu.queue.submit([encoder.finish()]);
    let bytes = target.read(gpu).unwrap();
    let values: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|b| flockfield::render::heatmap::raw_value([b[0], b[1], b[2], b[3]]))
        .collect();

    let snapshot = scene.snapshot();
    let model = snapshot.model.as_deref().unwrap();
    let state: Vec<f64> = snapshot
        .boids
        .iter()
        .flat_map(|b| b.state.to_array())
        .collect();
    let [sx, sy] = frame.field_params.world_from_ndc_scale.map(f64::from);
    let [ox, oy] = frame.field_params.world_from_ndc_offset.map(f64::from);
    // Distance from p to the nearest ring edge that counts for this mode.
    let ring_distance = |p: [f64; 2]| {
        let mut nearest = f64::INFINITY;
        for (o, ring) in model.obstacles.iter().zip(&model.obstacle_rings) {
            nearest = nearest.min(((p[0] - o[0]).hypot(p[1] - o[1]) - ring).abs());
        }
        for (j, block) in state.chunks_exact(BOID_DIM).enumerate() {
            if mode == FieldMode::Boid(j) {
                continue;
            }
            nearest = nearest.min(
                ((p[0] - block[0]).hypot(p[1] - block[1]) - 2.0 * model.protective_radius).abs(),
            );
        }
        nearest
    };
    let (mut compared, mut outside, mut worst) = (0, 0, 0.0f64);
    for py in 0..SIZE[1] {
        for px in 0..SIZE[0] {
            let ndc_x = (f64::from(px) + 0.5) / f64::from(SIZE[0]) * 2.0 - 1.0;
            let ndc_y = 1.0 - (f64::from(py) + 0.5) / f64::from(SIZE[1]) * 2.0;
            let p = [ndc_x * sx + ox, ndc_y * sy + oy];
            let cpu = match mode {
                FieldMode::Boid(i) => field_at(model, &state, i, p),
                FieldMode::Flock => flock_field_at(model, &state, p),
                FieldMode::Off => unreachable!(),
            };
            let gpu_value = f64::from(values[(py * SIZE[0] + px) as usize]);
            // f32 rounding of 1/W is amplified next to a ring: leave a 0.05 margin.
            if ring_distance(p) < 0.05 {
                continue;
            }
            match cpu {
                Some(cpu) => {
                    let error = (gpu_value - cpu).abs() / cpu.abs();
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-3,
                        "{mode:?} at t = {t}, pixel ({px}, {py}) = world {p:?}: GPU {gpu_value} vs CPU {cpu}"
                    );
                    compared += 1;
                }
                None => {
                    assert_eq!(
                        gpu_value, -1.0,
                        "{mode:?}: pixel ({px}, {py}) is outside the domain on the CPU"
                    );
                    outside += 1;
                }
            }
        }
    }
    assert!(compared >= 1000, "only {compared} pixels compared");
    eprintln!(
        "{mode:?} t = {t}: {compared} pixels compared, {outside} outside, worst relative error {worst:.2e}"
    );
}

#[test]
fn gpu_field_equals_cpu_field_for_both_attraction_forms_and_all_modes() {
    for (backend, gpu) in common::gpus() {
        eprintln!("backend {backend}");
        for name in ["arrowhead", "arrowhead-log", "circular"] {
            let scenario = common::builtin(name);
            for mode in [FieldMode::Boid(0), FieldMode::Boid(3), FieldMode::Flock] {
                compare(&gpu, &scenario, 0.0, mode);
                compare(&gpu, &scenario, 20.0, mode);
            }
        }
    }
}

#[test]
fn gpu_field_equals_cpu_field_with_per_pair_gains() {
    let gpus = common::gpus();
    let mut scenario = common::builtin("arrowhead").scenario;
    let n = scenario.boid_count();
    scenario.params.gains.alpha =
        PerPair::Each((0..n).map(|i| vec![0.3 + 0.05 * i as f64, 0.9]).collect());
    scenario.params.gains.beta = PerPair::Each(
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| 0.005 + 0.001 * ((i * 7 + j) % 5) as f64)
                    .collect()
            })
            .collect(),
    );
    let scenario = scenario.validate().unwrap();
    for (backend, gpu) in &gpus {
        eprintln!("backend {backend}");
        for mode in [FieldMode::Boid(0), FieldMode::Boid(6), FieldMode::Flock] {
            compare(gpu, &scenario, 15.0, mode);
        }
    }
}
