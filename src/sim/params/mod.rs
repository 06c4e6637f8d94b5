//! Live-tunable simulation parameters ([`SimParams`]) and their validation into a
//! dense [`Model`].
//!
//! How it works: everything a user may change while the flock moves (gains,
//! formation, obstacles, limits, the leader's target, the attraction form, the
//! integrator tolerances) lives here, as it is written in a scenario file. Each
//! number has one declaration in [`spec`] (key, meaning, unit, default, validity,
//! panel range): the `Default` impls below and [`SimParams::validate`] read it.
//! Gains may be one number for all boids, one per boid, or one per pair
//! ([`per_boid`]); they keep that shape so that a saved scenario round-trips
//! exactly. `validate` turns them into the dense arrays the controller reads,
//! refusing anything outside the domain of the paper's Lyapunov function with a
//! message that names the key, the value and what would be valid.

pub mod formation;
pub mod handover;
pub mod per_boid;
pub mod spec;

use serde::{Deserialize, Serialize};

pub use formation::{FormationPreset, FormationRotate, FormationSpec};
pub use per_boid::{LeaderAndFollowers, PerBoid, PerPair};

use crate::sim::attraction::Attraction;
use crate::sim::method::Method;
use crate::sim::model::{BetaTable, FlockHead, Model, Motion, Rotation};
use crate::sim::parking::{ParkingMode, Slide};
use crate::sim::problem::{Problem, Problems, Validity};
use spec::{ParamSpec, Slot};

// ---------------------------------------------------------------------------

/// Boid body dimensions and clearance (paper Section 2; [`spec::L1`] …).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Body {
    /// Axle distance l_1 ([`spec::L1`]).
    pub l1: f64,
    /// Axle length l_2 ([`spec::L2`]).
    pub l2: f64,
    /// Clearance ε_1 along the body ([`spec::EPSILON1`]).
    pub epsilon1: f64,
    /// Clearance ε_2 across the body ([`spec::EPSILON2`]).
    pub epsilon2: f64,
}

impl Default for Body {
    fn default() -> Self {
        Self {
            l1: spec::L1.default.scalar(),
            l2: spec::L2.default.scalar(),
            epsilon1: spec::EPSILON1.default.scalar(),
            epsilon2: spec::EPSILON2.default.scalar(),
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
    /// Maximum translational speed v_max ([`spec::V_MAX`]).
    pub v_max: f64,
    /// Minimum turning radius ρ_min ([`spec::RHO_MIN`]); ω_max = v_max / ρ_min.
    pub rho_min: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            v_max: spec::V_MAX.default.scalar(),
            rho_min: spec::RHO_MIN.default.scalar(),
        }
    }
}

/// The leader's target disk (paper Section 3.1.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Target {
    /// Centre t_11 ([`spec::TARGET_X`]).
    pub x: f64,
    /// Centre t_12 ([`spec::TARGET_Y`]).
    pub y: f64,
    /// Radius rt_1 ([`spec::TARGET_RADIUS`]): the leader has arrived within it.
    pub radius: f64,
}

impl Default for Target {
    fn default() -> Self {
        Self {
            x: spec::TARGET_X.default.scalar(),
            y: spec::TARGET_Y.default.scalar(),
            radius: spec::TARGET_RADIUS.default.scalar(),
        }
    }
}

/// The panel's range of obstacle radii (length units; the model needs > 0).
pub const OBSTACLE_RADIUS_RANGE: std::ops::RangeInclusive<f64> = 0.05..=20.0;

/// The panel's range of wall half-thicknesses (length units; the model needs > 0).
pub const WALL_HALF_THICKNESS_RANGE: std::ops::RangeInclusive<f64> = 0.01..=10.0;

/// Most boids a scenario may hold. Every evaluation of L is O(n²) (the pair
/// terms are exact, never cut off), β is an n × n table and a Rosenbrock step
/// factors a dense 5n × 5n matrix (200 MB at this size): beyond it a run would
/// take hours per simulated second, and a file of 10⁶ boids would ask for
/// terabytes, so it is refused before anything is allocated.
pub const MAX_BOIDS: usize = 1000;
/// Refuses a flock size outside 1..=[`MAX_BOIDS`] given on the command line as `flag`.
pub fn check_boid_count(flag: &str, n: usize) -> Result<(), String> {
    if (1..=MAX_BOIDS).contains(&n) {
        Ok(())
    } else {
        Err(format!("{flag} is {n}; give 1..={MAX_BOIDS}"))
    }
}

