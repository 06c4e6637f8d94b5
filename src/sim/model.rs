//! The validated, dense form of a scenario's parameters.
//!
//! How it works: [`SimParams::validate`](crate::sim::SimParams::validate)
//! expands every gain to its full table (n × m for α, n × n for β, n × 2 for
//! γ), resolves the formation preset to offsets, and precomputes r_v,
//! ω_max = v_max/ρ_min and each obstacle's avoidance ring ro_k + r_v. The
//! domain of L that these numbers define is `sim::domain`.

use crate::sim::attraction::Attraction;
use crate::sim::method::Solver;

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
    /// A dense table from its row-major n × n entries (β_ij at `i * n + j`).
    pub fn dense(rows: Vec<f64>, boid_count: usize) -> Self {
        let n = boid_count;
        let mut transposed = vec![0.0; rows.len()];
        for i in 0..n {
            for j in 0..n {
                if let (Some(slot), Some(value)) =
                    (transposed.get_mut(j * n + i), rows.get(i * n + j))
                {
                    *slot = *value;
                }
            }
        }
        Self::Dense { rows, transposed }
    }

    /// β_ij.
    pub fn get(&self, boid_count: usize, i: usize, j: usize) -> f64 {
        match self {
            Self::Uniform(beta) => *beta,
            Self::Dense { rows, .. } => rows.get(i * boid_count + j).copied().unwrap_or(f64::NAN),
        }
    }
}

/// How the ghost-target offsets turn with the flock (`formation.rotate`); see
/// `sim::potential` for the equations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Rotation {
    /// The paper's offsets: t_i = (x_1 − a_i, y_1 − b_i), t_i3 as given.
    #[default]
    Fixed,
    /// Turned by the leader's heading θ_1: t_i = x_1 − R(θ_1)(a_i, b_i),
    /// t_i3 = θ_1 + t_i3. Kept to show why it does not converge.
    LeaderHeading,
    /// Turned by a formation heading ψ, a state of its own (the last entry of
    /// the state vector) with ψ' = −rate ∂L/∂ψ and the term ½ stiffness (ψ − t_13)²
    /// in L: t_i = x_1 − R(ψ)(a_i, b_i), t_i3 = ψ + t_i3.
    Formation {
        /// κ_ψ: how hard ψ is pulled towards the leader's final heading t_13.
        stiffness: f64,
        /// k_ψ (1/s per unit of ∂L/∂ψ): how fast ψ descends L.
        rate: f64,
    },
}

impl Rotation {
    /// Entries the state vector has beyond the boids' five each (ψ: 1).
    pub fn extra_states(self) -> usize {
        match self {
            Self::Formation { .. } => 1,
            _ => 0,
        }
    }
}

/// Dense, validated model parameters (0-based boid indices; boid `leader` leads).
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
    /// The leader's target centre (t_11, t_12): flock 1's, `flocks[0].target`,
    /// copied out for the one-flock path of [`Model::target_of`].
    pub target: [f64; 2],
    /// The leader's target radius rt_1 (`flocks[0].target_radius`).
    pub target_radius: f64,
    /// Final orientations t_i3 (radians), one per boid.
    pub final_theta: Vec<f64>,
    /// Ghost-target offsets (a_i, b_i) from the leader, one per boid; the leader's is unused.
    pub offsets: Vec<[f64; 2]>,
    /// Obstacles as (o_k1, o_k2, ro_k).
    pub obstacles: Vec<[f64; 3]>,
    /// Avoidance-ring radius ro_k + r_v of each obstacle.
    pub obstacle_rings: Vec<f64>,
    /// How each obstacle moves; `obstacles` holds where it is at t = 0.
    pub obstacle_motion: Vec<Motion>,
    /// How each wall moves (both ends by the same translation of `from`).
    pub wall_motion: Vec<Motion>,
    /// α_ik at `i * m + k`.
    pub alpha: Vec<f64>,
    /// Wall segments as (a_x, a_y, b_x, b_y, h): end points and half-thickness (see `sim::wall`).
    pub walls: Vec<[f64; 5]>,
    /// Avoidance-ring radius h_k + r_v of each wall.
    pub wall_rings: Vec<f64>,
    /// α_wall,ik at `i * w + k` (w walls).
    pub alpha_wall: Vec<f64>,
    /// β_ij.
    pub beta: BetaTable,
    /// (γ_i1, γ_i2) per boid.
    pub gamma: Vec<[f64; 2]>,
    /// δ_i1 per boid.
    pub delta1: Vec<f64>,
    /// δ_i2 per boid.
    pub delta2: Vec<f64>,
    /// Integration method, `auto` resolved.
    pub method: Solver,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step (s).
    pub max_step_secs: f64,
    /// How the offsets turn with the flock.
    pub rotation: Rotation,
    /// The leading boid (0-based; 0 unless leadership was handed over): its
    /// target is `target`, every other boid's is a ghost target around it.
    /// With several flocks: flock 1's leader (`flocks[0]`).
    pub leader: usize,
    /// Which flock each boid is in (0-based; all 0 with one flock).
    pub flock_of: Vec<usize>,
    /// Each flock's leader and target, one flock included (the N = 1 case):
    /// never empty once validated; `flocks[0]` is `leader`, `target`,
    /// `target_radius`.
    pub flocks: Vec<FlockHead>,
    /// The slide of `parking = "slide"` (`None`: the paper's parking); its
    /// progress s is the state's last entry (see `sim::parking`).
    pub slide: Option<crate::sim::parking::Slide>,
}

