//! Shapes in the world: capsules and their outlines, segments, moving obstacles' paths and arrows.

use glam::Vec2;

use crate::render::colormap::linear_rgba;
use crate::render::gpu_data::{ShapeInstance, ShapeKind, Space};
use crate::scene::*;
use crate::sim::Model;
use crate::sim::model::Motion;

/// A shape in world space: `kind` at `center`, `half_size` wide, turned to
/// the unit direction `rotation`.
pub(crate) fn world_shape(
    center: Vec2,
    half_size: Vec2,
    rotation: Vec2,
    color: [f32; 4],
    kind: ShapeKind,
) -> ShapeInstance {
    ShapeInstance {
        center: center.to_array(),
        half_size: half_size.to_array(),
        rotation: rotation.to_array(),
        color,
        shape: kind as u32,
        space: Space::World as u32,
        payload: 0,
        ring_thickness: 0.0,
    }
}

/// A filled disk in world space.
pub(crate) fn disk(center: Vec2, radius: f32, color: [f32; 4]) -> ShapeInstance {
    world_shape(center, Vec2::splat(radius), Vec2::X, color, ShapeKind::Disk)
}

/// A circle `thickness` wide in world space.
pub(crate) fn ring(center: Vec2, radius: f32, thickness: f32, color: [f32; 4]) -> ShapeInstance {
    ShapeInstance {
        ring_thickness: thickness,
        ..world_shape(center, Vec2::splat(radius), Vec2::X, color, ShapeKind::Ring)
    }
}

/// A filled capsule: the segment `a`–`b` thickened by `half_thickness`
/// (a rectangle and a disk at each end).
pub(crate) fn capsule(
    shapes: &mut Vec<ShapeInstance>,
    [a, b]: [Vec2; 2],
    half_thickness: f32,
    fill: [f32; 4],
) {
    shapes.push(world_segment(a, b, 2.0 * half_thickness, fill));
    for end in [a, b] {
        shapes.push(disk(end, half_thickness, fill));
    }
}

/// Pieces of each half-circle of a capsule's outline.
pub(crate) const CAP_PIECES: usize = 12;

/// The outline of the capsule around the segment `a`–`b` at `radius`: two
/// sides and two half-circles, as world segments `thickness` wide.
pub(crate) fn capsule_outline(
    shapes: &mut Vec<ShapeInstance>,
    [a, b]: [Vec2; 2],
    radius: f32,
    thickness: f32,
    color: [f32; 4],
) {
    let along = (b - a).try_normalize().unwrap_or(Vec2::X);
    let across = along.perp() * radius;
    shapes.push(world_segment(a + across, b + across, thickness, color));
    shapes.push(world_segment(a - across, b - across, thickness, color));
    for (end, outward) in [(a, -along), (b, along)] {
        // From +across round the outside to −across.
        let point = |k: usize| {
            let angle = std::f32::consts::PI * k as f32 / CAP_PIECES as f32;
            let (sin, cos) = angle.sin_cos();
            end + across * cos + outward * radius * sin
        };
        for k in 0..CAP_PIECES {
            shapes.push(world_segment(point(k), point(k + 1), thickness, color));
        }
    }
}

/// A world-space segment `thickness` wide.
/// Where each moving obstacle goes: its path (a line 30 s on, the bounce's
/// segment, the orbit's circle) faintly, under the disk, and an arrow of
/// what it covers in the next 2 s from its avoidance ring.
pub(crate) fn moving_obstacle_paths(
    shapes: &mut Vec<ShapeInstance>,
    model: &Model,
    t: f64,
    line: f32,
    palette: &Palette,
) {
    let v2 = |p: [f64; 2]| Vec2::new(p[0] as f32, p[1] as f32);
    let faint = linear_rgba(palette.ink, 0.3);
    let strong = linear_rgba(palette.ink, 0.85);
    for (k, motion) in model.obstacle_motion.iter().enumerate() {
        let Some(([x, y, radius], velocity)) = model.obstacle_at(k, t) else {
            continue;
        };
        let start = model.obstacles[k];
        match *motion {
            Motion::Fixed => continue,
            Motion::Linear { velocity } => shapes.push(world_segment(
                v2([start[0], start[1]]),
                v2([x + velocity[0] * 30.0, y + velocity[1] * 30.0]),
                line,
                faint,
            )),
            Motion::Bounce { to, .. } => {
                shapes.push(world_segment(v2([start[0], start[1]]), v2(to), line, faint));
            }
            Motion::Orbit { centre, radius, .. } => {
                const SIDES: usize = 64;
                let point = |j: usize| {
                    let angle = std::f64::consts::TAU * j as f64 / SIDES as f64;
                    v2([
                        centre[0] + radius * angle.cos(),
                        centre[1] + radius * angle.sin(),
                    ])
                };
                for j in 0..SIDES {
                    shapes.push(world_segment(point(j), point(j + 1), line, faint));
                }
            }
        }
        let edge = model.obstacle_rings.get(k).copied().unwrap_or(radius);
        motion_arrow(shapes, [x, y], edge, velocity, 2.0 * line, strong);
    }
    // A moving wall: the arrow from its middle's ring.
    for (k, motion) in model.wall_motion.iter().enumerate() {
        if *motion == Motion::Fixed {
            continue;
        }
        let Some((wall, velocity)) = model.wall_at(k, t) else {
            continue;
        };
        let middle = [0.5 * (wall[0] + wall[2]), 0.5 * (wall[1] + wall[3])];
        let edge = model.wall_rings.get(k).copied().unwrap_or(wall[4]);
        motion_arrow(shapes, middle, edge, velocity, 2.0 * line, strong);
    }
}

/// An arrow of what a moving thing covers in the next 2 s, from `edge` out
/// of `centre` along its velocity.
pub(crate) fn motion_arrow(
    shapes: &mut Vec<ShapeInstance>,
    centre: [f64; 2],
    edge: f64,
    velocity: [f64; 2],
    width: f32,
    color: [f32; 4],
) {
    let v2 = |p: [f64; 2]| Vec2::new(p[0] as f32, p[1] as f32);
    let speed = velocity[0].hypot(velocity[1]);
    if speed.is_nan() || speed <= 0.0 || speed.is_infinite() {
        return;
    }
    let (ux, uy) = (velocity[0] / speed, velocity[1] / speed);
    let from = [centre[0] + ux * edge, centre[1] + uy * edge];
    let tip = [from[0] + velocity[0] * 2.0, from[1] + velocity[1] * 2.0];
    shapes.push(world_segment(v2(from), v2(tip), width, color));
    // The head: two short strokes back from the tip.
    let head = (0.25 * speed * 2.0).clamp(0.3, 1.0);
    for side in [-1.0, 1.0] {
        let back = [
            tip[0] - head * (ux * 0.8 - side * uy * 0.6),
            tip[1] - head * (uy * 0.8 + side * ux * 0.6),
        ];
        shapes.push(world_segment(v2(tip), v2(back), width, color));
    }
}

pub(crate) fn world_segment(
    from: Vec2,
    to: Vec2,
    thickness: f32,
    color: [f32; 4],
) -> ShapeInstance {
    let delta = to - from;
    ShapeInstance {
        center: (0.5 * (from + to)).to_array(),
        half_size: [0.5 * delta.length(), 0.5 * thickness],
        rotation: delta.try_normalize().unwrap_or(Vec2::X).to_array(),
        color,
        shape: ShapeKind::Rect as u32,
        space: Space::World as u32,
        payload: 0,
        ring_thickness: 0.0,
    }
}
