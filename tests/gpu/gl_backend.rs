//! the GL backend draws the same frames as Vulkan, and any wgpu
//! validation error fails the operation instead of writing a blank frame.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use crate::common::flockfield;
use flockfield::headless::HeadlessScene;
use flockfield::render::RenderError;
use flockfield::scene::ViewSettings;

/// `flockfield render arrowhead --frame-at 19 --size 640x360` on one backend:
/// (exit status, stderr, the frame's pixels if written).
fn render_on(backend: &str) -> (bool, String, Option<Vec<u8>>) {
    let dir = tempfile::tempdir().unwrap();
    let output = flockfield()
        .args([
            "render",
            "arrowhead",
            "--frame-at",
            "19",
            "--size",
            "640x360",
        ])
        .arg("--out")
        .arg(dir.path())
        .env("WGPU_BACKEND", backend)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let path = dir.path().join("frame_00000.png");
    let frame = path.exists().then(|| {
        let (width, height, pixels) = common::read_png(&path);
        assert_eq!((width, height), (640, 360));
        pixels
    });
    (output.status.success(), stderr, frame)
}

#[test]
fn gl_renders_the_same_frame_as_vulkan() {
    let backends: Vec<&str> = common::gpus().into_iter().map(|(name, _)| name).collect();
    if backends.len() < 2 {
        eprintln!("warning: needs both the Vulkan and the GL adapter; found {backends:?}");
        return;
    }
    let (vulkan_ok, vulkan_log, vulkan) = render_on("vulkan");
    assert!(vulkan_ok, "{vulkan_log}");
    let (gl_ok, gl_log, gl) = render_on("gl");
    assert!(gl_ok, "{gl_log}");
    assert!(
        !gl_log.contains("Validation Error"),
        "GL logged validation errors:\n{gl_log}"
    );
    let (vulkan, gl) = (vulkan.unwrap(), gl.unwrap());
    // Not blank: opaque everywhere, with the heat map's many colours.
    assert!(
        gl.chunks_exact(4).all(|p| p[3] == 255),
        "GL frame has transparent pixels"
    );
    let distinct: std::collections::HashSet<&[u8]> = gl.chunks_exact(4).collect();
    assert!(
        distinct.len() > 500,
        "GL frame has only {} colours",
        distinct.len()
    );
    // The same picture: both are llvmpipe, so they differ by rounding only.
    let differing = vulkan
        .chunks_exact(4)
        .zip(gl.chunks_exact(4))
        .filter(|(a, b)| a.iter().zip(*b).any(|(x, y)| x.abs_diff(*y) > 8))
        .count();
    let allowed = vulkan.len() / 4 / 1000;
    assert!(
        differing <= allowed,
        "{differing} of {} pixels differ by more than 8 between Vulkan and GL (at most {allowed})",
        vulkan.len() / 4
    );
}

#[test]
fn a_validation_error_fails_the_frame_on_every_backend() {
    for (backend, gpu) in common::gpus() {
        let scenario = common::builtin("arrowhead");
        let mut scene =
            HeadlessScene::new(&gpu, &scenario, [128, 64], ViewSettings::default()).unwrap();
        // A clean frame first.
        assert_eq!(scene.render(&gpu).unwrap().len(), 128 * 64 * 4);
        // Then an invalid command (a write past a buffer's end) before the next frame.
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("test/too_small"),
            size: 16,
            usage: wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        gpu.queue.write_buffer(&buffer, 64, &[0u8; 16]);
        let error = scene.render(&gpu).unwrap_err();
        let message = error.to_string();
        assert!(
            matches!(
                error,
                flockfield::headless::HeadlessError::Render(RenderError::Validation { .. })
            ),
            "{backend}: {message}"
        );
        assert!(
            message.contains(&gpu.adapter_description())
                && message.contains("no frame was written"),
            "{backend}: the message names the adapter and what happened: {message}"
        );
        // The error is reported once; the next frame is clean again.
        assert!(scene.render(&gpu).is_ok(), "{backend}");
    }
}
