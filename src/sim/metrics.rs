//! Running metrics of a run, located between steps: clearances, speed
//! extremes, monotonicity of L, formation error, convergence, which way each
//! boid passed the obstacles, and the run's moments.
//!
//! How it works: [`Metrics::observe`] takes the initial state (and the state
//! after an edit); [`Metrics::observe_step`] takes every accepted step with its
//! continuous solution ([`DenseStep`]). Nothing is measured at samples or
//! frames, so every view of one run (`simulate` at any `--sample-dt`, a sweep
//! cell, the what-if prediction, the figures, the timeline, the status line)
//! reads the same numbers.
//!
//! - **Minima and maxima are those of the continuous solution.** For each
//!   boid and disk, wall or other boid, the squared distance's rate at both
//!   ends of a step is exact (the field there); where it falls at the start
//!   and rises at the end, the minimum inside is located on the dense output
//!   (Brent's method, to 1e-13 of the step). Likewise max |v| (the rate of v²
//!   is 2 v σ) and max |ω|. An extremum inside a step where the rate has the
//!   same sign at both ends (two turns within one step) is not looked for.
//! - **Moments are located roots.** Each is a sign change of a function of
//!   the state over a step, bracketed by its ends and found on the dense
//!   output (Illinois, to 1e-13 of the step):
//!   - *formed*: before any split, the formation error (the largest distance
//!     of a follower from its ghost target) falls below
//!     [`FORMATION_TOLERANCE`] (a flock that splits before it ever formed has
//!     none: its first formation is its rejoin);
//!   - a boid *crosses the obstacles' line*: its distance along its flock's
//!     [`Route`] (from the leader's start towards the target) reaches the
//!     fixed disks' mean one; its passage is left of, right of or between
//!     them by how far across the route it is there. Measured in the scene's
//!     own frame, so a scene turned or shifted as a whole has the same moments;
//!   - *split*: the first crossing, once the crossings went two ways (so it
//!     is known only when a boid crosses on another side);
//!   - *passed*: the last boid's crossing;
//!   - *rejoined*: the first time after the split and the passage at which
//!     the formation error is below the tolerance again;
//!   - *arrived*: the leader (the farthest leader, with several flocks)
//!     comes within its target radius;
//!   - *converged since*: the start of the stretch in which every leader is
//!     within its own target, every follower within rt_1 of its slot, and
//!     every |v| and |ω| under [`REST_SPEED`] (the root of the largest of
//!     those margins).

use serde::{Deserialize, Serialize};

use crate::sim::dense::{DenseStep, locate_minimum, locate_root};
use crate::sim::model::{Model, Repeller, RepellerKind};
use crate::sim::potential::Workspace;
use crate::sim::state::{BOID_DIM, OMEGA, V, X, Y};

/// Speeds under this count as stopped for [`Metrics::converged_since`] (1/s).
pub const REST_SPEED: f64 = 1e-3;

/// Formation error (length units) under which the formation counts as formed
/// or rejoined: a third of Table 1's slot spacing.
pub const FORMATION_TOLERANCE: f64 = 1.0;

/// When the run's notable moments happened (s), each once; see the module
/// doc: each is a root located on the continuous solution, not a step's end.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    /// Before any split, the formation error first fell below
    /// [`FORMATION_TOLERANCE`] (`None` if the flock split before it formed).
    pub formed_at: Option<f64>,
    /// The first boid crossed the obstacles' line, and the crossings went two ways.
    pub split_at: Option<f64>,
    /// The last boid crossed the obstacles' line.
    pub passed_at: Option<f64>,
    /// After the split and the passage, the formation error first fell below
    /// the tolerance (whether or not it had formed before the split).
    pub rejoined_at: Option<f64>,
    /// The leader first came within its target radius.
    pub arrived_at: Option<f64>,
}

/// How a boid passed the obstacles, seen along its flock's route (facing the
/// target from the leader's start; see [`Route`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PassageSide {
    /// Left of every obstacle centre (above them in a scene laid out left to right).
    Left,
    /// Right of every obstacle centre.
    Right,
    /// Between the obstacles.
    Gap,
    /// Has not crossed the obstacles' line.
    DidNotPass,
}

/// A flock's route: from its leader's position at the start of the run
/// towards its target. The passage moments are measured along it, so a
/// scene turned or shifted as a whole is the same run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Route {
    /// Where the leader started.
    pub origin: [f64; 2],
    /// The unit vector from there towards the target.
    pub along: [f64; 2],
    /// How far the target was.
    #[serde(default)]
    pub length: f64,
}

impl Route {
    /// The world point `along` down the route and `left` of it.
    pub fn point(&self, along: f64, left: f64) -> [f64; 2] {
        let [ux, uy] = self.along;
        [
            self.origin[0] + along * ux - left * uy,
            self.origin[1] + along * uy + left * ux,
        ]
    }

    /// A point's coordinates in the route's frame: (along, left of) it.
    pub fn frame(&self, [x, y]: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (x - self.origin[0], y - self.origin[1]);
        let [ux, uy] = self.along;
        [dx * ux + dy * uy, dy * ux - dx * uy]
    }
}

/// The obstacles' line across a route: the fixed disks' mean distance along
/// it, and how far left of it the leftmost and the rightmost disk centre lie.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gate {
    /// The line's distance along the route from its origin.
    pub line: f64,
    /// How far left of the route the leftmost disk centre is (right of it: < 0).
    pub left: f64,
    /// How far left of the route the rightmost disk centre is.
    pub right: f64,
}

