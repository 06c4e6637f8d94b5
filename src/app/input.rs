//! Pointer and keys on the scene (the events egui did not use): what a click
//! picks, what a drag edits, what a key does. No window here: the window
//! feeds events in and applies what comes out, so this is tested without one.

use glam::Vec2;

use crate::runner::SimSnapshot;
use crate::sim::SimParams;
use crate::sim::drag::{obstacle_drag_stop, wall_end_drag_stop};
use crate::sim::model::Motion;

/// What lies under the pointer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pick {
    /// A boid (0-based) within its protective circle.
    Boid(usize),
    /// An obstacle (0-based) within its disk.
    Obstacle(usize),
    /// An end of a wall (0-based wall; end 0 is `from`, 1 is `to`), within
    /// its half-thickness (at least [`WALL_END_PICK`]).
    WallEnd(usize, usize),
    /// The leader's target disk.
    Target,
    /// Nothing: the pointer pans.
    Empty,
}

/// Least distance (world units) at which a wall's end is picked, for thin walls.
pub const WALL_END_PICK: f64 = 0.6;

/// Whether the leader's target disk (at least 1 unit around) is under `world`.
pub fn target_under(world: Vec2, snapshot: &SimSnapshot) -> bool {
    snapshot.model.as_deref().is_some_and(|model| {
        let (wx, wy) = (f64::from(world.x), f64::from(world.y));
        (wx - model.target[0]).hypot(wy - model.target[1]) <= model.target_radius.max(1.0)
    })
}

/// The thing under `world` in `snapshot`, boids first.
pub fn pick(world: Vec2, snapshot: &SimSnapshot) -> Pick {
    let Some(model) = snapshot.model.as_deref() else {
        return Pick::Empty;
    };
    // Compared in f64, the simulation's precision (f32 → f64 is exact).
    let (wx, wy) = (f64::from(world.x), f64::from(world.y));
    let near = |x: f64, y: f64, radius: f64| (wx - x).hypot(wy - y) <= radius;
    if let Some(index) = snapshot
        .boids
        .iter()
        .position(|b| near(b.state.x, b.state.y, model.protective_radius))
    {
        Pick::Boid(index)
    } else if let Some(k) = model
        .obstacles_at(snapshot.sim_time_secs)
        .iter()
        .position(|o| near(o[0], o[1], o[2]))
    {
        Pick::Obstacle(k)
    } else if let Some((k, end)) = model.walls.iter().enumerate().find_map(|(k, w)| {
        // A moving wall's ends are edited in the panel (its start), not dragged.
        if model
            .wall_motion
            .get(k)
            .is_some_and(|m| *m != Motion::Fixed)
        {
            return None;
        }
        let radius = w[4].max(WALL_END_PICK);
        if near(w[0], w[1], radius) {
            Some((k, 0))
        } else if near(w[2], w[3], radius) {
            Some((k, 1))
        } else {
            None
        }
    }) {
        Pick::WallEnd(k, end)
    } else if target_under(world, snapshot) {
        Pick::Target
    } else {
        Pick::Empty
    }
}

/// What a drag in progress moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drag {
    /// The view (the camera pans).
    Pan,
    /// Obstacle k (0-based).
    Obstacle(usize),
    /// End `end` of wall k (0-based).
    WallEnd(usize, usize),
    /// The leader's target.
    Target,
}

/// The drag in progress and the newest pointer position it has not applied.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneDrag {
    drag: Option<Drag>,
    pending: Option<Vec2>,
}

impl SceneDrag {
    /// A press on `picked`: starts dragging it. A boid is selected, not
    /// dragged, unless the target lies under it too (`on_target`: the leader
    /// parked on its target): then a drag moves the target.
    pub fn press(&mut self, picked: Pick, on_target: bool) -> Option<Drag> {
        self.drag = match picked {
            Pick::Boid(_) if on_target => Some(Drag::Target),
            Pick::Boid(_) => None,
            Pick::Obstacle(k) => Some(Drag::Obstacle(k)),
            Pick::WallEnd(k, end) => Some(Drag::WallEnd(k, end)),
            Pick::Target => Some(Drag::Target),
            Pick::Empty => Some(Drag::Pan),
        };
        self.pending = None;
        self.drag
    }

