//! Building a scene in the view: the handles of the scene editor (each
//! boid's start, its heading, each follower's ghost slot), what a press on
//! one grabs and what dragging it edits. Like `app::input`, no window here.
//!
//! How it works: a drag turns the pointer into a scene edit
//! (`sim::scene_edit`) once per frame: a start follows the pointer, stopped
//! at the nearest ring as an obstacle's drag is (a bisection on the
//! scenario's validity); a heading points at the pointer; a slot follows it
//! and the formation becomes `custom`. Held Ctrl snaps a placement to the
//! 0.5 grid and a heading to 15°; otherwise a coordinate is rounded to what
//! the view resolves (`input::view_resolution`), so a drag never writes float
//! noise into the file.

use crate::app::input::{round_to, view_resolution};
use crate::sim::scene_edit::{self, Handles};
use crate::sim::state::BoidState;
use crate::sim::{Model, Scenario};

/// A handle of the scene editor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handle {
    /// Boid i's start (0-based).
    Start(usize),
    /// Boid i's start heading.
    Heading(usize),
    /// Follower i's ghost slot.
    Slot(usize),
    /// Disk k's rim (its radius).
    Rim(usize),
    /// Disk k's velocity: the tip of its arrow (at its centre when at rest).
    Velocity(usize),
    /// A new wall drawn from the press (Shift+drag on empty space): `walls`
    /// is how many the scenario had before it.
    NewWall {
        /// Walls before the drag.
        walls: usize,
    },
}

/// Half-thickness of a wall drawn in the view (world units).
pub const DRAWN_WALL_HALF_THICKNESS: f64 = 0.3;

/// How far inside a disk of `radius` its handles reach (at most a third of
/// the radius: the middle third of a small disk on screen still moves it).
fn inner_grab(radius: f64, grab: f64) -> f64 {
    grab.min(radius / 3.0)
}

/// The rim of a disk of `scenario` (one that does not move) under `world`,
/// within `grab` world units outside it and at most a third of its radius inside.
pub fn pick_rim(world: [f64; 2], scenario: &Scenario, grab: f64) -> Option<Handle> {
    scenario
        .params
        .obstacles
        .iter()
        .position(|o| {
            let past_rim = (world[0] - o.x).hypot(world[1] - o.y) - o.radius;
            o.velocity.is_none()
                && o.orbit.is_none()
                && past_rim <= grab
                && past_rim >= -inner_grab(o.radius, grab)
        })
        .map(Handle::Rim)
}

/// The velocity handle of a disk of `scenario` under `world`, within `grab`
/// (within a third of the radius where the handle lies inside its disk: at rest, its centre).
pub fn pick_velocity(world: [f64; 2], scenario: &Scenario, grab: f64) -> Option<Handle> {
    (0..scenario.params.obstacles.len())
        .find(|&k| {
            let o = &scenario.params.obstacles[k];
            scene_edit::velocity_handle(scenario, k).is_some_and(|tip| {
                let reach = if (tip[0] - o.x).hypot(tip[1] - o.y) < o.radius {
                    inner_grab(o.radius, grab)
                } else {
                    grab
                };
                (world[0] - tip[0]).hypot(world[1] - tip[1]) <= reach
            })
        })
        .map(Handle::Velocity)
}

/// The handle under `world` (headings first, then slots, then starts),
/// within `grab` world units (a start within its protective radius).
pub fn pick(world: [f64; 2], handles: &Handles, protective: f64, grab: f64) -> Option<Handle> {
    let near = |p: &[f64; 2], radius: f64| (world[0] - p[0]).hypot(world[1] - p[1]) <= radius;
    if let Some(i) = handles.headings.iter().position(|p| near(p, grab)) {
        return Some(Handle::Heading(i));
    }
    if let Some(i) = handles
        .slots
        .iter()
        .position(|slot| slot.is_some_and(|p| near(&p, grab)))
    {
        return Some(Handle::Slot(i));
    }
    handles
        .starts
        .iter()
        .position(|p| near(p, protective.max(grab)))
        .map(Handle::Start)
}