/// Most disks, and most walls, a scenario may hold (α is an n × m table).
pub const MAX_OBSTACLES: usize = 1000;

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
    /// Moves at this velocity (length units / s) from (x, y): o_k(t) = o_k + v t,
    /// or back and forth between (x, y) and `bounce_to` at that speed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 2]>,
    /// With `velocity`: the other end of a back-and-forth path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounce_to: Option<[f64; 2]>,
    /// Moves round a circle instead, starting at (x, y)'s angle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orbit: Option<Orbit>,
}

/// A circular path of a moving obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orbit {
    /// Its centre (length units).
    pub centre: [f64; 2],
    /// Its radius (length units, > 0).
    pub radius: f64,
    /// Time of one turn (s, ≠ 0; negative turns clockwise).
    pub period: f64,
}

impl Obstacle {
    /// Its path, from its centre (x, y).
    fn path(&self) -> Path {
        Path::new(
            [self.x, self.y],
            "(x, y)",
            (self.velocity, self.bounce_to, self.orbit),
        )
    }

    /// The same obstacle with its start at `start` and its whole path (the
    /// bounce's other end, the orbit's centre) moved with it.
    pub fn moved_to(&self, start: [f64; 2]) -> Self {
        let delta = [start[0] - self.x, start[1] - self.y];
        Self {
            x: start[0],
            y: start[1],
            bounce_to: self
                .bounce_to
                .map(|to| [to[0] + delta[0], to[1] + delta[1]]),
            orbit: self.orbit.map(|orbit| Orbit {
                centre: [orbit.centre[0] + delta[0], orbit.centre[1] + delta[1]],
                ..orbit
            }),
            ..*self
        }
    }

    /// A fixed disk.
    pub fn fixed(x: f64, y: f64, radius: f64) -> Self {
        Self {
            x,
            y,
            radius,
            velocity: None,
            bounce_to: None,
            orbit: None,
        }
    }
}

/// A wall segment (a capsule): the minimum-distance barrier of `sim::wall`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// One end point a_k (length units).
    pub from: [f64; 2],
    /// The other end point b_k (length units; equal to `from` makes a disk).
    pub to: [f64; 2],
    /// Half-thickness h_k (length units, > 0): the wall is every point within h_k of the segment.
    pub half_thickness: f64,
    /// Moves (without turning) at this velocity: both ends by v t, or back
    /// and forth with `bounce_to` (where `from` goes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[f64; 2]>,
    /// With `velocity`: where `from` goes before it comes back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounce_to: Option<[f64; 2]>,
    /// Moves round a circle instead (without turning), `from` on it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orbit: Option<Orbit>,
}

impl Wall {
    /// Its path, `from` the point that moves.
    fn path(&self) -> Path {
        Path::new(
            self.from,
            "from",
            (self.velocity, self.bounce_to, self.orbit),
        )
    }

    /// A wall that stays where it is.
    pub fn fixed(from: [f64; 2], to: [f64; 2], half_thickness: f64) -> Self {
        Self {
            from,
            to,
            half_thickness,
            velocity: None,
            bounce_to: None,
            orbit: None,
        }
    }
}

/// Tuning and convergence gains (paper eq. 4.1–4.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gains {
    /// Obstacle avoidance α_ik ([`spec::ALPHA`]): number, per boid, or n × m table.
    pub alpha: PerPair,
    /// Boid avoidance β_ij ([`spec::BETA`]): number, per boid, or n × n table (diagonal ignored).
    pub beta: PerPair,
    /// Speed-limit avoidance γ_is ([`spec::GAMMA`]): number, per boid, or n × 2 table (v, ω).
    pub gamma: PerPair,
    /// Wall avoidance α_wall,ik ([`spec::ALPHA_WALL`]): number, per boid, or n × walls table.
    pub alpha_wall: PerPair,
    /// Translational convergence δ_i1 ([`spec::DELTA1`]).
    pub delta1: PerBoid,
    /// Rotational convergence δ_i2 ([`spec::DELTA2`]).
    pub delta2: PerBoid,
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            alpha: spec::ALPHA.default.per_pair(),
            beta: spec::BETA.default.per_pair(),
            gamma: spec::GAMMA.default.per_pair(),
            alpha_wall: spec::ALPHA_WALL.default.per_pair(),
            delta1: spec::DELTA1.default.per_boid(),
            delta2: spec::DELTA2.default.per_boid(),
        }
    }
}

/// Adaptive integrator settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntegratorParams {
    /// Which method (default: `auto`).
    pub method: Method,
    /// Relative tolerance of the local error ([`spec::RTOL`]).
    pub rtol: f64,
    /// Absolute tolerance of the local error ([`spec::ATOL`]).
    pub atol: f64,
    /// Largest step ([`spec::MAX_STEP`]).
    pub max_step_secs: f64,
}

impl Default for IntegratorParams {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            rtol: spec::RTOL.default.scalar(),
            atol: spec::ATOL.default.scalar(),
            max_step_secs: spec::MAX_STEP.default.scalar(),
        }
    }
}