/// Boid `boid`'s position (x, y) in `state` (the origin if `state` is short).
fn position_in(state: &[f64], boid: usize) -> [f64; 2] {
    let base = crate::sim::state::BOID_DIM * boid;
    [
        state
            .get(base + crate::sim::state::X)
            .copied()
            .unwrap_or(0.0),
        state
            .get(base + crate::sim::state::Y)
            .copied()
            .unwrap_or(0.0),
    ]
}

/// One flock's leader and target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlockHead {
    /// Its leading boid (0-based).
    pub leader: usize,
    /// Its leader's target centre.
    pub target: [f64; 2],
    /// Its leader's target radius.
    pub target_radius: f64,
}

impl Model {
    /// Number of flocks (1 unless `[[params.flocks]]` adds more).
    pub fn flock_count(&self) -> usize {
        self.flocks.len().max(1)
    }

    /// Boid `i`'s flock (0-based).
    pub fn flock_index(&self, i: usize) -> usize {
        self.flock_of.get(i).copied().unwrap_or(0)
    }

    /// The target of boid `i`, a leader of a flock other than flock 1 (kept
    /// out of line: the one-flock path of [`Model::target_of`] stays small).
    #[cold]
    #[inline(never)]
    fn other_flock_target(&self, i: usize) -> [f64; 2] {
        self.head_of(i).target
    }

    /// Boid `i`'s flock's head (its leader and target).
    pub fn head_of(&self, i: usize) -> FlockHead {
        self.flocks
            .get(self.flock_index(i))
            .copied()
            .unwrap_or(FlockHead {
                leader: self.leader,
                target: self.target,
                target_radius: self.target_radius,
            })
    }

    /// The leader boid `i` follows (itself if it leads).
    pub fn leader_of(&self, i: usize) -> usize {
        if self.flocks.len() <= 1 {
            self.leader
        } else {
            self.head_of(i).leader
        }
    }

    /// The position (x, y) of the leader boid `i` follows.
    pub fn leader_position_of(&self, i: usize, state: &[f64]) -> [f64; 2] {
        position_in(state, self.leader_of(i))
    }

    /// Number of obstacles m.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    /// Number of walls w.
    pub fn wall_count(&self) -> usize {
        self.walls.len()
    }

    /// Whether an obstacle moves: then L depends on t, and the state carries
    /// the clock τ (τ' = 1) as its last entry, so every evaluation knows t.
    pub fn moving(&self) -> bool {
        self.obstacle_motion
            .iter()
            .chain(&self.wall_motion)
            .any(|m| *m != Motion::Fixed)
    }

