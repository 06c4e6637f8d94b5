//! How far an edit may move a repeller (an obstacle, a wall's end) towards a
//! point: up to the boundary of the domain of L (`sim::domain`), keeping a
//! margin, never past it. The window's drags are the edits that ask.
//!
//! How it works: [`obstacle_reach`] bisects the segment from the
//! obstacle's centre to the cursor, validating the moved parameters and
//! checking the state against their domain at each point; the window calls it
//! once per drag frame and sends the result as an ordinary edit.

use crate::sim::model::RepellerKind;
use crate::sim::params::SimParams;
use crate::sim::state::{BOID_DIM, X, Y};

/// Closest a dragged obstacle's ring may come to a boid (length units): a boid
/// pressed against a ring makes the field singular there.
pub const REACH_MARGIN: f64 = 0.05;

/// Bisection steps of [`obstacle_reach`]: the stop lies within 2⁻³⁰ of
/// the drag's length of the boundary.
const REACH_BISECTION_STEPS: usize = 30;

/// How far obstacle `k` may be dragged from its centre towards `cursor`: the
/// point of that segment closest to the cursor at which the parameters are
/// valid, `state` lies in their domain, and every boid stays [`REACH_MARGIN`]
/// outside the obstacle's ring (bisection along the segment). `None` if even
/// the start is not. Returns the obstacle's new start (x, y): for a moving
/// obstacle, the segment runs from where it is at the state's clock, and its
/// path moves with it ([`SimParams`]' `Obstacle::moved_to`).
pub fn obstacle_reach(
    params: &SimParams,
    state: &[f64],
    k: usize,
    cursor: [f64; 2],
) -> Option<[f64; 2]> {
    let obstacle = params.obstacles.get(k)?.clone();
    // A moving obstacle is dragged where it is now (at the state's clock):
    // its whole path moves with it, so its start moves by the same amount.
    let boid_count = state.len() / BOID_DIM;
    let model = params.validate(boid_count).ok()?;
    let time = model.time_of(state);
    let ([now_x, now_y, _], _) = model.obstacle_at(k, time)?;
    let (shift_x, shift_y) = (obstacle.x - now_x, obstacle.y - now_y);
    let now = drag_stop(
        params,
        state,
        [[now_x, now_y], cursor],
        |moved, position| {
            if let Some(moved) = moved.obstacles.get_mut(k) {
                *moved = obstacle.moved_to([position[0] + shift_x, position[1] + shift_y]);
            }
        },
        RepellerKind::Disk(k),
    )?;
    Some([now[0] + shift_x, now[1] + shift_y])
}

/// How far end `end` (0: `from`, 1: `to`) of wall `k` may be dragged towards
/// `cursor`, by the rule of [`obstacle_reach`]: every boid stays
/// [`REACH_MARGIN`] outside the wall's ring (measured to the moved segment).
pub fn wall_end_reach(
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
        RepellerKind::Wall(k),
    )
}

/// The bisection of the drag stops: the point of `start`–`cursor` closest to
/// the cursor at which `apply` gives valid parameters, `state` lies in their
/// domain and every boid is [`REACH_MARGIN`] clear of repeller `moving`'s
/// ring, where it is at the state's clock.
fn drag_stop(
    params: &SimParams,
    state: &[f64],
    [start, cursor]: [[f64; 2]; 2],
    apply: impl Fn(&mut SimParams, [f64; 2]),
    moving: RepellerKind,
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
            let time = model.time_of(state);
            model.check_domain(state).is_ok()
                && model.repeller_at(moving, time).is_some_and(|repeller| {
                    state
                        .chunks_exact(BOID_DIM)
                        .all(|boid| repeller.clearance([boid[X], boid[Y]]) >= REACH_MARGIN)
                })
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
    for _ in 0..REACH_BISECTION_STEPS {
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
        let position = obstacle_reach(params, state, 0, [8.0, 24.0]).unwrap();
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
            (REACH_MARGIN..REACH_MARGIN + 1e-6).contains(&clearance),
            "clearance {clearance}"
        );
        assert!(position[0] < 25.0 && position[0] > 8.0, "{position:?}");
        // A drag to a free spot goes all the way.
        let free = obstacle_reach(params, state, 0, [30.0, 40.0]).unwrap();
        assert_eq!(free, [30.0, 40.0]);
        // No such obstacle.
        assert_eq!(obstacle_reach(params, state, 7, [30.0, 40.0]), None);
    }

    /// A moving obstacle is dragged where it is now; its path moves with it.
    #[test]
    fn a_moving_obstacle_is_dragged_where_it_is_and_keeps_its_motion() {
        let text = "[scene]\nname = \"m\"\nboids = [{ x = 0.0, y = 0.0, theta = 0.0, v = 0.0, omega = 0.0 }]\n\
                    [params.target]\nx = 50.0\ny = 0.0\nradius = 0.5\n\
                    [[params.obstacles]]\nx = 20.0\ny = 20.0\nradius = 1.0\n\
                    velocity = [0.0, -1.0]\nbounce_to = [20.0, 10.0]\n";
        let scenario: Scenario = toml::from_str(text).unwrap();
        let valid = scenario.validate().unwrap();
        let params = &valid.scenario.params;
        // At t = 4 it is at (20, 16); drag it to (25, 16).
        let mut state = valid.initial_state.clone();
        let clock = valid.model.clock_index().unwrap();
        state[clock] = 4.0;
        let start = obstacle_reach(params, &state, 0, [25.0, 16.0]).unwrap();
        assert_eq!(start, [25.0, 20.0], "the start moves by the drag");
        let moved = params.obstacles[0].moved_to(start);
        assert_eq!(moved.bounce_to, Some([25.0, 10.0]));
        assert_eq!(moved.velocity, Some([0.0, -1.0]));
        let mut edited = params.clone();
        edited.obstacles[0] = moved;
        let model = edited.validate(1).unwrap();
        let (now, _) = model.obstacle_at(0, 4.0).unwrap();
        assert!((now[0] - 25.0).abs() < 1e-12 && (now[1] - 16.0).abs() < 1e-12);
    }
}
