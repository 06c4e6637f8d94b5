//! Running metrics of a run: clearances, speed extremes, monotonicity of L,
//! formation error, convergence and which way each boid passed the obstacles.
//!
//! How it works: [`Metrics::observe`] is called at the initial state and after
//! every accepted step with the evaluation the integrator already made there,
//! so it costs O(n + m) per step (the pair minimum comes out of the pair loop).
//! Passages: the obstacles' mean x is the crossing line; the first time a boid
//! crosses it left to right, its y (interpolated between the two steps) is
//! compared with the obstacle centres: above all of them, below all of them,
//! or between (through the gap).
//!
//! Moments ([`Moments`]), the rules the timeline, the prediction and the
//! `simulate` summary share: the formation has *formed* the first time its
//! error falls below [`FORMATION_TOLERANCE`]; the flock has *split* when the
//! boids that crossed the obstacles' line did so on two sides (the moment is
//! the first crossing); it has *passed* when the last boid crossed; it has
//! *rejoined* at the first time after the split and the passage at which the
//! formation error is below the tolerance again; the leader has *arrived* the
//! first time it is within its target radius; the flock has *converged* from
//! `converged_since` on.

use serde::{Deserialize, Serialize};

use crate::sim::model::Model;
use crate::sim::potential::Workspace;
use crate::sim::state::{BOID_DIM, OMEGA, V, X, Y};

/// Speeds under this count as stopped for [`Metrics::converged_since`] (1/s).
pub const REST_SPEED: f64 = 1e-3;

/// Formation error (length units) under which the formation counts as formed
/// or rejoined: a third of Table 1's slot spacing.
pub const FORMATION_TOLERANCE: f64 = 1.0;

/// When the run's notable moments happened (s), each once; see the module doc.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    /// The formation error first fell below [`FORMATION_TOLERANCE`].
    pub formed_at: Option<f64>,
    /// The first boid crossed the obstacles' line, and the crossings went two ways.
    pub split_at: Option<f64>,
    /// The last boid crossed the obstacles' line.
    pub passed_at: Option<f64>,
    /// After the split and the passage, the formation error fell below the tolerance.
    pub rejoined_at: Option<f64>,
    /// The leader first came within its target radius.
    pub arrived_at: Option<f64>,
}
/// How a boid passed the obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PassageSide {
    /// Above (larger y than) every obstacle centre.
    Above,
    /// Below every obstacle centre.
    Below,
    /// Between the obstacles.
    Gap,
    /// Has not crossed the obstacles' line.
    DidNotPass,
}

/// One boid's passage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Passage {
    /// The boid, 1-based.
    pub boid: usize,
    /// Which way it went.
    pub side: PassageSide,
    /// When it crossed the obstacles' line (s), if it did.
    pub time_secs: Option<f64>,
    /// Its y there, if it crossed.
    pub y: Option<f64>,
}

/// Running metrics over accepted steps (serialisable whole, for checkpoints;
/// the infinite and undefined values go as strings).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// min over time of centre distance − (ro_k + r_v) (∞ without obstacles).
    #[serde(with = "crate::sim::state::any_f64")]
    pub min_obstacle_clearance: f64,
    /// Smallest distance to a wall's segment − (h + r_v) so far (∞ without walls).
    #[serde(with = "crate::sim::state::any_f64")]
    pub min_wall_clearance: f64,
    /// min over time of distance − 2 r_v (∞ with one boid).
    #[serde(with = "crate::sim::state::any_f64")]
    pub min_boid_clearance: f64,
    /// max over time of |v_i|.
    pub max_abs_v: f64,
    /// max over time of |ω_i|.
    pub max_abs_omega: f64,
    /// Largest rise of L between consecutive accepted steps (0 if it never rose).
    pub max_l_increase: f64,
    /// Largest ∂L/∂t seen, the moving obstacles' share of dL/dt (0 when none moves).
    pub max_l_rate_from_motion: f64,
    /// Start of the current stretch in which the flock is converged, if any.
    pub converged_since: Option<f64>,
    /// Current formation error: max over followers of the distance to the ghost target.
    pub formation_error: f64,
    /// Current distance of the leader from its target centre (the farthest leader with several flocks).
    pub leader_distance: f64,
    /// Current L.
    #[serde(with = "crate::sim::state::any_f64")]
    pub lyapunov: f64,
    /// Per-boid passages (empty without obstacles).
    pub passages: Vec<Passage>,
    /// The run's moments so far.
    pub moments: Moments,
    previous_x: Vec<f64>,
    previous_y: Vec<f64>,
    previous_time_secs: f64,
    started: bool,
}

impl Metrics {
    /// Empty metrics for a model.
    pub fn new(model: &Model) -> Self {
        let n = model.boid_count;
        let passages = if model.fixed_obstacles().next().is_none() {
            Vec::new()
        } else {
            (0..n)
                .map(|i| Passage {
                    boid: i + 1,
                    side: PassageSide::DidNotPass,
                    time_secs: None,
                    y: None,
                })
                .collect()
        };
        Self {
            min_obstacle_clearance: f64::INFINITY,
            min_wall_clearance: f64::INFINITY,
            min_boid_clearance: f64::INFINITY,
            max_abs_v: 0.0,
            max_abs_omega: 0.0,
            max_l_increase: 0.0,
            max_l_rate_from_motion: 0.0,
            converged_since: None,
            formation_error: 0.0,
            leader_distance: 0.0,
            lyapunov: f64::NAN,
            passages,
            moments: Moments::default(),
            previous_x: Vec::new(),
            previous_y: Vec::new(),
            previous_time_secs: 0.0,
            started: false,
        }
    }