// ---------------------------------------------------------------------------

/// Everything that may change while the simulation runs, without a reset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimParams {
    /// The attraction form (default: `quadratic`).
    pub attraction: Attraction,
    /// Final orientation t_i3 of each boid ([`spec::FINAL_THETA`]).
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
    /// Wall segments (default: none).
    pub walls: Vec<Wall>,
    /// Gains.
    pub gains: Gains,
    /// Integrator settings.
    pub integrator: IntegratorParams,
    /// The leading boid (1-based, default: 1): it drives to `target`, every
    /// other boid to its ghost target around it; a handover changes it
    /// ([`SimParams::handed_over`]).
    pub leader: usize,
    /// Flocks 2, 3, … (default: none, one flock). Each names its boids, its
    /// leader, its target and its formation; the boids no entry names are
    /// flock 1, led by `leader` to `target` in `formation`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub flocks: Vec<FlockSpec>,
    /// How the flock parks (default: `paper`; `slide` reaches the final
    /// headings, see `sim::parking`). Left out of a saved file when `paper`.
    #[serde(skip_serializing_if = "ParkingMode::is_paper")]
    pub parking: ParkingMode,
    /// The slide's numbers (used with `parking = "slide"`; left out of a
    /// saved file at their defaults).
    #[serde(skip_serializing_if = "SlideParams::is_default")]
    pub slide: SlideParams,
}

/// The slide of `parking = "slide"` (see `sim::parking`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SlideParams {
    /// d ([`spec::SLIDE_DISTANCE`]).
    pub distance: f64,
    /// κ_s ([`spec::SLIDE_STIFFNESS`]).
    pub stiffness: f64,
    /// k_s ([`spec::SLIDE_RATE`]).
    pub rate: f64,
    /// ρ_s ([`spec::SLIDE_RADIUS`]).
    pub radius: f64,
}

impl Default for SlideParams {
    fn default() -> Self {
        Self {
            distance: spec::SLIDE_DISTANCE.default.scalar(),
            stiffness: spec::SLIDE_STIFFNESS.default.scalar(),
            rate: spec::SLIDE_RATE.default.scalar(),
            radius: spec::SLIDE_RADIUS.default.scalar(),
        }
    }
}

impl SlideParams {
    /// Whether every number is its default (then a saved file leaves the table out).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// One more flock (`[[params.flocks]]`): flock 2 is the first entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlockSpec {
    /// Its boids (1-based numbers), the leader among them.
    pub boids: Vec<usize>,
    /// Its leading boid (1-based).
    pub leader: usize,
    /// Where its leader drives.
    pub target: Target,
    /// Its followers' offsets from its leader (the preset's slots go to its
    /// followers in the order of `boids`).
    #[serde(default)]
    pub formation: FormationSpec,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            attraction: Attraction::Quadratic,
            final_theta: spec::FINAL_THETA.default.per_boid(),
            body: Body::default(),
            limits: Limits::default(),
            target: Target::default(),
            formation: FormationSpec::default(),
            obstacles: vec![
                Obstacle::fixed(25.0, 28.0, 1.5),
                Obstacle::fixed(25.0, 20.0, 1.5),
            ],
            walls: Vec::new(),
            gains: Gains::default(),
            integrator: IntegratorParams::default(),
            leader: 1,
            flocks: Vec::new(),
            parking: ParkingMode::Paper,
            slide: SlideParams::default(),
        }
    }
}

impl SimParams {
    /// The speed limits these values give: v_max and ω_max = v_max / ρ_min.
    pub fn speed_limits(&self) -> [f64; 2] {
        [self.limits.v_max, self.limits.v_max / self.limits.rho_min]
    }

