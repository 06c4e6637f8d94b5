//! The trails: past positions of every boid, and the future a branch abandoned.

use glam::Vec2;
use std::collections::VecDeque;

use crate::runner::SimSnapshot;

/// Past positions of every boid with their times, a bounded ring buffer
/// each. A scrub back shows the points up to the state's time; when the run
/// branches there, the points after it become the abandoned future, drawn
/// faintly until cleared.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trails {
    capacity: usize,
    /// Points per boid for the flock recorded now, and the move that adds one
    /// (see [`TRAIL_POINT_BUDGET`]).
    per_boid: usize,
    step: f32,
    generation: u64,
    branch: u64,
    /// The time of the state shown (the trails end there).
    until_secs: f64,
    points: Vec<VecDeque<(f64, Vec2)>>,
    abandoned: Vec<Vec<Vec2>>,
}

/// Smallest move (world units) that adds a trail point, for a flock within
/// [`TRAIL_POINT_BUDGET`].
const TRAIL_STEP: f32 = 0.1;

/// Trail points of the whole flock: a flock of more than budget / capacity
/// boids keeps fewer points each, spaced wider so that a trail still reaches
/// as far back (every flock up to 62 boids keeps the full capacity; 1000
/// boids keep 256 points each, a point per 1.6 units). Drawing 1000 trails of
/// 4096 points cost 50 ms a frame on lavapipe at t = 36 s, and grew with t.
pub const TRAIL_POINT_BUDGET: usize = 256_000;

/// (points per boid, the step between them) for `boids` within the budget.
fn trail_shape(capacity: usize, boids: usize) -> (usize, f32) {
    let capacity = capacity.max(2);
    let per_boid = (TRAIL_POINT_BUDGET / boids.max(1)).clamp(2, capacity);
    (per_boid, TRAIL_STEP * capacity as f32 / per_boid as f32)
}

impl Trails {
    /// Trails keeping at most `capacity` points per boid.
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(2);
        Self {
            capacity,
            per_boid: capacity,
            step: TRAIL_STEP,
            ..Self::default()
        }
    }

    /// Adds the snapshot's positions (starting over after a reset or load;
    /// keeping what lies ahead of a scrubbed state; splitting it off as the
    /// abandoned future when the run branches).
    pub fn record(&mut self, snapshot: &SimSnapshot) {
        if snapshot.frame.generation != self.generation
            || self.points.len() != snapshot.frame.boids.len()
        {
            self.generation = snapshot.frame.generation;
            self.branch = snapshot.status.branch;
            (self.per_boid, self.step) = trail_shape(self.capacity, snapshot.frame.boids.len());
            self.points = vec![VecDeque::with_capacity(self.per_boid); snapshot.frame.boids.len()];
            self.abandoned.clear();
        }
        let t = snapshot.frame.sim_time_secs;
        if snapshot.status.branch != self.branch {
            self.branch = snapshot.status.branch;
            let cut = snapshot.status.branch_time_secs;
            self.abandoned = self
                .points
                .iter_mut()
                .map(|trail| {
                    let keep = trail.partition_point(|(time, _)| *time <= cut);
                    trail.drain(keep..).map(|(_, point)| point).collect()
                })
                .collect();
        }
        self.until_secs = t;
        for (trail, boid) in self.points.iter_mut().zip(&snapshot.frame.boids) {
            let point = Vec2::new(boid.state.x as f32, boid.state.y as f32);
            if !point.is_finite() {
                continue;
            }
            let Some(&(last_time, last)) = trail.back() else {
                trail.push_back((t, point));
                continue;
            };
            if t > last_time && last.distance(point) >= self.step {
                if trail.len() == self.per_boid {
                    trail.pop_front();
                }
                trail.push_back((t, point));
            }
        }
    }

    /// These trails as the past of `snapshot`'s run, a run that starts from
    /// the state they end at (a recording from mid-run, whose clock starts at
    /// 0): their times are shifted so they end at its time, the abandoned
    /// futures and what lies ahead are left behind.
    pub fn continued_from(&self, snapshot: &SimSnapshot) -> Self {
        let shift = snapshot.frame.sim_time_secs - self.until_secs;
        let until = self.until_secs;
        let points = self
            .points
            .iter()
            .map(|trail| {
                trail
                    .iter()
                    .filter(|(time, _)| *time <= until)
                    .map(|&(time, point)| (time + shift, point))
                    .collect()
            })
            .collect();
        Self {
            generation: snapshot.frame.generation,
            branch: snapshot.status.branch,
            until_secs: snapshot.frame.sim_time_secs,
            points,
            abandoned: Vec::new(),
            ..self.clone()
        }
    }

    /// The points of boid `index` up to the state shown, oldest first.
    pub fn points(&self, index: usize) -> impl Iterator<Item = &Vec2> {
        let until = self.until_secs;
        self.points
            .get(index)
            .into_iter()
            .flatten()
            .take_while(move |(time, _)| *time <= until)
            .map(|(_, point)| point)
    }

    /// The points recorded past the state shown (a scrub back), oldest first.
    pub fn ahead(&self, index: usize) -> impl Iterator<Item = &Vec2> {
        let until = self.until_secs;
        self.points
            .get(index)
            .into_iter()
            .flatten()
            .skip_while(move |(time, _)| *time <= until)
            .map(|(_, point)| point)
    }

    /// The abandoned future of boid `index` (the run branched before it).
    pub fn abandoned(&self, index: usize) -> &[Vec2] {
        self.abandoned.get(index).map_or(&[], Vec::as_slice)
    }

    /// Whether an abandoned future is drawn.
    pub fn has_abandoned(&self) -> bool {
        self.abandoned.iter().any(|path| !path.is_empty())
    }

    /// Stops drawing the abandoned future.
    pub fn clear_abandoned(&mut self) {
        self.abandoned.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_large_flock_keeps_fewer_trail_points_each_spaced_wider() {
        assert_eq!(trail_shape(4096, 10), (4096, TRAIL_STEP));
        assert_eq!(trail_shape(4096, 62), (4096, TRAIL_STEP));
        let (per_boid, step) = trail_shape(4096, 1000);
        assert_eq!(per_boid, 256);
        assert!((step - 1.6).abs() < 1e-6, "{step}");
        // As far back either way: points × step is the same.
        assert!((per_boid as f32 * step - 4096.0 * TRAIL_STEP).abs() < 1e-3);
    }
}
