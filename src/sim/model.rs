//! The validated, dense form of a scenario's parameters, and the domain of L.
//!
//! How it works: [`SimParams::validate`] expands every gain to its full table
//! (n × m for α, n × n for β, n × 2 for γ), resolves the formation preset to
//! offsets, and precomputes r_v, ω_max = v_max/ρ_min and each obstacle's
//! avoidance ring ro_k + r_v. [`Model::check_domain`] tests a state against the
//! domain D(L) of the paper's eq. (4.3): every W_ik, V_ij, U_i1, U_i2 > 0.

use std::fmt;

use crate::sim::params::{
    Attraction, Method, RTOL_RANGE, SimParams, require_all_positive, require_finite,
    require_non_negative, require_positive,
};
use crate::sim::problem::{Problem, Problems};
use crate::sim::state::{BOID_DIM, OMEGA, V, X, Y};

/// Boid-avoidance gains β_ij.
#[derive(Clone, Debug, PartialEq)]
pub enum BetaTable {
    /// One value for every ordered pair (the fast path of the pair loop).
    Uniform(f64),
    /// Row-major n × n table and its transpose (the pair loop reads β_ij and β_ji by rows).
    Dense {
        /// β_ij at `i * n + j`.
        rows: Vec<f64>,
        /// β_ji at `i * n + j`.
        transposed: Vec<f64>,
    },
}

impl BetaTable {
    /// β_ij.
    pub fn get(&self, boid_count: usize, i: usize, j: usize) -> f64 {
        match self {
            Self::Uniform(beta) => *beta,
            Self::Dense { rows, .. } => rows.get(i * boid_count + j).copied().unwrap_or(f64::NAN),
        }
    }
}

/// Dense, validated model parameters (0-based boid indices; boid 0 is the leader).
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The attraction form.
    pub attraction: Attraction,
    /// Number of boids n ≥ 1.
    pub boid_count: usize,
    /// Axle distance l_1 (length units).
    pub l1: f64,
    /// Axle length l_2 (length units).
    pub l2: f64,
    /// Protective radius r_v (length units).
    pub protective_radius: f64,
    /// Maximum speed v_max (length units / s).
    pub v_max: f64,
    /// Maximum turn rate ω_max = v_max / ρ_min (rad / s).
    pub omega_max: f64,
    /// The leader's target centre (t_11, t_12).
    pub target: [f64; 2],
    /// The leader's target radius rt_1.
    pub target_radius: f64,
    /// Final orientations t_i3 (radians), one per boid.
    pub final_theta: Vec<f64>,
    /// Ghost-target offsets (a_i, b_i), one per boid; entry 0 is unused.
    pub offsets: Vec<[f64; 2]>,
    /// Obstacles as (o_k1, o_k2, ro_k).
    pub obstacles: Vec<[f64; 3]>,
    /// Avoidance-ring radius ro_k + r_v of each obstacle.
    pub obstacle_rings: Vec<f64>,
    /// α_ik at `i * m + k`.
    pub alpha: Vec<f64>,
    /// β_ij.
    pub beta: BetaTable,
    /// (γ_i1, γ_i2) per boid.
    pub gamma: Vec<[f64; 2]>,
    /// δ_i1 per boid.
    pub delta1: Vec<f64>,
    /// δ_i2 per boid.
    pub delta2: Vec<f64>,
    /// Integration method, `auto` resolved.
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step (s).
    pub max_step_secs: f64,
}

