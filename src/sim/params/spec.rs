//! One declaration per live-tunable number: its scenario-file key, meaning,
//! unit, default, the model's validity rule, the panel's range, and where it
//! lives in [`SimParams`]. The defaults of `SimParams`, its validation, the
//! panel's rows and the README's table all read these.
//!
//! How it works: each parameter is a `const` [`ParamSpec`]; [`LIVE`] lists
//! them in panel order. A [`Slot`] reaches the value through plain function
//! pointers, so code can read and write a parameter by its key (`gains.alpha`)
//! without naming the field. `tests/ui/params_spec.rs` serialises `SimParams` and
//! fails for any key that has no spec here (or no widget in the panel), so a
//! new field cannot be forgotten.
//!
//! Ranges: `valid` is the model's rule, checked on every load and edit; the
//! `panel` range is how far a drag or a slider goes (typed values are limited
//! by `valid` only, see the README's panel section).

use std::ops::RangeInclusive;

use crate::sim::params::SimParams;
use crate::sim::params::per_boid::{LeaderAndFollowers, PerBoid, PerPair};
use crate::sim::problem::Validity;

/// The default of a parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DefaultValue {
    /// One number (for every boid, if per boid).
    All(f64),
    /// One for the leader, one for the followers.
    LeaderAndFollowers(f64, f64),
}

impl DefaultValue {
    /// The default of a scalar (the leader's, for a split default).
    pub const fn scalar(self) -> f64 {
        match self {
            Self::All(value) | Self::LeaderAndFollowers(value, _) => value,
        }
    }

    /// The default of a per-boid quantity.
    pub const fn per_boid(self) -> PerBoid {
        match self {
            Self::All(value) => PerBoid::All(value),
            Self::LeaderAndFollowers(leader, followers) => {
                PerBoid::Split(LeaderAndFollowers { leader, followers })
            }
        }
    }

    /// The default of a per-pair gain.
    pub const fn per_pair(self) -> PerPair {
        PerPair::All(self.scalar())
    }
}

/// What the second index of a [`PerPair`] gain runs over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Columns {
    /// One column per obstacle (α_ik).
    Obstacles,
    /// One column per boid, the diagonal ignored (β_ij).
    Boids,
    /// One column for v, one for ω (γ_is).
    SpeedLimits,
    /// One column per wall (α_wall,ik).
    Walls,
}

impl Columns {
    /// How many columns for `boid_count` boids, `obstacle_count` obstacles and `wall_count` walls.
    pub fn count(self, boid_count: usize, obstacle_count: usize, wall_count: usize) -> usize {
        match self {
            Self::Obstacles => obstacle_count,
            Self::Boids => boid_count,
            Self::SpeedLimits => 2,
            Self::Walls => wall_count,
        }
    }

    /// The columns in words, for messages.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Obstacles => "one per obstacle",
            Self::Boids => "one per boid; the diagonal is ignored",
            Self::SpeedLimits => "one for v, one for ω",
            Self::Walls => "one per wall",
        }
    }
}

/// Where a parameter lives in [`SimParams`].
#[derive(Clone, Copy, Debug)]
pub enum Slot {
    /// One number.
    Scalar {
        /// Reads it.
        get: fn(&SimParams) -> &f64,
        /// Writes it.
        get_mut: fn(&mut SimParams) -> &mut f64,
    },
    /// A whole number (`formation.columns`).
    Count {
        /// Reads it.
        get: fn(&SimParams) -> &usize,
        /// Writes it.
        get_mut: fn(&mut SimParams) -> &mut usize,
    },
    /// One number per boid.
    PerBoid {
        /// Reads it.
        get: fn(&SimParams) -> &PerBoid,
        /// Writes it.
        get_mut: fn(&mut SimParams) -> &mut PerBoid,
    },
    /// A gain per boid and second index.
    PerPair {
        /// Reads it.
        get: fn(&SimParams) -> &PerPair,
        /// Writes it.
        get_mut: fn(&mut SimParams) -> &mut PerPair,
        /// What the second index runs over.
        columns: Columns,
    },
}

