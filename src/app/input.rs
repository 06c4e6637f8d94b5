//! Pointer and keys on the scene (the events egui did not use): what a click
//! picks, what a drag edits, what a key does. No window here: the window
//! feeds events in and applies what comes out, so this is tested without one.

use glam::Vec2;

use crate::runner::SimSnapshot;
use crate::sim::SimParams;
use crate::sim::model::Motion;
use crate::sim::reach::{obstacle_reach, wall_end_reach};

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
    snapshot.values.model.as_deref().is_some_and(|model| {
        let (wx, wy) = (f64::from(world.x), f64::from(world.y));
        (wx - model.target[0]).hypot(wy - model.target[1]) <= model.target_radius.max(1.0)
    })
}

/// The thing under `world` in `snapshot`, boids first.
pub fn pick(world: Vec2, snapshot: &SimSnapshot) -> Pick {
    let Some(model) = snapshot.values.model.as_deref() else {
        return Pick::Empty;
    };
    // Compared in f64, the simulation's precision (f32 → f64 is exact).
    let (wx, wy) = (f64::from(world.x), f64::from(world.y));
    let near = |x: f64, y: f64, radius: f64| (wx - x).hypot(wy - y) <= radius;
    if let Some(index) = snapshot
        .frame
        .boids
        .iter()
        .position(|b| near(b.state.x, b.state.y, model.protective_radius))
    {
        Pick::Boid(index)
    } else if let Some(k) = model
        .obstacles_at(snapshot.frame.sim_time_secs)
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

/// The drag in progress: what it moves, where that was when the button went
/// down, and the pointer's motion since then, not yet applied.
///
/// How it works: a drag moves its object by the pointer's motion only, in f64
/// scene units counted from the press (pixels moved × world per pixel), so an
/// axis the pointer did not move keeps its value bit for bit. A moved
/// coordinate is rounded to what the view resolves ([`view_resolution`]: the
/// decade at or below one pixel) before it is applied, shown and saved, so a
/// drag never writes float noise (`20.14789581298828`) into the values.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneDrag {
    drag: Option<Drag>,
    /// The pointer's pixel at the press.
    press_pixel: [f64; 2],
    /// Where the dragged thing was at the press (its centre, its end or the
    /// target), from the values in force and the state shown.
    origin: [f64; 2],
    /// The pointer's motion since the press (world units), the view's
    /// resolution and Ctrl (the 0.5 grid), when it moved since the last edit.
    pending: Option<([f64; 2], f64, bool)>,
}

pub use crate::numbers::{round_to, view_resolution};

impl SceneDrag {
    /// A press at `pixel` on `picked`: starts dragging it. A boid is selected,
    /// not dragged, unless the target lies under it too (`on_target`: the
    /// leader parked on its target): then a drag moves the target. The
    /// dragged thing's position comes from `params` (and, for a moving
    /// obstacle, where `snapshot` shows it).
    pub fn press(
        &mut self,
        picked: Pick,
        on_target: bool,
        pixel: [f64; 2],
        snapshot: &SimSnapshot,
    ) -> Option<Drag> {
        self.drag = match picked {
            Pick::Boid(_) if on_target => Some(Drag::Target),
            Pick::Boid(_) => None,
            Pick::Obstacle(k) => Some(Drag::Obstacle(k)),
            Pick::WallEnd(k, end) => Some(Drag::WallEnd(k, end)),
            Pick::Target => Some(Drag::Target),
            Pick::Empty => Some(Drag::Pan),
        };
        self.press_pixel = pixel;
        self.origin = self
            .drag
            .and_then(|drag| origin_of(drag, snapshot))
            .unwrap_or_default();
        self.pending = None;
        self.drag
    }

