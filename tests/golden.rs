//! Golden images of the built-in scenarios, rendered headless on the CI rasterizer.
//! Update on purpose with `UPDATE_SNAPSHOTS=1 cargo test --test golden`.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

mod common;

use flockfield::headless::HeadlessScene;
use flockfield::render::ViewSettings;

/// 256 × 256 (a multiple of 64), no MSAA, fixed simulated times.
const SIZE: [u32; 2] = [256, 256];

/// Every backend is compared with the same reference (made on lavapipe).
fn check(name: &str) {
    for (backend, gpu) in common::gpus() {
        let scenario = common::builtin(name);
        let mut scene = HeadlessScene::new(&gpu, &scenario, SIZE, ViewSettings::default()).unwrap();
        for (label, t) in [("start", 0.0), ("passage", 20.0), ("end", 300.0)] {
            scene.advance_to(t).unwrap();
            let pixels = scene.render(&gpu).unwrap();
            common::assert_snapshot_on(
                backend,
                &format!("{name}_{label}"),
                common::Reference::Shared,
                SIZE,
                &pixels,
                common::Kind::Scene,
            );
        }
    }
}

#[test]
fn arrowhead_golden() {
    check("arrowhead");
}

#[test]
fn circular_golden() {
    check("circular");
}