impl SimParams {
    /// Validates these parameters for `boid_count` boids and expands them.
    ///
    /// Keys in the problems are relative to the `[params]` table.
    pub fn validate(&self, boid_count: usize) -> Result<Model, Problems> {
        let mut problems = Problems::default();
        let n = boid_count;
        if n == 0 {
            problems.push(Problem::new(
                "boids",
                "is empty; a flock needs at least one boid (the leader)",
            ));
        }
        let body = &self.body;
        require_positive("body.l1", body.l1, "the axle distance l1", &mut problems);
        require_positive("body.l2", body.l2, "the axle length l2", &mut problems);
        require_non_negative(
            "body.epsilon1",
            body.epsilon1,
            "the clearance ε1",
            &mut problems,
        );
        require_non_negative(
            "body.epsilon2",
            body.epsilon2,
            "the clearance ε2",
            &mut problems,
        );
        require_positive(
            "limits.v_max",
            self.limits.v_max,
            "the maximum speed v_max",
            &mut problems,
        );
        require_positive(
            "limits.rho_min",
            self.limits.rho_min,
            "the minimum turning radius ρ_min",
            &mut problems,
        );
        require_finite("target.x", self.target.x, &mut problems);
        require_finite("target.y", self.target.y, &mut problems);
        require_positive(
            "target.radius",
            self.target.radius,
            "the target radius rt1",
            &mut problems,
        );

        let final_theta = self.final_theta.expand("final_theta", n, &mut problems);
        if !problems.mentions("final_theta") {
            for (index, theta) in final_theta.iter().enumerate() {
                if !theta.is_finite() {
                    problems.push(Problem::new(
                        "final_theta",
                        format!(
                            "is {theta} for boid {}; it must be finite (radians)",
                            index + 1
                        ),
                    ));
                }
            }
        }

        let offsets = match self.formation.offsets(n) {
            Ok(offsets) => offsets,
            Err(formation_problems) => {
                problems
                    .0
                    .extend(formation_problems.prefixed("formation.").0);
                vec![[0.0, 0.0]; n]
            }
        };

        let protective_radius = body.protective_radius();
        let mut obstacles = Vec::with_capacity(self.obstacles.len());
        for (index, obstacle) in self.obstacles.iter().enumerate() {
            let key = format!("obstacles[{index}]");
            require_finite(&format!("{key}.x"), obstacle.x, &mut problems);
            require_finite(&format!("{key}.y"), obstacle.y, &mut problems);
            require_positive(
                &format!("{key}.radius"),
                obstacle.radius,
                &format!("the radius of obstacle {}", index + 1),
                &mut problems,
            );
            obstacles.push([obstacle.x, obstacle.y, obstacle.radius]);
        }
        let m = obstacles.len();
        let obstacle_rings = obstacles.iter().map(|o| o[2] + protective_radius).collect();

        let gains = &self.gains;
        let alpha = gains
            .alpha
            .expand("gains.alpha", n, m, "one per obstacle", &mut problems);
        require_all_positive(
            "gains.alpha",
            &alpha,
            m,
            "α (obstacle avoidance)",
            &mut problems,
        );
        let beta_dense = gains.beta.expand(
            "gains.beta",
            n,
            n,
            "one per boid; the diagonal is ignored",
            &mut problems,
        );
        let beta_off_diagonal: Vec<f64> = beta_dense
            .iter()
            .enumerate()
            .map(|(index, &value)| {
                if index / n.max(1) == index % n.max(1) {
                    1.0
                } else {
                    value
                }
            })
            .collect();
        require_all_positive(
            "gains.beta",
            &beta_off_diagonal,
            n,
            "β (boid avoidance)",
            &mut problems,
        );
        let beta = match gains.beta.uniform() {
            Some(value) => BetaTable::Uniform(value),
            None => {
                let mut transposed = vec![0.0; n * n];
                for i in 0..n {
                    for j in 0..n {
                        if let (Some(slot), Some(value)) =
                            (transposed.get_mut(j * n + i), beta_dense.get(i * n + j))
                        {
                            *slot = *value;
                        }
                    }
                }
                BetaTable::Dense {
                    rows: beta_dense,
                    transposed,
                }
            }
        };
        let gamma_flat =
            gains
                .gamma
                .expand("gains.gamma", n, 2, "one for v, one for ω", &mut problems);
        require_all_positive(
            "gains.gamma",
            &gamma_flat,
            2,
            "γ (speed-limit avoidance)",
            &mut problems,
        );
        let gamma = gamma_flat
            .chunks_exact(2)
            .map(|pair| [pair[0], pair[1]])
            .collect();
        let delta1 = gains.delta1.expand("gains.delta1", n, &mut problems);
        require_all_positive(
            "gains.delta1",
            &delta1,
            1,
            "δ1 (convergence)",
            &mut problems,
        );
        let delta2 = gains.delta2.expand("gains.delta2", n, &mut problems);
        require_all_positive(
            "gains.delta2",
            &delta2,
            1,
            "δ2 (convergence)",
            &mut problems,
        );

        let integrator = &self.integrator;
        if !(integrator.rtol.is_finite() && RTOL_RANGE.contains(&integrator.rtol)) {
            problems.push(Problem::new(
                "integrator.rtol",
                format!(
                    "is {}; the relative tolerance must lie in [{:e}, {}]",
                    integrator.rtol,
                    RTOL_RANGE.start(),
                    RTOL_RANGE.end()
                ),
            ));
        }
        require_positive(
            "integrator.atol",
            integrator.atol,
            "the absolute tolerance",
            &mut problems,
        );
        require_positive(
            "integrator.max_step_secs",
            integrator.max_step_secs,
            "the largest step",
            &mut problems,
        );
        let method = match (integrator.method, self.attraction) {
            (Method::Auto, Attraction::Log) => Method::Rosenbrock,
            (Method::Auto, Attraction::Quadratic) => Method::Dopri5,
            (method, _) => method,
        };

        problems.into_result(Model {
            attraction: self.attraction,
            boid_count: n,
            l1: body.l1,
            l2: body.l2,
            protective_radius,
            v_max: self.limits.v_max,
            omega_max: self.limits.v_max / self.limits.rho_min,
            target: [self.target.x, self.target.y],
            target_radius: self.target.radius,
            final_theta,
            offsets,
            obstacles,
            obstacle_rings,
            alpha,
            beta,
            gamma,
            delta1,
            delta2,
            method,
            rtol: integrator.rtol,
            atol: integrator.atol,
            max_step_secs: integrator.max_step_secs,
        })
    }
}