    /// The pointer moved to `world` (an obstacle or target drag remembers it).
    pub fn moved(&mut self, world: Vec2) {
        if matches!(
            self.drag,
            Some(Drag::Obstacle(_) | Drag::WallEnd(..) | Drag::Target)
        ) {
            self.pending = Some(world);
        }
    }

    /// The button went up.
    pub fn release(&mut self) {
        self.drag = None;
        self.pending = None;
    }

    /// The drag in progress.
    pub fn current(&self) -> Option<Drag> {
        self.drag
    }

    /// The edit of the newest pointer position, once per frame: the target
    /// goes to the pointer; an obstacle goes as far towards it as keeps every
    /// boid of `state` outside its ring ([`obstacle_drag_stop`]). `None` when
    /// nothing moved.
    pub fn take_edit(&mut self, params: &SimParams, state: &[f64]) -> Option<SimParams> {
        let world = self.pending.take()?;
        let cursor = [f64::from(world.x), f64::from(world.y)];
        let mut edited = params.clone();
        match self.drag? {
            Drag::Obstacle(k) => {
                let position = obstacle_drag_stop(params, state, k, cursor)?;
                let obstacle = edited.obstacles.get_mut(k)?;
                *obstacle = obstacle.moved_to(position);
            }
            Drag::WallEnd(k, end) => {
                let position = wall_end_drag_stop(params, state, k, end, cursor)?;
                let wall = edited.walls.get_mut(k)?;
                if end == 0 {
                    wall.from = position;
                } else {
                    wall.to = position;
                }
            }
            Drag::Target => [edited.target.x, edited.target.y] = cursor,
            Drag::Pan => return None,
        }
        (edited != *params).then_some(edited)
    }
}

/// What a key does on the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyCommand {
    /// Space: play or pause.
    PlayPause,
    /// S: one integrator step.
    Step,
    /// R: reset.
    Reset,
    /// F: the next field mode (selected boid → flock → off).
    CycleField,
    /// H: hide or show the panel.
    TogglePanel,
    /// P: presentation mode (the scene alone) on or off.
    Presentation,
    /// L: hand the lead to the selected boid.
    Handover,
}

