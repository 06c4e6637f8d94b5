//! Edits of a scenario as a person makes them in the window: a new empty
//! world, a boid added, removed or moved, the flock resized (new boids in
//! their formation slots behind the leader), a follower's slot moved (the
//! formation becomes `custom`), and snapping to a grid and to headings.
//!
//! How it works: each edit is a pure function from a [`Scenario`] to a new
//! one; nothing here validates. The caller hands the result to the runner as
//! a load (`SimCommand::Load`), which validates it exactly as a file is
//! (`Scenario::validate`) and refuses it with the loader's words, changing
//! nothing; accepted, the run restarts from t = 0 (a scene is the initial
//! state, `STYLE.md` §7). Every list that holds one value per boid (the gains
//! given per boid, the final headings, a custom formation's offsets, the
//! flocks' boid numbers, the leader's number) follows the boids it belongs
//! to, so an edit never leaves a list of the wrong length behind.

use crate::sim::params::formation::FormationSpec;
use crate::sim::params::per_boid::{PerBoid, PerPair};
use crate::sim::params::{FormationPreset, MAX_BOIDS, SimParams};
use crate::sim::scenario::{Scenario, SceneConfig};
use crate::sim::state::BoidState;

/// The grid a snapped placement lands on (world units).
pub const SNAP_GRID: f64 = 0.5;
/// The headings a snapped heading lands on: every 15°.
pub const SNAP_HEADING_DEG: f64 = 15.0;

/// A new, empty world: one leader at rest where Table 1's starts, Table 1's
/// gains, limits and target, no obstacles, no walls, no events.
pub fn new_scene() -> Scenario {
    let table_1 = Scenario::default();
    let leader = table_1.scene.boids.first().copied().unwrap_or(BoidState {
        x: 8.0,
        y: 24.0,
        theta: 0.0,
        v: 0.0,
        omega: 0.0,
    });
    let mut params = SimParams::default();
    params.obstacles.clear();
    params.gains.alpha = PerPair::All(per_pair_default(&table_1.params.gains.alpha));
    Scenario {
        scene: SceneConfig {
            name: "new scene".to_owned(),
            description: String::new(),
            boids: vec![BoidState {
                v: 0.0,
                omega: 0.0,
                ..leader
            }],
        },
        params,
        events: Vec::new(),
    }
}

/// The one value a per-pair quantity has for everyone, or its first.
fn per_pair_default(value: &PerPair) -> f64 {
    match value {
        PerPair::All(v) => *v,
        PerPair::PerBoid(values) => values.first().copied().unwrap_or(0.0),
        PerPair::Each(rows) => rows
            .first()
            .and_then(|row| row.first())
            .copied()
            .unwrap_or(0.0),
    }
}

/// `p` on the [`SNAP_GRID`].
pub fn snap_position([x, y]: [f64; 2]) -> [f64; 2] {
    let snap = |v: f64| (v / SNAP_GRID).round() * SNAP_GRID + 0.0;
    [snap(x), snap(y)]
}

/// `theta` on the nearest multiple of [`SNAP_HEADING_DEG`], in (−π, π].
pub fn snap_heading(theta: f64) -> f64 {
    let step = SNAP_HEADING_DEG.to_radians();
    let snapped = (theta / step).round() * step;
    // Whole multiples of 15° as the shortest decimals (π/2, not 1.5707963267948968).
    let degrees = (snapped.to_degrees() / SNAP_HEADING_DEG).round() * SNAP_HEADING_DEG;
    let wrapped = (degrees + 180.0).rem_euclid(360.0) - 180.0;
    let wrapped = if wrapped == -180.0 { 180.0 } else { wrapped };
    wrapped.to_radians() + 0.0
}

/// Where follower `index` (0-based boid) of a flock of `count` boids sits
/// when it starts in its slot: its ghost target (x_L − a_i, y_L − b_i), the
/// formation's offsets as the scenario's values give them. `None` if the
/// formation has no slot for it (a custom list too short).
pub fn slot_position(scenario: &Scenario, count: usize, index: usize) -> Option<[f64; 2]> {
    let params = &scenario.params;
    let leader_index = params.leader.checked_sub(1)?;
    let leader = scenario.scene.boids.get(leader_index)?;
    let offsets = params.formation.offsets_led_by(count, leader_index).ok()?;
    let [a, b] = *offsets.get(index)?;
    Some([leader.x - a, leader.y - b])
}