// ---------------------------------------------------------------------------

/// Which barrier of D(L) a state reaches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Barrier {
    /// W_ik ≤ 0: inside the avoidance ring of obstacle k (0-based).
    Obstacle(usize),
    /// V_ij ≤ 0: the protective circles of boid i and boid j (0-based) overlap.
    Boid(usize),
    /// U_i1 ≤ 0: |v_i| ≥ v_max.
    Speed,
    /// U_i2 ≤ 0: |ω_i| ≥ ω_max.
    TurnRate,
    /// A state component is not a finite number.
    NotFinite,
}

/// A state outside the domain of L: which boid, which barrier, and the numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DomainViolation {
    /// The boid (0-based; messages print it 1-based).
    pub boid: usize,
    /// The barrier function that is ≤ 0.
    pub barrier: Barrier,
    /// The barrier function's value (W, V or U; ≤ 0).
    pub value: f64,
    /// The quantity compared (a distance, |v| or |ω|).
    pub actual: f64,
    /// Its limit (a ring radius, 2 r_v, v_max or ω_max).
    pub limit: f64,
}

impl fmt::Display for DomainViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let boid = self.boid + 1;
        match self.barrier {
            Barrier::Obstacle(k) => write!(
                f,
                "boid {boid} is inside the avoidance ring of obstacle {}: W_{boid},{} = {:.6} ≤ 0 (centre distance {:.4} < ro + r_v = {:.4})",
                k + 1,
                k + 1,
                self.value,
                self.actual,
                self.limit
            ),
            Barrier::Boid(j) => write!(
                f,
                "boids {boid} and {} overlap: V_{boid},{} = {:.6} ≤ 0 (distance {:.4} < 2 r_v = {:.4})",
                j + 1,
                j + 1,
                self.value,
                self.actual,
                self.limit
            ),
            Barrier::Speed => write!(
                f,
                "boid {boid} is at or over the speed limit: U_{boid},1 = {:.6} ≤ 0 (|v| = {:.4} ≥ v_max = {:.4})",
                self.value, self.actual, self.limit
            ),
            Barrier::TurnRate => write!(
                f,
                "boid {boid} is at or over the turn-rate limit: U_{boid},2 = {:.6} ≤ 0 (|ω| = {:.4} ≥ ω_max = v_max/ρ_min = {:.4})",
                self.value, self.actual, self.limit
            ),
            Barrier::NotFinite => write!(
                f,
                "boid {boid} has a state component that is not a finite number"
            ),
        }
    }
}

impl std::error::Error for DomainViolation {}

impl DomainViolation {
    /// Describes a barrier that is close to 0 but still positive.
    pub fn describe_approach(&self) -> String {
        let boid = self.boid + 1;
        match self.barrier {
            Barrier::Obstacle(k) => format!(
                "boid {boid} is at the avoidance ring of obstacle {}: W_{boid},{} = {:.3e} (centre distance {:.6} vs ro + r_v = {:.6})",
                k + 1,
                k + 1,
                self.value,
                self.actual,
                self.limit
            ),
            Barrier::Boid(j) => format!(
                "boids {boid} and {} touch: V_{boid},{} = {:.3e} (distance {:.6} vs 2 r_v = {:.6})",
                j + 1,
                j + 1,
                self.value,
                self.actual,
                self.limit
            ),
            Barrier::Speed => format!(
                "boid {boid} is at the speed limit: U_{boid},1 = {:.3e} (|v| = {:.6} vs v_max = {:.6})",
                self.value, self.actual, self.limit
            ),
            Barrier::TurnRate => format!(
                "boid {boid} is at the turn-rate limit: U_{boid},2 = {:.3e} (|ω| = {:.6} vs ω_max = {:.6})",
                self.value, self.actual, self.limit
            ),
            Barrier::NotFinite => {
                format!("boid {boid} has a state component that is not a finite number")
            }
        }
    }

