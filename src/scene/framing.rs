//! Where the scene is: boid positions, the state of a snapshot, the scene's bounds and the camera that fits them.

use glam::Vec2;

use crate::render::camera::{Camera, ScreenRect};
use crate::runner::SimSnapshot;
use crate::scene::*;
use crate::sim::Model;
use crate::sim::state::BOID_DIM;

/// Where boid `index` (0-based) of a snapshot is, in render coordinates.
pub fn boid_position(snapshot: &SimSnapshot, index: usize) -> Option<Vec2> {
    let boid = snapshot.frame.boids.get(index)?;
    Some(Vec2::new(boid.state.x as f32, boid.state.y as f32)).filter(|p| p.is_finite())
}

/// The state vector of a snapshot: its boids, then ψ and the clock where the model has them.
pub fn state_of(snapshot: &SimSnapshot) -> Vec<f64> {
    let mut state: Vec<f64> = snapshot
        .frame
        .boids
        .iter()
        .flat_map(|boid| boid.state.to_array())
        .collect();
    state.extend_from_slice(&snapshot.frame.extra_state);
    state
}

/// What the scene spans: initial boids, targets (with the final ghost
/// targets around the leader's target), obstacles with their rings.
pub fn scene_bounds(model: &Model, state: &[f64]) -> (Vec2, Vec2) {
    let mut min = Vec2::splat(f32::INFINITY);
    let mut max = Vec2::splat(f32::NEG_INFINITY);
    let mut add = |center: [f64; 2], radius: f64| {
        let c = Vec2::new(center[0] as f32, center[1] as f32);
        let r = radius as f32;
        if c.is_finite() && r.is_finite() {
            min = min.min(c - Vec2::splat(r));
            max = max.max(c + Vec2::splat(r));
        }
    };
    for block in state.chunks_exact(BOID_DIM) {
        add([block[0], block[1]], model.protective_radius);
    }
    for i in 0..model.boid_count {
        let [x, y, _] =
            model.turned_target_of(i, model.head_of(i).target, model.final_formation_angle());
        add([x, y], model.protective_radius.max(model.target_radius));
    }
    for (obstacle, ring) in model.obstacles.iter().zip(&model.obstacle_rings) {
        add([obstacle[0], obstacle[1]], *ring);
    }
    for (wall, ring) in model.walls.iter().zip(&model.wall_rings) {
        add([wall[0], wall[1]], *ring);
        add([wall[2], wall[3]], *ring);
    }
    if !min.is_finite() || !max.is_finite() {
        return (Vec2::splat(-1.0), Vec2::splat(1.0));
    }
    (min, max)
}

/// The camera that shows the whole scene, left of the colour bar if it is drawn.
pub fn fit_camera(model: &Model, state: &[f64], size: [u32; 2], view: &ViewSettings) -> Camera {
    let full = ScreenRect::full(Vec2::new(size[0].max(1) as f32, size[1].max(1) as f32));
    fit_camera_in(model, state, size, view, full)
}

/// The part of `scene` (the pixels no panel covers) that the colour bar leaves free.
pub fn visible_scene(size: [u32; 2], scene: ScreenRect, view: &ViewSettings) -> ScreenRect {
    let size = Vec2::new(size[0].max(1) as f32, size[1].max(1) as f32);
    let inset = if view.colorbar && view.field != FieldMode::Off {
        colorbar_inset(size)
    } else {
        0.0
    };
    ScreenRect {
        min: scene.min,
        max: Vec2::new(scene.max.x.min(size.x - inset), scene.max.y),
    }
}

/// The camera that shows the whole scene inside `scene` (the part of a
/// `size` target that no panel covers), left of the colour bar.
pub fn fit_camera_in(
    model: &Model,
    state: &[f64],
    size: [u32; 2],
    view: &ViewSettings,
    scene: ScreenRect,
) -> Camera {
    let visible = visible_scene(size, scene, view);
    let size = Vec2::new(size[0].max(1) as f32, size[1].max(1) as f32);
    let (min, max) = scene_bounds(model, state);
    Camera::fit_in(min, max, size, visible, 0.04)
}