    /// Validates these parameters for `boid_count` boids and expands them.
    ///
    /// Keys in the problems are relative to the `[params]` table.
    pub fn validate(&self, boid_count: usize) -> Result<Model, Problems> {
        let mut problems = Problems::default();
        let n = boid_count;
        // Sizes first: the tables below are expanded to n × n and n × m.
        if !self.check_sizes(n, &mut problems) {
            return Err(problems);
        }
        self.check_scalars(n, &mut problems);
        let leader = self.leader.saturating_sub(1).min(n.saturating_sub(1));
        let (flock_of, flocks) = self.flocks_of(n, leader, &mut problems);
        let leaders: Vec<usize> = flocks.iter().map(|flock| flock.leader).collect();
        let mut final_theta = expand_per_boid(&spec::FINAL_THETA, self, n, leader, &mut problems);
        let offsets = self.formation_offsets(n, &flock_of, &flocks, &mut problems);
        let protective_radius = self.body.protective_radius();
        let (obstacles, obstacle_motion) = self.checked_obstacles(&mut problems);
        let obstacle_rings = obstacles.iter().map(|o| o[2] + protective_radius).collect();
        let (walls, wall_motion) = self.checked_walls(&mut problems);
        let wall_rings = walls.iter().map(|w| w[4] + protective_radius).collect();
        let columns = (obstacles.len(), walls.len());
        let alpha = expand_per_pair(&spec::ALPHA, self, n, columns, &mut problems);
        let alpha_wall = expand_per_pair(&spec::ALPHA_WALL, self, n, columns, &mut problems);
        let beta_dense = expand_per_pair(&spec::BETA, self, n, columns, &mut problems);
        let beta = match self.gains.beta.uniform() {
            Some(value) => BetaTable::Uniform(value),
            None => BetaTable::dense(beta_dense, n),
        };
        let gamma = expand_per_pair(&spec::GAMMA, self, n, columns, &mut problems)
            .chunks_exact(2)
            .map(|pair| [pair[0], pair[1]])
            .collect();
        let mut delta1 = expand_per_boid(&spec::DELTA1, self, n, leader, &mut problems);
        let mut delta2 = expand_per_boid(&spec::DELTA2, self, n, leader, &mut problems);
        self.split_values_to_every_leader(&leaders, [&mut final_theta, &mut delta1, &mut delta2]);
        let rotation = self.rotation(flocks.len(), &mut problems);
        let integrator = &self.integrator;
        let method = integrator.method.resolved(self.attraction);

        let model = Model {
            attraction: self.attraction,
            boid_count: n,
            l1: self.body.l1,
            l2: self.body.l2,
            protective_radius,
            v_max: self.speed_limits()[0],
            omega_max: self.speed_limits()[1],
            target: [self.target.x, self.target.y],
            target_radius: self.target.radius,
            final_theta,
            offsets,
            obstacles,
            obstacle_rings,
            obstacle_motion,
            alpha,
            walls,
            wall_rings,
            wall_motion,
            alpha_wall,
            beta,
            gamma,
            delta1,
            delta2,
            method,
            rtol: integrator.rtol,
            atol: integrator.atol,
            max_step_secs: integrator.max_step_secs,
            rotation,
            leader,
            flock_of,
            flocks,
            slide: None,
        };
        let model = self.with_slide(model, &mut problems);
        problems.into_result(model)
    }

