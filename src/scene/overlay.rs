//! The runs drawn as paths over the scene (the prediction, the pinned run) and their markers.

use glam::Vec2;

use crate::render::colormap::linear_rgba;
use crate::render::gpu_data::{ShapeInstance, ShapeKind, Space};
use crate::runner::Prediction;
use crate::scene::*;

/// The runs drawn as paths over the scene: the prediction from the state
/// shown (B), the pinned run (A, dimmed).
#[derive(Clone, Copy, Debug, Default)]
pub struct PathOverlay<'a> {
    /// The newest prediction.
    pub prediction: Option<&'a Prediction>,
    /// The pinned run.
    pub pinned: Option<&'a Prediction>,
}

/// Colours of the overlay's markers (sRGB), also the panel's legend.
pub mod marker_colors {
    /// The predicted split.
    pub const SPLIT: [u8; 3] = [255, 80, 220];
    /// The predicted rejoin.
    pub const REJOIN: [u8; 3] = [90, 240, 120];
    /// The leader's predicted arrival.
    pub const ARRIVAL: [u8; 3] = [255, 225, 60];
    /// The tightest predicted approach to an obstacle.
    pub const OBSTACLE_APPROACH: [u8; 3] = [255, 60, 60];
    /// The tightest predicted approach of two boids.
    pub const BOID_APPROACH: [u8; 3] = [255, 150, 40];
    /// The pinned run's paths.
    pub const PINNED: [u8; 3] = [140, 170, 255];
}

/// Smallest length (pixels) of one drawn piece of a predicted path.
pub(crate) const PATH_PIECE_PX: f32 = 3.0;

/// Pieces of the predicted paths drawn at most (about): past it every piece
/// grows in proportion. A thousand boids' paths in 3-pixel pieces were
/// 20 000–32 000 quads, 85 of a frame's 106 ms on lavapipe (`render swarm-1000
/// --prediction on`, 1280×800); the paper's flocks (Table 1's paths, a few
/// hundred pieces each) stay well inside it and keep their 3-pixel pieces.
pub(crate) const PATH_PIECE_BUDGET: usize = 8_000;

/// One thin line per boid from `from_secs` on, coloured by `color(boid,
/// age)` (age 0 at the start of the prediction, 1 at its end), in pieces of
/// at least [`PATH_PIECE_PX`] (longer where the flock's paths would take
/// more than [`PATH_PIECE_BUDGET`] of them).
pub(crate) fn predicted_paths(
    shapes: &mut Vec<ShapeInstance>,
    prediction: &Prediction,
    from_secs: f64,
    pixel_in_world: f32,
    color: &dyn Fn(usize, f32) -> [f32; 4],
) {
    let first = prediction.sample_at(from_secs);
    let times = &prediction.series.times;
    let span = (prediction.end_secs - prediction.start_secs).max(1e-9);
    let piece = path_piece_length(&prediction.paths, first, PATH_PIECE_PX * pixel_in_world);
    for (i, path) in prediction.paths.iter().enumerate() {
        path_pieces(path, first, piece, |sample, from, point| {
            let age = times
                .get(sample)
                .map_or(1.0, |t| ((t - prediction.start_secs) / span) as f32);
            shapes.push(world_segment(
                from,
                point,
                pixel_in_world,
                color(i, age.clamp(0.0, 1.0)),
            ));
        });
    }
}

/// Paths counted at most to estimate the flock's pieces (evenly spread over
/// the flock): counting all of a thousand paths cost the window's frame 4 ms.
const PATHS_COUNTED: usize = 64;

/// The pieces' length for `paths` from sample `first` on: `smallest`, or
/// longer in proportion where the paths would take more than
/// [`PATH_PIECE_BUDGET`] pieces of it (estimated from every k-th path when
/// there are more than [`PATHS_COUNTED`]).
fn path_piece_length(paths: &[Vec<[f32; 2]>], first: usize, smallest: f32) -> f32 {
    let stride = paths.len().div_ceil(PATHS_COUNTED).max(1);
    let (counted, pieces) =
        paths
            .iter()
            .step_by(stride)
            .fold((0_usize, 0_usize), |(counted, pieces), path| {
                (
                    counted + 1,
                    pieces + path_pieces(path, first, smallest, |_, _, _| {}),
                )
            });
    let estimate = pieces as f64 * paths.len() as f64 / counted.max(1) as f64;
    if estimate > PATH_PIECE_BUDGET as f64 {
        (f64::from(smallest) * estimate / PATH_PIECE_BUDGET as f64) as f32
    } else {
        smallest
    }
}

/// Walks `path` from sample `first` on in pieces of at least `piece` (the
/// last one ends at the path's last point), calling `draw(sample, from, to)`
/// for each; returns how many. Points that are not finite are skipped.
fn path_pieces(
    path: &[[f32; 2]],
    first: usize,
    piece: f32,
    mut draw: impl FnMut(usize, Vec2, Vec2),
) -> usize {
    let mut last: Option<Vec2> = None;
    let mut count = 0;
    for (sample, point) in path.iter().enumerate().skip(first) {
        let point = Vec2::from_array(*point);
        if !point.is_finite() {
            continue;
        }
        let Some(from) = last else {
            last = Some(point);
            continue;
        };
        if from.distance(point) < piece && sample + 1 < path.len() {
            continue;
        }
        draw(sample, from, point);
        count += 1;
        last = Some(point);
    }
    count
}