/// Where a placement at `p` lands: on the 0.5 grid with Ctrl (`snap`),
/// else rounded to what a view of `world_per_pixel` resolves.
pub fn place(p: [f64; 2], world_per_pixel: f64, snap: bool) -> [f64; 2] {
    if snap {
        scene_edit::snap_position(p)
    } else {
        let step = view_resolution(world_per_pixel);
        [round_to(p[0], step), round_to(p[1], step)]
    }
}

/// A handle being dragged.
#[derive(Clone, Debug, PartialEq)]
pub struct HandleDrag {
    handle: Handle,
    /// Where the pointer is (world), the view's resolution and Ctrl, when it
    /// moved since the last edit.
    pending: Option<([f64; 2], f64, bool)>,
    /// Where the grabbed point was at the press and where the pointer was.
    origin: [f64; 2],
    press: [f64; 2],
}

impl HandleDrag {
    /// A press at `world` on `handle` of `handles`.
    pub fn press(handle: Handle, world: [f64; 2], handles: &Handles) -> Self {
        let origin = match handle {
            Handle::Start(i) => handles.starts.get(i).copied(),
            Handle::Heading(i) => handles.headings.get(i).copied(),
            Handle::Slot(i) => handles.slots.get(i).copied().flatten(),
            Handle::Rim(_) | Handle::Velocity(_) | Handle::NewWall { .. } => None,
        }
        .unwrap_or(world);
        Self {
            handle,
            pending: None,
            origin,
            press: world,
        }
    }

    /// What is grabbed.
    pub fn handle(&self) -> Handle {
        self.handle
    }

    /// The pointer is at `world` on a view of `world_per_pixel`; `snap`: Ctrl is held.
    pub fn moved(&mut self, world: [f64; 2], world_per_pixel: f64, snap: bool) {
        self.pending = Some((world, world_per_pixel, snap));
    }