impl Gate {
    /// The gate of the fixed disks across `route` (`None` without any).
    pub fn across(route: &Route, model: &Model) -> Option<Self> {
        let (mut count, mut sum) = (0usize, 0.0);
        let (mut left, mut right) = (f64::NEG_INFINITY, f64::INFINITY);
        for [x, y, _] in model.fixed_obstacles() {
            let [along, lateral] = route.frame([x, y]);
            count += 1;
            sum += along;
            left = left.max(lateral);
            right = right.min(lateral);
        }
        (count > 0).then(|| Self {
            line: sum / count as f64,
            left,
            right,
        })
    }

    /// The side of a crossing `lateral` left of the route.
    pub fn side(&self, lateral: f64) -> PassageSide {
        if lateral > self.left {
            PassageSide::Left
        } else if lateral < self.right {
            PassageSide::Right
        } else {
            PassageSide::Gap
        }
    }
}

/// One boid's passage.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Passage {
    /// The boid, 1-based.
    pub boid: usize,
    /// Which way it went.
    pub side: PassageSide,
    /// When it crossed the obstacles' line (s): the located root.
    pub time_secs: Option<f64>,
    /// How far left of its flock's route it crossed (right of it: < 0), if it crossed.
    pub lateral: Option<f64>,
}

/// The tightest approach of a boid to a disk, a wall or another boid: the
/// minimum of the continuous solution, where and when.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Approach {
    /// The clearance there (distance − ring).
    pub clearance: f64,
    /// When (s).
    pub time_secs: f64,
    /// The boid (0-based).
    pub boid: usize,
    /// The disk, the wall or the other boid (0-based).
    pub other: usize,
    /// Where the boid was.
    pub position: [f64; 2],
}

/// Running metrics over accepted steps (serialisable whole, for checkpoints;
/// the infinite and undefined values go as strings).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// min over time of centre distance − (ro_k + r_v) (∞ without obstacles):
    /// the continuous minimum.
    #[serde(with = "crate::sim::state::any_f64")]
    pub min_obstacle_clearance: f64,
    /// min over time of the distance to a wall's segment − (h + r_v) (∞
    /// without walls): the continuous minimum.
    #[serde(with = "crate::sim::state::any_f64")]
    pub min_wall_clearance: f64,
    /// min over time of distance − 2 r_v (∞ with one boid): the continuous minimum.
    #[serde(with = "crate::sim::state::any_f64")]
    pub min_boid_clearance: f64,
    /// Where and when [`Self::min_obstacle_clearance`] happened.
    pub obstacle_approach: Option<Approach>,
    /// Where and when [`Self::min_wall_clearance`] happened.
    pub wall_approach: Option<Approach>,
    /// Where and when [`Self::min_boid_clearance`] happened.
    pub boid_approach: Option<Approach>,
    /// max over time of |v_i| (the continuous maximum).
    pub max_abs_v: f64,
    /// max over time of |ω_i| (the continuous maximum).
    pub max_abs_omega: f64,
    /// Largest rise of L between consecutive accepted steps (0 if it never rose).
    pub max_l_increase: f64,
    /// Largest ∂L/∂t seen, the moving obstacles' share of dL/dt (0 when none moves).
    pub max_l_rate_from_motion: f64,
    /// Start of the current stretch in which the flock is converged, if any:
    /// the located root.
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
    /// Each flock's route (set by the first state observed; `None` for a
    /// flock whose leader starts on its target).
    #[serde(default)]
    pub routes: Vec<Option<Route>>,
    /// The run's moments so far.
    pub moments: Moments,
    started: bool,
    /// Per-step buffers (not state: equal and serialised as nothing).
    #[serde(skip)]
    scratch: Scratch,
}

/// The boids' positions and rates at both ends of a step, kept between steps
/// so that observing a step allocates nothing.
#[derive(Clone, Debug, Default)]
struct Scratch {
    p0: Vec<[f64; 2]>,
    p1: Vec<[f64; 2]>,
    r0: Vec<[f64; 2]>,
    r1: Vec<[f64; 2]>,
}

/// A pair's candidate for the tightest boid clearance of a step: the other
/// boid j, the clearance, when and where (boid i's position).
type PairCandidate = (usize, f64, f64, [f64; 2]);

/// The boids' positions and position rates at a step's two ends, by coordinate.
struct PairColumns {
    p0: [Vec<f64>; 2],
    p1: [Vec<f64>; 2],
    r0: [Vec<f64>; 2],
    r1: [Vec<f64>; 2],
}

/// The boids j > i whose pair with i a step's clearance pass must look at:
/// closing at the start and opening at the end with a minimum inside the
/// step that may beat `before` ([`may_beat`] for a ring of `two_rv`), or
/// closer at the end than √`end_bound_squared` (−∞: none). The same
/// operations in the same order as the scalar test, four pairs at a time,
/// built for the CPU's vector units as the pair kernel is
/// ([`crate::sim::potential::PairKernel`]).
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma"
))]
fn pair_row_flags_detected(
    i: usize,
    columns: &PairColumns,
    two_h: f64,
    limits: [f64; 2],
    end_bound_squared: f64,
    flagged: &mut Vec<usize>,
) {
    pair_row_flags(i, columns, two_h, limits, end_bound_squared, flagged);
}

