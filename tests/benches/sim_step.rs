//! Benchmarks of the simulation core: one evaluation of every control for
//! growing flocks, and whole scenario runs. `cargo bench --bench sim_step`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use flockfield::config;
use flockfield::sim::{Flock, Scenario, ValidScenario, Workspace, control};

/// The closed loop's derivative at the scenario's start (every control).
fn derivative_at_start(valid: &ValidScenario, ws: &mut Workspace, out: &mut [f64]) {
    control::derivative(&valid.model, black_box(&valid.initial_state), ws, out)
        .expect("inside D(L)");
    black_box(out);
}

/// All controls of n boids (L's gradient, its O(n²) pair terms included):
/// `controls/{baseline,detected}/{10,100,1000}` (the pair kernel's baseline
/// build and the one for this CPU's vector units, see
/// `PairKernel::detected_units`), and `controls_threads/{1,2}` of 1000 boids
/// on a pool of that many threads. Throughput: pairs (n²/2).
fn control_evaluation(c: &mut Criterion) {
    use flockfield::sim::potential::PairKernel;
    let mut group = c.benchmark_group("controls");
    for kernel in [PairKernel::Baseline, PairKernel::Detected] {
        for boid_count in [10usize, 100, 1000] {
            let valid = Scenario::scaled_table_1(boid_count)
                .validate()
                .expect("valid scaled scenario");
            let mut ws = Workspace::new(boid_count);
            ws.kernel = kernel;
            let mut out = vec![0.0; valid.initial_state.len()];
            group.throughput(Throughput::Elements(
                (boid_count * (boid_count - 1) / 2) as u64,
            ));
            let name = match kernel {
                PairKernel::Baseline => "baseline",
                PairKernel::Detected => "detected",
            };
            group.bench_with_input(BenchmarkId::new(name, boid_count), &valid, |b, valid| {
                b.iter(|| derivative_at_start(valid, &mut ws, &mut out));
            });
        }
    }
    group.finish();
    let mut group = c.benchmark_group("controls_threads");
    let valid = Scenario::scaled_table_1(1000)
        .validate()
        .expect("valid scaled scenario");
    group.throughput(Throughput::Elements(1000 * 999 / 2));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool");
        let mut ws = Workspace::new(1000);
        let mut out = vec![0.0; valid.initial_state.len()];
        group.bench_function(BenchmarkId::from_parameter(threads), |b| {
            pool.install(|| b.iter(|| derivative_at_start(&valid, &mut ws, &mut out)));
        });
    }
    group.finish();
}

/// `simulate swarm-1000` to 3 s and `swarm-100` to 300 s in-process (the
/// integrator, the metrics' per-step pair pass and the CSV rows as the
/// command line runs them, on a rayon worker).
fn swarms(c: &mut Criterion) {
    use flockfield::simulate::{self, SimulateOptions};
    let mut group = c.benchmark_group("swarm");
    group.sample_size(10);
    let dir = tempfile::tempdir().expect("a temporary directory");
    for (name, t_end) in [("swarm-1000", 3.0), ("swarm-100", 300.0)] {
        let valid = config::builtin(name).expect("built-in").expect("valid");
        let options = SimulateOptions {
            t_end_secs: t_end,
            out: Some(dir.path().join("swarm.csv")),
            ..SimulateOptions::default()
        };
        group.bench_function(format!("{name}_t{t_end}"), |b| {
            b.iter(|| {
                let summary = rayon::join(|| simulate::run(&valid, &options, |_| {}), || ()).0;
                black_box(summary.expect("runs"));
            });
        });
    }
    group.finish();
}

fn full_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("full_run");
    group.sample_size(10);
    for (name, t_end) in [
        ("arrowhead", 300.0),
        ("circular", 300.0),
        ("arrowhead-log", 200.0),
    ] {
        let valid = config::builtin(name).expect("built-in").expect("valid");
        group.bench_function(format!("{name}_t{t_end}"), |b| {
            b.iter(|| {
                let mut flock = Flock::new(&valid).expect("inside D(L)");
                flock.advance_to(t_end).expect("stays inside D(L)");
                black_box(flock.lyapunov());
            });
        });
    }
    group.finish();
}

