//! Helpers shared by the integration tests.
#![allow(dead_code)] // Each test binary uses a different subset.

use flockfield::config;
use flockfield::sim::{Flock, ValidScenario};

/// The `flockfield` binary under test.
pub fn flockfield() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_flockfield"))
}

/// A built-in scenario, validated.
pub fn builtin(name: &str) -> ValidScenario {
    config::builtin(name)
        .unwrap_or_else(|| panic!("no built-in scenario {name}"))
        .unwrap_or_else(|error| panic!("{error}"))
}

/// Samples of a run: (t, formation error, per-boid x, per-boid θ).
pub struct Trace {
    pub times: Vec<f64>,
    pub formation_error: Vec<f64>,
    pub xs: Vec<Vec<f64>>,
    pub leader_x: Vec<f64>,
}

/// Runs `flock` to `t_end`, sampling every `dt`.
pub fn trace(flock: &mut Flock, t_end: f64, dt: f64) -> Trace {
    let mut trace = Trace {
        times: Vec::new(),
        formation_error: Vec::new(),
        xs: Vec::new(),
        leader_x: Vec::new(),
    };
    let n = flock.model().boid_count;
    let mut k = 0u64;
    loop {
        let t = k as f64 * dt;
        if t > t_end + 1e-9 {
            break;
        }
        flock
            .advance_to(t)
            .unwrap_or_else(|error| panic!("{error}"));
        trace.times.push(t);
        trace.formation_error.push(flock.metrics().formation_error);
        let xs: Vec<f64> = (0..n).map(|i| flock.boid(i).unwrap().x).collect();
        trace.leader_x.push(xs[0]);
        trace.xs.push(xs);
        k += 1;
    }
    trace
}

/// The GPU for tests: `None` (skip, with a warning) without an adapter, but a
/// failure when `CI` is set — CI installs lavapipe, so a missing adapter is a bug there.
pub fn gpu() -> Option<flockfield::render::GpuContext> {
    match flockfield::render::GpuContext::headless() {
        Ok(gpu) => Some(gpu),
        Err(error) if std::env::var_os("CI").is_some() => {
            panic!("CI is set but there is no GPU adapter: {error}")
        }
        Err(error) => {
            eprintln!("warning: skipping a GPU test: {error}");
            None
        }
    }
}

/// A GPU on each backend the CPU rasterizers offer: lavapipe (Vulkan) and
/// llvmpipe (GL). With `CI` set both must exist (`.ci/run` installs them);
/// locally a missing one is skipped with a warning.
pub fn gpus() -> Vec<(&'static str, flockfield::render::GpuContext)> {
    let mut found = Vec::new();
    for (name, backends) in [
        ("vulkan", wgpu::Backends::VULKAN),
        ("gl", wgpu::Backends::GL),
    ] {
        match flockfield::render::GpuContext::headless_on(backends) {
            Ok(gpu) => found.push((name, gpu)),
            Err(error) if std::env::var_os("CI").is_some() => {
                panic!("CI is set but there is no {name} adapter: {error}")
            }
            Err(error) => eprintln!("warning: skipping the {name} backend: {error}"),
        }
    }
    found
}

/// Which tolerance a snapshot comparison uses.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// Rendered scenes (gradients, anti-aliased edges) and the app over them.
    Scene,
    /// Figures drawn on the CPU (plotters): lines and glyphs whose edges may
    /// move by a pixel with the font rasteriser's version or the float
    /// rounding of another CPU.
    Figure,
}

/// Whether a picture looks the same on every backend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// One reference, made on Vulkan (lavapipe, the CI rasterizer): the scene
    /// draws the same on GL (llvmpipe) within the Scene tolerance.
    Shared,
    /// `<name>.<backend>.png` for backends other than Vulkan: egui's panel
    /// blends in linear space on GL (no view formats; see `TargetFormats`).
    PerBackend,
}

/// Compares `pixels` (RGBA8, `size`) with `tests/snapshots/<name>.png`.
pub fn assert_snapshot(name: &str, size: [u32; 2], pixels: &[u8], kind: Kind) {
    assert_snapshot_on("vulkan", name, Reference::Shared, size, pixels, kind);
}

/// Compares a frame drawn on `backend` ("vulkan" or "gl") with its reference
/// through egui_kittest's snapshot test (`try_image_snapshot_options`: dify's
/// perceptual per-pixel threshold and a count of pixels allowed to fail).
///
/// Scene: threshold 2.0 and 0.04 % of the pixels on CI; locally (lavapipe
/// JITs for the host CPU, so other machines differ a little) 4.0 and 0.4 %.
/// A missing reference fails; `UPDATE_SNAPSHOTS=1` writes references (a
/// shared one only from Vulkan). Failures leave `<name>.new.png` and
/// `<name>.diff.png` beside the reference (git-ignored).
pub fn assert_snapshot_on(
    backend: &str,
    name: &str,
    reference: Reference,
    size: [u32; 2],
    pixels: &[u8],
    kind: Kind,
) {
    let updating = std::env::var_os("UPDATE_SNAPSHOTS").is_some();
    let file_name = match reference {
        Reference::PerBackend if backend != "vulkan" => format!("{name}.{backend}"),
        _ => name.to_owned(),
    };
    if updating && reference == Reference::Shared && backend != "vulkan" {
        return;
    }
    let strict = std::env::var_os("CI").is_some();
    let pixel_count = (size[0] * size[1]) as f64;
    let (threshold, failed_fraction) = match kind {
        Kind::Scene if strict => (2.0, 0.0004),
        Kind::Scene => (4.0, 0.004),
        Kind::Figure => (2.0, 0.002),
    };
    let image = image::RgbaImage::from_raw(size[0], size[1], pixels.to_vec())
        .expect("pixels of the given size");
    let options = egui_kittest::SnapshotOptions::new()
        .threshold(threshold)
        .max_failed_pixels((pixel_count * failed_fraction) as usize)
        .output_path(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots"));
    if let Err(error) = egui_kittest::try_image_snapshot_options(&image, &file_name, &options) {
        panic!("{file_name} on {backend}: {error}");
    }
}

/// Reads an RGBA8 PNG (frames written by `render`): (width, height, pixels).
pub fn read_png(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let image = image::open(path)
        .unwrap_or_else(|error| panic!("{}: {error}", path.display()))
        .to_rgba8();
    (image.width(), image.height(), image.into_raw())
}

/// How many RGBA8 pixels differ between two images of one size.
pub fn changed_pixels(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(a, b)| a != b)
        .count()
}

/// Fails with the command's stderr unless it succeeded.
pub fn assert_success(output: &std::process::Output) {
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// A one-boid scenario that must stop: a disk runs at it at 12 length units
/// a second, four times what the boid may drive, so no step can stay inside
/// D(L); it stops at t = 0.645943 s, whatever the sampling (the run's steps
/// never depend on it).
pub const DOOMED_SCENARIO: &str = r#"
[scene]
name = "doomed"
boids = [{ x = 0.0, y = 0.0, theta = 0.0, v = 0.0, omega = 0.0 }]
[params]
[params.target]
x = -1.0e6
y = 0.0
[[params.obstacles]]
x = 8.0
y = 0.0
radius = 1.0
velocity = [-12.0, 0.0]
"#;