/// The body of [`pair_row_flags_detected`], inlined into each build.
#[inline(always)]
fn pair_row_flags(
    i: usize,
    columns: &PairColumns,
    two_h: f64,
    [before, two_rv]: [f64; 2],
    end_bound_squared: f64,
    flagged: &mut Vec<usize>,
) {
    const LANES: usize = 4;
    let n = columns.p0[0].len();
    let others = i + 1..n;
    let (xi0, yi0) = (columns.p0[0][i], columns.p0[1][i]);
    let (xi1, yi1) = (columns.p1[0][i], columns.p1[1][i]);
    let (ui0, wi0) = (columns.r0[0][i], columns.r0[1][i]);
    let (ui1, wi1) = (columns.r1[0][i], columns.r1[1][i]);
    let x0 = &columns.p0[0][others.clone()];
    let y0 = &columns.p0[1][others.clone()];
    let x1 = &columns.p1[0][others.clone()];
    let y1 = &columns.p1[1][others.clone()];
    let u0 = &columns.r0[0][others.clone()];
    let w0 = &columns.r0[1][others.clone()];
    let u1 = &columns.r1[0][others.clone()];
    let w1 = &columns.r1[1][others];
    let limits = [before, two_rv, end_bound_squared];
    let whole = x0.len() / LANES * LANES;
    for start in (0..whole).step_by(LANES) {
        let lanes =
            |values: &[f64]| -> [f64; LANES] { std::array::from_fn(|lane| values[start + lane]) };
        let mask = pair_flags(
            [xi0, yi0, ui0, wi0, xi1, yi1, ui1, wi1],
            [
                lanes(x0),
                lanes(y0),
                lanes(u0),
                lanes(w0),
                lanes(x1),
                lanes(y1),
                lanes(u1),
                lanes(w1),
            ],
            two_h,
            limits,
        );
        if mask.contains(&true) {
            for (lane, &m) in mask.iter().enumerate() {
                if m {
                    flagged.push(i + 1 + start + lane);
                }
            }
        }
    }
    for j in whole..x0.len() {
        if pair_flag(
            [xi0 - x0[j], yi0 - y0[j]],
            [ui0 - u0[j], wi0 - w0[j]],
            [xi1 - x1[j], yi1 - y1[j]],
            [ui1 - u1[j], wi1 - w1[j]],
            two_h,
            limits,
        ) {
            flagged.push(i + 1 + j);
        }
    }
}

/// Four pairs (i, j..j+4) of [`pair_row_flags`], lane by lane as
/// [`pair_flag`] computes one: the cheap tests on the vector units, the
/// interior estimate only for a lane that turns inside the step. `own` is
/// i's x0, y0, u0, w0 (the rates), x1, y1, u1, w1 and `theirs` the same of
/// the four js.
#[inline(always)]
fn pair_flags(
    own: [f64; 8],
    theirs: [[f64; 4]; 8],
    two_h: f64,
    [before, two_rv, end_bound_squared]: [f64; 3],
) -> [bool; 4] {
    type L = [f64; 4];
    #[inline(always)]
    fn map(f: impl Fn(usize) -> f64) -> L {
        std::array::from_fn(f)
    }
    let diff = |k: usize| -> L { map(|l| own[k] - theirs[k][l]) };
    let (d0x, d0y, r0x, r0y) = (diff(0), diff(1), diff(2), diff(3));
    let (d1x, d1y, r1x, r1y) = (diff(4), diff(5), diff(6), diff(7));
    let s0 = map(|l| two_h * (d0x[l] * r0x[l] + d0y[l] * r0y[l]));
    let d1_squared = map(|l| d1x[l] * d1x[l] + d1y[l] * d1y[l]);
    let s1 = map(|l| two_h * (d1x[l] * r1x[l] + d1y[l] * r1y[l]));
    let d0_squared = map(|l| d0x[l] * d0x[l] + d0y[l] * d0y[l]);
    // The cheap tests on the vector lanes; the interior estimate (two
    // divisions, a square root) only for a pair that turns inside the step.
    // Loops, not `from_fn`: closures this large were not inlined.
    let mut turning = [false; 4];
    let mut flags = [false; 4];
    for l in 0..4 {
        turning[l] = (s0[l] < 0.0) & (s1[l] > 0.0);
        flags[l] = d1_squared[l] < end_bound_squared;
    }
    if turning.contains(&true) {
        for l in 0..4 {
            if turning[l] && may_beat(before, two_rv, [d0_squared[l], d1_squared[l], s0[l], s1[l]])
            {
                flags[l] = true;
            }
        }
    }
    flags
}

/// One pair of [`pair_row_flags`]: its offsets and their rates at the
/// step's ends (i − j).
#[inline(always)]
fn pair_flag(
    d0: [f64; 2],
    r0: [f64; 2],
    d1: [f64; 2],
    r1: [f64; 2],
    two_h: f64,
    [before, two_rv, end_bound_squared]: [f64; 3],
) -> bool {
    let s0 = two_h * (d0[0] * r0[0] + d0[1] * r0[1]);
    let d1_squared = d1[0] * d1[0] + d1[1] * d1[1];
    let s1 = two_h * (d1[0] * r1[0] + d1[1] * r1[1]);
    let inside = s0 < 0.0
        && s1 > 0.0
        && may_beat(
            before,
            two_rv,
            [d0[0] * d0[0] + d0[1] * d0[1], d1_squared, s0, s1],
        );
    inside || d1_squared < end_bound_squared
}

