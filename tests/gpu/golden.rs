//! Golden images of the built-in scenarios, rendered headless on the CI rasterizer.
//! Update on purpose with `UPDATE_SNAPSHOTS=1 cargo test --test gpu`.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use flockfield::headless::HeadlessScene;
use flockfield::scene::ViewSettings;

/// 256 × 256 (a multiple of 64), no MSAA, fixed simulated times.
const SIZE: [u32; 2] = [256, 256];

/// Every backend is compared with the same reference (made on lavapipe).
fn check(name: &str) {
    check_at(name, &[("start", 0.0), ("passage", 20.0), ("end", 300.0)]);
}

/// [`check`] at the given (label, time) pairs.
fn check_at(name: &str, times: &[(&str, f64)]) {
    let gpus = common::gpus();
    let Some((_, first)) = gpus.first() else {
        return;
    };
    // One run, simulated once, drawn by every backend.
    let scenario = common::builtin(name);
    let mut scene = HeadlessScene::new(first, &scenario, SIZE, ViewSettings::default()).unwrap();
    for &(label, t) in times {
        scene.advance_to(t).unwrap();
        for (index, (backend, gpu)) in gpus.iter().enumerate() {
            let pixels = if index == 0 {
                scene.render(gpu).unwrap()
            } else {
                scene.render_on(gpu).unwrap()
            };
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

/// The walls (capsules, their rings, the field's turned-away valleys) and
/// the re-formed arrowhead after the scheduled event.
#[test]
fn tunnel_golden() {
    check("tunnel");
}

/// Two flocks (each leader's shape and colour, its followers in its
/// colour family, both targets) through the funnel of walls, merged at the end.
#[test]
fn lane_merge_golden() {
    check("lane-merge");
}

/// A hundred boids: in their lattice, split three ways round the disks
/// (split at 25.9 s), and rejoined behind them (131.3 s).
#[test]
fn swarm_100_golden() {
    check_at(
        "swarm-100",
        &[("start", 0.0), ("split", 80.0), ("rejoined", 220.0)],
    );
}

/// A thousand boids: the lattice, and on the way at 30 s (the split, at
/// 117 s, is swarm-100's golden: simulating a thousand boids to it took 68 s
/// of the suite).
#[test]
fn swarm_1000_golden() {
    check_at("swarm-1000", &[("start", 0.0), ("moving", 30.0)]);
}

/// The looks a user picks, each at one state: the paper style, numbers and
/// the legend on, another colour map with the hatched outside, the scene
/// editor's handles, and one 640 × 360 frame with the time stamp.
#[test]
fn style_goldens() {
    use flockfield::render::colormap::Colormap;
    use flockfield::scene::Style;
    let looks: [(&str, [u32; 2], ViewSettings); 5] = [
        (
            "look_paper",
            SIZE,
            ViewSettings {
                style: Style::Paper,
                ..ViewSettings::default()
            },
        ),
        (
            "look_labels",
            SIZE,
            ViewSettings {
                labels: true,
                legend: true,
                ..ViewSettings::default()
            },
        ),
        (
            "look_magma_hatch",
            SIZE,
            ViewSettings {
                colormap: Colormap::Magma,
                outside: flockfield::scene::Outside::Hatch,
                ..ViewSettings::default()
            },
        ),
        (
            // The scene editor's handles at the starts, the flock at 20 s.
            "look_scene_editor",
            SIZE,
            ViewSettings {
                scene_handles: true,
                ..ViewSettings::default()
            },
        ),
        (
            "look_640x360",
            [640, 360],
            ViewSettings {
                labels: true,
                timestamp: true,
                ..ViewSettings::default()
            },
        ),
    ];
    for (backend, gpu) in common::gpus() {
        let scenario = common::builtin("arrowhead");
        for (name, size, view) in &looks {
            let mut scene = HeadlessScene::new(&gpu, &scenario, *size, view.clone()).unwrap();
            scene.advance_to(20.0).unwrap();
            let pixels = scene.render(&gpu).unwrap();
            common::assert_snapshot_on(
                backend,
                name,
                common::Reference::Shared,
                *size,
                &pixels,
                common::Kind::Scene,
            );
        }
    }
}