fn extract_frames(c: &mut Criterion) {
    use flockfield::runner::SimRunner;
    use flockfield::scene::{self, Trails, ViewSettings};
    let mut group = c.benchmark_group("extract");
    for boid_count in [10usize, 100, 1000] {
        let valid = Scenario::scaled_table_1(boid_count)
            .validate()
            .expect("valid scaled scenario");
        let mut runner = SimRunner::new(valid.clone()).expect("inside D(L)");
        let snapshot = runner.snapshot();
        let mut trails = Trails::new(256);
        trails.record(&snapshot);
        let view = ViewSettings::default();
        let camera = scene::fit_camera(&valid.model, &valid.initial_state, [1280, 720], &view);
        group.throughput(Throughput::Elements(boid_count as u64));
        group.bench_function(BenchmarkId::from_parameter(boid_count), |b| {
            b.iter(|| {
                black_box(scene::extract(
                    &snapshot,
                    &view,
                    &camera,
                    &trails,
                    scene::PathOverlay::default(),
                    [1280, 720],
                    [0.0, 4.0],
                ))
            });
        });
    }
    group.finish();
}

/// What-if latency: a whole prediction from the state after an edit (t = 0
/// here), to convergence (+2 s at rest), samples and outcome included; the
/// window shows it as soon as it is published.
fn predictions(c: &mut Criterion) {
    use flockfield::runner::SimRunner;
    use flockfield::runner::predict::predict;
    let mut group = c.benchmark_group("predict");
    group.sample_size(10);
    for name in ["arrowhead", "circular", "arrowhead-log"] {
        let valid = config::builtin(name).expect("built-in").expect("valid");
        let runner = SimRunner::new(valid).expect("inside D(L)");
        let request = runner.prediction_request();
        group.bench_function(name, |b| {
            b.iter(|| black_box(predict(&request, &|| false, &mut |_| {})));
        });
    }
    // A large flock under a 100 ms budget: how far it gets is printed.
    let valid = Scenario::scaled_table_1(200).validate().expect("valid");
    let runner = SimRunner::new(valid).expect("inside D(L)");
    let mut request = runner.prediction_request();
    request.budget = Some(std::time::Duration::from_millis(100));
    let reached = predict(&request, &|| false, &mut |_| {});
    eprintln!(
        "predict/200 boids in a 100 ms budget: {:.1} s of sim time ({:?})",
        reached.end_secs - reached.start_secs,
        reached.status
    );
    group.finish();
}

/// What the window waits for: from an edit sent to the simulation thread
/// until its prediction (to convergence) is published, through the real
/// threads (`sim` and `predict`), the flock paused at t = 0 or running.
fn edit_to_prediction(c: &mut Criterion) {
    use flockfield::runner::{SimCommand, SimHandle};
    use flockfield::sim::params::PerPair;
    use std::time::{Duration, Instant};
    let mut group = c.benchmark_group("edit_to_prediction");
    group.sample_size(20);
    for (name, paused) in [
        ("arrowhead", true),
        ("arrowhead", false),
        ("circular", true),
    ] {
        let valid = config::builtin(name).expect("built-in").expect("valid");
        let params = valid.scenario.params.clone();
        let mut handle = SimHandle::spawn(valid, Box::new(|| {})).expect("starts");
        handle.send(SimCommand::Pause(paused)).expect("sent");
        let mut k = 0u32;
        let label = format!("{name}_{}", if paused { "paused" } else { "running" });
        group.bench_function(label, |b| {
            b.iter_custom(|iterations| {
                let mut total = Duration::ZERO;
                for _ in 0..iterations {
                    k += 1;
                    let mut edited = params.clone();
                    let alpha = 0.5 + 0.001 * f64::from(k % 500);
                    edited.gains.alpha = PerPair::All(alpha);
                    let sent = Instant::now();
                    while handle
                        .send(SimCommand::SetParams(Box::new(edited.clone())))
                        .is_err()
                    {
                        std::thread::sleep(Duration::from_micros(100));
                    }
                    loop {
                        if let Some(p) = handle.prediction()
                            && p.is_final()
                            && p.params.gains.alpha == PerPair::All(alpha)
                        {
                            break;
                        }
                        std::thread::sleep(Duration::from_micros(50));
                    }
                    total += sent.elapsed();
                }
                total
            });
        });
        black_box(handle.latest());
    }
    group.finish();
}