/// The scenario with `count` boids (1 ..= the loader's limit): boids past the
/// count removed from the end (the leader stays), new ones added at rest in
/// their formation slots behind the leader, facing its way. A custom
/// formation gets a slot for each new follower one spacing behind the last.
pub fn resize(scenario: &Scenario, count: usize) -> Scenario {
    let count = count.clamp(1, MAX_BOIDS);
    let mut edited = scenario.clone();
    while edited.scene.boids.len() > count {
        // The last boid that may go: a flock's leader stays.
        let Some(fewer) = (0..edited.scene.boids.len())
            .rev()
            .find_map(|index| remove_boid(&edited, index))
        else {
            break;
        };
        edited = fewer;
    }
    while edited.scene.boids.len() < count {
        let n = edited.scene.boids.len() + 1;
        extend_custom_slots(&mut edited.params.formation, n);
        let leader = edited.params.leader.saturating_sub(1);
        let heading = edited
            .scene
            .boids
            .get(leader)
            .map_or(0.0, |boid| boid.theta);
        let [x, y] = slot_position(&edited, n, n - 1).unwrap_or_else(|| {
            let last = edited.scene.boids.last().copied().unwrap_or_default();
            [last.x - 3.0, last.y]
        });
        edited = add_boid(
            &edited,
            BoidState {
                x,
                y,
                theta: heading,
                v: 0.0,
                omega: 0.0,
            },
        );
    }
    edited
}

/// A custom formation's offsets grown to fit `count` boids: each new slot one
/// spacing behind the last (or behind the leader).
fn extend_custom_slots(formation: &mut FormationSpec, count: usize) {
    if formation.preset != FormationPreset::Custom {
        return;
    }
    while formation.offsets.len() + 1 < count {
        let [a, b] = formation.offsets.last().copied().unwrap_or([0.0, 0.0]);
        formation.offsets.push([a + formation.spacing, b]);
    }
}

/// The scenario with `boid` added as the last boid (a follower of flock 1):
/// every per-boid list gets the last follower's value for it.
pub fn add_boid(scenario: &Scenario, boid: BoidState) -> Scenario {
    let mut edited = scenario.clone();
    let n = edited.scene.boids.len();
    edited.scene.boids.push(boid);
    let params = &mut edited.params;
    extend_custom_slots(&mut params.formation, n + 1);
    let copy_from = n.saturating_sub(1);
    per_boid_lists(params, |list| match list {
        List::Boid(values) => {
            let value = values.get(copy_from).copied().unwrap_or(0.0);
            values.push(value);
        }
        List::Rows { rows, square } => {
            if let Some(mut row) = rows.get(copy_from).cloned() {
                if square {
                    // β_{n+1, n+1} is not used; the new column copies the last follower's.
                    let value = row.get(copy_from).copied().unwrap_or(0.0);
                    row.push(value);
                }
                rows.push(row);
            }
            if square {
                for row in rows.iter_mut().take(n) {
                    let value = row.get(copy_from).copied().unwrap_or(0.0);
                    row.push(value);
                }
            }
        }
    });
    edited
}

/// The scenario without boid `index` (0-based): its entries of the per-boid
/// lists removed, the later boids renumbered in the leader's and the flocks'
/// numbers. `None` for the last boid left, a flock's leader (hand the lead on
/// first), or an index past the flock.
pub fn remove_boid(scenario: &Scenario, index: usize) -> Option<Scenario> {
    let n = scenario.scene.boids.len();
    if n <= 1 || index >= n {
        return None;
    }
    let number = index + 1;
    if scenario.params.leader == number || scenario.params.flocks.iter().any(|f| f.leader == number)
    {
        return None;
    }
    let mut edited = scenario.clone();
    edited.scene.boids.remove(index);
    let params = &mut edited.params;
    let renumber = |k: usize| if k > number { k - 1 } else { k };
    params.leader = renumber(params.leader);
    for flock in &mut params.flocks {
        flock.boids.retain(|&k| k != number);
        flock.boids.iter_mut().for_each(|k| *k = renumber(*k));
        flock.leader = renumber(flock.leader);
    }
    if params.formation.preset == FormationPreset::Custom {
        // Follower slots are listed without the leader's entry.
        let leader = params.leader.saturating_sub(1);
        let slot = if index > leader { index - 1 } else { index };
        if slot < params.formation.offsets.len() {
            params.formation.offsets.remove(slot);
        }
    }
    per_boid_lists(params, |list| match list {
        List::Boid(values) => {
            if index < values.len() {
                values.remove(index);
            }
        }
        List::Rows { rows, square } => {
            if index < rows.len() {
                rows.remove(index);
            }
            if square {
                for row in rows.iter_mut() {
                    if index < row.len() {
                        row.remove(index);
                    }
                }
            }
        }
    });
    Some(edited)
}