    /// State entry `index` in words: "boid 3's v", "the formation heading
    /// ψ", "the clock τ", "the slide's progress s".
    pub fn state_entry_name(&self, index: usize) -> String {
        use crate::sim::state::BOID_DIM;
        const NAMES: [&str; BOID_DIM] = ["x", "y", "θ", "v", "ω"];
        if index < BOID_DIM * self.boid_count {
            return format!(
                "boid {}'s {}",
                index / BOID_DIM + 1,
                NAMES[index % BOID_DIM]
            );
        }
        let at = Some(index);
        if at == self.psi_index() {
            "the formation heading ψ".to_owned()
        } else if at == self.clock_index() {
            "the clock τ".to_owned()
        } else if at == self.slide_index() {
            "the slide's progress s".to_owned()
        } else {
            format!("state entry {}", index + 1)
        }
    }

    /// The state index of the formation heading ψ, if the model has one.
    pub fn psi_index(&self) -> Option<usize> {
        (self.rotation.extra_states() == 1).then_some(crate::sim::state::BOID_DIM * self.boid_count)
    }

    /// The state index of the clock τ, if an obstacle moves.
    pub fn clock_index(&self) -> Option<usize> {
        self.moving()
            .then_some(crate::sim::state::BOID_DIM * self.boid_count + self.rotation.extra_states())
    }

    /// The state index of the slide's progress s (the last entry), if the model slides.
    pub fn slide_index(&self) -> Option<usize> {
        self.slide.is_some().then_some(
            crate::sim::state::BOID_DIM * self.boid_count
                + self.rotation.extra_states()
                + usize::from(self.moving()),
        )
    }

    /// The slide's progress s in `state` (0 for a model without a slide).
    pub fn slide_progress(&self, state: &[f64]) -> f64 {
        self.slide_index()
            .and_then(|index| state.get(index).copied())
            .unwrap_or(0.0)
    }

    /// The time a state is at (its clock; 0 for a model without moving obstacles).
    pub fn time_of(&self, state: &[f64]) -> f64 {
        self.clock_index()
            .and_then(|index| state.get(index).copied())
            .unwrap_or(0.0)
    }

    /// Obstacle k as (o_k1, o_k2, ro_k) at time `t`, and its velocity.
    pub fn obstacle_at(&self, k: usize, t: f64) -> Option<([f64; 3], [f64; 2])> {
        let [x, y, radius] = *self.obstacles.get(k)?;
        let motion = self.obstacle_motion.get(k).copied().unwrap_or_default();
        let ([ox, oy], velocity) = motion.at([x, y], t);
        Some(([ox, oy, radius], velocity))
    }

    /// Wall k (ends and half-thickness) at time `t`, and its velocity.
    pub fn wall_at(&self, k: usize, t: f64) -> Option<([f64; 5], [f64; 2])> {
        let wall = *self.walls.get(k)?;
        let motion = self.wall_motion.get(k).copied().unwrap_or_default();
        let ([x, y], velocity) = motion.at([wall[0], wall[1]], t);
        let (dx, dy) = (x - wall[0], y - wall[1]);
        Some((
            [
                wall[0] + dx,
                wall[1] + dy,
                wall[2] + dx,
                wall[3] + dy,
                wall[4],
            ],
            velocity,
        ))
    }

    /// How repeller `kind` moves.
    pub fn motion_of(&self, kind: RepellerKind) -> Motion {
        match kind {
            RepellerKind::Disk(k) => self.obstacle_motion.get(k),
            RepellerKind::Wall(k) => self.wall_motion.get(k),
        }
        .copied()
        .unwrap_or_default()
    }

    /// Repeller `kind`'s velocity at time `t` (zero for one that does not move).
    pub fn repeller_velocity(&self, kind: RepellerKind, t: f64) -> [f64; 2] {
        match kind {
            RepellerKind::Disk(k) => self.obstacle_at(k, t).map(|(_, v)| v),
            RepellerKind::Wall(k) => self.wall_at(k, t).map(|(_, v)| v),
        }
        .unwrap_or_default()
    }