impl PartialEq for Scratch {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// The smallest value over θ ∈ [0, 1] of the cubic Hermite interpolant with
/// values `d0`, `d1` and θ-rates `s0` < 0 < `s1` at the ends (its one
/// interior minimum, in closed form): a cheap estimate of the interior
/// minimum of the squared distance, to decide whether it is worth locating.
#[inline(always)]
fn hermite_minimum(d0: f64, d1: f64, s0: f64, s1: f64) -> f64 {
    // D(θ) = a θ³ + b θ² + s0 θ + d0; D'(θ) = 3a θ² + 2b θ + s0 changes sign once.
    let a = 2.0 * (d0 - d1) + s0 + s1;
    let b = 3.0 * (d1 - d0) - 2.0 * s0 - s1;
    let discriminant = (b * b - 3.0 * a * s0).max(0.0);
    let q = -(b + b.signum() * discriminant.sqrt());
    // Each candidate θ in [0, 1] lowers the ends' minimum (selects rather
    // than a filter over the two).
    let first = if a != 0.0 { q / (3.0 * a) } else { f64::NAN };
    let second = if q != 0.0 { s0 / q } else { f64::NAN };
    let value = |t: f64| ((a * t + b) * t + s0) * t + d0;
    let lower = |minimum: f64, t: f64| {
        let at = value(t);
        if (0.0..=1.0).contains(&t) {
            minimum.min(at)
        } else {
            minimum
        }
    };
    lower(lower(d0.min(d1), first), second)
}

/// Whether an interior minimum of the squared distance (values `d0`, `d1`,
/// θ-rates `s0` < 0 < `s1`) may beat `minimum` for a `ring`: its cubic
/// estimate, lowered by its own dip below the ends, is compared.
#[inline(always)]
fn may_beat(minimum: f64, ring: f64, [d0, d1, s0, s1]: [f64; 4]) -> bool {
    let estimate = hermite_minimum(d0, d1, s0, s1).max(0.0).sqrt();
    let ends = d0.min(d1).max(0.0).sqrt();
    estimate - ring - (ends - estimate) < minimum
}

/// The quantities of a state the moments are judged by.
#[derive(Clone, Copy, Debug)]
struct Judged {
    /// The largest distance of a follower from its ghost target.
    formation_error: f64,
    /// The largest distance of a leader from its target.
    leader_distance: f64,
    /// The convergence margin: < 0 exactly when the flock is converged.
    convergence: f64,
}

impl Judged {
    /// Judges `state` of `model` (the targets as the field has them).
    fn of(model: &Model, state: &[f64]) -> Self {
        let angle = model.formation_angle(state);
        // (The fixed offsets turn by nothing: no sine to take.)
        let turn = if angle == 0.0 {
            (0.0, 1.0)
        } else {
            angle.sin_cos()
        };
        Self::with_targets(model, state, |i| {
            let followed = model.leader_position_of(i, state);
            let [tx, ty, _] = model.turned_target_with(i, followed, angle, turn);
            [tx, ty]
        })
    }

    /// Judges `state`, which `ws` evaluated (its targets are the state's).
    /// A slide's targets move until it ends, so a sliding flock is judged by
    /// its slots (where the targets come to rest), as [`Judged::of`] does.
    fn of_evaluated(model: &Model, state: &[f64], ws: &Workspace) -> Self {
        if model.slide.is_some() {
            return Self::of(model, state);
        }
        Self::with_targets(model, state, |i| [ws.target_x[i], ws.target_y[i]])
    }