/// How far below the flock a new flock starts, and its target below the
/// first flock's (world units).
pub const NEW_FLOCK_GAP: f64 = 12.0;

/// The scenario with one more flock (`[[params.flocks]]`): a leader
/// [`NEW_FLOCK_GAP`] below the lowest start, under the first leader, and
/// `followers` boids at rest in its arrowhead's slots behind it; its target
/// as far below the first flock's.
pub fn add_flock(scenario: &Scenario, followers: usize) -> Scenario {
    use crate::sim::params::FlockSpec;
    let boids = &scenario.scene.boids;
    let first = boids
        .get(scenario.params.leader.saturating_sub(1))
        .copied()
        .unwrap_or_default();
    let lowest = boids.iter().map(|b| b.y).fold(first.y, f64::min);
    let leader = BoidState {
        x: first.x,
        y: lowest - NEW_FLOCK_GAP,
        theta: first.theta,
        v: 0.0,
        omega: 0.0,
    };
    let formation = FormationSpec::default();
    let offsets = formation
        .offsets(followers + 1)
        .unwrap_or_else(|_| vec![[0.0, 0.0]; followers + 1]);
    let mut edited = add_boid(scenario, leader);
    let number = edited.scene.boids.len();
    for [a, b] in offsets.iter().skip(1) {
        edited = add_boid(
            &edited,
            BoidState {
                x: leader.x - a,
                y: leader.y - b,
                ..leader
            },
        );
    }
    let target = &scenario.params.target;
    edited.params.flocks.push(FlockSpec {
        boids: (number..=edited.scene.boids.len()).collect(),
        leader: number,
        target: crate::sim::params::Target {
            y: target.y - (first.y - leader.y),
            ..target.clone()
        },
        formation,
    });
    edited
}

/// The scenario with boid `index`'s start replaced by `boid`.
pub fn set_boid(scenario: &Scenario, index: usize, boid: BoidState) -> Scenario {
    let mut edited = scenario.clone();
    if let Some(slot) = edited.scene.boids.get_mut(index) {
        *slot = boid;
    }
    edited
}

/// The scenario with follower `index`'s (0-based boid) ghost slot at
/// `offset` (a_i, b_i) from its leader: the formation becomes `custom` with
/// the offsets in force (`offsets_in_force`, one per boid, the leader's
/// (0, 0) included) and this one moved.
pub fn set_slot(
    scenario: &Scenario,
    offsets_in_force: &[[f64; 2]],
    index: usize,
    offset: [f64; 2],
) -> Scenario {
    let mut edited = scenario.clone();
    let leader = edited.params.leader.saturating_sub(1);
    let mut followers: Vec<[f64; 2]> = offsets_in_force
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != leader)
        .map(|(_, offset)| *offset)
        .collect();
    let slot = if index > leader { index - 1 } else { index };
    if index != leader
        && let Some(entry) = followers.get_mut(slot)
    {
        *entry = offset;
    }
    let formation = &mut edited.params.formation;
    *formation = FormationSpec {
        rotate: formation.rotate,
        rotate_stiffness: formation.rotate_stiffness,
        rotate_rate: formation.rotate_rate,
        ..FormationSpec::custom(followers)
    };
    edited
}

/// Where a scene's handles are: each boid's start, the tip of its heading
/// handle, and each follower's ghost slot at the start (its leader's start
/// less its offset), in boid order (a leader has no slot).
#[derive(Clone, Debug, PartialEq)]
pub struct Handles {
    /// The starts (x, y).
    pub starts: Vec<[f64; 2]>,
    /// The heading handles' tips.
    pub headings: Vec<[f64; 2]>,
    /// The ghost slots (`None` for a leader).
    pub slots: Vec<Option<[f64; 2]>>,
}