    /// Every repeller at time `t`, the disks first, then the walls: the one
    /// shape that the CPU field, the stall rule, the metrics and the domain
    /// check read (see [`Repeller`]).
    pub fn repellers_at(&self, t: f64) -> impl Iterator<Item = Repeller> + '_ {
        let disks = (0..self.obstacle_rings.len()).map(RepellerKind::Disk);
        let walls = (0..self.wall_rings.len()).map(RepellerKind::Wall);
        disks
            .chain(walls)
            .filter_map(move |kind| self.repeller_at(kind, t))
    }

    /// Repeller `kind` where it is at time `t` (`None` past the lists).
    pub fn repeller_at(&self, kind: RepellerKind, t: f64) -> Option<Repeller> {
        let (segment, ring) = match kind {
            RepellerKind::Disk(k) => {
                let ([x, y, _], _) = self.obstacle_at(k, t)?;
                ([x, y, x, y], self.obstacle_rings.get(k)?)
            }
            RepellerKind::Wall(k) => {
                let ([ax, ay, bx, by, _], _) = self.wall_at(k, t)?;
                ([ax, ay, bx, by], self.wall_rings.get(k)?)
            }
        };
        Some(Repeller {
            kind,
            segment,
            ring: *ring,
        })
    }

    /// The gain boid `boid` gives repeller `kind`: α_ik of a disk, α_wall,ik of a wall.
    pub fn repeller_gain(&self, boid: usize, kind: RepellerKind) -> Option<f64> {
        match kind {
            RepellerKind::Disk(k) => self.alpha.get(boid * self.obstacle_count() + k).copied(),
            RepellerKind::Wall(k) => self.alpha_wall.get(boid * self.wall_count() + k).copied(),
        }
    }

    /// Every wall at time `t`.
    pub fn walls_at(&self, t: f64) -> Vec<[f64; 5]> {
        (0..self.walls.len())
            .filter_map(|k| self.wall_at(k, t).map(|(w, _)| w))
            .collect()
    }

    /// The obstacles that do not move, as (o_k1, o_k2, ro_k).
    pub fn fixed_obstacles(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.obstacles
            .iter()
            .enumerate()
            .filter(|(k, _)| {
                self.obstacle_motion.get(*k).copied().unwrap_or_default() == Motion::Fixed
            })
            .map(|(_, o)| *o)
    }

    /// Every obstacle as (o_k1, o_k2, ro_k) at time `t`.
    pub fn obstacles_at(&self, t: f64) -> Vec<[f64; 3]> {
        (0..self.obstacle_count())
            .filter_map(|k| self.obstacle_at(k, t).map(|(o, _)| o))
            .collect()
    }

    /// Length of the state vector: five per boid, plus ψ with a turning
    /// formation, plus the clock τ when an obstacle moves, plus the slide's
    /// progress s with `parking = "slide"`.
    pub fn state_len(&self) -> usize {
        crate::sim::state::BOID_DIM * self.boid_count
            + self.rotation.extra_states()
            + usize::from(self.moving())
            + usize::from(self.slide.is_some())
    }

    /// Whether boid `i` leads (its flock).
    pub fn is_leader(&self, i: usize) -> bool {
        i == self.leader_of(i)
    }

    /// The leader's position (x, y) in `state` (the origin if `state` is short).
    pub fn leader_position(&self, state: &[f64]) -> [f64; 2] {
        position_in(state, self.leader)
    }

    /// The leader's heading θ in `state` (0 if `state` is short).
    pub fn leader_heading(&self, state: &[f64]) -> f64 {
        state
            .get(crate::sim::state::BOID_DIM * self.leader + crate::sim::state::THETA)
            .copied()
            .unwrap_or(0.0)
    }

    /// How G_i measures a heading error: wrapped on the circle with the
    /// slide, the paper's ½ Δθ² without.
    pub fn heading_term(&self) -> crate::sim::parking::HeadingTerm {
        use crate::sim::parking::HeadingTerm;
        if self.slide.is_some() {
            HeadingTerm::Wrapped
        } else {
            HeadingTerm::Quadratic
        }
    }

    /// The leader's final heading t_13 (radians).
    pub fn leader_final_theta(&self) -> f64 {
        self.final_theta.get(self.leader).copied().unwrap_or(0.0)
    }

    /// Makes `state` (at time `t`) this model's length: a formation heading ψ
    /// is added (starting at the leader's heading: the formation faces where
    /// the leader does) or dropped, and the clock τ = t is added or dropped.
    /// A state of the right length keeps its ψ; its clock is set to `t`.
    pub fn adapt_state(&self, state: &mut Vec<f64>, t: f64) {
        self.adapt_state_from(state, None, t);
    }

    /// [`Model::adapt_state`] for a state laid out for `old` (a live edit):
    /// its ψ is kept if both have one.
    pub fn adapt_state_from(&self, state: &mut Vec<f64>, old: Option<&Model>, t: f64) {
        let boids = crate::sim::state::BOID_DIM * self.boid_count;
        if state.len() < boids {
            return;
        }
        if old.is_none() && state.len() == self.state_len() {
            if let Some(clock) = self.clock_index()
                && let Some(tau) = state.get_mut(clock)
            {
                *tau = t;
            }
            return;
        }
        let psi = match old {
            Some(old) => old.psi_index().and_then(|index| state.get(index).copied()),
            // Of unknown layout: ψ starts again at the leader's heading.
            None => None,
        };
        // The slide's progress is kept across an edit; a new slide starts at s = 1.
        let progress = old.and_then(|old| {
            old.slide_index()
                .and_then(|index| state.get(index).copied())
        });
        state.truncate(boids);
        if self.psi_index().is_some() {
            let psi = psi.unwrap_or_else(|| self.leader_heading(state));
            state.push(psi);
        }
        if self.moving() {
            state.push(t);
        }
        if self.slide.is_some() {
            state.push(progress.unwrap_or(1.0));
        }
    }

    /// The angle φ the offsets are turned by at `state` (0 when `Fixed`).
    pub fn formation_angle(&self, state: &[f64]) -> f64 {
        match self.rotation {
            Rotation::Fixed => 0.0,
            Rotation::LeaderHeading => self.leader_heading(state),
            Rotation::Formation { .. } => state
                .get(crate::sim::state::BOID_DIM * self.boid_count)
                .copied()
                .unwrap_or(0.0),
        }
    }

    /// The angle the offsets are turned by once the flock has converged
    /// (the leader at t_13 and, with `Formation`, ψ = t_13; 0 when `Fixed`).
    pub fn final_formation_angle(&self) -> f64 {
        match self.rotation {
            Rotation::Fixed => 0.0,
            _ => self.leader_final_theta(),
        }
    }

    /// Boid `i`'s target (ghost target for followers) and final heading t_i3
    /// with the offsets turned by `angle` (see [`Rotation`]); with `Fixed`
    /// exactly [`Model::target_of`] and `final_theta[i]`.
    pub fn turned_target_of(&self, i: usize, leader: [f64; 2], angle: f64) -> [f64; 3] {
        self.turned_target_with(i, leader, angle, angle.sin_cos())
    }

    /// [`Model::turned_target_of`] with `angle.sin_cos()` given (a loop over
    /// the boids forms it once).
    #[inline]
    pub fn turned_target_with(
        &self,
        i: usize,
        leader: [f64; 2],
        angle: f64,
        (sin, cos): (f64, f64),
    ) -> [f64; 3] {
        let theta = self.final_theta.get(i).copied().unwrap_or(0.0);
        if self.rotation == Rotation::Fixed || self.is_leader(i) {
            let [x, y] = self.target_of(i, leader);
            return [x, y, theta];
        }
        let [a, b] = self.offsets.get(i).copied().unwrap_or([0.0, 0.0]);
        [
            leader[0] - (cos * a - sin * b),
            leader[1] - (sin * a + cos * b),
            angle + theta,
        ]
    }

    /// The target (ghost target for followers) of boid `i` given the position
    /// of the leader it follows ([`Model::leader_position_of`]).
    #[inline]
    pub fn target_of(&self, i: usize, leader: [f64; 2]) -> [f64; 2] {
        if i == self.leader {
            self.target
        } else if self.flocks.len() > 1 && self.is_leader(i) {
            self.other_flock_target(i)
        } else {
            let offset = self.offsets.get(i).copied().unwrap_or([0.0, 0.0]);
            [leader[0] - offset[0], leader[1] - offset[1]]
        }
    }
}

