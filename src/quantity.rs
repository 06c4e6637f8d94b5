//! What each figure of a run is called, with its unit: the one table that
//! `summary.md`, the report, the what-if's outcome table and the sweep's
//! metrics read, so a figure has one name and one unit everywhere.

/// A figure a run reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Quantity {
    /// What a person reads: "min obstacle clearance".
    pub label: &'static str,
    /// Its unit: "s" for times, "" for the scene's lengths and speeds.
    pub unit: &'static str,
    /// Its field in `summary.json` (and column in a sweep's CSV).
    pub field: &'static str,
}

impl Quantity {
    /// The label with its unit: "converged at (s)", "max |v|".
    pub fn titled(self) -> String {
        if self.unit.is_empty() {
            self.label.to_owned()
        } else {
            format!("{} ({})", self.label, self.unit)
        }
    }
}

macro_rules! quantities {
    ($($(#[$doc:meta])* $name:ident = $label:literal, $unit:literal, $field:literal;)*) => {$(
        $(#[$doc])*
        pub const $name: Quantity = Quantity { label: $label, unit: $unit, field: $field };
    )*};
}

quantities! {
    /// How far the run went.
    SIMULATED_TO = "simulated to", "s", "t_end";
    /// The formation first formed (before any split).
    FORMED_AT = "formed at", "s", "moments.formed_at";
    /// The flock split around the obstacles.
    SPLIT_AT = "split at", "s", "moments.split_at";
    /// The last boid crossed the obstacles' line.
    PASSED_AT = "passed at", "s", "moments.passed_at";
    /// The formation rejoined after the split.
    REJOINED_AT = "rejoined at", "s", "moments.rejoined_at";
    /// The leader entered its target radius.
    ARRIVED_AT = "leader arrived at", "s", "moments.arrived_at";
    /// The flock converged (leader in, formation formed, at rest).
    CONVERGED_AT = "converged at", "s", "converged_at";
    /// The largest |Δθ_i| at the end.
    FINAL_HEADING_ERROR = "largest final heading error", "rad", "final_heading_error";
    /// L at the start.
    L_INITIAL = "L(0)", "", "L_initial";
    /// L at the end.
    L_FINAL = "L at the end", "", "L_final";
    /// The largest rise of L between accepted steps.
    MAX_L_INCREASE = "largest rise of L between steps", "", "max_L_increase";
    /// The tightest clearance of a boid from a disk's ring.
    MIN_OBSTACLE_CLEARANCE = "min obstacle clearance", "", "min_obstacle_clearance";
    /// The tightest clearance of a boid from a wall's ring.
    MIN_WALL_CLEARANCE = "min wall clearance", "", "min_wall_clearance";
    /// The tightest clearance of two boids' rings.
    MIN_BOID_CLEARANCE = "min boid clearance", "", "min_boid_clearance";
    /// The largest |v| of any boid.
    MAX_ABS_V = "max |v|", "", "max_abs_v";
    /// The largest |ω| of any boid.
    MAX_ABS_OMEGA = "max |ω|", "", "max_abs_omega";
    /// The formation error at the end.
    FINAL_FORMATION_ERROR = "final formation error", "", "final_formation_error";
    /// The leader's distance from its target at the end.
    FINAL_LEADER_DISTANCE = "final leader distance", "", "final_leader_distance";
    /// Accepted integrator steps.
    ACCEPTED_STEPS = "accepted steps", "", "steps.accepted";
    /// The largest ∂L/∂t that moving obstacles caused.
    MAX_DL_DT_MOTION = "largest ∂L/∂t from moving obstacles", "", "max_dL_dt_motion";
}
