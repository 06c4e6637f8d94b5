//! Live-tunable simulation parameters ([`SimParams`]) and their validation into a
//! dense [`Model`](crate::sim::Model).
//!
//! How it works: everything a user may change while the flock moves (gains,
//! formation, obstacles, limits, the leader's target, the attraction form, the
//! integrator tolerances) lives here, as it is written in a scenario file. Gains
//! may be one number for all boids, one per boid, or one per pair; they keep that
//! shape so that a saved scenario round-trips exactly. [`SimParams::validate`]
//! turns them into the dense arrays the controller reads, refusing anything
//! outside the domain of the paper's Lyapunov function with a message that names
//! the key, the value and what would be valid.

use serde::{Deserialize, Serialize};

use crate::sim::formation::FormationSpec;
use crate::sim::problem::{Problem, Problems};

// ---------------------------------------------------------------------------

/// The attraction term H_N of the Lyapunov function (paper eq. 3.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Attraction {
    /// The printed form H_N = ½ ln(H + 1). With the printed gains it cannot
    /// reach the obstacles (see the README); its dynamics are stiff.
    Log,
    /// The classic Lyapunov-based-control-scheme form H_N = H / 2, which
    /// reproduces the paper's Figs. 4 and 6 with the printed gains.
    #[default]
    Quadratic,
}

impl Attraction {
    /// Name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Log => "log",
            Self::Quadratic => "quadratic",
        }
    }
}

/// Which integrator advances the flock.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// `rosenbrock` for the stiff `log` attraction, `dopri5` for `quadratic`.
    #[default]
    Auto,
    /// Explicit Dormand–Prince 5(4), adaptive.
    Dopri5,
    /// Linearly implicit Rosenbrock 2(3) (Shampine's ode23s), adaptive, L-stable.
    Rosenbrock,
}

// ---------------------------------------------------------------------------

/// A per-boid quantity: one number for every boid, or a list with one per boid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerBoid {
    /// The same value for every boid.
    All(f64),
    /// One value per boid, boid 1 (the leader) first.
    Each(Vec<f64>),
}

/// A gain indexed by boid and by a second index (an obstacle, another boid, a
/// speed limit): one number for all, one per boid, or a full table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerPair {
    /// The same value everywhere.
    All(f64),
    /// One value per boid, the same for each second index.
    PerBoid(Vec<f64>),
    /// A table: one row per boid, one column per second index.
    Each(Vec<Vec<f64>>),
}

impl PerBoid {
    /// Expands to `boid_count` values, or explains why it cannot.
    pub fn expand(&self, key: &str, boid_count: usize, problems: &mut Problems) -> Vec<f64> {
        match self {
            Self::All(value) => vec![*value; boid_count],
            Self::Each(values) if values.len() == boid_count => values.clone(),
            Self::Each(values) => {
                problems.push(Problem::new(
                    key,
                    format!(
                        "has {} values but the scenario has {boid_count} boids: give one number for all, or exactly {boid_count}",
                        values.len()
                    ),
                ));
                vec![f64::NAN; boid_count]
            }
        }
    }
}

impl PerPair {
    /// Expands to a row-major `boid_count × column_count` table, or explains why it cannot.
    pub fn expand(
        &self,
        key: &str,
        boid_count: usize,
        column_count: usize,
        column_what: &str,
        problems: &mut Problems,
    ) -> Vec<f64> {
        let bad = || vec![f64::NAN; boid_count * column_count];
        match self {
            Self::All(value) => vec![*value; boid_count * column_count],
            Self::PerBoid(values) if values.len() == boid_count => values
                .iter()
                .flat_map(|&value| std::iter::repeat_n(value, column_count))
                .collect(),
            Self::PerBoid(values) => {
                problems.push(Problem::new(
                    key,
                    format!(
                        "has {} values but the scenario has {boid_count} boids: give one number, {boid_count} numbers, or {boid_count} lists of {column_count} ({column_what})",
                        values.len()
                    ),
                ));
                bad()
            }
            Self::Each(rows) => {
                if rows.len() != boid_count {
                    problems.push(Problem::new(
                        key,
                        format!(
                            "has {} rows but the scenario has {boid_count} boids: give {boid_count} rows of {column_count} ({column_what})",
                            rows.len()
                        ),
                    ));
                    return bad();
                }
                let mut table = Vec::with_capacity(boid_count * column_count);
                for (row_index, row) in rows.iter().enumerate() {
                    if row.len() != column_count {
                        problems.push(Problem::new(
                            format!("{key}[{row_index}]"),
                            format!(
                                "row for boid {} has {} values; it needs {column_count} ({column_what})",
                                row_index + 1,
                                row.len()
                            ),
                        ));
                        return bad();
                    }
                    table.extend_from_slice(row);
                }
                table
            }
        }
    }