// ---------------------------------------------------------------------------

/// How an obstacle moves (`params.obstacles[k].velocity` / `orbit`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Motion {
    /// It stays where it is (the paper's).
    #[default]
    Fixed,
    /// o(t) = o(0) + v t.
    Linear {
        /// Velocity (length units / s).
        velocity: [f64; 2],
    },
    /// Back and forth between o(0) and `to` at |v|: a triangle wave.
    Bounce {
        /// The other end.
        to: [f64; 2],
        /// Speed (length units / s, > 0).
        speed: f64,
    },
    /// o(t) = c + r (cos(φ_0 + ω t), sin(φ_0 + ω t)), ω = 2π / period.
    Orbit {
        /// Centre.
        centre: [f64; 2],
        /// Radius.
        radius: f64,
        /// Angular rate (rad / s).
        rate: f64,
        /// Angle at t = 0.
        phase: f64,
    },
}

impl Motion {
    /// Position and velocity at `t` of an obstacle that starts at `start`.
    pub fn at(self, start: [f64; 2], t: f64) -> ([f64; 2], [f64; 2]) {
        match self {
            Self::Fixed => (start, [0.0, 0.0]),
            Self::Linear { velocity } => (
                [start[0] + velocity[0] * t, start[1] + velocity[1] * t],
                velocity,
            ),
            Self::Bounce { to, speed } => {
                let (dx, dy) = (to[0] - start[0], to[1] - start[1]);
                let length = dx.hypot(dy);
                if length == 0.0 || speed <= 0.0 {
                    return (start, [0.0, 0.0]);
                }
                // Distance travelled, folded into [0, 2 L): out, then back.
                let travelled = (speed * t).rem_euclid(2.0 * length);
                let (along, sign) = if travelled <= length {
                    (travelled, 1.0)
                } else {
                    (2.0 * length - travelled, -1.0)
                };
                let (ux, uy) = (dx / length, dy / length);
                (
                    [start[0] + ux * along, start[1] + uy * along],
                    [sign * speed * ux, sign * speed * uy],
                )
            }
            Self::Orbit {
                centre,
                radius,
                rate,
                phase,
            } => {
                let (sin, cos) = (phase + rate * t).sin_cos();
                (
                    [centre[0] + radius * cos, centre[1] + radius * sin],
                    [-radius * rate * sin, radius * rate * cos],
                )
            }
        }
    }
}