    /// The scene edit of the pointer's newest position, once per frame:
    /// `scenario` edited, or `None` when nothing moved or the edit would
    /// leave the domain of L even where the drag began.
    pub fn take_edit(&mut self, scenario: &Scenario, model: &Model) -> Option<Scenario> {
        let (pointer, world_per_pixel, snap) = self.pending.take()?;
        let step = view_resolution(world_per_pixel);
        // The grabbed point moves by the pointer's motion since the press.
        let aim = [
            self.origin[0] + pointer[0] - self.press[0],
            self.origin[1] + pointer[1] - self.press[1],
        ];
        let place = |p: [f64; 2]| place(p, world_per_pixel, snap);
        let edited = match self.handle {
            Handle::Start(i) => {
                let boid = *scenario.scene.boids.get(i)?;
                let with = |p: [f64; 2]| {
                    scene_edit::set_boid(
                        scenario,
                        i,
                        BoidState {
                            x: p[0],
                            y: p[1],
                            ..boid
                        },
                    )
                };
                let stop =
                    stop_at_the_ring([boid.x, boid.y], place(aim), |p| with(p).validate().is_ok())?;
                with(place(stop))
            }
            Handle::Heading(i) => {
                let boid = *scenario.scene.boids.get(i)?;
                let angle = (aim[1] - boid.y).atan2(aim[0] - boid.x);
                // The angle a pixel subtends at the handle's reach.
                let reach = scene_edit::HEADING_HANDLE_RADII * model.protective_radius;
                let theta = if snap {
                    scene_edit::snap_heading(angle)
                } else {
                    round_to(angle, view_resolution(world_per_pixel / reach.max(1e-9)))
                };
                scene_edit::set_boid(scenario, i, BoidState { theta, ..boid })
            }
            Handle::Rim(k) => {
                let obstacle = scenario.params.obstacles.get(k)?;
                let (centre, old) = ([obstacle.x, obstacle.y], obstacle.radius);
                let with = |radius: f64| {
                    let mut edited = scenario.clone();
                    edited.params.obstacles[k].radius = radius;
                    edited
                };
                let wanted = (aim[0] - centre[0]).hypot(aim[1] - centre[1]);
                let radius = |r: f64| {
                    if snap {
                        (r / scene_edit::SNAP_GRID).round() * scene_edit::SNAP_GRID
                    } else {
                        round_to(r, step)
                    }
                };
                let wanted = radius(wanted).max(step);
                // A growing disk stops where its ring would reach a boid.
                let stop = stop_at_the_ring([old, 0.0], [wanted, 0.0], |[r, _]| {
                    with(r).validate().is_ok()
                })?;
                let rounded = radius(stop[0]).clamp(step.min(old), wanted.max(old));
                // Rounded up past the stop, one step back.
                let rounded = if with(rounded).validate().is_ok() {
                    rounded
                } else {
                    (rounded - step).max(old.min(rounded))
                };
                with(rounded)
            }
            Handle::Velocity(k) => {
                let obstacle = scenario.params.obstacles.get(k)?;
                let tip = place(aim);
                let secs = scene_edit::VELOCITY_HANDLE_SECS;
                let velocity = [(tip[0] - obstacle.x) / secs, (tip[1] - obstacle.y) / secs];
                let mut edited = scenario.clone();
                edited.params.obstacles[k].velocity =
                    (velocity != [0.0, 0.0]).then_some(velocity.map(|v| v + 0.0));
                edited
            }
            Handle::NewWall { walls } => {
                let from = place(self.press);
                let to = place(aim);
                if from == to {
                    return None;
                }
                let mut edited = scenario.clone();
                let wall = crate::sim::params::Wall::fixed(from, to, DRAWN_WALL_HALF_THICKNESS);
                // The drag's wall once: added by its first frame, moved after.
                edited.params.walls.truncate(walls);
                edited.params.walls.push(wall);
                // Where the wall would take a boid's ring, it is refused (the
                // loader's words); where it would not, it is drawn.
                edited
            }
            Handle::Slot(i) => {
                let leader = model.leader_of(i);
                let start = scenario.scene.boids.get(leader)?;
                let [x, y] = place(aim);
                scene_edit::set_slot(scenario, &model.offsets, i, [start.x - x, start.y - y])
            }
        };
        (edited != *scenario).then_some(edited)
    }
}