    /// The pointer moved to `pixel` on a view of `world_per_pixel` (an
    /// obstacle, wall end or target drag remembers the motion); `snap`: Ctrl
    /// is held, and a moved coordinate goes to the 0.5 grid
    /// ([`scene_edit::SNAP_GRID`](crate::sim::scene_edit::SNAP_GRID)).
    pub fn moved(&mut self, pixel: [f64; 2], world_per_pixel: f64, snap: bool) {
        if matches!(
            self.drag,
            Some(Drag::Obstacle(_) | Drag::WallEnd(..) | Drag::Target)
        ) {
            // Screen y runs down, the world's up.
            let motion = [
                (pixel[0] - self.press_pixel[0]) * world_per_pixel,
                -(pixel[1] - self.press_pixel[1]) * world_per_pixel,
            ];
            self.pending = Some((motion, view_resolution(world_per_pixel), snap));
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

    /// The edit of the pointer's newest motion, once per frame: the target
    /// moves with the pointer; an obstacle or a wall end as far as keeps every
    /// boid of `state` outside its ring ([`obstacle_reach`]). Each moved
    /// coordinate is rounded to the view's resolution (with Ctrl, to the 0.5
    /// grid); the other keeps its value. `None` when nothing moved.
    pub fn take_edit(&mut self, params: &SimParams, state: &[f64]) -> Option<SimParams> {
        let (motion, step, snap) = self.pending.take()?;
        let moved = [motion[0] != 0.0, motion[1] != 0.0];
        let aim_step = if snap {
            crate::sim::scene_edit::SNAP_GRID
        } else {
            step
        };
        let aim: [f64; 2] = std::array::from_fn(|a| {
            if moved[a] {
                round_to(self.origin[a] + motion[a], aim_step)
            } else {
                self.origin[a]
            }
        });
        // A stop short of the aim is rounded to the view's resolution (a
        // grid point past the ring would leave the domain of L); an axis the
        // pointer did not move keeps the value in force.
        let settle = |stop: [f64; 2], kept: [f64; 2]| -> [f64; 2] {
            std::array::from_fn(|a| {
                if moved[a] {
                    round_to(stop[a], step)
                } else {
                    kept[a]
                }
            })
        };
        let mut edited = params.clone();
        match self.drag? {
            Drag::Obstacle(k) => {
                let stop = obstacle_reach(params, state, k, aim)?;
                let obstacle = edited.obstacles.get_mut(k)?;
                *obstacle = obstacle.moved_to(settle(stop, [obstacle.x, obstacle.y]));
            }
            Drag::WallEnd(k, end) => {
                let stop = wall_end_reach(params, state, k, end, aim)?;
                let wall = edited.walls.get_mut(k)?;
                let point = if end == 0 {
                    &mut wall.from
                } else {
                    &mut wall.to
                };
                *point = settle(stop, *point);
            }
            Drag::Target => [edited.target.x, edited.target.y] = aim,
            Drag::Pan => return None,
        }
        (edited != *params).then_some(edited)
    }
}

/// Where `drag`'s object is in `snapshot`: an obstacle's centre where it is
/// now, a wall's end, the leader's target.
fn origin_of(drag: Drag, snapshot: &SimSnapshot) -> Option<[f64; 2]> {
    let params = snapshot.values.params.as_deref()?;
    match drag {
        Drag::Obstacle(k) => {
            let model = snapshot.values.model.as_deref()?;
            let o = model
                .obstacles_at(snapshot.frame.sim_time_secs)
                .get(k)
                .copied()?;
            let start = params.obstacles.get(k)?;
            // A fixed disk's centre is its start, exactly.
            Some(if model.obstacle_motion.get(k) == Some(&Motion::Fixed) {
                [start.x, start.y]
            } else {
                [o[0], o[1]]
            })
        }
        Drag::WallEnd(k, end) => {
            let wall = params.walls.get(k)?;
            Some(if end == 0 { wall.from } else { wall.to })
        }
        Drag::Target => Some([params.target.x, params.target.y]),
        Drag::Pan => None,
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
    /// E: the scene editor's handles on or off.
    EditScene,
    /// B: a boid at the pointer (a scene edit).
    AddBoid,
    /// Delete: remove the selected boid (a scene edit).
    RemoveBoid,
}

/// The command of a pressed key, if it has one.
pub fn key_command(key: &winit::keyboard::Key) -> Option<KeyCommand> {
    use winit::keyboard::{Key, NamedKey};
    match key {
        Key::Named(NamedKey::Space) => Some(KeyCommand::PlayPause),
        Key::Named(NamedKey::Delete) => Some(KeyCommand::RemoveBoid),
        Key::Character(c) => match c.to_ascii_lowercase().as_str() {
            "s" => Some(KeyCommand::Step),
            "r" => Some(KeyCommand::Reset),
            "f" => Some(KeyCommand::CycleField),
            "h" => Some(KeyCommand::TogglePanel),
            "p" => Some(KeyCommand::Presentation),
            "l" => Some(KeyCommand::Handover),
            "e" => Some(KeyCommand::EditScene),
            "b" => Some(KeyCommand::AddBoid),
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

    /// World per pixel of the test drags: a power of two, so a pixel motion
    /// times it is exact and the world motion is what the test names.
    const WORLD_PER_PIXEL: f64 = 1.0 / 64.0;

    /// Moves the pointer of `drag` (pressed at pixel 0, 0) by `world` units.
    fn drag_by(drag: &mut SceneDrag, world: [f64; 2]) {
        drag.moved(
            [world[0] / WORLD_PER_PIXEL, -world[1] / WORLD_PER_PIXEL],
            WORLD_PER_PIXEL,
            false,
        );
    }

    #[test]
    fn with_ctrl_an_obstacle_or_the_target_lands_on_the_grid_and_a_stop_at_a_ring_does_not() {
        let snapshot = snapshot();
        let scenario = Scenario::default().validate().unwrap();
        let params = scenario.scenario.params.clone();
        let state = &scenario.initial_state;
        // The target from (50, 24) by (2.3, -1.1): (52.5, 23) on the grid.
        let mut drag = SceneDrag::default();
        drag.press(Pick::Target, false, [0.0, 0.0], &snapshot);
        drag.moved([2.3 / 0.05, 1.1 / 0.05], 0.05, true);
        let edited = drag.take_edit(&params, state).expect("moved");
        assert_eq!([edited.target.x, edited.target.y], [52.5, 23.0]);
        // The upper disk from (25, 28) up by 3.8: (25, 32) with 28 → 31.8 → 32.
        let mut drag = SceneDrag::default();
        drag.press(Pick::Obstacle(0), false, [0.0, 0.0], &snapshot);
        drag.moved([0.0, -3.8 / 0.05], 0.05, true);
        let edited = drag.take_edit(&params, state).expect("moved");
        assert_eq!([edited.obstacles[0].x, edited.obstacles[0].y], [25.0, 32.0]);
        // Onto the leader: stopped at its ring, rounded to the view (0.01),
        // still inside the domain of L.
        let mut drag = SceneDrag::default();
        drag.press(Pick::Obstacle(0), false, [0.0, 0.0], &snapshot);
        drag.moved([-17.0 / 0.05, 4.0 / 0.05], 0.05, true);
        let edited = drag.take_edit(&params, state).expect("moved");
        let stop = [edited.obstacles[0].x, edited.obstacles[0].y];
        assert!(stop[0] > 8.0 && stop[0] < 25.0, "{stop:?}");
        assert!(stop.iter().all(|&v| v == round_to(v, 0.01)), "{stop:?}");
        edited
            .validate(snapshot.frame.boids.len())
            .unwrap()
            .check_domain(state)
            .expect("still inside the domain");
    }

    #[test]
    fn dragging_an_obstacle_onto_the_flock_stops_outside_it() {
        let snapshot = snapshot();
        let scenario = Scenario::default().validate().unwrap();
        let params = scenario.scenario.params.clone();
        let mut drag = SceneDrag::default();
        assert_eq!(
            drag.press(Pick::Obstacle(0), false, [0.0, 0.0], &snapshot),
            Some(Drag::Obstacle(0))
        );
        assert_eq!(drag.take_edit(&params, &scenario.initial_state), None);
        // From (25, 28) onto the leader at (8, 24).
        drag_by(&mut drag, [-17.0, -4.0]);
        let edited = drag
            .take_edit(&params, &scenario.initial_state)
            .expect("moved");
        let moved = [edited.obstacles[0].x, edited.obstacles[0].y];
        assert!(moved[0] > 8.0 && moved[0] < 25.0, "{moved:?}");
        // The stop is rounded to the view's 0.01.
        for value in moved {
            assert_eq!(value, round_to(value, 0.01), "{moved:?}");
        }
        edited
            .validate(snapshot.frame.boids.len())
            .unwrap()
            .check_domain(&scenario.initial_state)
            .expect("still inside the domain");
        // Once per frame: nothing more until the pointer moves again.
        assert_eq!(drag.take_edit(&params, &scenario.initial_state), None);
        drag.release();
        drag_by(&mut drag, [5.0, 2.0]);
        assert_eq!(drag.take_edit(&params, &scenario.initial_state), None);
    }

    #[test]
    fn a_drag_moves_by_the_pointers_motion_and_an_axis_it_did_not_move_stays_bit_for_bit() {
        // The arrowhead paused at 12 s, the upper disk grabbed off its centre
        // and dragged straight up by 1.37 units at 0.0537 units a pixel.
        let scenario = Scenario::default().validate().unwrap();
        let mut runner = SimRunner::new(scenario).unwrap();
        runner.advance(12.0, None).unwrap();
        let snapshot = runner.snapshot();
        let params = snapshot.values.params.as_deref().unwrap().clone();
        let state = crate::scene::state_of(&snapshot);
        let mut drag = SceneDrag::default();
        let press = [611.0, 203.0];
        drag.press(Pick::Obstacle(0), false, press, &snapshot);
        let world_per_pixel = 0.0537;
        drag.moved([press[0], press[1] - 25.5], world_per_pixel, false);
        let edited = drag.take_edit(&params, &state).expect("moved");
        let obstacle = &edited.obstacles[0];
        assert_eq!(obstacle.x.to_bits(), 25.0f64.to_bits());
        // 28 + 25.5 × 0.0537 = 29.36935, to the view's 0.01.
        assert_eq!(obstacle.y, 29.37);
        assert_eq!(format!("{}", obstacle.y), "29.37");
        // The same for a wall end and for the target, along x only.
        let tunnel = crate::config::builtin("tunnel").unwrap().unwrap();
        let snapshot = SimRunner::new(tunnel.clone()).unwrap().snapshot();
        let params = tunnel.scenario.params.clone();
        for picked in [Pick::WallEnd(0, 1), Pick::Target] {
            let mut drag = SceneDrag::default();
            drag.press(picked, false, press, &snapshot);
            drag.moved([press[0] + 7.0, press[1]], world_per_pixel, false);
            let edited = drag
                .take_edit(&params, &tunnel.initial_state)
                .expect("moved");
            let (before, after) = match picked {
                Pick::Target => (
                    [params.target.x, params.target.y],
                    [edited.target.x, edited.target.y],
                ),
                _ => (params.walls[0].to, edited.walls[0].to),
            };
            assert_eq!(after[1].to_bits(), before[1].to_bits(), "{picked:?}");
            assert_eq!(
                after[0],
                round_to(before[0] + 7.0 * 0.0537, 0.01),
                "{picked:?}"
            );
        }
    }

    #[test]
    fn a_saved_scenario_after_a_drag_has_no_float_noise() {
        let scenario = Scenario::default().validate().unwrap();
        let snapshot = snapshot();
        let mut params = scenario.scenario.params.clone();
        for (picked, pixels) in [
            (Pick::Obstacle(1), [-13.0, 29.0]),
            (Pick::Target, [-131.0, -77.0]),
        ] {
            let mut drag = SceneDrag::default();
            drag.press(picked, false, [100.0, 100.0], &snapshot);
            drag.moved([100.0 + pixels[0], 100.0 + pixels[1]], 0.0731, false);
            params = drag
                .take_edit(&params, &scenario.initial_state)
                .expect("moved");
        }
        let saved = crate::config::to_toml(&crate::sim::Scenario {
            params,
            ..scenario.scenario.clone()
        })
        .unwrap();
        // Every number in the file has at most 5 significant digits.
        for token in saved.split(|c: char| !(c.is_ascii_digit() || c == '.')) {
            let digits = token.trim_start_matches(['0', '.']).replace('.', "");
            assert!(digits.len() <= 5, "{token} in\n{saved}");
        }
        assert!(saved.contains("x = 40.42"), "{saved}");
    }

    #[test]
    fn a_dragged_value_is_rounded_to_what_the_view_resolves() {
        assert_eq!(view_resolution(0.0537), 0.01);
        assert_eq!(view_resolution(0.004), 0.001);
        assert_eq!(view_resolution(2.5), 1.0);
        assert_eq!(round_to(20.14789581298828, 0.01), 20.15);
        assert_eq!(round_to(-0.0049, 0.01), 0.0);
        assert!(
            round_to(-0.0049, 0.01).is_sign_positive(),
            "no negative zero"
        );
        assert_eq!(round_to(1234.5, 10.0), 1230.0);
    }

    #[test]
    fn the_target_follows_the_pointer_and_a_boid_press_does_not_drag() {
        let scenario = Scenario::default().validate().unwrap();
        let params = scenario.scenario.params.clone();
        let snapshot = snapshot();
        let mut drag = SceneDrag::default();
        drag.press(Pick::Target, true, [0.0, 0.0], &snapshot);
        // From (50, 24).
        drag_by(&mut drag, [-10.0, 6.0]);
        let edited = drag.take_edit(&params, &scenario.initial_state).unwrap();
        assert_eq!([edited.target.x, edited.target.y], [40.0, 30.0]);
        assert_eq!(
            drag.press(Pick::Boid(3), false, [0.0, 0.0], &snapshot),
            None
        );
        drag_by(&mut drag, [1.0, 1.0]);
        assert_eq!(drag.take_edit(&params, &scenario.initial_state), None);
    }

    #[test]
    fn a_drag_on_the_leader_parked_on_its_target_moves_the_target() {
        let scenario = Scenario::default().validate().unwrap();
        let mut runner = SimRunner::new(scenario.clone()).unwrap();
        runner.advance(300.0, None).unwrap();
        let snapshot = runner.snapshot();
        let leader = snapshot.frame.boids[0].state;
        let world = Vec2::new(leader.x as f32, leader.y as f32);
        assert_eq!(
            pick(world, &snapshot),
            Pick::Boid(0),
            "the leader is on top"
        );
        assert!(target_under(world, &snapshot), "and the target under it");
        let mut drag = SceneDrag::default();
        assert_eq!(
            drag.press(Pick::Boid(0), true, [0.0, 0.0], &snapshot),
            Some(Drag::Target)
        );
        drag_by(&mut drag, [-5.0, 6.0]);
        let state: Vec<f64> = snapshot
            .frame
            .boids
            .iter()
            .flat_map(|b| b.state.to_array())
            .collect();
        let params = scenario.scenario.params;
        let edited = drag.take_edit(&params, &state).unwrap();
        assert_eq!([edited.target.x, edited.target.y], [45.0, 30.0]);
    }
}

/// Splits a frame's egui input before the first pointer press that follows
/// typed keys, into two passes: the keys, then the click.
///
/// In the window (winit under Xvfb, typed with xdotool), the last keys and a
/// click on a button arriving in one frame lost the keys: `saved2.tom` was
/// saved for `saved2.toml`, the field never showing the `l`, though its
/// focus was there when the frame began. egui_kittest given the same events
/// does not lose them, so the cause sits between egui and the window; run
/// apart, the keys reach the field before the click takes its focus, and the
/// click acts on all that was typed.
pub fn split_before_click(mut input: egui::RawInput) -> (egui::RawInput, Option<egui::RawInput>) {
    let typed = |event: &egui::Event| {
        matches!(
            event,
            egui::Event::Text(_)
                | egui::Event::Key { .. }
                | egui::Event::Paste(_)
                | egui::Event::Ime(_)
        )
    };
    let press = input
        .events
        .iter()
        .position(|event| matches!(event, egui::Event::PointerButton { pressed: true, .. }));
    match press {
        Some(at) if input.events[..at].iter().any(typed) => {
            let mut click = input.clone();
            click.events = input.events.split_off(at);
            // What comes once (a dropped file) comes with the first pass only.
            click.dropped_files.clear();
            click.hovered_files.clear();
            (input, Some(click))
        }
        _ => (input, None),
    }
}

#[cfg(test)]
mod split_tests {
    use super::split_before_click;

    fn press(pressed: bool) -> egui::Event {
        egui::Event::PointerButton {
            pos: egui::pos2(298.0, 173.0),
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        }
    }

    /// Bug: the last keys and a click in one frame lost the keys in the
    /// window: they run one pass before the click.
    #[test]
    fn bug_keys_typed_in_the_frame_of_a_click_were_lost() {
        let text = egui::Event::Text("l".to_owned());
        let moved = egui::Event::PointerMoved(egui::pos2(298.0, 173.0));
        let input = egui::RawInput {
            events: vec![text.clone(), moved.clone(), press(true), press(false)],
            ..Default::default()
        };
        let (keys, click) = split_before_click(input);
        assert_eq!(keys.events, [text, moved]);
        assert_eq!(click.unwrap().events, [press(true), press(false)]);
    }

    #[test]
    fn a_frame_without_keys_before_a_click_is_one_pass() {
        let input = egui::RawInput {
            events: vec![press(true), egui::Event::Text("a".to_owned()), press(false)],
            ..Default::default()
        };
        let (all, click) = split_before_click(input.clone());
        assert!(click.is_none());
        assert_eq!(all.events, input.events);
        let typing = egui::RawInput {
            events: vec![egui::Event::Text("a".to_owned())],
            ..Default::default()
        };
        assert!(split_before_click(typing).1.is_none());
    }
}