/// Which part of the panel shows a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Section {
    /// Formation (shown with the presets that use it).
    Formation,
    /// Gains and limits.
    Gains,
    /// The leader's target.
    Target,
    /// Body dimensions and clearances.
    Body,
    /// Integrator tolerances.
    Integrator,
}

/// The panel's range for drags and sliders.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelRange {
    /// How far a drag or slider goes.
    pub range: RangeInclusive<f64>,
    /// Log-scaled slider (gains over several decades).
    pub logarithmic: bool,
    /// A slider (true) or a drag value.
    pub slider: bool,
}

/// One live-tunable parameter.
#[derive(Clone, Debug)]
pub struct ParamSpec {
    /// The scenario-file key under `[params]`, e.g. `gains.alpha`.
    pub key: &'static str,
    /// The panel's label, e.g. `α`.
    pub label: &'static str,
    /// What it is, for messages and tooltips ("the obstacle-avoidance gain α").
    pub meaning: &'static str,
    /// Its unit ("" when dimensionless).
    pub unit: &'static str,
    /// Its default.
    pub default: DefaultValue,
    /// The model's rule (checked on load and on every edit).
    pub valid: Validity,
    /// How far the panel's drag or slider goes.
    pub panel: PanelRange,
    /// Where the panel shows it.
    pub section: Section,
    /// Where it lives in [`SimParams`].
    pub slot: Slot,
}

const fn drag(range: RangeInclusive<f64>) -> PanelRange {
    PanelRange {
        range,
        logarithmic: false,
        slider: false,
    }
}

const fn slider(range: RangeInclusive<f64>) -> PanelRange {
    PanelRange {
        range,
        logarithmic: false,
        slider: true,
    }
}

const fn log_drag(range: RangeInclusive<f64>) -> PanelRange {
    PanelRange {
        range,
        logarithmic: true,
        slider: false,
    }
}

/// Anywhere a coordinate may be (length units).
const COORDINATE_RANGE: RangeInclusive<f64> = -1e6..=1e6;
/// The panel's range of the avoidance gains α, β, γ (dimensionless).
pub const GAIN_RANGE: RangeInclusive<f64> = 1e-6..=100.0;
/// The range of the relative tolerance (the model's rule and the panel's).
pub const RTOL_RANGE: RangeInclusive<f64> = 1e-12..=0.1;

// --- Formation -------------------------------------------------------------

/// Slot spacing of the presets other than `circle`.
pub const SPACING: ParamSpec = ParamSpec {
    key: "formation.spacing",
    label: "spacing",
    meaning: "the formation spacing",
    unit: "length",
    default: DefaultValue::All(3.0),
    valid: Validity::Positive,
    panel: slider(0.5..=20.0),
    section: Section::Formation,
    slot: Slot::Scalar {
        get: |p| &p.formation.spacing,
        get_mut: |p| &mut p.formation.spacing,
    },
};

/// Circle radius κ of the `circle` preset.
pub const RADIUS: ParamSpec = ParamSpec {
    key: "formation.radius",
    label: "radius κ",
    meaning: "the circle radius κ",
    unit: "length",
    default: DefaultValue::All(7.0),
    valid: Validity::Positive,
    panel: slider(0.5..=30.0),
    section: Section::Formation,
    slot: Slot::Scalar {
        get: |p| &p.formation.radius,
        get_mut: |p| &mut p.formation.radius,
    },
};

/// Boids per row of the `grid` preset.
pub const COLUMNS: ParamSpec = ParamSpec {
    key: "formation.columns",
    label: "columns",
    meaning: "the boids per row of a grid",
    unit: "",
    default: DefaultValue::All(3.0),
    valid: Validity::Positive,
    panel: slider(1.0..=12.0),
    section: Section::Formation,
    slot: Slot::Count {
        get: |p| &p.formation.columns,
        get_mut: |p| &mut p.formation.columns,
    },
};