/// Which repeller: disk k or wall k (0-based, each in its own list).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RepellerKind {
    /// Obstacle (disk) k.
    Disk(usize),
    /// Wall k.
    Wall(usize),
}

/// A disk or a wall where it is at one time, as one shape: a capsule, the
/// segment `segment` thickened to the avoidance ring `ring` (ro_k + r_v, or
/// h_k + r_v). A disk is the capsule whose ends coincide, so both have the
/// barrier W = ½ (|p − c(p)|² − ring²) with c(p) the segment's nearest point
/// ([`barrier_value`] of [`Repeller::offset`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Repeller {
    /// Which one.
    pub kind: RepellerKind,
    /// The ends (ax, ay, bx, by); a disk's are its centre twice.
    pub segment: [f64; 4],
    /// The radius of its avoidance ring.
    pub ring: f64,
}

impl Repeller {
    /// The clearance of a boid's centre at `p` from its avoidance ring
    /// (negative inside it): the one distance every repeller is measured by.
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        let [dx, dy] = self.offset(p);
        dx.hypot(dy) - self.ring
    }

    /// p − c(p): the offset of `p` from the nearest point of the segment (a
    /// disk's centre: exactly p − o, as the field's sums compute it).
    pub fn offset(&self, p: [f64; 2]) -> [f64; 2] {
        let [ax, ay, bx, by] = self.segment;
        if ax == bx && ay == by {
            return [p[0] - ax, p[1] - ay];
        }
        crate::sim::wall::offset(&[ax, ay, bx, by, 0.0], p)
    }
}

/// The barrier ½ (|p − c|² − ring²) of a point whose offset p − c from the
/// nearest point c of a repeller (a disk's centre, a wall's nearest point,
/// another boid) is `offset`: positive outside the ring.
#[inline]
pub fn barrier_value([dx, dy]: [f64; 2], ring: f64) -> f64 {
    0.5 * (dx * dx + dy * dy - ring * ring)
}