    /// The single value if every entry is the same number.
    pub fn uniform(&self) -> Option<f64> {
        match self {
            Self::All(value) => Some(*value),
            _ => None,
        }
    }
}

// ---------------------------------------------------------------------------

/// Boid body dimensions and clearance (paper Section 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Body {
    /// Distance between rear and front axles l_1 (length units, default: 1.6, > 0).
    pub l1: f64,
    /// Axle length l_2 (length units, default: 1.4, > 0).
    pub l2: f64,
    /// Clearance ε_1 along the body (length units, default: 0.1, ≥ 0).
    pub epsilon1: f64,
    /// Clearance ε_2 across the body (length units, default: 0.05, ≥ 0).
    pub epsilon2: f64,
}

impl Default for Body {
    fn default() -> Self {
        Self {
            l1: 1.6,
            l2: 1.4,
            epsilon1: 0.1,
            epsilon2: 0.05,
        }
    }
}

impl Body {
    /// Radius of the protective circle, r_v = √((l1+2ε1)² + (l2+2ε2)²)/2.
    pub fn protective_radius(&self) -> f64 {
        (self.l1 + 2.0 * self.epsilon1).hypot(self.l2 + 2.0 * self.epsilon2) / 2.0
    }
}

/// Speed limits (paper Section 3.2.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    /// Maximum translational speed v_max (length units per second, default: 3, > 0).
    pub v_max: f64,
    /// Minimum turning radius ρ_min (length units, default: 0.14, > 0); ω_max = v_max / ρ_min.
    pub rho_min: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            v_max: 3.0,
            rho_min: 0.14,
        }
    }
}

/// The leader's target disk (paper Section 3.1.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Target {
    /// Centre t_11 (length units, default: 50).
    pub x: f64,
    /// Centre t_12 (length units, default: 24).
    pub y: f64,
    /// Radius rt_1 (length units, default: 0.5, > 0): the leader has arrived within it.
    pub radius: f64,
}

impl Default for Target {
    fn default() -> Self {
        Self {
            x: 50.0,
            y: 24.0,
            radius: 0.5,
        }
    }
}

/// A fixed disk-shaped obstacle (paper Definition 3.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre o_k1 (length units).
    pub x: f64,
    /// Centre o_k2 (length units).
    pub y: f64,
    /// Radius ro_k (length units, > 0).
    pub radius: f64,
}

/// Tuning and convergence gains (paper eq. 4.1–4.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gains {
    /// Obstacle avoidance α_ik (dimensionless, default: 0.6, > 0): number, per boid, or n × m table.
    pub alpha: PerPair,
    /// Boid avoidance β_ij (dimensionless, default: 0.01, > 0): number, per boid, or n × n table (diagonal ignored).
    pub beta: PerPair,
    /// Speed-limit avoidance γ_is (dimensionless, default: 0.0001, > 0): number, per boid, or n × 2 table (v, ω).
    pub gamma: PerPair,
    /// Translational convergence δ_i1 (1/s, default: 3 for the leader and 2 for the others, > 0).
    pub delta1: PerBoid,
    /// Rotational convergence δ_i2 (1/s, default: 3 for the leader and 2 for the others, > 0).
    pub delta2: PerBoid,
}

impl Default for Gains {
    fn default() -> Self {
        // Table 1 of the paper.
        let delta = PerBoid::Each(vec![3.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0]);
        Self {
            alpha: PerPair::All(0.6),
            beta: PerPair::All(0.01),
            gamma: PerPair::All(0.0001),
            delta1: delta.clone(),
            delta2: delta,
        }
    }
}

/// Adaptive integrator settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntegratorParams {
    /// Which method (default: `auto`).
    pub method: Method,
    /// Relative tolerance of the local error (dimensionless, default: 1e-6, in (0, 0.1]).
    pub rtol: f64,
    /// Absolute tolerance of the local error (state units, default: 1e-9, > 0).
    pub atol: f64,
    /// Largest step (seconds, default: 0.5, > 0).
    pub max_step_secs: f64,
}