/// A disk's velocity handle sits where the disk is this many seconds on:
/// at its centre for a disk at rest.
pub const VELOCITY_HANDLE_SECS: f64 = 2.0;

/// The tip of disk k's velocity handle, for a disk at rest or moving in a
/// straight line (not one that bounces or orbits).
pub fn velocity_handle(scenario: &Scenario, k: usize) -> Option<[f64; 2]> {
    let o = scenario.params.obstacles.get(k)?;
    if o.orbit.is_some() || o.bounce_to.is_some() {
        return None;
    }
    let [vx, vy] = o.velocity.unwrap_or([0.0, 0.0]);
    Some([
        o.x + VELOCITY_HANDLE_SECS * vx,
        o.y + VELOCITY_HANDLE_SECS * vy,
    ])
}

/// How far from its start a boid's heading handle is, in protective radii.
pub const HEADING_HANDLE_RADII: f64 = 2.0;

/// The handles of `scenario`, whose formation's offsets (a_i, b_i) in force
/// are `offsets` (one per boid), boids of protective radius `protective`.
pub fn handles(scenario: &Scenario, offsets: &[[f64; 2]], protective: f64) -> Handles {
    let boids = &scenario.scene.boids;
    let reach = HEADING_HANDLE_RADII * protective;
    let leaders: Vec<usize> = std::iter::once(scenario.params.leader)
        .chain(scenario.params.flocks.iter().map(|flock| flock.leader))
        .collect();
    let leader_of = |i: usize| {
        scenario
            .params
            .flocks
            .iter()
            .find(|flock| flock.boids.contains(&(i + 1)))
            .map_or(scenario.params.leader, |flock| flock.leader)
    };
    Handles {
        starts: boids.iter().map(|b| [b.x, b.y]).collect(),
        headings: boids
            .iter()
            .map(|b| [b.x + reach * b.theta.cos(), b.y + reach * b.theta.sin()])
            .collect(),
        slots: (0..boids.len())
            .map(|i| {
                if leaders.contains(&(i + 1)) {
                    return None;
                }
                let leader = boids.get(leader_of(i).checked_sub(1)?)?;
                let [a, b] = *offsets.get(i)?;
                Some([leader.x - a, leader.y - b])
            })
            .collect(),
    }
}

/// One list with an entry per boid.
enum List<'a> {
    /// One value per boid.
    Boid(&'a mut Vec<f64>),
    /// One row per boid; `square`: one column per boid too (β).
    Rows {
        rows: &'a mut Vec<Vec<f64>>,
        square: bool,
    },
}