/// κ_ψ of `rotate = "formation"`: the pull of the formation heading ψ towards t_13.
pub const ROTATE_STIFFNESS: ParamSpec = ParamSpec {
    key: "formation.rotate_stiffness",
    label: "turn stiffness κ_ψ",
    meaning: "the formation heading's stiffness κ_ψ",
    unit: "",
    default: DefaultValue::All(100.0),
    valid: Validity::Positive,
    panel: log_drag(0.01..=1e4),
    section: Section::Formation,
    slot: Slot::Scalar {
        get: |p| &p.formation.rotate_stiffness,
        get_mut: |p| &mut p.formation.rotate_stiffness,
    },
};

/// k_ψ of `rotate = "formation"`: ψ' = −k_ψ ∂L/∂ψ.
pub const ROTATE_RATE: ParamSpec = ParamSpec {
    key: "formation.rotate_rate",
    label: "turn rate k_ψ",
    meaning: "the formation heading's rate k_ψ",
    unit: "1/s",
    default: DefaultValue::All(0.1),
    valid: Validity::Positive,
    panel: log_drag(1e-3..=10.0),
    section: Section::Formation,
    slot: Slot::Scalar {
        get: |p| &p.formation.rotate_rate,
        get_mut: |p| &mut p.formation.rotate_rate,
    },
};

// --- Gains and limits ------------------------------------------------------

/// Obstacle avoidance α_ik (eq. 4.3).
pub const ALPHA: ParamSpec = ParamSpec {
    key: "gains.alpha",
    label: "α",
    meaning: "α (obstacle avoidance)",
    unit: "",
    default: DefaultValue::All(0.6),
    valid: Validity::Positive,
    panel: log_drag(GAIN_RANGE),
    section: Section::Gains,
    slot: Slot::PerPair {
        get: |p| &p.gains.alpha,
        get_mut: |p| &mut p.gains.alpha,
        columns: Columns::Obstacles,
    },
};

/// Boid avoidance β_ij (eq. 4.3).
pub const BETA: ParamSpec = ParamSpec {
    key: "gains.beta",
    label: "β",
    meaning: "β (boid avoidance)",
    unit: "",
    default: DefaultValue::All(0.01),
    valid: Validity::Positive,
    panel: log_drag(GAIN_RANGE),
    section: Section::Gains,
    slot: Slot::PerPair {
        get: |p| &p.gains.beta,
        get_mut: |p| &mut p.gains.beta,
        columns: Columns::Boids,
    },
};

/// Wall avoidance α_wall,ik: the weight of 1/W_wall,ik in R_i. Walls repel far
/// more than disks at the same gain (the term is weighted by G_i, which grows
/// with the squared distance to the target, all along the wall), hence the
/// small default; see the README's "Walls".
pub const ALPHA_WALL: ParamSpec = ParamSpec {
    key: "gains.alpha_wall",
    label: "α_wall",
    meaning: "α_wall (wall avoidance)",
    unit: "",
    default: DefaultValue::All(0.05),
    valid: Validity::Positive,
    panel: log_drag(GAIN_RANGE),
    section: Section::Gains,
    slot: Slot::PerPair {
        get: |p| &p.gains.alpha_wall,
        get_mut: |p| &mut p.gains.alpha_wall,
        columns: Columns::Walls,
    },
};

/// Speed-limit avoidance γ_is (eq. 4.3).
pub const GAMMA: ParamSpec = ParamSpec {
    key: "gains.gamma",
    label: "γ",
    meaning: "γ (speed-limit avoidance)",
    unit: "",
    default: DefaultValue::All(0.0001),
    valid: Validity::Positive,
    panel: log_drag(GAIN_RANGE),
    section: Section::Gains,
    slot: Slot::PerPair {
        get: |p| &p.gains.gamma,
        get_mut: |p| &mut p.gains.gamma,
        columns: Columns::SpeedLimits,
    },
};