    /// Judges `state` with boid i's target `target(i)`.
    fn with_targets(model: &Model, state: &[f64], target: impl Fn(usize) -> [f64; 2]) -> Self {
        // The followers' largest squared distance, one square root at the end.
        let mut formation_squared: f64 = 0.0;
        let mut leader_distance: f64 = 0.0;
        let mut leaders_margin = f64::NEG_INFINITY;
        let (mut max_speed, mut max_turn): (f64, f64) = (0.0, 0.0);
        for i in 0..model.boid_count {
            let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
            max_speed = max_speed.max(s[V].abs());
            max_turn = max_turn.max(s[OMEGA].abs());
            let [tx, ty] = target(i);
            let (dx, dy) = (s[X] - tx, s[Y] - ty);
            if model.is_leader(i) {
                let distance = dx.hypot(dy);
                leader_distance = leader_distance.max(distance);
                leaders_margin = leaders_margin.max(distance - model.head_of(i).target_radius);
            } else {
                formation_squared = formation_squared.max(dx * dx + dy * dy);
            }
        }
        let formation_error = formation_squared.sqrt();
        let convergence = leaders_margin
            .max(formation_error - model.target_radius)
            .max(max_speed - REST_SPEED)
            .max(max_turn - REST_SPEED);
        Self {
            formation_error,
            leader_distance,
            convergence,
        }
    }
}

/// The formation error (the largest distance of a follower from its ghost
/// target) and the leader's distance from its target (the farthest leader,
/// with several flocks) at `state`.
pub fn formation_of(model: &Model, state: &[f64]) -> (f64, f64) {
    let judged = Judged::of(model, state);
    (judged.formation_error, judged.leader_distance)
}

/// The first θ in [`from`, 1] at which `measure` of the state falls below
/// `limit`, given its values at `from` and at 1 (the latter below it).
fn first_below(
    judged_at: &mut impl FnMut(f64) -> Judged,
    measure: fn(&Judged) -> f64,
    limit: f64,
    from: f64,
    at_from: f64,
    at_end: f64,
) -> f64 {
    if at_from < limit {
        from
    } else {
        locate_root(
            |theta| measure(&judged_at(theta)) - limit,
            [from, 1.0],
            [at_from - limit, at_end - limit],
        )
    }
}

/// Each flock's route from `state` (its leader's position there) to its target.
fn routes_of(model: &Model, state: &[f64]) -> Vec<Option<Route>> {
    (0..model.flock_count())
        .map(|flock| {
            let head = model
                .flocks
                .get(flock)
                .copied()
                .unwrap_or_else(|| model.head_of(0));
            let origin = [
                *state.get(BOID_DIM * head.leader + X)?,
                *state.get(BOID_DIM * head.leader + Y)?,
            ];
            let (dx, dy) = (head.target[0] - origin[0], head.target[1] - origin[1]);
            let length = dx.hypot(dy);
            (length > 0.0 && length.is_finite()).then(|| Route {
                origin,
                along: [dx / length, dy / length],
                length,
            })
        })
        .collect()
}

/// What a clearance is measured to.
#[derive(Clone, Copy)]
enum Other {
    Repeller(RepellerKind),
    Boid(usize),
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
                    lateral: None,
                })
                .collect()
        };
        Self {
            min_obstacle_clearance: f64::INFINITY,
            min_wall_clearance: f64::INFINITY,
            min_boid_clearance: f64::INFINITY,
            obstacle_approach: None,
            wall_approach: None,
            boid_approach: None,
            max_abs_v: 0.0,
            max_abs_omega: 0.0,
            max_l_increase: 0.0,
            max_l_rate_from_motion: 0.0,
            converged_since: None,
            formation_error: 0.0,
            leader_distance: 0.0,
            lyapunov: f64::NAN,
            passages,
            routes: Vec::new(),
            moments: Moments::default(),
            started: false,
            scratch: Scratch::default(),
        }
    }

    /// Bytes these metrics hold (for history budgets).
    pub fn size_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.passages.len() * std::mem::size_of::<Passage>()
            + self.routes.len() * std::mem::size_of::<Option<Route>>()
    }

    /// Forgets the extremes so far (minima, maxima and where they were), to
    /// measure them from the state at `time_secs` on: a prediction reports
    /// the extremes of its future alone.
    pub fn restart_extremes(&mut self, model: &Model, state: &[f64], time_secs: f64) {
        self.min_obstacle_clearance = f64::INFINITY;
        self.min_wall_clearance = f64::INFINITY;
        self.min_boid_clearance = f64::INFINITY;
        self.obstacle_approach = None;
        self.wall_approach = None;
        self.boid_approach = None;
        self.max_abs_v = 0.0;
        self.max_abs_omega = 0.0;
        self.note_point_extremes(model, state, time_secs);
    }

    /// Folds in the state at `time_secs` on its own (the start, or the state
    /// after an edit), whose evaluation is `ws`.
    pub fn observe(&mut self, model: &Model, state: &[f64], ws: &Workspace, time_secs: f64) {
        if !self.started {
            self.routes = routes_of(model, state);
        }
        self.note_values(ws);
        self.note_point_extremes(model, state, time_secs);
        let judged = Judged::of_evaluated(model, state, ws);
        self.formation_error = judged.formation_error;
        self.leader_distance = judged.leader_distance;
        if judged.convergence < 0.0 {
            self.converged_since.get_or_insert(time_secs);
        } else {
            self.converged_since = None;
        }
        let moments = &mut self.moments;
        if moments.formed_at.is_none()
            && moments.split_at.is_none()
            && judged.formation_error < FORMATION_TOLERANCE
        {
            moments.formed_at = Some(time_secs);
        }
        if moments.arrived_at.is_none() && judged.leader_distance < model.target_radius {
            moments.arrived_at = Some(time_secs);
        }
        self.started = true;
    }

    // A numerical kernel, long on purpose: the moments of one step located on its dense
    // output in one pass (each root shares the step's evaluations).
    /// Folds in an accepted step ending at `time_secs`: `dense` is its
    /// continuous solution, `state` its end and `ws` the evaluation there. A
    /// step with no continuous solution of its own (a landing below the
    /// resolution of t moves only the clock) counts as a point.
    pub fn observe_step(
        &mut self,
        model: &Model,
        dense: &DenseStep,
        state: &[f64],
        ws: &Workspace,
        time_secs: f64,
    ) {
        if dense.is_empty() || dense.len() != state.len() || dense.t1() != time_secs {
            self.observe(model, state, ws, time_secs);
            return;
        }
        self.note_values(ws);
        self.note_step_extremes(model, dense, state, ws);
        let start = Judged {
            formation_error: self.formation_error,
            leader_distance: self.leader_distance,
            convergence: if self.converged_since.is_some() {
                -1.0
            } else {
                1.0
            },
        };
        let end = Judged::of_evaluated(model, state, ws);
        self.formation_error = end.formation_error;
        self.leader_distance = end.leader_distance;
        let mut scratch = Vec::new();
        let mut judged_at = |theta: f64| {
            dense.state_at(theta, &mut scratch);
            Judged::of(model, &scratch)
        };
        let time_at = |theta: f64| dense.t0 + theta * dense.h;
        let formation = |j: &Judged| j.formation_error;
        if self.moments.formed_at.is_none()
            && self.moments.split_at.is_none()
            && end.formation_error < FORMATION_TOLERANCE
        {
            let theta = first_below(
                &mut judged_at,
                formation,
                FORMATION_TOLERANCE,
                0.0,
                start.formation_error,
                end.formation_error,
            );
            self.moments.formed_at = Some(time_at(theta));
        }
        if self.moments.arrived_at.is_none() && end.leader_distance < model.target_radius {
            let theta = first_below(
                &mut judged_at,
                |j| j.leader_distance,
                model.target_radius,
                0.0,
                start.leader_distance,
                end.leader_distance,
            );
            self.moments.arrived_at = Some(time_at(theta));
        }
        if end.convergence < 0.0 {
            if self.converged_since.is_none() {
                let at_start = judged_at(0.0).convergence;
                let theta = first_below(
                    &mut judged_at,
                    |j| j.convergence,
                    0.0,
                    0.0,
                    at_start,
                    end.convergence,
                );
                self.converged_since = Some(time_at(theta));
            }
        } else {
            self.converged_since = None;
        }
        self.note_crossings(model, dense);
        let moments = self.moments;
        if moments.rejoined_at.is_none()
            && moments.split_at.is_some()
            && let Some(passed) = moments.passed_at
            && end.formation_error < FORMATION_TOLERANCE
        {
            // From the passage on, if it happened in this step.
            let from = dense.theta_of(passed);
            let at_from = if from > 0.0 {
                judged_at(from).formation_error
            } else {
                start.formation_error
            };
            let theta = first_below(
                &mut judged_at,
                formation,
                FORMATION_TOLERANCE,
                from,
                at_from,
                end.formation_error,
            );
            self.moments.rejoined_at = Some(time_at(theta).max(passed));
        }
        self.started = true;
    }

    /// L, its rise and ∂L/∂t at the state `ws` evaluated.
    fn note_values(&mut self, ws: &Workspace) {
        if self.started && ws.lyapunov > self.lyapunov {
            self.max_l_increase = self.max_l_increase.max(ws.lyapunov - self.lyapunov);
        }
        self.lyapunov = ws.lyapunov;
        self.max_l_rate_from_motion = self.max_l_rate_from_motion.max(ws.f_tau);
    }

    /// Keeps `clearance` of `boid` to `other` at `time_secs` if it is the tightest yet.
    fn keep(
        &mut self,
        other: Other,
        boid: usize,
        clearance: f64,
        time_secs: f64,
        position: [f64; 2],
    ) {
        let (minimum, approach, index) = match other {
            Other::Repeller(RepellerKind::Disk(k)) => (
                &mut self.min_obstacle_clearance,
                &mut self.obstacle_approach,
                k,
            ),
            Other::Repeller(RepellerKind::Wall(k)) => {
                (&mut self.min_wall_clearance, &mut self.wall_approach, k)
            }
            Other::Boid(j) => (&mut self.min_boid_clearance, &mut self.boid_approach, j),
        };
        if clearance < *minimum {
            *minimum = clearance;
            *approach = Some(Approach {
                clearance,
                time_secs,
                boid,
                other: index,
                position,
            });
        }
    }

    /// The clearances and speeds of one state.
    fn note_point_extremes(&mut self, model: &Model, state: &[f64], time_secs: f64) {
        let n = model.boid_count;
        let position = |i: usize| [state[BOID_DIM * i + X], state[BOID_DIM * i + Y]];
        let repellers: Vec<Repeller> = model.repellers_at(time_secs).collect();
        let two_rv = 2.0 * model.protective_radius;
        for i in 0..n {
            let p = position(i);
            self.max_abs_v = self.max_abs_v.max(state[BOID_DIM * i + V].abs());
            self.max_abs_omega = self.max_abs_omega.max(state[BOID_DIM * i + OMEGA].abs());
            for repeller in &repellers {
                let clearance = repeller.clearance(p);
                self.keep(Other::Repeller(repeller.kind), i, clearance, time_secs, p);
            }
            for j in i + 1..n {
                let q = position(j);
                let clearance = (p[0] - q[0]).hypot(p[1] - q[1]) - two_rv;
                self.keep(Other::Boid(j), i, clearance, time_secs, p);
            }
        }
    }

    /// The smallest clearance kept so far from what `other` is one of.
    fn minimum(&self, other: Other) -> f64 {
        match other {
            Other::Repeller(RepellerKind::Disk(_)) => self.min_obstacle_clearance,
            Other::Repeller(RepellerKind::Wall(_)) => self.min_wall_clearance,
            Other::Boid(_) => self.min_boid_clearance,
        }
    }

    /// Whether a clearance of √`distance_squared` − `ring` would be the
    /// tightest yet (compared squared: a square root only for a new minimum).
    fn tighter(minimum: f64, distance_squared: f64, ring: f64) -> bool {
        let bound = minimum + ring;
        bound > 0.0 && distance_squared < bound * bound
    }

    /// The clearances and speeds over a step: the end state, and the minimum
    /// (maximum) inside where the rate turns there.
    // A numerical kernel: one pass over boids and what they clear, kept whole
    // for the per-boid values it shares (positions and rates at both ends).
    fn note_step_extremes(
        &mut self,
        model: &Model,
        dense: &DenseStep,
        state: &[f64],
        ws: &Workspace,
    ) {
        let n = model.boid_count;
        let (t0, t1, h) = (dense.t0, dense.t1(), dense.h);
        let ix = |i: usize| BOID_DIM * i + X;
        let iy = |i: usize| BOID_DIM * i + Y;
        let at =
            |i: usize, theta: f64| [dense.component(ix(i), theta), dense.component(iy(i), theta)];
        let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
        let minus = |a: [f64; 2], b: [f64; 2]| [a[0] - b[0], a[1] - b[1]];
        // Positions and rates of every boid at both ends, once.
        let mut scratch = std::mem::take(&mut self.scratch);
        let rate_at_start = |i: usize| [dense.rate_at_start(ix(i)), dense.rate_at_start(iy(i))];
        let rate_at_end = |i: usize| [dense.rate_at_end(ix(i)), dense.rate_at_end(iy(i))];
        scratch.p0.clear();
        scratch.p0.extend((0..n).map(|i| at(i, 0.0)));
        scratch.p1.clear();
        scratch
            .p1
            .extend((0..n).map(|i| [state[ix(i)], state[iy(i)]]));
        scratch.r0.clear();
        scratch.r0.extend((0..n).map(rate_at_start));
        scratch.r1.clear();
        scratch.r1.extend((0..n).map(rate_at_end));
        let Scratch { p0, p1, r0, r1 } = &scratch;
        // Speeds: |v| and |ω| at the end, and their maximum inside where
        // d(v²)/dt = 2 v σ turns from rising to falling.
        for i in 0..n {
            for (j, maximum) in [
                (BOID_DIM * i + V, &mut self.max_abs_v),
                (BOID_DIM * i + OMEGA, &mut self.max_abs_omega),
            ] {
                *maximum = maximum.max(state[j].abs());
                let rising = dense.component(j, 0.0) * dense.rate_at_start(j) > 0.0;
                let falling = state[j] * dense.rate_at_end(j) < 0.0;
                if rising && falling {
                    let (_, negative_square) =
                        locate_minimum(|theta| -dense.component(j, theta).powi(2));
                    *maximum = maximum.max((-negative_square).max(0.0).sqrt());
                }
            }
        }
        // The evaluation at the end already has the smallest end clearances:
        // which pair holds one is looked for only when it is a new minimum.
        let (end_obstacle, end_boid) = crate::sim::clearances_of(model, ws);
        let obstacle_end_may_beat = end_obstacle < self.min_obstacle_clearance;
        let wall_end_may_beat = ws.min_wall_clearance < self.min_wall_clearance;
        let boid_end_may_beat = end_boid < self.min_boid_clearance;
        let repellers = model.repellers_at(t0).zip(model.repellers_at(t1));
        for (start, end) in repellers {
            let other = Other::Repeller(end.kind);
            let (v0, v1) = (
                model.repeller_velocity(start.kind, t0),
                model.repeller_velocity(end.kind, t1),
            );
            let end_may_beat = match end.kind {
                RepellerKind::Disk(_) => obstacle_end_may_beat,
                RepellerKind::Wall(_) => wall_end_may_beat,
            };
            let ring = end.ring;
            for i in 0..n {
                let (o0, o1) = (start.offset(p0[i]), end.offset(p1[i]));
                let o1_squared = dot(o1, o1);
                if end_may_beat && Self::tighter(self.minimum(other), o1_squared, ring) {
                    self.keep(other, i, o1_squared.sqrt() - ring, t1, p1[i]);
                }
                // θ-rates of the squared distance at the ends. A wall's
                // nearest point slides along the segment (or sits at an end,
                // moving with the wall): the offset's rate is p' − v then too.
                let s0 = 2.0 * h * dot(o0, minus(r0[i], v0));
                let s1 = 2.0 * h * dot(o1, minus(r1[i], v1));
                if s0 < 0.0
                    && s1 > 0.0
                    && may_beat(self.minimum(other), ring, [dot(o0, o0), o1_squared, s0, s1])
                {
                    let square = |theta: f64| {
                        let repeller = model.repeller_at(end.kind, t0 + theta * h).unwrap_or(end);
                        let o = repeller.offset(at(i, theta));
                        dot(o, o)
                    };
                    let (theta, d2) = locate_minimum(square);
                    self.keep(other, i, d2.sqrt() - ring, t0 + theta * h, at(i, theta));
                }
            }
        }
        // The pairs: each row's candidates for the tightest boid clearance
        // (at the end, or inside the step where the pair turns from closing
        // to opening), filtered against the minimum before the step; rows on
        // rayon's threads for a large flock. They are kept in row order, so
        // the minimum and where it is come out as one sequential pass gives
        // (a candidate looser than the running minimum is not kept).
        let two_rv = 2.0 * model.protective_radius;
        let before = self.min_boid_clearance;
        // The pair test's inputs by coordinate (structure of arrays, for the vector units).
        let column = |points: &[[f64; 2]], axis: usize| -> Vec<f64> {
            points.iter().map(|p| p[axis]).collect()
        };
        let columns = PairColumns {
            p0: [column(p0, 0), column(p0, 1)],
            p1: [column(p1, 0), column(p1, 1)],
            r0: [column(r0, 0), column(r0, 1)],
            r1: [column(r1, 0), column(r1, 1)],
        };
        let bound = before + two_rv;
        let end_bound_squared = if boid_end_may_beat && bound > 0.0 {
            bound * bound
        } else {
            f64::NEG_INFINITY
        };
        let row = |i: usize| -> Vec<PairCandidate> {
            let mut flagged = Vec::new();
            let limits = [before, two_rv];
            match ws.kernel {
                // The body inlined here, built for the baseline CPU.
                crate::sim::potential::PairKernel::Baseline => {
                    pair_row_flags(
                        i,
                        &columns,
                        2.0 * h,
                        limits,
                        end_bound_squared,
                        &mut flagged,
                    );
                }
                crate::sim::potential::PairKernel::Detected => pair_row_flags_detected(
                    i,
                    &columns,
                    2.0 * h,
                    limits,
                    end_bound_squared,
                    &mut flagged,
                ),
            }
            let mut found = Vec::new();
            // The flagged pairs again, one by one, as the scalar test reads them.
            for j in flagged {
                let d0 = minus(p0[i], p0[j]);
                let s0 = 2.0 * h * dot(d0, minus(r0[i], r0[j]));
                let d1 = minus(p1[i], p1[j]);
                let d1_squared = dot(d1, d1);
                if boid_end_may_beat && Self::tighter(before, d1_squared, two_rv) {
                    found.push((j, d1_squared.sqrt() - two_rv, t1, p1[i]));
                }
                if s0 >= 0.0 {
                    continue;
                }
                let s1 = 2.0 * h * dot(d1, minus(r1[i], r1[j]));
                if s1 > 0.0 && may_beat(before, two_rv, [dot(d0, d0), d1_squared, s0, s1]) {
                    let square = |theta: f64| {
                        let d = minus(at(i, theta), at(j, theta));
                        dot(d, d)
                    };
                    let (theta, d2) = locate_minimum(square);
                    found.push((j, d2.sqrt() - two_rv, t0 + theta * h, at(i, theta)));
                }
            }
            found
        };
        let rows: Vec<Vec<PairCandidate>> = if n >= crate::sim::potential::PARALLEL_MIN_BOIDS {
            use rayon::prelude::*;
            (0..n).into_par_iter().map(row).collect()
        } else {
            (0..n).map(row).collect()
        };
        for (i, found) in rows.into_iter().enumerate() {
            for (j, clearance, time_secs, position) in found {
                self.keep(Other::Boid(j), i, clearance, time_secs, position);
            }
        }
        self.scratch = scratch;
    }

    /// The crossings of the obstacles' line in a step, located: a boid
    /// crosses when its distance along its flock's route reaches the fixed
    /// disks' mean one ([`Gate`]); its side is where it is across the route then.
    fn note_crossings(&mut self, model: &Model, dense: &DenseStep) {
        if self.passages.is_empty() || self.moments.passed_at.is_some() {
            return;
        }
        // The gate of each flock's route (a moving disk is not a gate).
        let gates: Vec<Option<(Route, Gate)>> = self
            .routes
            .iter()
            .map(|route| route.and_then(|route| Some((route, Gate::across(&route, model)?))))
            .collect();
        let mut crossed = false;
        for (i, passage) in self.passages.iter_mut().enumerate() {
            if passage.side != PassageSide::DidNotPass {
                continue;
            }
            let Some(Some((route, gate))) = gates.get(model.flock_index(i)) else {
                continue;
            };
            let (ix, iy) = (BOID_DIM * i + X, BOID_DIM * i + Y);
            let at =
                |theta: f64| route.frame([dense.component(ix, theta), dense.component(iy, theta)]);
            let (s0, s1) = (at(0.0)[0] - gate.line, at(1.0)[0] - gate.line);
            if !(s0 < 0.0 && s1 >= 0.0) {
                continue;
            }
            let theta = locate_root(|theta| at(theta)[0] - gate.line, [0.0, 1.0], [s0, s1]);
            let lateral = at(theta)[1];
            passage.side = gate.side(lateral);
            passage.lateral = Some(lateral);
            passage.time_secs = Some(dense.t0 + theta * dense.h);
            crossed = true;
        }
        if crossed {
            self.note_passage_moments();
        }
    }

    /// The split and the passage from the crossings so far.
    fn note_passage_moments(&mut self) {
        let moments = &mut self.moments;
        let crossed: Vec<&Passage> = self
            .passages
            .iter()
            .filter(|p| p.side != PassageSide::DidNotPass)
            .collect();
        if moments.split_at.is_none() && crossed.iter().any(|p| p.side != crossed[0].side) {
            moments.split_at = crossed.iter().filter_map(|p| p.time_secs).reduce(f64::min);
            // Formed means formed before the split (it is known only now, at a later
            // crossing): a formation first met after the split is its rejoin.
            if let (Some(formed), Some(split)) = (moments.formed_at, moments.split_at)
                && formed >= split
            {
                moments.formed_at = None;
            }
        }
        if moments.passed_at.is_none()
            && !self.passages.is_empty()
            && crossed.len() == self.passages.len()
        {
            moments.passed_at = crossed.iter().filter_map(|p| p.time_secs).reduce(f64::max);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cubic_estimate_finds_the_interior_minimum() {
        // D(θ) = (θ − 0.3)² + 0.5 as a cubic: D0 = 0.59, D1 = 0.99, rates −0.6 and 1.4.
        let estimate = hermite_minimum(0.59, 0.99, -0.6, 1.4);
        assert!((estimate - 0.5).abs() < 1e-12, "{estimate}");
        // A true cubic: D = θ³ − θ + 1, minimum at θ = 1/√3.
        let (d0, d1, s0, s1) = (1.0, 1.0, -1.0, 2.0);
        let t = 1.0 / 3f64.sqrt();
        let expected = t * t * t - t + 1.0;
        assert!((hermite_minimum(d0, d1, s0, s1) - expected).abs() < 1e-12);
    }
}