    /// `model` with the slide of `parking = "slide"`: each boid's direction
    /// w_i (see `sim::parking`), and a slide that crosses a fixed obstacle's
    /// ring refused, naming the boid and the obstacle.
    fn with_slide(&self, mut model: Model, problems: &mut Problems) -> Model {
        if self.parking != ParkingMode::Slide || !problems.is_empty() {
            return model;
        }
        if model.flock_count() > 1 {
            // One progress s moves every target: a flock still on its way when the
            // slide has run parks as the paper's scheme does, facing the way it came.
            problems.push(Problem::new(
                "parking",
                format!(
                    "is \"slide\" with {} flocks; the slide parks one flock: its progress s is one \
                     for the whole scene, so a flock that arrives after the slide has run parks \
                     without its heading (lane-merge with final_theta = 0.6 and the slide: flock 2 \
                     ends 0.31–0.35 rad off); use parking = \"paper\" with several flocks",
                    model.flock_count()
                ),
            ));
            return model;
        }
        let n = model.boid_count;
        let angle = model.final_formation_angle();
        let heading = |i: usize| {
            crate::sim::parking::heading_vector(model.turned_target_of(i, [0.0, 0.0], angle)[2])
        };
        let directions: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let [ex, ey] = heading(i);
                if model.is_leader(i) {
                    [ex, ey]
                } else {
                    let [lx, ly] = heading(model.leader_of(i));
                    [ex - lx, ey - ly]
                }
            })
            .collect();
        let distance = self.slide.distance;
        // Each boid's slot at rest and where its slide starts, d back along ê_i.
        for i in 0..n {
            let head = model.head_of(i);
            let [sx, sy, theta] = model.turned_target_of(i, head.target, angle);
            let [ex, ey] = crate::sim::parking::heading_vector(theta);
            let start = [sx - distance * ex, sy - distance * ey];
            for (k, [ox, oy, radius]) in model.obstacles.iter().copied().enumerate() {
                if model.obstacle_motion.get(k).copied().unwrap_or_default() != Motion::Fixed {
                    continue;
                }
                let ring = radius + model.protective_radius;
                if (sx - ox).hypot(sy - oy) <= ring {
                    // A slot inside a ring is unreachable in either mode; the slide adds nothing to refuse.
                    continue;
                }
                let gap = crate::sim::wall::offset(&[start[0], start[1], sx, sy, 0.0], [ox, oy]);
                let gap = gap[0].hypot(gap[1]);
                if gap <= ring {
                    problems.push(Problem::new(
                        "slide.distance",
                        format!(
                            "is {distance}: boid {}'s target would slide from ({:.2}, {:.2}) to its slot ({sx:.2}, {sy:.2}), within {gap:.2} of obstacle {}'s centre, inside its ring ro + r_v = {ring:.2}; shorten slide.distance, move the target or the obstacle, or use parking = \"paper\"",
                            i + 1,
                            start[0],
                            start[1],
                            k + 1
                        ),
                    ));
                    return model;
                }
            }
        }
        model.slide = Some(Slide {
            distance,
            stiffness: self.slide.stiffness,
            rate: self.slide.rate,
            radius: self.slide.radius,
            directions,
        });
        model
    }

    /// A `{ leader, followers }` pair of `final_theta`, `delta1` or `delta2` gives
    /// every flock's leader the leader's value (the expansion gave it flock 1's).
    fn split_values_to_every_leader(&self, leaders: &[usize], values: [&mut Vec<f64>; 3]) {
        let [final_theta, delta1, delta2] = values;
        for (values, per_boid) in [
            (final_theta, &self.final_theta),
            (delta1, &self.gains.delta1),
            (delta2, &self.gains.delta2),
        ] {
            if let PerBoid::Split(split) = per_boid {
                for &other in leaders.iter().skip(1) {
                    if let Some(value) = values.get_mut(other) {
                        *value = split.leader;
                    }
                }
            }
        }
    }

    /// The counts: at least one boid, at most [`MAX_BOIDS`], at most
    /// [`MAX_OBSTACLES`] disks and walls. `false`: too large to go on (the
    /// gain tables would be expanded to n × n).
    fn check_sizes(&self, n: usize, problems: &mut Problems) -> bool {
        if n == 0 {
            problems.push(Problem::new(
                "boids",
                "is empty; a flock needs at least one boid (the leader)",
            ));
        }
        if n > MAX_BOIDS {
            problems.push(Problem::new(
                "boids",
                format!("has {n} boids; at most {MAX_BOIDS} (each evaluation of L is O(n²))"),
            ));
        }
        for (key, count, what) in [
            ("obstacles", self.obstacles.len(), "disks"),
            ("walls", self.walls.len(), "walls"),
        ] {
            if count > MAX_OBSTACLES {
                problems.push(Problem::new(
                    key,
                    format!("has {count} {what}; at most {MAX_OBSTACLES}"),
                ));
            }
        }
        n <= MAX_BOIDS && self.obstacles.len().max(self.walls.len()) <= MAX_OBSTACLES
    }

    /// Every scalar by its spec (the formation's sizes are the preset's to
    /// check), and the leader's number.
    fn check_scalars(&self, n: usize, problems: &mut Problems) {
        for spec in spec::LIVE {
            if let Slot::Scalar { get, .. } = spec.slot
                && spec.section != spec::Section::Formation
            {
                problems.check(spec.key, *get(self), &spec.valid, spec.meaning);
            }
        }
        if !(1..=n.max(1)).contains(&self.leader) {
            problems.push(Problem::new(
                "leader",
                format!(
                    "is {}; name the leading boid by its number, 1..={}",
                    self.leader,
                    n.max(1)
                ),
            ));
        }
    }

    /// Every boid's formation offset (a_i, b_i) from its flock's formation:
    /// flock 1's followers in boid order, another flock's in the order its
    /// `boids` lists them (its formation's slots go in that order).
    fn formation_offsets(
        &self,
        n: usize,
        flock_of: &[usize],
        flocks: &[FlockHead],
        problems: &mut Problems,
    ) -> Vec<[f64; 2]> {
        let mut offsets = vec![[0.0, 0.0]; n];
        for (f, head) in flocks.iter().enumerate() {
            let members: Vec<usize> = if f == 0 {
                (0..n).filter(|i| flock_of[*i] == 0).collect()
            } else {
                let mut listed = Vec::new();
                for i in self.flocks[f - 1].boids.iter().map(|b| b.wrapping_sub(1)) {
                    if flock_of.get(i) == Some(&f) && !listed.contains(&i) {
                        listed.push(i);
                    }
                }
                listed
            };
            let (formation, prefix) = if f == 0 {
                (&self.formation, "formation.".to_owned())
            } else {
                (
                    &self.flocks[f - 1].formation,
                    format!("flocks[{}].formation.", f - 1),
                )
            };
            let led_by = members.iter().position(|i| *i == head.leader).unwrap_or(0);
            match formation.offsets_led_by(members.len(), led_by) {
                Ok(slots) => {
                    for (member, slot) in members.iter().zip(slots) {
                        offsets[*member] = slot;
                    }
                }
                Err(formation_problems) => {
                    problems.0.extend(formation_problems.prefixed(&prefix).0);
                }
            }
        }
        offsets
    }

    /// The disks as (o_k1, o_k2, ro_k) and their paths, checked.
    fn checked_obstacles(&self, problems: &mut Problems) -> (Vec<[f64; 3]>, Vec<Motion>) {
        let mut obstacles = Vec::with_capacity(self.obstacles.len());
        let mut motion = Vec::with_capacity(self.obstacles.len());
        for (index, obstacle) in self.obstacles.iter().enumerate() {
            let key = format!("obstacles[{index}]");
            let what = format!("the radius of obstacle {}", index + 1);
            problems.check(&format!("{key}.x"), obstacle.x, &Validity::Finite, "x");
            problems.check(&format!("{key}.y"), obstacle.y, &Validity::Finite, "y");
            let radius_key = format!("{key}.radius");
            problems.check(&radius_key, obstacle.radius, &Validity::Positive, &what);
            obstacles.push([obstacle.x, obstacle.y, obstacle.radius]);
            motion.push(motion_of_path(&obstacle.path(), &key, problems));
        }
        (obstacles, motion)
    }

    /// The walls as (a_x, a_y, b_x, b_y, h_k) and their paths, checked.
    fn checked_walls(&self, problems: &mut Problems) -> (Vec<[f64; 5]>, Vec<Motion>) {
        let mut walls = Vec::with_capacity(self.walls.len());
        let mut motion = Vec::with_capacity(self.walls.len());
        for (index, wall) in self.walls.iter().enumerate() {
            let key = format!("walls[{index}]");
            for (end, point) in [("from", wall.from), ("to", wall.to)] {
                for value in point {
                    problems.check(
                        &format!("{key}.{end}"),
                        value,
                        &Validity::Finite,
                        "an end point",
                    );
                }
            }
            problems.check(
                &format!("{key}.half_thickness"),
                wall.half_thickness,
                &Validity::Positive,
                &format!("the half-thickness of wall {}", index + 1),
            );
            walls.push([
                wall.from[0],
                wall.from[1],
                wall.to[0],
                wall.to[1],
                wall.half_thickness,
            ]);
            motion.push(motion_of_path(&wall.path(), &key, problems));
        }
        (walls, motion)
    }

    /// How the formation turns, checked: a turning formation needs one flock,
    /// and `formation`'s stiffness and rate by their specs.
    fn rotation(&self, flock_count: usize, problems: &mut Problems) -> Rotation {
        if flock_count > 1 && self.formation.rotate != FormationRotate::Fixed {
            problems.push(Problem::new(
                "formation.rotate",
                format!(
                    "is \"{}\" with {} flocks; turning formations are built for one flock: set rotate = \"fixed\" or remove [[params.flocks]]",
                    self.formation.rotate.name(),
                    flock_count
                ),
            ));
        }
        match self.formation.rotate {
            FormationRotate::Fixed => Rotation::Fixed,
            FormationRotate::LeaderHeading => Rotation::LeaderHeading,
            FormationRotate::Formation => {
                for spec in [&spec::ROTATE_STIFFNESS, &spec::ROTATE_RATE] {
                    if let Slot::Scalar { get, .. } = spec.slot {
                        problems.check(spec.key, *get(self), &spec.valid, spec.meaning);
                    }
                }
                Rotation::Formation {
                    stiffness: self.formation.rotate_stiffness,
                    rate: self.formation.rotate_rate,
                }
            }
        }
    }

    /// Which flock each boid is in and each flock's leader and target, checked:
    /// flock 1 is every boid no `[[params.flocks]]` entry names.
    fn flocks_of(
        &self,
        n: usize,
        leader: usize,
        problems: &mut Problems,
    ) -> (Vec<usize>, Vec<FlockHead>) {
        let mut flock_of = vec![0; n];
        let mut heads = vec![FlockHead {
            leader,
            target: [self.target.x, self.target.y],
            target_radius: self.target.radius,
        }];
        for (index, flock) in self.flocks.iter().enumerate() {
            let key = format!("flocks[{index}]");
            let number = index + 2;
            if flock.boids.is_empty() {
                problems.push(Problem::new(
                    format!("{key}.boids"),
                    format!("is empty; name flock {number}'s boids by their numbers, 1..={n}"),
                ));
            }
            for &boid in &flock.boids {
                if !(1..=n).contains(&boid) {
                    problems.push(Problem::new(
                        format!("{key}.boids"),
                        format!("names boid {boid}; the scenario has boids 1..={n}"),
                    ));
                } else if flock_of[boid - 1] != 0 {
                    problems.push(Problem::new(
                        format!("{key}.boids"),
                        format!(
                            "names boid {boid}, which is already in flock {}; a boid is in one flock",
                            flock_of[boid - 1] + 1
                        ),
                    ));
                } else if boid - 1 == leader {
                    problems.push(Problem::new(
                        format!("{key}.boids"),
                        format!("names boid {boid}, flock 1's leader (params.leader); lead flock 1 with another boid"),
                    ));
                } else {
                    flock_of[boid - 1] = index + 1;
                }
            }
            if !flock.boids.contains(&flock.leader) {
                problems.push(Problem::new(
                    format!("{key}.leader"),
                    format!(
                        "is {}, not one of the flock's boids {:?}; name one of them",
                        flock.leader, flock.boids
                    ),
                ));
            }
            for (name, value, valid) in [
                ("target.x", flock.target.x, Validity::Finite),
                ("target.y", flock.target.y, Validity::Finite),
                ("target.radius", flock.target.radius, Validity::Positive),
            ] {
                problems.check(
                    &format!("{key}.{name}"),
                    value,
                    &valid,
                    &format!("flock {number}'s {name}"),
                );
            }
            heads.push(FlockHead {
                leader: flock.leader.saturating_sub(1).min(n.saturating_sub(1)),
                target: [flock.target.x, flock.target.y],
                target_radius: flock.target.radius,
            });
        }
        (flock_of, heads)
    }
}