/// The prediction's markers still ahead of `from_secs`: split and rejoin
/// (rings at the flock's centre), the leader's arrival (a disk), the
/// tightest approaches (crosses).
pub(crate) fn markers(
    shapes: &mut Vec<ShapeInstance>,
    prediction: &Prediction,
    from_secs: f64,
    pixel_in_world: f32,
    alpha: f32,
) {
    let outcome = &prediction.outcome;
    let radius = 9.0 * pixel_in_world;
    let thickness = 2.5 * pixel_in_world;
    let ring = |center: [f32; 2], color: [u8; 3]| ShapeInstance {
        center,
        half_size: [radius, radius],
        rotation: [1.0, 0.0],
        color: linear_rgba(color, alpha),
        shape: ShapeKind::Ring as u32,
        space: Space::World as u32,
        payload: 0,
        ring_thickness: thickness,
    };
    let moment_at = |t: Option<f64>| {
        t.filter(|&t| t >= from_secs)
            .map(|t| prediction.sample_at(t))
    };
    if let Some(center) = moment_at(outcome.moments.split_at).and_then(|s| prediction.centroid(s)) {
        shapes.push(ring(center, marker_colors::SPLIT));
    }
    if let Some(center) =
        moment_at(outcome.moments.rejoined_at).and_then(|s| prediction.centroid(s))
    {
        shapes.push(ring(center, marker_colors::REJOIN));
    }
    if let Some(center) =
        moment_at(outcome.moments.arrived_at).and_then(|s| prediction.position(0, s))
    {
        shapes.push(ShapeInstance {
            half_size: [0.6 * radius, 0.6 * radius],
            shape: ShapeKind::Disk as u32,
            ..ring(center, marker_colors::ARRIVAL)
        });
    }
    let cross = |shapes: &mut Vec<ShapeInstance>, at: [f64; 2], color: [u8; 3]| {
        let center = Vec2::new(at[0] as f32, at[1] as f32);
        for direction in [Vec2::new(1.0, 1.0), Vec2::new(1.0, -1.0)] {
            let arm = direction.normalize_or_zero() * (0.8 * radius);
            shapes.push(world_segment(
                center - arm,
                center + arm,
                thickness,
                linear_rgba(color, alpha),
            ));
        }
    };
    let ahead = |approach: &Option<crate::runner::predict::Approach>| {
        approach.filter(|a| a.time_secs >= from_secs)
    };
    if let Some(approach) = ahead(&outcome.obstacle_approach) {
        cross(shapes, approach.position, marker_colors::OBSTACLE_APPROACH);
    }
    if let Some(approach) = ahead(&outcome.boid_approach) {
        cross(shapes, approach.position, marker_colors::BOID_APPROACH);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `count` paths of `samples` points each, winding (a boid weaving
    /// between its neighbours): 0.05 world units a sample.
    fn winding_paths(count: usize, samples: usize) -> Vec<Vec<[f32; 2]>> {
        (0..count)
            .map(|i| {
                (0..samples)
                    .map(|k| {
                        let t = k as f32 * 0.05;
                        [t, i as f32 + 0.4 * (3.0 * t + i as f32).sin()]
                    })
                    .collect()
            })
            .collect()
    }

    fn total_pieces(paths: &[Vec<[f32; 2]>], piece: f32) -> usize {
        paths
            .iter()
            .map(|path| path_pieces(path, 0, piece, |_, _, _| {}))
            .sum()
    }

    #[test]
    fn a_small_flocks_predicted_paths_keep_their_smallest_pieces() {
        let paths = winding_paths(7, 1000);
        let smallest = 0.1;
        assert!(total_pieces(&paths, smallest) <= PATH_PIECE_BUDGET);
        assert_eq!(path_piece_length(&paths, 0, smallest), smallest);
    }

    #[test]
    fn a_thousand_predicted_paths_take_about_the_piece_budget_and_still_reach_their_ends() {
        let paths = winding_paths(1000, 3000);
        let smallest = 0.1;
        assert!(total_pieces(&paths, smallest) > 10 * PATH_PIECE_BUDGET);
        let piece = path_piece_length(&paths, 0, smallest);
        assert!(piece > smallest);
        let drawn = total_pieces(&paths, piece);
        assert!(
            (PATH_PIECE_BUDGET / 2..=PATH_PIECE_BUDGET * 5 / 4).contains(&drawn),
            "{drawn} pieces against a budget of {PATH_PIECE_BUDGET}"
        );
        // Every path is drawn from its first point to its last, joined.
        for path in &paths {
            let mut pieces = Vec::new();
            path_pieces(path, 0, piece, |_, from, to| pieces.push((from, to)));
            assert_eq!(pieces[0].0, Vec2::from_array(path[0]));
            assert_eq!(
                pieces[pieces.len() - 1].1,
                Vec2::from_array(path[path.len() - 1])
            );
            assert!(pieces.windows(2).all(|pair| pair[0].1 == pair[1].0));
        }
    }
}