/// Translational convergence δ_i1 (eq. 4.1); Table 1: 3 for the leader, 2 for the rest.
pub const DELTA1: ParamSpec = ParamSpec {
    key: "gains.delta1",
    label: "δ1",
    meaning: "δ1 (convergence)",
    unit: "1/s",
    default: DefaultValue::LeaderAndFollowers(3.0, 2.0),
    valid: Validity::Positive,
    panel: log_drag(0.01..=50.0),
    section: Section::Gains,
    slot: Slot::PerBoid {
        get: |p| &p.gains.delta1,
        get_mut: |p| &mut p.gains.delta1,
    },
};

/// Rotational convergence δ_i2 (eq. 4.2); Table 1: 3 for the leader, 2 for the rest.
pub const DELTA2: ParamSpec = ParamSpec {
    key: "gains.delta2",
    label: "δ2",
    meaning: "δ2 (convergence)",
    unit: "1/s",
    default: DefaultValue::LeaderAndFollowers(3.0, 2.0),
    valid: Validity::Positive,
    panel: log_drag(0.01..=50.0),
    section: Section::Gains,
    slot: Slot::PerBoid {
        get: |p| &p.gains.delta2,
        get_mut: |p| &mut p.gains.delta2,
    },
};

/// Maximum speed v_max (Section 3.2.3).
pub const V_MAX: ParamSpec = ParamSpec {
    key: "limits.v_max",
    label: "v_max",
    meaning: "the maximum speed v_max",
    unit: "length/s",
    default: DefaultValue::All(3.0),
    valid: Validity::Positive,
    panel: slider(0.1..=20.0),
    section: Section::Gains,
    slot: Slot::Scalar {
        get: |p| &p.limits.v_max,
        get_mut: |p| &mut p.limits.v_max,
    },
};

/// Minimum turning radius ρ_min; ω_max = v_max/ρ_min.
pub const RHO_MIN: ParamSpec = ParamSpec {
    key: "limits.rho_min",
    label: "ρ_min",
    meaning: "the minimum turning radius ρ_min",
    unit: "length",
    default: DefaultValue::All(0.14),
    valid: Validity::Positive,
    panel: slider(0.01..=5.0),
    section: Section::Gains,
    slot: Slot::Scalar {
        get: |p| &p.limits.rho_min,
        get_mut: |p| &mut p.limits.rho_min,
    },
};

/// Final orientations t_i3.
pub const FINAL_THETA: ParamSpec = ParamSpec {
    key: "final_theta",
    label: "t_i3",
    meaning: "the final orientation t_i3",
    unit: "rad",
    default: DefaultValue::All(0.0),
    valid: Validity::Finite,
    panel: drag(-std::f64::consts::PI..=std::f64::consts::PI),
    section: Section::Gains,
    slot: Slot::PerBoid {
        get: |p| &p.final_theta,
        get_mut: |p| &mut p.final_theta,
    },
};

// --- Target ----------------------------------------------------------------

/// The leader's target t_11.
pub const TARGET_X: ParamSpec = ParamSpec {
    key: "target.x",
    label: "target x",
    meaning: "the target's x",
    unit: "length",
    default: DefaultValue::All(50.0),
    valid: Validity::Finite,
    panel: drag(COORDINATE_RANGE),
    section: Section::Target,
    slot: Slot::Scalar {
        get: |p| &p.target.x,
        get_mut: |p| &mut p.target.x,
    },
};

/// The leader's target t_12.
pub const TARGET_Y: ParamSpec = ParamSpec {
    key: "target.y",
    label: "target y",
    meaning: "the target's y",
    unit: "length",
    default: DefaultValue::All(24.0),
    valid: Validity::Finite,
    panel: drag(COORDINATE_RANGE),
    section: Section::Target,
    slot: Slot::Scalar {
        get: |p| &p.target.y,
        get_mut: |p| &mut p.target.y,
    },
};

/// The target radius rt_1: the leader has arrived within it.
pub const TARGET_RADIUS: ParamSpec = ParamSpec {
    key: "target.radius",
    label: "target radius",
    meaning: "the target radius rt1",
    unit: "length",
    default: DefaultValue::All(0.5),
    valid: Validity::Positive,
    panel: drag(0.05..=10.0),
    section: Section::Target,
    slot: Slot::Scalar {
        get: |p| &p.target.radius,
        get_mut: |p| &mut p.target.radius,
    },
};