impl SimParams {
    /// These parameters with every live number named in `keys` (as problems
    /// name them: `gains.delta1`, `gains.beta[2]`) back at its default; the
    /// keys that have no default to go back to are returned.
    pub fn with_defaults_for<'k>(&self, keys: &[&'k str]) -> (Self, Vec<&'k str>) {
        let mut repaired = self.clone();
        let mut kept = Vec::new();
        for key in keys {
            let base = key.split('[').next().unwrap_or(key);
            let Some(spec) = spec::find(base) else {
                kept.push(*key);
                continue;
            };
            match spec.slot {
                Slot::Scalar { get_mut, .. } => *get_mut(&mut repaired) = spec.default.scalar(),
                Slot::Count { get_mut, .. } => {
                    *get_mut(&mut repaired) = spec.default.scalar() as usize;
                }
                Slot::PerBoid { get_mut, .. } => *get_mut(&mut repaired) = spec.default.per_boid(),
                Slot::PerPair { get_mut, .. } => *get_mut(&mut repaired) = spec.default.per_pair(),
            }
        }
        (repaired, kept)
    }
}

/// A prescribed path: where it starts (named as the file names it) and how it goes on.
struct Path {
    start: [f64; 2],
    start_name: &'static str,
    velocity: Option<[f64; 2]>,
    bounce_to: Option<[f64; 2]>,
    orbit: Option<Orbit>,
}

