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
    /// Rendered scenes (gradients, anti-aliased edges).
    Scene,
    /// The UI panel (text).
    Ui,
}

/// Compares `pixels` (RGBA8, `size`) with `tests/snapshots/<name>.png`.
///
/// A pixel differs when a channel differs by more than the kind's threshold;
/// the comparison fails when more pixels differ than the kind allows
/// (Scene: 0.04 % of the pixels, Ui: 10). Stricter on CI than locally
/// (lavapipe compiles shaders for the host CPU, so other machines differ a
/// little). A missing reference fails; `UPDATE_SNAPSHOTS=1` writes references.
/// On failure `<name>.new.png` and `<name>.diff.png` are written beside it.
pub fn assert_snapshot(name: &str, size: [u32; 2], pixels: &[u8], kind: Kind) {
    assert_snapshot_on("vulkan", name, Reference::Shared, size, pixels, kind);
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

/// [`assert_snapshot`] for a frame drawn on `backend` ("vulkan" or "gl");
/// failures write `<name>.<backend>.new.png` for backends other than Vulkan.
pub fn assert_snapshot_on(
    backend: &str,
    name: &str,
    reference_kind: Reference,
    size: [u32; 2],
    pixels: &[u8],
    kind: Kind,
) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    let suffix = if backend == "vulkan" {
        String::new()
    } else {
        format!(".{backend}")
    };
    let reference = match reference_kind {
        Reference::Shared => dir.join(format!("{name}.png")),
        Reference::PerBackend => dir.join(format!("{name}{suffix}.png")),
    };
    let new = dir.join(format!("{name}{suffix}.new.png"));
    let diff_path = dir.join(format!("{name}{suffix}.diff.png"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        if reference_kind == Reference::Shared && backend != "vulkan" {
            return;
        }
        std::fs::create_dir_all(&dir).unwrap();
        flockfield::io::png::write_rgba(&reference, size[0], size[1], pixels).unwrap();
        std::fs::remove_file(&new).ok();
        std::fs::remove_file(&diff_path).ok();
        return;
    }
    let Ok((width, height, expected)) = flockfield::io::png::read_rgba(&reference) else {
        flockfield::io::png::write_rgba(&new, size[0], size[1], pixels).unwrap();
        panic!(
            "missing reference {}; look at {} and run `UPDATE_SNAPSHOTS=1 cargo test --test golden` to accept it",
            reference.display(),
            new.display()
        );
    };
    assert_eq!(
        [width, height],
        size,
        "{name}: size differs from the reference"
    );
    let strict = std::env::var_os("CI").is_some();
    let (threshold, max_failed) = match kind {
        Kind::Scene => (
            if strict { 8 } else { 24 },
            (pixels.len() / 4) as f64 * if strict { 0.0004 } else { 0.004 },
        ),
        Kind::Ui => (
            if strict { 4 } else { 16 },
            if strict { 10.0 } else { 100.0 },
        ),
    };
    let mut failed = 0usize;
    let mut diff = vec![0u8; pixels.len()];
    for (index, (a, b)) in pixels
        .chunks_exact(4)
        .zip(expected.chunks_exact(4))
        .enumerate()
    {
        let worst = a
            .iter()
            .zip(b)
            .map(|(x, y)| x.abs_diff(*y))
            .max()
            .unwrap_or(0);
        let out = &mut diff[4 * index..4 * index + 4];
        if worst > threshold {
            failed += 1;
            out.copy_from_slice(&[255, 0, 255, 255]);
        } else {
            out.copy_from_slice(&[a[0] / 4, a[1] / 4, a[2] / 4, 255]);
        }
    }
    if failed as f64 > max_failed {
        flockfield::io::png::write_rgba(&new, size[0], size[1], pixels).unwrap();
        flockfield::io::png::write_rgba(&diff_path, size[0], size[1], &diff).unwrap();
        panic!(
            "{name} on {backend}: {failed} pixels differ by more than {threshold} (at most {max_failed:.0} may); see {} and {}; \
             if the change is intended, run `UPDATE_SNAPSHOTS=1 cargo test --test golden`",
            new.display(),
            diff_path.display()
        );
    }
    std::fs::remove_file(&new).ok();
    std::fs::remove_file(&diff_path).ok();
}