    /// How to get back inside the domain, for messages.
    pub fn fix(&self) -> String {
        match self.barrier {
            Barrier::Obstacle(k) => format!(
                "move boid {} or obstacle {} so that their centres are more than {:.4} apart (obstacle radius + r_v)",
                self.boid + 1,
                k + 1,
                self.limit
            ),
            Barrier::Boid(j) => format!(
                "move boids {} and {} more than 2 r_v = {:.4} apart",
                self.boid + 1,
                j + 1,
                self.limit
            ),
            Barrier::Speed => format!(
                "give boid {} a |v| below v_max = {}",
                self.boid + 1,
                self.limit
            ),
            Barrier::TurnRate => format!(
                "give boid {} an |ω| below ω_max = v_max/ρ_min = {:.4}",
                self.boid + 1,
                self.limit
            ),
            Barrier::NotFinite => format!("give boid {} finite numbers", self.boid + 1),
        }
    }
}

impl Model {
    /// Number of obstacles m.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    /// Length of the state vector, 5 n.
    pub fn state_len(&self) -> usize {
        BOID_DIM * self.boid_count
    }

    /// The target (ghost target for followers) of boid `i` given the leader's position.
    pub fn target_of(&self, i: usize, leader: [f64; 2]) -> [f64; 2] {
        if i == 0 {
            self.target
        } else {
            let offset = self.offsets.get(i).copied().unwrap_or([0.0, 0.0]);
            [leader[0] - offset[0], leader[1] - offset[1]]
        }
    }

    /// Checks that `state` lies in D(L); reports the first barrier that is ≤ 0.
    pub fn check_domain(&self, state: &[f64]) -> Result<(), DomainViolation> {
        match self.domain_violations(state).first() {
            Some(violation) => Err(*violation),
            None => Ok(()),
        }
    }

    /// The barrier function (W, V or U) with the smallest value at `state`.
    pub fn nearest_barrier(&self, state: &[f64]) -> Option<DomainViolation> {
        self.barriers(state)
            .into_iter()
            .filter(|barrier| barrier.barrier != Barrier::NotFinite)
            .min_by(|a, b| a.value.total_cmp(&b.value))
    }

    /// Every barrier of D(L) that is ≤ 0 at `state` (empty inside the domain).
    pub fn domain_violations(&self, state: &[f64]) -> Vec<DomainViolation> {
        self.barriers(state)
            .into_iter()
            .filter(|barrier| barrier.barrier == Barrier::NotFinite || barrier.value <= 0.0)
            .collect()
    }

    /// Every barrier function of D(L) at `state`: U_i1, U_i2, W_ik and V_ij
    /// (i < j) with what they compare, boid by boid; a boid with a component
    /// that is not finite gives one `NotFinite` entry instead.
    fn barriers(&self, state: &[f64]) -> Vec<DomainViolation> {
        let n = self.boid_count;
        let block = |i: usize| {
            state
                .get(BOID_DIM * i..BOID_DIM * (i + 1))
                .filter(|s| s.iter().all(|value| value.is_finite()))
        };
        let mut barriers = Vec::new();
        let two_rv = 2.0 * self.protective_radius;
        for i in 0..n {
            let Some(s) = block(i) else {
                barriers.push(DomainViolation {
                    boid: i,
                    barrier: Barrier::NotFinite,
                    value: f64::NAN,
                    actual: f64::NAN,
                    limit: f64::NAN,
                });
                continue;
            };
            barriers.push(DomainViolation {
                boid: i,
                barrier: Barrier::Speed,
                value: 0.5 * (self.v_max * self.v_max - s[V] * s[V]),
                actual: s[V].abs(),
                limit: self.v_max,
            });
            barriers.push(DomainViolation {
                boid: i,
                barrier: Barrier::TurnRate,
                value: 0.5 * (self.omega_max * self.omega_max - s[OMEGA] * s[OMEGA]),
                actual: s[OMEGA].abs(),
                limit: self.omega_max,
            });
            for (k, (obstacle, ring)) in self.obstacles.iter().zip(&self.obstacle_rings).enumerate()
            {
                let distance = (s[X] - obstacle[0]).hypot(s[Y] - obstacle[1]);
                barriers.push(DomainViolation {
                    boid: i,
                    barrier: Barrier::Obstacle(k),
                    value: 0.5 * (distance * distance - ring * ring),
                    actual: distance,
                    limit: *ring,
                });
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let (Some(a), Some(b)) = (block(i), block(j)) else {
                    continue;
                };
                let distance = (a[X] - b[X]).hypot(a[Y] - b[Y]);
                barriers.push(DomainViolation {
                    boid: i,
                    barrier: Barrier::Boid(j),
                    value: 0.5 * (distance * distance - two_rv * two_rv),
                    actual: distance,
                    limit: two_rv,
                });
            }
        }
        barriers
    }
}
