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

use serde::Serialize;

use crate::sim::model::Model;
use crate::sim::potential::Workspace;
use crate::sim::state::{BOID_DIM, OMEGA, V, X, Y};

/// Speeds under this count as stopped for [`Metrics::converged_since`] (1/s).
pub const REST_SPEED: f64 = 1e-3;

/// How a boid passed the obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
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

/// Running metrics over accepted steps.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// min over time of centre distance − (ro_k + r_v) (∞ without obstacles).
    pub min_obstacle_clearance: f64,
    /// min over time of distance − 2 r_v (∞ with one boid).
    pub min_boid_clearance: f64,
    /// max over time of |v_i|.
    pub max_abs_v: f64,
    /// max over time of |ω_i|.
    pub max_abs_omega: f64,
    /// Largest rise of L between consecutive accepted steps (0 if it never rose).
    pub max_l_increase: f64,
    /// Start of the current stretch in which the flock is converged, if any.
    pub converged_since: Option<f64>,
    /// Current formation error: max over followers of the distance to the ghost target.
    pub formation_error: f64,
    /// Current distance of the leader from its target centre.
    pub leader_distance: f64,
    /// Current L.
    pub lyapunov: f64,
    /// Per-boid passages (empty without obstacles).
    pub passages: Vec<Passage>,
    #[serde(skip)]
    previous_x: Vec<f64>,
    #[serde(skip)]
    previous_y: Vec<f64>,
    #[serde(skip)]
    previous_time_secs: f64,
    #[serde(skip)]
    started: bool,
}

impl Metrics {
    /// Empty metrics for a model.
    pub fn new(model: &Model) -> Self {
        let n = model.boid_count;
        let passages = if model.obstacle_count() == 0 {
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
            min_boid_clearance: f64::INFINITY,
            max_abs_v: 0.0,
            max_abs_omega: 0.0,
            max_l_increase: 0.0,
            converged_since: None,
            formation_error: 0.0,
            leader_distance: 0.0,
            lyapunov: f64::NAN,
            passages,
            previous_x: Vec::new(),
            previous_y: Vec::new(),
            previous_time_secs: 0.0,
            started: false,
        }
    }

    /// Folds in the accepted state at `time_secs`, whose evaluation is `ws`.
    pub fn observe(&mut self, model: &Model, state: &[f64], ws: &Workspace, time_secs: f64) {
        let n = model.boid_count;
        if self.started && ws.lyapunov > self.lyapunov {
            self.max_l_increase = self.max_l_increase.max(ws.lyapunov - self.lyapunov);
        }
        self.lyapunov = ws.lyapunov;
        self.min_obstacle_clearance = self.min_obstacle_clearance.min(ws.min_obstacle_clearance);
        if ws.min_pair_v.is_finite() {
            let two_rv = 2.0 * model.protective_radius;
            let distance = (2.0 * ws.min_pair_v + two_rv * two_rv).sqrt();
            self.min_boid_clearance = self.min_boid_clearance.min(distance - two_rv);
        }
        let mut formation_error: f64 = 0.0;
        let mut max_speed: f64 = 0.0;
        let mut max_turn: f64 = 0.0;
        for i in 0..n {
            let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
            max_speed = max_speed.max(s[V].abs());
            max_turn = max_turn.max(s[OMEGA].abs());
            let distance = (s[X] - ws.target_x[i]).hypot(s[Y] - ws.target_y[i]);
            if i == 0 {
                self.leader_distance = distance;
            } else {
                formation_error = formation_error.max(distance);
            }
        }
        self.formation_error = formation_error;
        self.max_abs_v = self.max_abs_v.max(max_speed);
        self.max_abs_omega = self.max_abs_omega.max(max_turn);
        let converged = self.leader_distance < model.target_radius
            && formation_error < model.target_radius
            && max_speed < REST_SPEED
            && max_turn < REST_SPEED;
        self.converged_since = match (converged, self.converged_since) {
            (true, Some(since)) => Some(since),
            (true, None) => Some(time_secs),
            (false, _) => None,
        };

        if !self.passages.is_empty() {
            let m = model.obstacle_count() as f64;
            let line_x = model.obstacles.iter().map(|o| o[0]).sum::<f64>() / m;
            let top = model
                .obstacles
                .iter()
                .map(|o| o[1])
                .fold(f64::NEG_INFINITY, f64::max);
            let bottom = model
                .obstacles
                .iter()
                .map(|o| o[1])
                .fold(f64::INFINITY, f64::min);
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
    }
}