    /// Bytes these metrics hold (for history budgets).
    pub fn size_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.passages.len() * std::mem::size_of::<Passage>()
            + (self.previous_x.len() + self.previous_y.len()) * std::mem::size_of::<f64>()
    }

    /// Folds in the accepted state at `time_secs`, whose evaluation is `ws`.
    pub fn observe(&mut self, model: &Model, state: &[f64], ws: &Workspace, time_secs: f64) {
        let n = model.boid_count;
        if self.started && ws.lyapunov > self.lyapunov {
            self.max_l_increase = self.max_l_increase.max(ws.lyapunov - self.lyapunov);
        }
        self.lyapunov = ws.lyapunov;
        self.max_l_rate_from_motion = self.max_l_rate_from_motion.max(ws.f_tau);
        self.min_obstacle_clearance = self.min_obstacle_clearance.min(ws.min_obstacle_clearance);
        self.min_wall_clearance = self.min_wall_clearance.min(ws.min_wall_clearance);
        if ws.min_pair_v.is_finite() {
            let two_rv = 2.0 * model.protective_radius;
            let distance = (2.0 * ws.min_pair_v + two_rv * two_rv).sqrt();
            self.min_boid_clearance = self.min_boid_clearance.min(distance - two_rv);
        }
        let mut formation_error: f64 = 0.0;
        let mut max_speed: f64 = 0.0;
        let mut max_turn: f64 = 0.0;
        let mut leader_distance: f64 = 0.0;
        // Every flock's leader within its own target's radius.
        let mut leaders_arrived = true;
        for i in 0..n {
            let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
            max_speed = max_speed.max(s[V].abs());
            max_turn = max_turn.max(s[OMEGA].abs());
            let distance = (s[X] - ws.target_x[i]).hypot(s[Y] - ws.target_y[i]);
            if model.is_leader(i) {
                leader_distance = leader_distance.max(distance);
                leaders_arrived &= distance < model.head_of(i).target_radius;
            } else {
                formation_error = formation_error.max(distance);
            }
        }
        self.leader_distance = leader_distance;
        self.formation_error = formation_error;
        self.max_abs_v = self.max_abs_v.max(max_speed);
        self.max_abs_omega = self.max_abs_omega.max(max_turn);
        let converged = leaders_arrived
            && formation_error < model.target_radius
            && max_speed < REST_SPEED
            && max_turn < REST_SPEED;
        self.converged_since = match (converged, self.converged_since) {
            (true, Some(since)) => Some(since),
            (true, None) => Some(time_secs),
            (false, _) => None,
        };

        if !self.passages.is_empty() {
            // The passage line is the fixed disks' (a moving disk is not a gate).
            let fixed: Vec<[f64; 3]> = model.fixed_obstacles().collect();
            let line_x = fixed.iter().map(|o| o[0]).sum::<f64>() / fixed.len() as f64;
            let top = fixed.iter().map(|o| o[1]).fold(f64::NEG_INFINITY, f64::max);
            let bottom = fixed.iter().map(|o| o[1]).fold(f64::INFINITY, f64::min);
            if self.started && self.previous_x.len() == n {
                for (i, passage) in self.passages.iter_mut().enumerate() {
                    let (x0, y0) = (self.previous_x[i], self.previous_y[i]);
                    let (x1, y1) = (state[BOID_DIM * i + X], state[BOID_DIM * i + Y]);
                    if passage.side == PassageSide::DidNotPass && x0 < line_x && x1 >= line_x {
                        let fraction = (line_x - x0) / (x1 - x0);
                        let y = y0 + fraction * (y1 - y0);
                        passage.side = if y > top {
                            PassageSide::Above
                        } else if y < bottom {
                            PassageSide::Below
                        } else {
                            PassageSide::Gap
                        };
                        passage.y = Some(y);
                        passage.time_secs = Some(
                            self.previous_time_secs
                                + fraction * (time_secs - self.previous_time_secs),
                        );
                    }
                }
            }
            self.previous_x.clear();
            self.previous_y.clear();
            for i in 0..n {
                self.previous_x.push(state[BOID_DIM * i + X]);
                self.previous_y.push(state[BOID_DIM * i + Y]);
            }
        }
        self.previous_time_secs = time_secs;
        self.started = true;
        self.note_moments(model, time_secs);
    }

    /// Updates [`Self::moments`] after an observation at `time_secs`.
    fn note_moments(&mut self, model: &Model, time_secs: f64) {
        let moments = &mut self.moments;
        if moments.formed_at.is_none() && self.formation_error < FORMATION_TOLERANCE {
            moments.formed_at = Some(time_secs);
        }
        if moments.arrived_at.is_none() && self.leader_distance < model.target_radius {
            // (With several flocks: the farthest leader within flock 1's radius.)
            moments.arrived_at = Some(time_secs);
        }
        let crossed: Vec<&Passage> = self
            .passages
            .iter()
            .filter(|p| p.side != PassageSide::DidNotPass)
            .collect();
        if moments.split_at.is_none() && crossed.iter().any(|p| p.side != crossed[0].side) {
            moments.split_at = crossed.iter().filter_map(|p| p.time_secs).reduce(f64::min);
        }
        if moments.passed_at.is_none()
            && !self.passages.is_empty()
            && crossed.len() == self.passages.len()
        {
            moments.passed_at = crossed.iter().filter_map(|p| p.time_secs).reduce(f64::max);
        }
        if moments.rejoined_at.is_none()
            && moments.split_at.is_some()
            && moments.passed_at.is_some()
            && self.formation_error < FORMATION_TOLERANCE
        {
            moments.rejoined_at = Some(time_secs);
        }
    }
}