// --- Parking (the slide of `parking = "slide"`, see `sim::parking`) ----------

/// d: how far back along its final heading each target starts.
pub const SLIDE_DISTANCE: ParamSpec = ParamSpec {
    key: "slide.distance",
    label: "slide d",
    meaning: "the slide's length d (parking = \"slide\": each target starts d back along its final heading)",
    unit: "length",
    default: DefaultValue::All(12.0),
    valid: Validity::Positive,
    panel: drag(0.5..=50.0),
    section: Section::Target,
    slot: Slot::Scalar {
        get: |p| &p.slide.distance,
        get_mut: |p| &mut p.slide.distance,
    },
};

/// κ_s: the pull of the slide towards the slots.
pub const SLIDE_STIFFNESS: ParamSpec = ParamSpec {
    key: "slide.stiffness",
    label: "slide κs",
    meaning: "the slide's stiffness κ_s (its term κ_s d² (√(s² + ε²) − ε) in L, ε = ρ_s/d)",
    unit: "",
    default: DefaultValue::All(1.0),
    valid: Validity::Positive,
    panel: log_drag(0.01..=100.0),
    section: Section::Target,
    slot: Slot::Scalar {
        get: |p| &p.slide.stiffness,
        get_mut: |p| &mut p.slide.stiffness,
    },
};

/// k_s: how fast the slide's progress falls when the flock keeps up.
pub const SLIDE_RATE: ParamSpec = ParamSpec {
    key: "slide.rate",
    label: "slide ks",
    meaning: "the slide's rate k_s (how fast its progress s falls while the flock keeps up)",
    unit: "1/s",
    default: DefaultValue::All(0.015),
    valid: Validity::Positive,
    panel: log_drag(0.001..=10.0),
    section: Section::Target,
    slot: Slot::Scalar {
        get: |p| &p.slide.rate,
        get_mut: |p| &mut p.slide.rate,
    },
};

/// ρ_s: the gate's radius.
pub const SLIDE_RADIUS: ParamSpec = ParamSpec {
    key: "slide.radius",
    label: "slide ρs",
    meaning: "the slide's gate radius ρ_s (it moves once the flock's mean H_i is within ρ_s²)",
    unit: "length",
    default: DefaultValue::All(1.0),
    valid: Validity::Positive,
    panel: drag(0.05..=20.0),
    section: Section::Target,
    slot: Slot::Scalar {
        get: |p| &p.slide.radius,
        get_mut: |p| &mut p.slide.radius,
    },
};

// --- Body ------------------------------------------------------------------

/// Axle distance l_1.
pub const L1: ParamSpec = ParamSpec {
    key: "body.l1",
    label: "l1",
    meaning: "the axle distance l1",
    unit: "length",
    default: DefaultValue::All(1.6),
    valid: Validity::Positive,
    panel: drag(0.05..=10.0),
    section: Section::Body,
    slot: Slot::Scalar {
        get: |p| &p.body.l1,
        get_mut: |p| &mut p.body.l1,
    },
};

/// Axle length l_2.
pub const L2: ParamSpec = ParamSpec {
    key: "body.l2",
    label: "l2",
    meaning: "the axle length l2",
    unit: "length",
    default: DefaultValue::All(1.4),
    valid: Validity::Positive,
    panel: drag(0.05..=10.0),
    section: Section::Body,
    slot: Slot::Scalar {
        get: |p| &p.body.l2,
        get_mut: |p| &mut p.body.l2,
    },
};

/// Clearance ε_1 along the body.
pub const EPSILON1: ParamSpec = ParamSpec {
    key: "body.epsilon1",
    label: "ε1",
    meaning: "the clearance ε1",
    unit: "length",
    default: DefaultValue::All(0.1),
    valid: Validity::NonNegative,
    panel: drag(0.0..=5.0),
    section: Section::Body,
    slot: Slot::Scalar {
        get: |p| &p.body.epsilon1,
        get_mut: |p| &mut p.body.epsilon1,
    },
};