impl Path {
    /// The path of a disk or a wall: its start, the start's name in the
    /// file, and the keys every path has (`velocity`, `bounce_to`, `orbit`).
    fn new(
        start: [f64; 2],
        start_name: &'static str,
        (velocity, bounce_to, orbit): (Option<[f64; 2]>, Option<[f64; 2]>, Option<Orbit>),
    ) -> Self {
        Self {
            start,
            start_name,
            velocity,
            bounce_to,
            orbit,
        }
    }
}

/// How a disk or a wall (`key`) moves, checked.
fn motion_of_path(path: &Path, key: &str, problems: &mut Problems) -> Motion {
    let finite = |problems: &mut Problems, name: &str, values: &[f64]| {
        for value in values {
            problems.check(&format!("{key}.{name}"), *value, &Validity::Finite, name);
        }
    };
    match (path.velocity, path.bounce_to, path.orbit) {
        (None, None, None) => Motion::Fixed,
        (Some(_), _, Some(_)) => {
            problems.push(Problem::new(
                format!("{key}.orbit"),
                "is given with `velocity`; an obstacle moves in a line or round a circle, not both: remove one",
            ));
            Motion::Fixed
        }
        (None, Some(_), _) => {
            problems.push(Problem::new(
                format!("{key}.bounce_to"),
                "needs a `velocity` (its speed is the speed back and forth): add velocity = [vx, vy]",
            ));
            Motion::Fixed
        }
        (Some(velocity), None, None) => {
            finite(problems, "velocity", &velocity);
            Motion::Linear { velocity }
        }
        (Some(velocity), Some(to), None) => {
            finite(problems, "velocity", &velocity);
            finite(problems, "bounce_to", &to);
            bounce_motion(path, velocity, to, key, problems)
        }
        (None, None, Some(orbit)) => {
            finite(problems, "orbit.centre", &orbit.centre);
            orbit_motion(path, orbit, key, problems)
        }
    }
}