impl Default for IntegratorParams {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            rtol: 1e-6,
            atol: 1e-9,
            max_step_secs: 0.5,
        }
    }
}

/// UI range of the avoidance gains α, β, γ (dimensionless; validation only needs > 0).
pub const GAIN_RANGE: std::ops::RangeInclusive<f64> = 1e-6..=100.0;
/// UI range of the convergence gains δ1, δ2 (1/s).
pub const DELTA_RANGE: std::ops::RangeInclusive<f64> = 0.01..=50.0;
/// UI range of v_max (length units / s).
pub const V_MAX_RANGE: std::ops::RangeInclusive<f64> = 0.1..=20.0;
/// UI range of ρ_min (length units).
pub const RHO_MIN_RANGE: std::ops::RangeInclusive<f64> = 0.01..=5.0;
/// UI range of obstacle radii (length units).
pub const OBSTACLE_RADIUS_RANGE: std::ops::RangeInclusive<f64> = 0.05..=20.0;
/// UI range of the target radius rt1 (length units).
pub const TARGET_RADIUS_RANGE: std::ops::RangeInclusive<f64> = 0.05..=10.0;

/// Range of the relative tolerance (UI sliders and validation).
pub const RTOL_RANGE: std::ops::RangeInclusive<f64> = 1e-12..=0.1;

// ---------------------------------------------------------------------------

/// Everything that may change while the simulation runs, without a reset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimParams {
    /// The attraction form (default: `quadratic`).
    pub attraction: Attraction,
    /// Final orientation t_i3 of each boid (radians, default: 0).
    pub final_theta: PerBoid,
    /// Body dimensions.
    pub body: Body,
    /// Speed limits.
    pub limits: Limits,
    /// The leader's target.
    pub target: Target,
    /// Ghost-target offsets (a_i, b_i) of the followers.
    pub formation: FormationSpec,
    /// Fixed obstacles (default: the two disks of Table 1).
    pub obstacles: Vec<Obstacle>,
    /// Gains.
    pub gains: Gains,
    /// Integrator settings.
    pub integrator: IntegratorParams,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            attraction: Attraction::Quadratic,
            final_theta: PerBoid::All(0.0),
            body: Body::default(),
            limits: Limits::default(),
            target: Target::default(),
            formation: FormationSpec::default(),
            obstacles: vec![
                Obstacle {
                    x: 25.0,
                    y: 28.0,
                    radius: 1.5,
                },
                Obstacle {
                    x: 25.0,
                    y: 20.0,
                    radius: 1.5,
                },
            ],
            gains: Gains::default(),
            integrator: IntegratorParams::default(),
        }
    }
}

/// Pushes a problem unless `value` is finite and > 0.
pub(crate) fn require_positive(key: &str, value: f64, what: &str, problems: &mut Problems) {
    if !(value.is_finite() && value > 0.0) {
        problems.push(Problem::new(
            key,
            format!("is {value}; {what} must be a finite number > 0"),
        ));
    }
}

/// Pushes a problem unless `value` is finite and ≥ 0.
pub(crate) fn require_non_negative(key: &str, value: f64, what: &str, problems: &mut Problems) {
    if !(value.is_finite() && value >= 0.0) {
        problems.push(Problem::new(
            key,
            format!("is {value}; {what} must be a finite number ≥ 0"),
        ));
    }
}

/// Pushes a problem unless `value` is finite.
pub(crate) fn require_finite(key: &str, value: f64, problems: &mut Problems) {
    if !value.is_finite() {
        problems.push(Problem::new(key, format!("is {value}; it must be finite")));
    }
}

/// Pushes one problem for the first entry of a table that is not finite and > 0.
pub(crate) fn require_all_positive(
    key: &str,
    values: &[f64],
    column_count: usize,
    what: &str,
    problems: &mut Problems,
) {
    let column_count = column_count.max(1);
    if let Some((index, value)) = values
        .iter()
        .enumerate()
        .find(|(_, value)| !(value.is_finite() && **value > 0.0))
    {
        // NaN marks a table that already failed to expand.
        if value.is_nan() && problems.mentions(key) {
            return;
        }
        let boid = index / column_count + 1;
        let location = if column_count > 1 {
            format!("boid {boid}, column {}", index % column_count + 1)
        } else {
            format!("boid {boid}")
        };
        problems.push(Problem::new(
            key,
            format!("is {value} for {location}; {what} must be a finite number > 0"),
        ));
    }
}