/// Sweep throughput: an 8 × 8 grid of the quadratic arrowhead to t = 300
/// on one and on two worker threads (cells share nothing).
fn sweeps(c: &mut Criterion) {
    use flockfield::sweep::{AxisSpec, Metric, Shard, Sweep, run_cells};
    use std::sync::atomic::AtomicBool;
    let mut group = c.benchmark_group("sweep_8x8");
    group.sample_size(10);
    let valid = config::builtin("arrowhead")
        .expect("built-in")
        .expect("valid");
    let axes = ["gains.alpha=0.2:2:8", "gains.beta=0.002:0.05:8:log"]
        .map(|text| AxisSpec::parse(text).expect("an axis"));
    let sweep = Sweep::new(valid, &axes, 300.0, Metric::ConvergedAt, 100).expect("valid sweep");
    let stop = AtomicBool::new(false);
    let cells: Vec<usize> = sweep.cells_of(Shard::ALL).collect();
    group.throughput(Throughput::Elements(64));
    for jobs in [1usize, 2] {
        group.bench_function(format!("jobs{jobs}"), |b| {
            b.iter(|| {
                black_box(
                    run_cells(&sweep, &cells, jobs, &stop, &|_, _| {}, &|_| Ok(())).expect("runs"),
                )
            });
        });
    }
    group.finish();
}

/// `figures` for the arrowhead at 300 s: recording (the run and its 3001
/// samples), drawing each figure as PNG (supersampled, anti-aliased, PNG
/// encoded) and as SVG.
fn figures(c: &mut Criterion) {
    use flockfield::figures::{self, FiguresOptions, Format};
    let mut group = c.benchmark_group("figures_arrowhead");
    group.sample_size(10);
    let valid = config::builtin("arrowhead")
        .expect("built-in")
        .expect("valid");
    group.bench_function("record_t300", |b| {
        b.iter(|| black_box(figures::record(&valid, 300.0, 0.1).expect("runs")));
    });
    let recording = figures::record(&valid, 300.0, 0.1).expect("runs");
    let options = FiguresOptions::default();
    for format in [Format::Png, Format::Svg] {
        group.bench_function(format!("draw_{}", format.extension()), |b| {
            b.iter(|| {
                black_box(figures::draw_all(&recording, None, &options, &[format]).expect("draws"))
            });
        });
    }
    group.finish();
}

/// One whole window frame drawn offscreen (egui's pass, the scene, egui's
/// drawing, the readback) at 1280×800, Table 1 at 60 s with the leader's field:
/// with the panel, status line and timeline, and the scene alone (presentation
/// mode); and `swarm-1000` at 48 s, with and without them. Needs a GPU adapter (lavapipe will do); skipped without one.
fn app_frames(c: &mut Criterion) {
    use flockfield::app::OffscreenApp;
    use flockfield::app::painter::Chrome;
    let Ok(gpu) = flockfield::render::GpuContext::headless() else {
        eprintln!("app_frame: no GPU adapter, skipped");
        return;
    };
    let mut group = c.benchmark_group("app_frame_1280x800");
    group.sample_size(10);
    let only = |panel, status, timeline| Chrome {
        panel,
        status,
        timeline,
    };
    // Table 1 at 60 s; a thousand boids at 48 s (the window's frame: trails,
    // predicted paths, the leader's field as fine as its budget of field
    // terms allows).
    for (name, scenario, t, chrome) in [
        ("panel", "arrowhead", 60.0, Chrome::ALL),
        ("scene_alone", "arrowhead", 60.0, Chrome::NONE),
        (
            "side_panel_only",
            "arrowhead",
            60.0,
            only(true, false, false),
        ),
        ("timeline_only", "arrowhead", 60.0, only(false, false, true)),
        ("status_only", "arrowhead", 60.0, only(false, true, false)),
        ("swarm1000_panel", "swarm-1000", 48.0, Chrome::ALL),
        ("swarm1000_scene_alone", "swarm-1000", 48.0, Chrome::NONE),
    ] {
        let valid = config::builtin(scenario).expect("built-in").expect("valid");
        let mut app = OffscreenApp::new(&gpu, &valid, [1280, 800]).expect("offscreen app");
        app.set_chrome(chrome);
        app.advance_to(t).expect("runs");
        app.render(&gpu).expect("first frame");
        group.bench_function(name, |b| {
            b.iter(|| black_box(app.render(&gpu).expect("frame").len()));
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    app_frames,
    figures,
    sweeps,
    control_evaluation,
    swarms,
    full_runs,
    extract_frames,
    predictions,
    edit_to_prediction
);
criterion_main!(benches);