/// Clearance ε_2 across the body.
pub const EPSILON2: ParamSpec = ParamSpec {
    key: "body.epsilon2",
    label: "ε2",
    meaning: "the clearance ε2",
    unit: "length",
    default: DefaultValue::All(0.05),
    valid: Validity::NonNegative,
    panel: drag(0.0..=5.0),
    section: Section::Body,
    slot: Slot::Scalar {
        get: |p| &p.body.epsilon2,
        get_mut: |p| &mut p.body.epsilon2,
    },
};

// --- Integrator ------------------------------------------------------------

/// Relative tolerance of the local error.
pub const RTOL: ParamSpec = ParamSpec {
    key: "integrator.rtol",
    label: "rtol",
    meaning: "the relative tolerance",
    unit: "",
    default: DefaultValue::All(1e-6),
    valid: Validity::Within(RTOL_RANGE),
    panel: log_drag(RTOL_RANGE),
    section: Section::Integrator,
    slot: Slot::Scalar {
        get: |p| &p.integrator.rtol,
        get_mut: |p| &mut p.integrator.rtol,
    },
};

/// Absolute tolerance of the local error.
pub const ATOL: ParamSpec = ParamSpec {
    key: "integrator.atol",
    label: "atol",
    meaning: "the absolute tolerance",
    unit: "state units",
    default: DefaultValue::All(1e-9),
    valid: Validity::Positive,
    panel: log_drag(1e-15..=1.0),
    section: Section::Integrator,
    slot: Slot::Scalar {
        get: |p| &p.integrator.atol,
        get_mut: |p| &mut p.integrator.atol,
    },
};

/// Largest step.
pub const MAX_STEP: ParamSpec = ParamSpec {
    key: "integrator.max_step_secs",
    label: "max step",
    meaning: "the largest step",
    unit: "s",
    default: DefaultValue::All(0.5),
    valid: Validity::Positive,
    panel: log_drag(1e-4..=10.0),
    section: Section::Integrator,
    slot: Slot::Scalar {
        get: |p| &p.integrator.max_step_secs,
        get_mut: |p| &mut p.integrator.max_step_secs,
    },
};

/// Every live-tunable number, in panel order.
pub const LIVE: &[&ParamSpec] = &[
    &SPACING,
    &RADIUS,
    &COLUMNS,
    &ROTATE_STIFFNESS,
    &ROTATE_RATE,
    &ALPHA,
    &ALPHA_WALL,
    &BETA,
    &GAMMA,
    &DELTA1,
    &DELTA2,
    &V_MAX,
    &RHO_MIN,
    &FINAL_THETA,
    &TARGET_X,
    &TARGET_Y,
    &TARGET_RADIUS,
    &SLIDE_DISTANCE,
    &SLIDE_STIFFNESS,
    &SLIDE_RATE,
    &SLIDE_RADIUS,
    &L1,
    &L2,
    &EPSILON1,
    &EPSILON2,
    &RTOL,
    &ATOL,
    &MAX_STEP,
];

/// Keys of `[params]` that are not numbers of [`LIVE`]: the choices and
/// lists the panel edits with widgets of their own (and tests check).
pub const OTHER_KEYS: &[&str] = &[
    "attraction",
    "formation.preset",
    "formation.rotate",
    "formation.angles_deg",
    "formation.offsets",
    "obstacles",
    "walls",
    "integrator.method",
    "leader",
    "parking",
];

/// The spec of `key` (as written under `[params]`), if it is a live number.
pub fn find(key: &str) -> Option<&'static ParamSpec> {
    LIVE.iter().copied().find(|spec| spec.key == key)
}

impl ParamSpec {
    /// "α (obstacle avoidance), dimensionless, > 0" for tooltips and the README.
    pub fn describe(&self) -> String {
        let unit = if self.unit.is_empty() {
            "dimensionless".to_owned()
        } else {
            self.unit.to_owned()
        };
        format!(
            "`{}`: {}, {unit}, {}",
            self.key,
            self.meaning,
            self.valid.describe()
        )
    }
}