/// The point of `from`–`to` nearest `to` at which `valid` holds, by
/// bisection (`None` if not even `from`).
fn stop_at_the_ring(
    from: [f64; 2],
    to: [f64; 2],
    valid: impl Fn([f64; 2]) -> bool,
) -> Option<[f64; 2]> {
    let at = |t: f64| {
        [
            from[0] + t * (to[0] - from[0]),
            from[1] + t * (to[1] - from[1]),
        ]
    };
    if valid(to) {
        return Some(to);
    }
    if !valid(from) {
        return None;
    }
    let (mut good, mut bad) = (0.0, 1.0);
    for _ in 0..30 {
        let middle = 0.5 * (good + bad);
        if valid(at(middle)) {
            good = middle;
        } else {
            bad = middle;
        }
    }
    Some(at(good))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table_1() -> (Scenario, Model, Handles) {
        let valid = Scenario::default().validate().unwrap();
        let handles = scene_edit::handles(
            &valid.scenario,
            &valid.model.offsets,
            valid.model.protective_radius,
        );
        (valid.scenario, valid.model, handles)
    }

    #[test]
    fn a_press_grabs_a_heading_a_slot_or_a_start() {
        let (_, model, handles) = table_1();
        let r = model.protective_radius;
        // Boid 2 starts at (8, 27) facing +x: its handle is 2 r_v ahead.
        assert_eq!(
            pick([8.0 + 2.0 * r, 27.0], &handles, r, 0.4),
            Some(Handle::Heading(1))
        );
        assert_eq!(pick([8.0, 27.0], &handles, r, 0.4), Some(Handle::Start(1)));
        // Boid 3's slot is at (8, 24) − (3, 3).
        assert_eq!(pick([5.1, 21.0], &handles, r, 0.4), Some(Handle::Slot(2)));
        // Boid 5 starts in its slot: the slot is grabbed at the body's
        // centre, the start anywhere else on it.
        assert_eq!(pick([2.0, 24.0], &handles, r, 0.4), Some(Handle::Slot(4)));
        assert_eq!(pick([2.6, 24.6], &handles, r, 0.4), Some(Handle::Start(4)));
        assert_eq!(pick([8.0, 24.0], &handles, r, 0.4), Some(Handle::Start(0)));
        assert_eq!(pick([40.0, 40.0], &handles, r, 0.4), None);
    }

    #[test]
    fn a_dragged_start_snaps_rounds_and_stops_at_the_ring() {
        let (scenario, model, handles) = table_1();
        // Boid 2 from (8, 27), grabbed 0.2 off its centre.
        let mut drag = HandleDrag::press(Handle::Start(1), [8.2, 27.0], &handles);
        drag.moved([10.46, 32.77], 0.05, true);
        let edited = drag.take_edit(&scenario, &model).expect("moved");
        assert_eq!(
            [edited.scene.boids[1].x, edited.scene.boids[1].y],
            [10.5, 33.0]
        );
        drag.moved([10.46, 32.77], 0.05, false);
        let edited = drag.take_edit(&scenario, &model).unwrap();
        assert_eq!(
            [edited.scene.boids[1].x, edited.scene.boids[1].y],
            [10.26, 32.77]
        );
        // Onto the upper disk at (25, 28): stopped outside its ring.
        let mut drag = HandleDrag::press(Handle::Start(1), [8.0, 27.0], &handles);
        drag.moved([25.0, 28.0], 0.05, false);
        let edited = drag
            .take_edit(&scenario, &model)
            .expect("stopped, not refused");
        let valid = edited.validate().expect("inside D(L)");
        let boid = edited.scene.boids[1];
        let ring = valid.model.obstacle_rings[0];
        let clearance = (boid.x - 25.0).hypot(boid.y - 28.0) - ring;
        assert!((0.0..0.05).contains(&clearance), "{clearance}");
    }

    #[test]
    fn a_dragged_heading_points_at_the_pointer_and_snaps_to_15_degrees() {
        let (scenario, model, handles) = table_1();
        let mut drag = HandleDrag::press(Handle::Heading(0), handles.headings[0], &handles);
        // Up and a little left of the leader at (8, 24).
        drag.moved([7.7, 27.0], 0.05, true);
        let edited = drag.take_edit(&scenario, &model).unwrap();
        assert_eq!(
            edited.scene.boids[0].theta,
            std::f64::consts::FRAC_PI_2 + 0.0
        );
    }

    #[test]
    fn a_dragged_rim_resizes_the_disk_and_stops_before_a_boid() {
        let (scenario, model, _) = table_1();
        // The upper disk at (25, 28), radius 1.5: grabbed on its rim.
        assert_eq!(pick_rim([26.5, 28.0], &scenario, 0.3), Some(Handle::Rim(0)));
        assert_eq!(pick_rim([25.0, 28.0], &scenario, 0.3), None);
        let handles = scene_edit::handles(&scenario, &model.offsets, model.protective_radius);
        let mut drag = HandleDrag::press(Handle::Rim(0), [26.5, 28.0], &handles);
        drag.moved([27.74, 28.0], 0.05, true);
        let edited = drag.take_edit(&scenario, &model).unwrap();
        assert_eq!(edited.params.obstacles[0].radius, 2.5);
        // Out to the flock at x = 8: stopped where its ring clears the boids.
        drag.moved([12.0, 28.0], 0.05, false);
        let edited = drag.take_edit(&scenario, &model).unwrap();
        let radius = edited.params.obstacles[0].radius;
        assert!(radius > 10.0 && radius < 15.0, "{radius}");
        edited.validate().expect("inside D(L)");
    }

    #[test]
    fn a_small_disks_middle_third_is_no_handle_so_a_press_there_moves_the_disk() {
        let (scenario, _, _) = table_1();
        // Radius 1.5 at 0.1 world per pixel: the handles grab 8 px (0.8) but
        // reach only 0.5 into the disk, from its centre and from its rim.
        let grab = 0.8;
        let at = |dx: f64| [25.0 + dx, 20.0];
        assert_eq!(
            pick_velocity(at(0.45), &scenario, grab),
            Some(Handle::Velocity(1))
        );
        assert_eq!(pick_rim(at(1.05), &scenario, grab), Some(Handle::Rim(1)));
        assert_eq!(pick_rim(at(2.25), &scenario, grab), Some(Handle::Rim(1)));
        for dx in [0.55, 0.75, 0.95] {
            assert_eq!(pick_velocity(at(dx), &scenario, grab), None, "{dx}");
            assert_eq!(pick_rim(at(dx), &scenario, grab), None, "{dx}");
        }
    }

    #[test]
    fn a_disks_velocity_is_its_arrow_dragged_out_of_its_centre() {
        let (scenario, model, handles) = table_1();
        // The lower disk at (25, 20) is at rest: its arrow's tip is its centre.
        assert_eq!(
            pick_velocity([25.1, 20.0], &scenario, 0.4),
            Some(Handle::Velocity(1))
        );
        let mut drag = HandleDrag::press(Handle::Velocity(1), [25.1, 20.0], &handles);
        drag.moved([25.1, 22.1], 0.05, true);
        let edited = drag.take_edit(&scenario, &model).unwrap();
        // The tip snapped to (25, 22): 2 units in 2 s.
        assert_eq!(edited.params.obstacles[1].velocity, Some([0.0, 1.0]));
        let valid = edited.validate().expect("a moving disk is valid");
        assert!(valid.model.moving());
        // Back onto the centre: at rest again.
        drag.moved([25.1, 20.1], 0.05, true);
        let rest = drag.take_edit(&edited, &model).unwrap();
        assert_eq!(rest.params.obstacles[1].velocity, None);
    }

    #[test]
    fn a_shift_drag_draws_one_wall_that_follows_the_pointer() {
        let (scenario, model, handles) = table_1();
        let handle = Handle::NewWall { walls: 0 };
        let mut drag = HandleDrag::press(handle, [30.1, 10.2], &handles);
        drag.moved([40.2, 10.1], 0.05, true);
        let first = drag.take_edit(&scenario, &model).unwrap();
        assert_eq!(first.params.walls.len(), 1);
        assert_eq!(
            (first.params.walls[0].from, first.params.walls[0].to),
            ([30.0, 10.0], [40.0, 10.0])
        );
        // The next frame moves the same wall (the scenario now has it).
        drag.moved([40.2, 14.9], 0.05, true);
        let second = drag.take_edit(&first, &model).unwrap();
        assert_eq!(second.params.walls.len(), 1);
        assert_eq!(second.params.walls[0].to, [40.0, 15.0]);
        second.validate().expect("a wall clear of the flock");
    }

    #[test]
    fn a_dragged_slot_makes_the_formation_custom() {
        let (scenario, model, handles) = table_1();
        let slot = handles.slots[3].unwrap();
        let mut drag = HandleDrag::press(Handle::Slot(3), slot, &handles);
        drag.moved([slot[0] - 1.0, slot[1] + 0.5], 0.05, true);
        let edited = drag.take_edit(&scenario, &model).unwrap();
        let offsets = edited.validate().unwrap().model.offsets;
        let [a, b] = model.offsets[3];
        assert_eq!(offsets[3], [a + 1.0, b - 0.5]);
    }
}