/// The command of a pressed key, if it has one.
pub fn key_command(key: &winit::keyboard::Key) -> Option<KeyCommand> {
    use winit::keyboard::{Key, NamedKey};
    match key {
        Key::Named(NamedKey::Space) => Some(KeyCommand::PlayPause),
        Key::Character(c) => match c.to_ascii_lowercase().as_str() {
            "s" => Some(KeyCommand::Step),
            "r" => Some(KeyCommand::Reset),
            "f" => Some(KeyCommand::CycleField),
            "h" => Some(KeyCommand::TogglePanel),
            "p" => Some(KeyCommand::Presentation),
            "l" => Some(KeyCommand::Handover),
            _ => None,
        },
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::SimRunner;
    use crate::sim::Scenario;

    fn snapshot() -> SimSnapshot {
        let scenario = Scenario::default().validate().unwrap();
        SimRunner::new(scenario).unwrap().snapshot()
    }

    #[test]
    fn a_press_picks_boids_obstacles_the_target_or_empty_space() {
        let snapshot = snapshot();
        assert_eq!(pick(Vec2::new(8.0, 24.0), &snapshot), Pick::Boid(0));
        assert_eq!(pick(Vec2::new(25.5, 28.0), &snapshot), Pick::Obstacle(0));
        assert_eq!(pick(Vec2::new(50.0, 24.5), &snapshot), Pick::Target);
        assert_eq!(pick(Vec2::new(40.0, 40.0), &snapshot), Pick::Empty);
    }

    #[test]
    fn dragging_an_obstacle_onto_the_flock_stops_outside_it() {
        let snapshot = snapshot();
        let scenario = Scenario::default().validate().unwrap();
        let params = scenario.scenario.params.clone();
        let mut drag = SceneDrag::default();
        assert_eq!(
            drag.press(Pick::Obstacle(0), false),
            Some(Drag::Obstacle(0))
        );
        assert_eq!(drag.take_edit(&params, &scenario.initial_state), None);
        drag.moved(Vec2::new(8.0, 24.0));
        let edited = drag
            .take_edit(&params, &scenario.initial_state)
            .expect("moved");
        let moved = [edited.obstacles[0].x, edited.obstacles[0].y];
        assert!(moved[0] > 8.0 && moved[0] < 25.0, "{moved:?}");
        edited
            .validate(snapshot.boids.len())
            .unwrap()
            .check_domain(&scenario.initial_state)
            .expect("still inside the domain");
        // Once per frame: nothing more until the pointer moves again.
        assert_eq!(drag.take_edit(&params, &scenario.initial_state), None);
        drag.release();
        drag.moved(Vec2::new(30.0, 30.0));
        assert_eq!(drag.take_edit(&params, &scenario.initial_state), None);
    }

    #[test]
    fn a_wall_end_is_picked_and_dragged_up_to_the_margin_outside_the_flock() {
        let scenario = crate::config::builtin("tunnel").unwrap().unwrap();
        let snapshot = SimRunner::new(scenario.clone()).unwrap().snapshot();
        assert_eq!(pick(Vec2::new(20.2, 26.1), &snapshot), Pick::WallEnd(0, 0));
        assert_eq!(pick(Vec2::new(35.0, 22.0), &snapshot), Pick::WallEnd(1, 1));
        assert_eq!(pick(Vec2::new(27.0, 26.0), &snapshot), Pick::Empty);
        let params = scenario.scenario.params.clone();
        let state = &scenario.initial_state;
        let mut drag = SceneDrag::default();
        assert_eq!(
            drag.press(Pick::WallEnd(0, 0), false),
            Some(Drag::WallEnd(0, 0))
        );
        // Towards boid 2 at (8, 27): the end stops where the wall's ring is
        // DRAG_MARGIN from the nearest boid.
        drag.moved(Vec2::new(8.0, 27.0));
        let edited = drag.take_edit(&params, state).expect("moved");
        let from = edited.walls[0].from;
        assert!(from[0] > 8.0 && from[0] < 20.0, "{from:?}");
        assert_eq!(edited.walls[0].to, params.walls[0].to);
        let model = edited.validate(10).unwrap();
        model.check_domain(state).expect("still inside the domain");
        let nearest = state
            .chunks_exact(crate::sim::state::BOID_DIM)
            .map(|boid| {
                let [ox, oy] = crate::sim::wall::offset(&model.walls[0], [boid[0], boid[1]]);
                ox.hypot(oy) - model.wall_rings[0]
            })
            .fold(f64::INFINITY, f64::min);
        let margin = crate::sim::drag::DRAG_MARGIN;
        assert!(
            (margin - 1e-9..margin + 1e-3).contains(&nearest),
            "{nearest}"
        );
    }

    #[test]
    fn the_target_follows_the_pointer_and_a_boid_press_does_not_drag() {
        let scenario = Scenario::default().validate().unwrap();
        let params = scenario.scenario.params.clone();
        let mut drag = SceneDrag::default();
        drag.press(Pick::Target, true);
        drag.moved(Vec2::new(40.0, 30.0));
        let edited = drag.take_edit(&params, &scenario.initial_state).unwrap();
        assert_eq!([edited.target.x, edited.target.y], [40.0, 30.0]);
        assert_eq!(drag.press(Pick::Boid(3), false), None);
        drag.moved(Vec2::new(1.0, 1.0));
        assert_eq!(drag.take_edit(&params, &scenario.initial_state), None);
    }

    #[test]
    fn a_drag_on_the_leader_parked_on_its_target_moves_the_target() {
        let scenario = Scenario::default().validate().unwrap();
        let mut runner = SimRunner::new(scenario.clone()).unwrap();
        runner.advance(300.0, None).unwrap();
        let snapshot = runner.snapshot();
        let leader = snapshot.boids[0].state;
        let world = Vec2::new(leader.x as f32, leader.y as f32);
        assert_eq!(
            pick(world, &snapshot),
            Pick::Boid(0),
            "the leader is on top"
        );
        assert!(target_under(world, &snapshot), "and the target under it");
        let mut drag = SceneDrag::default();
        assert_eq!(drag.press(Pick::Boid(0), true), Some(Drag::Target));
        drag.moved(Vec2::new(45.0, 30.0));
        let state: Vec<f64> = snapshot
            .boids
            .iter()
            .flat_map(|b| b.state.to_array())
            .collect();
        let params = scenario.scenario.params;
        let edited = drag.take_edit(&params, &state).unwrap();
        assert_eq!([edited.target.x, edited.target.y], [45.0, 30.0]);
    }
}