/// Calls `edit` on every list of `params` that holds one entry per boid.
fn per_boid_lists(params: &mut SimParams, mut edit: impl FnMut(List<'_>)) {
    let gains = &mut params.gains;
    for value in [
        &mut params.final_theta,
        &mut gains.delta1,
        &mut gains.delta2,
    ] {
        if let PerBoid::Each(values) = value {
            edit(List::Boid(values));
        }
    }
    for (value, square) in [
        (&mut gains.alpha, false),
        (&mut gains.beta, true),
        (&mut gains.gamma, false),
        (&mut gains.alpha_wall, false),
    ] {
        match value {
            PerPair::All(_) => {}
            PerPair::PerBoid(values) => edit(List::Boid(values)),
            PerPair::Each(rows) => edit(List::Rows { rows, square }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_scene_is_one_leader_with_table_1s_values_and_no_obstacles() {
        let scene = new_scene();
        assert_eq!(scene.scene.boids.len(), 1);
        assert!(scene.params.obstacles.is_empty());
        assert_eq!(scene.params.target, SimParams::default().target);
        scene.validate().expect("an empty world is valid");
    }

    #[test]
    fn resizing_places_new_boids_in_their_slots_and_keeps_every_list_the_flocks_size() {
        let table_1 = Scenario::default();
        let mut scenario = table_1.clone();
        scenario.params.gains.delta1 = PerBoid::Each((1..=10).map(f64::from).collect());
        scenario.params.gains.beta = PerPair::Each(vec![vec![0.01; 10]; 10]);
        let grown = resize(&scenario, 13);
        assert_eq!(grown.scene.boids.len(), 13);
        let valid = grown.validate().expect("grown in its slots, inside D(L)");
        // Each new boid starts on its ghost target, at rest.
        for i in 10..13 {
            let [a, b] = valid.model.offsets[i];
            let boid = grown.scene.boids[i];
            assert_eq!([boid.x, boid.y], [8.0 - a, 24.0 - b], "boid {}", i + 1);
            assert_eq!((boid.v, boid.omega), (0.0, 0.0));
        }
        let shrunk = resize(&grown, 4);
        assert_eq!(shrunk.scene.boids, table_1.scene.boids[..4]);
        let PerPair::Each(rows) = &shrunk.params.gains.beta else {
            panic!("β stays a table")
        };
        assert!(rows.len() == 4 && rows.iter().all(|row| row.len() == 4));
        shrunk.validate().expect("valid at 4");
    }

    #[test]
    fn shrinking_keeps_every_flocks_leader_wherever_it_is_numbered() {
        // The leader last, and a second flock led by its last boid.
        let mut scenario = Scenario::default();
        scenario.params.leader = 10;
        let with_flock = add_flock(&scenario, 2);
        assert_eq!(with_flock.params.flocks[0].leader, 11);
        let shrunk = resize(&with_flock, 3);
        assert_eq!(shrunk.scene.boids.len(), 3);
        assert_eq!(shrunk.params.flocks[0].boids, [3]);
        assert_eq!(
            (shrunk.params.leader, shrunk.params.flocks[0].leader),
            (2, 3)
        );
        shrunk.validate().expect("valid");
        // Two leaders cannot be shrunk below two boids.
        assert_eq!(resize(&with_flock, 1).scene.boids.len(), 2);
    }

    #[test]
    fn removing_a_boid_renumbers_the_leader_and_the_flocks() {
        let mut scenario = Scenario::default();
        scenario.params.leader = 5;
        let removed = remove_boid(&scenario, 1).expect("boid 2 is a follower");
        assert_eq!(removed.params.leader, 4);
        assert_eq!(removed.scene.boids.len(), 9);
        assert!(remove_boid(&removed, 3).is_none(), "the leader stays");
        removed.validate().expect("valid");
    }

    #[test]
    fn a_moved_slot_makes_the_formation_custom_with_the_others_in_force() {
        let scenario = Scenario::default();
        let valid = scenario.validate().unwrap();
        let moved = set_slot(&scenario, &valid.model.offsets, 3, [5.0, -1.5]);
        assert_eq!(moved.params.formation.preset, FormationPreset::Custom);
        let offsets = moved.validate().unwrap().model.offsets;
        for (i, offset) in offsets.iter().enumerate() {
            let expected = if i == 3 {
                [5.0, -1.5]
            } else {
                valid.model.offsets[i]
            };
            assert_eq!(*offset, expected, "boid {}", i + 1);
        }
    }

    #[test]
    fn a_new_flock_has_its_own_leader_target_and_slots_and_is_valid() {
        let scenario = Scenario::default();
        let edited = add_flock(&scenario, 4);
        assert_eq!(edited.scene.boids.len(), 15);
        let flock = &edited.params.flocks[0];
        assert_eq!(
            (flock.boids.clone(), flock.leader),
            ((11..=15).collect(), 11)
        );
        assert_eq!(flock.target.y, scenario.params.target.y - (24.0 - 6.0));
        let valid = edited.validate().expect("a valid second flock");
        assert_eq!(valid.model.flocks.len(), 2);
    }

    #[test]
    fn snapping_lands_on_the_half_grid_and_on_whole_multiples_of_15_degrees() {
        assert_eq!(snap_position([7.76, -2.24]), [8.0, -2.0]);
        assert_eq!(snap_position([-0.1, 0.26]), [0.0, 0.5]);
        assert_eq!(snap_heading(1.5), std::f64::consts::FRAC_PI_2);
        assert_eq!(snap_heading(0.1), 0.0);
        assert_eq!(snap_heading(-3.1), std::f64::consts::PI);
        assert_eq!(snap_heading(0.27), 15f64.to_radians());
    }
}