/// A bounce from the path's start to `to` at the speed of `velocity`, checked: a
/// speed > 0, a path of some length, and `velocity` pointing along it.
fn bounce_motion(
    path: &Path,
    velocity: [f64; 2],
    to: [f64; 2],
    key: &str,
    problems: &mut Problems,
) -> Motion {
    let (start, start_name) = (path.start, path.start_name);
    let speed = velocity[0].hypot(velocity[1]);
    let (dx, dy) = (to[0] - start[0], to[1] - start[1]);
    let length = dx.hypot(dy);
    if speed.is_nan() || speed <= 0.0 {
        problems.push(Problem::new(
            format!("{key}.velocity"),
            "is zero; a bouncing obstacle needs a speed > 0",
        ));
    } else if length.is_nan() || length == 0.0 {
        problems.push(Problem::new(
            format!("{key}.bounce_to"),
            format!("is {start_name} itself; give the other end of its path"),
        ));
    } else if (velocity[0] * dx + velocity[1] * dy) / (speed * length) < 1.0 - 1e-9 {
        problems.push(Problem::new(
            format!("{key}.velocity"),
            format!(
                "does not point from {start_name} to bounce_to; it starts towards bounce_to: give velocity = [{:.6}, {:.6}] for the same speed",
                speed * dx / length,
                speed * dy / length
            ),
        ));
    }
    Motion::Bounce { to, speed }
}

/// An orbit round `orbit`'s centre through the path's start, checked: the start on
/// the circle, a radius > 0 and a finite, non-zero period.
fn orbit_motion(path: &Path, orbit: Orbit, key: &str, problems: &mut Problems) -> Motion {
    let (start, start_name) = (path.start, path.start_name);
    problems.check(
        &format!("{key}.orbit.radius"),
        orbit.radius,
        &Validity::Positive,
        "the orbit's radius",
    );
    let from_centre = (start[0] - orbit.centre[0]).hypot(start[1] - orbit.centre[1]);
    if orbit.radius > 0.0 && (from_centre - orbit.radius).abs() > 1e-9 * orbit.radius.max(1.0) {
        problems.push(Problem::new(
            format!("{key}.orbit.radius"),
            format!(
                "is {} but {start_name} is {from_centre} from the orbit's centre; it starts there: put {start_name} on the circle or set radius = {from_centre}",
                orbit.radius
            ),
        ));
    }
    if !(orbit.period.is_finite() && orbit.period != 0.0) {
        problems.push(Problem::new(
            format!("{key}.orbit.period"),
            format!(
                "is {}; give the time of one turn in seconds (negative turns clockwise)",
                orbit.period
            ),
        ));
    }
    Motion::Orbit {
        centre: orbit.centre,
        radius: orbit.radius,
        rate: std::f64::consts::TAU / orbit.period,
        phase: (start[1] - orbit.centre[1]).atan2(start[0] - orbit.centre[0]),
    }
}

/// Expands a per-boid spec's value to `n` numbers and checks each by its rule.
fn expand_per_boid(
    spec: &ParamSpec,
    params: &SimParams,
    n: usize,
    leader: usize,
    problems: &mut Problems,
) -> Vec<f64> {
    let Slot::PerBoid { get, .. } = spec.slot else {
        return vec![f64::NAN; n];
    };
    let given = get(params);
    let values = given.expand(spec.key, n, leader, problems);
    match given {
        PerBoid::All(value) => {
            problems.check_scalar(spec.key, *value, "boid", &spec.valid, spec.meaning);
        }
        _ => problems.check_table(spec.key, &values, 1, &spec.valid, spec.meaning),
    }
    values
}

/// Expands a per-pair spec's gain to its row-major table and checks each
/// entry by its rule (the diagonal of a boid × boid table is not checked).
fn expand_per_pair(
    spec: &ParamSpec,
    params: &SimParams,
    n: usize,
    (m, wall_count): (usize, usize),
    problems: &mut Problems,
) -> Vec<f64> {
    let Slot::PerPair { get, columns, .. } = spec.slot else {
        return Vec::new();
    };
    let column_count = columns.count(n, m, wall_count);
    let given = get(params);
    let values = given.expand(spec.key, n, column_count, columns.describe(), problems);
    if let PerPair::All(value) = given {
        // One number: its error names the number, not an entry it became.
        problems.check_scalar(spec.key, *value, "pair", &spec.valid, spec.meaning);
        return values;
    }
    let checked: Vec<f64> = match columns {
        spec::Columns::Boids => values
            .iter()
            .enumerate()
            .map(|(index, &value)| {
                if index / n.max(1) == index % n.max(1) {
                    1.0
                } else {
                    value
                }
            })
            .collect(),
        _ => values.clone(),
    };
    problems.check_table(spec.key, &checked, column_count, &spec.valid, spec.meaning);
    values
}
