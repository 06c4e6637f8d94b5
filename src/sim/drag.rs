//! How far a mouse drag may move an obstacle: up to the boundary of the domain
//! of L (`sim::domain`), keeping a margin, never past it.
//!
//! How it works: [`obstacle_drag_stop`] bisects the segment from the
//! obstacle's centre to the cursor, validating the moved parameters and
//! checking the state against their domain at each point; the window calls it
//! once per drag frame and sends the result as an ordinary edit.

use crate::sim::params::SimParams;
use crate::sim::state::{BOID_DIM, X, Y};

/// Closest a dragged obstacle's ring may come to a boid (length units): a boid
/// pressed against a ring makes the field singular there.
pub const DRAG_MARGIN: f64 = 0.05;

/// Bisection steps of [`obstacle_drag_stop`]: the stop lies within 2⁻³⁰ of
/// the drag's length of the boundary.
const DRAG_BISECTION_STEPS: usize = 30;

/// How far obstacle `k` may be dragged from its centre towards `cursor`: the
/// point of that segment closest to the cursor at which the parameters are
/// valid, `state` lies in their domain, and every boid stays [`DRAG_MARGIN`]
/// outside the obstacle's ring (bisection along the segment). `None` if even
/// the start is not.
pub fn obstacle_drag_stop(
    params: &SimParams,
    state: &[f64],
    k: usize,
    cursor: [f64; 2],
) -> Option<[f64; 2]> {
    let start = params.obstacles.get(k).map(|o| [o.x, o.y])?;
    drag_stop(
        params,
        state,
        [start, cursor],
        |moved, position| {
            if let Some(obstacle) = moved.obstacles.get_mut(k) {
                [obstacle.x, obstacle.y] = position;
            }
        },
        |model, boid| {
            let ring = model.obstacle_rings.get(k).copied().unwrap_or(0.0);
            model
                .obstacles
                .get(k)
                .is_some_and(|o| (boid[0] - o[0]).hypot(boid[1] - o[1]) - ring >= DRAG_MARGIN)
        },
    )
}

/// How far end `end` (0: `from`, 1: `to`) of wall `k` may be dragged towards
/// `cursor`, by the rule of [`obstacle_drag_stop`]: every boid stays
/// [`DRAG_MARGIN`] outside the wall's ring (measured to the moved segment).
pub fn wall_end_drag_stop(
    params: &SimParams,
    state: &[f64],
    k: usize,
    end: usize,
    cursor: [f64; 2],
) -> Option<[f64; 2]> {
    let wall = params.walls.get(k)?;
    let start = if end == 0 { wall.from } else { wall.to };
    drag_stop(
        params,
        state,
        [start, cursor],
        |moved, position| {
            if let Some(wall) = moved.walls.get_mut(k) {
                if end == 0 {
                    wall.from = position;
                } else {
                    wall.to = position;
                }
            }
        },
        |model, boid| {
            let ring = model.wall_rings.get(k).copied().unwrap_or(0.0);
            model.walls.get(k).is_some_and(|wall| {
                let [ox, oy] = crate::sim::wall::offset(wall, boid);
                ox.hypot(oy) - ring >= DRAG_MARGIN
            })
        },
    )
}

/// The bisection of the drag stops: the point of `start`–`cursor` closest to
/// the cursor at which `apply` gives valid parameters, `state` lies in their
/// domain and `clear(model, boid position)` holds for every boid.
fn drag_stop(
    params: &SimParams,
    state: &[f64],
    [start, cursor]: [[f64; 2]; 2],
    apply: impl Fn(&mut SimParams, [f64; 2]),
    clear: impl Fn(&crate::sim::Model, [f64; 2]) -> bool,
) -> Option<[f64; 2]> {
    let boid_count = state.len() / BOID_DIM;
    let mut moved = params.clone();
    let mut valid_at = |t: f64| {
        let position = [
            start[0] + t * (cursor[0] - start[0]),
            start[1] + t * (cursor[1] - start[1]),
        ];
        apply(&mut moved, position);
        let valid = moved.validate(boid_count).is_ok_and(|model| {
            model.check_domain(state).is_ok()
                && state
                    .chunks_exact(BOID_DIM)
                    .all(|boid| clear(&model, [boid[X], boid[Y]]))
        });
        (valid, position)
    };
    if let (true, position) = valid_at(1.0) {
        return Some(position);
    }
    if !valid_at(0.0).0 {
        return None;
    }
    let (mut good, mut bad) = (0.0, 1.0);
    for _ in 0..DRAG_BISECTION_STEPS {
        let middle = 0.5 * (good + bad);
        if valid_at(middle).0 {
            good = middle;
        } else {
            bad = middle;
        }
    }
    Some(valid_at(good).1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Scenario;

    #[test]
    fn an_obstacle_drag_stops_at_the_margin_outside_the_nearest_ring() {
        let scenario = Scenario::default().validate().unwrap();
        let params = &scenario.scenario.params;
        let state = &scenario.initial_state;
        // Drag obstacle 1 from (25, 28) onto the leader at (8, 24).
        let position = obstacle_drag_stop(params, state, 0, [8.0, 24.0]).unwrap();
        let mut moved = params.clone();
        [moved.obstacles[0].x, moved.obstacles[0].y] = position;
        let model = moved.validate(10).unwrap();
        model
            .check_domain(state)
            .expect("the stopped position is inside the domain");
        let ring = model.obstacle_rings[0];
        let clearance = state
            .chunks_exact(BOID_DIM)
            .map(|boid| (boid[X] - position[0]).hypot(boid[Y] - position[1]) - ring)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (DRAG_MARGIN..DRAG_MARGIN + 1e-6).contains(&clearance),
            "clearance {clearance}"
        );
        assert!(position[0] < 25.0 && position[0] > 8.0, "{position:?}");
        // A drag to a free spot goes all the way.
        let free = obstacle_drag_stop(params, state, 0, [30.0, 40.0]).unwrap();
        assert_eq!(free, [30.0, 40.0]);
        // No such obstacle.
        assert_eq!(obstacle_drag_stop(params, state, 7, [30.0, 40.0]), None);
    }
}
