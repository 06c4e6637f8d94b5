//! The domain D(L) of the Lyapunov function (paper eq. 4.3): every barrier
//! function W_ik, V_ij, U_i1, U_i2 is > 0. How far a state is from its edge,
//! and which barrier it reaches.
//!
//! How it works: `Model::barriers` lists every barrier function at a state
//! with the quantity it compares (a distance, |v| or |ω|) and its limit;
//! [`Model::check_domain`] reports the first that is ≤ 0. One table
//! (`Barrier::words`) words each barrier for every message. How far an edit
//! may move an obstacle before the state leaves the domain is `sim::drag`.

use std::fmt;

use crate::sim::model::{Model, RepellerKind, barrier_value};
use crate::sim::state::{BOID_DIM, OMEGA, V, X, Y};

/// Which barrier of D(L) a state reaches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Barrier {
    /// W_ik ≤ 0: inside the avoidance ring of obstacle k (0-based).
    Obstacle(usize),
    /// W_wall,ik ≤ 0: inside the avoidance ring of wall k (0-based).
    Wall(usize),
    /// V_ij ≤ 0: the protective circles of boid i and boid j (0-based) overlap.
    Boid(usize),
    /// U_i1 ≤ 0: |v_i| ≥ v_max.
    Speed,
    /// U_i2 ≤ 0: |ω_i| ≥ ω_max.
    TurnRate,
    /// A state component is not a finite number.
    NotFinite,
}

/// How one barrier reads in messages.
struct BarrierWords {
    /// "boid 3" or "boids 3 and 5".
    subject: String,
    /// The relation when the barrier is ≤ 0 ("is inside the avoidance ring of obstacle 2").
    reached: String,
    /// The relation when it is close to 0 ("is at the avoidance ring of obstacle 2").
    approached: String,
    /// The barrier function's name, "W_3,2".
    function: String,
    /// What it compares: (the quantity, "≥"/"<" when reached, the limit's name).
    quantity: &'static str,
    reached_comparison: &'static str,
    limit_name: &'static str,
}

impl Barrier {
    /// What a trial that reached this barrier did: "boids 3 and 8 overlap",
    /// "boid 4 is inside the avoidance ring of obstacle 1" (`boid` 0-based).
    pub fn reached_by(self, boid: usize) -> String {
        match self.words(boid) {
            Some(words) => format!("{} {}", words.subject, words.reached),
            None => format!("boid {}'s state is not a finite number", boid + 1),
        }
    }

    fn words(self, boid: usize) -> Option<BarrierWords> {
        let b = boid + 1;
        Some(match self {
            Self::Obstacle(k) => BarrierWords {
                subject: format!("boid {b}"),
                reached: format!("is inside the avoidance ring of obstacle {}", k + 1),
                approached: format!("is at the avoidance ring of obstacle {}", k + 1),
                function: format!("W_{b},{}", k + 1),
                quantity: "centre distance",
                reached_comparison: "<",
                limit_name: "ro + r_v",
            },
            Self::Wall(k) => BarrierWords {
                subject: format!("boid {b}"),
                reached: format!("is inside the avoidance ring of wall {}", k + 1),
                approached: format!("is at the avoidance ring of wall {}", k + 1),
                function: format!("W_wall{b},{}", k + 1),
                quantity: "distance to the segment",
                reached_comparison: "<",
                limit_name: "h + r_v",
            },
            Self::Boid(j) => BarrierWords {
                subject: format!("boids {b} and {}", j + 1),
                reached: "overlap".to_owned(),
                approached: "touch".to_owned(),
                function: format!("V_{b},{}", j + 1),
                quantity: "distance",
                reached_comparison: "<",
                limit_name: "2 r_v",
            },
            Self::Speed => BarrierWords {
                subject: format!("boid {b}"),
                reached: "is at or over the speed limit".to_owned(),
                approached: "is at the speed limit".to_owned(),
                function: format!("U_{b},1"),
                quantity: "|v| =",
                reached_comparison: "≥",
                limit_name: "v_max",
            },
            Self::TurnRate => BarrierWords {
                subject: format!("boid {b}"),
                reached: "is at or over the turn-rate limit".to_owned(),
                approached: "is at the turn-rate limit".to_owned(),
                function: format!("U_{b},2"),
                quantity: "|ω| =",
                reached_comparison: "≥",
                limit_name: "ω_max = v_max/ρ_min",
            },
            Self::NotFinite => return None,
        })
    }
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
        match self.barrier.words(self.boid) {
            Some(words) => write!(
                f,
                "{} {}: {} = {:.6} ≤ 0 ({} {:.4} {} {} = {:.4})",
                words.subject,
                words.reached,
                words.function,
                self.value,
                words.quantity,
                self.actual,
                words.reached_comparison,
                words.limit_name,
                self.limit
            ),
            None => write!(f, "{}", self.not_finite_text()),
        }
    }
}

impl std::error::Error for DomainViolation {}

/// How near its limit a barrier must be ([`DomainViolation::margin`]) for a
/// message to name it as the one the state is at: a thousandth of the limit.
pub const NEAR_MARGIN: f64 = 1e-3;

/// How many times the rounding of its own value ([`barrier_rounding`]) a
/// barrier must exceed for a state to lie resolvably inside D(L)
/// ([`Model::unresolved_barrier`]): within that, f64 fixes the barrier to
/// fewer than three decimal digits, and L's term γ G/U (α G/W, β G/V) with
/// it, so L's rise over a step says nothing of the integrator's error. The
/// scheme drives some flocks onto their limits exponentially (a boid that
/// rides v_max and ω_max while it chases its ghost target: U falls ≈ 10× per
/// second in random scenarios of 30–50 boids), and there no f64 trajectory
/// can follow it.
pub const RESOLUTION_FACTOR: f64 = 1024.0;

/// The rounding of a barrier value ½ (|o|² − ring²) (o = p − c, c the nearest
/// point of what it clears, `point` p and `other` c): the last bits of the
/// coordinates through |∂W/∂p| |p| + |∂W/∂c| |c|, and the sum's own rounding.
pub fn barrier_rounding([ox, oy]: [f64; 2], ring: f64, point: [f64; 2], other: [f64; 2]) -> f64 {
    f64::EPSILON
        * (ox * ox
            + oy * oy
            + ring * ring
            + ox.abs() * (point[0].abs() + other[0].abs())
            + oy.abs() * (point[1].abs() + other[1].abs()))
}

/// The rounding of a limit barrier ½ (limit² − q²) (U_i1, U_i2): the
/// square's last bit and the difference's own rounding.
pub fn limit_rounding(quantity: f64, limit: f64) -> f64 {
    f64::EPSILON * (quantity * quantity + limit * limit)
}

impl DomainViolation {
    /// How far the compared quantity is from its limit, as a fraction of the
    /// limit: (v_max − |v|)/v_max, (distance − ring)/ring; ≤ 0 outside D(L).
    pub fn margin(&self) -> f64 {
        match self.barrier {
            Barrier::Speed | Barrier::TurnRate => (self.limit - self.actual) / self.limit,
            Barrier::Obstacle(_) | Barrier::Wall(_) | Barrier::Boid(_) => {
                (self.actual - self.limit) / self.limit
            }
            Barrier::NotFinite => f64::NAN,
        }
    }

    /// A state component of `boid` (0-based) that is not a finite number.
    pub fn not_finite(boid: usize) -> Self {
        Self {
            boid,
            barrier: Barrier::NotFinite,
            value: f64::NAN,
            actual: f64::NAN,
            limit: f64::NAN,
        }
    }

    fn not_finite_text(&self) -> String {
        format!(
            "boid {} has a state component that is not a finite number",
            self.boid + 1
        )
    }

    /// Describes a barrier that is close to 0 but still positive.
    pub fn describe_approach(&self) -> String {
        match self.barrier.words(self.boid) {
            Some(words) => format!(
                "{} {}: {} = {:.3e} ({} {:.6} vs {} = {:.6}, {:.3e} from it)",
                words.subject,
                words.approached,
                words.function,
                self.value,
                words.quantity,
                self.actual,
                words.limit_name,
                self.limit,
                (self.limit - self.actual).abs()
            ),
            None => self.not_finite_text(),
        }
    }

    /// How to get back inside the domain, for messages.
    pub fn fix(&self) -> String {
        let boid = self.boid + 1;
        match self.barrier {
            Barrier::Obstacle(k) => format!(
                "move boid {boid} or obstacle {} so that their centres are more than {:.4} apart (obstacle radius + r_v)",
                k + 1,
                self.limit
            ),
            Barrier::Wall(k) => format!(
                "move boid {boid} or wall {} so that the boid is more than {:.4} from the wall's segment (half-thickness + r_v)",
                k + 1,
                self.limit
            ),
            Barrier::Boid(j) => format!(
                "move boids {boid} and {} more than 2 r_v = {:.4} apart",
                j + 1,
                self.limit
            ),
            Barrier::Speed => format!("give boid {boid} a |v| below v_max = {}", self.limit),
            Barrier::TurnRate => format!(
                "give boid {boid} an |ω| below ω_max = v_max/ρ_min = {:.4}",
                self.limit
            ),
            Barrier::NotFinite => format!("give boid {boid} finite numbers"),
        }
    }
}

impl Model {
    /// Checks that `state` lies in D(L); reports the first barrier that is ≤ 0.
    pub fn check_domain(&self, state: &[f64]) -> Result<(), DomainViolation> {
        match self.domain_violations(state).first() {
            Some(violation) => Err(*violation),
            None => Ok(()),
        }
    }

    /// The barrier `state` is nearest by [`DomainViolation::margin`] (the
    /// barrier functions' own values are not comparable: U is in speed², W
    /// and V in length²), if it is within [`NEAR_MARGIN`] of its limit.
    pub fn barrier_near(&self, state: &[f64]) -> Option<DomainViolation> {
        self.barriers(state)
            .into_iter()
            .filter(|barrier| barrier.barrier != Barrier::NotFinite)
            .min_by(|a, b| a.margin().total_cmp(&b.margin()))
            .filter(|nearest| nearest.margin() < NEAR_MARGIN)
    }

    /// The first barrier of `state` that f64 does not resolve from 0: a value
    /// within [`RESOLUTION_FACTOR`] of its own rounding ([`barrier_rounding`],
    /// [`limit_rounding`]). `None` for a state resolvably inside D(L); a
    /// state outside it gives its first violation (value ≤ 0).
    pub fn unresolved_barrier(&self, state: &[f64]) -> Option<DomainViolation> {
        let n = self.boid_count;
        let two_rv = 2.0 * self.protective_radius;
        let unresolved = |barrier: &DomainViolation, rounding: f64| {
            barrier.value <= RESOLUTION_FACTOR * rounding
        };
        let boid = |i: usize| state.get(BOID_DIM * i..BOID_DIM * (i + 1));
        for i in 0..n {
            let Some(s) = boid(i).filter(|s| s.iter().all(|value| value.is_finite())) else {
                return Some(DomainViolation::not_finite(i));
            };
            for (barrier, quantity, limit) in [
                (Barrier::Speed, s[V], self.v_max),
                (Barrier::TurnRate, s[OMEGA], self.omega_max),
            ] {
                let found = DomainViolation {
                    boid: i,
                    barrier,
                    value: 0.5 * (limit * limit - quantity * quantity),
                    actual: quantity.abs(),
                    limit,
                };
                if unresolved(&found, limit_rounding(quantity, limit)) {
                    return Some(found);
                }
            }
            let p = [s[X], s[Y]];
            for repeller in self.repellers_at(self.time_of(state)) {
                let offset = repeller.offset(p);
                let found = DomainViolation {
                    boid: i,
                    barrier: match repeller.kind {
                        RepellerKind::Disk(k) => Barrier::Obstacle(k),
                        RepellerKind::Wall(k) => Barrier::Wall(k),
                    },
                    value: barrier_value(offset, repeller.ring),
                    actual: offset[0].hypot(offset[1]),
                    limit: repeller.ring,
                };
                let nearest = [p[0] - offset[0], p[1] - offset[1]];
                if unresolved(&found, barrier_rounding(offset, repeller.ring, p, nearest)) {
                    return Some(found);
                }
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let (Some(a), Some(b)) = (boid(i), boid(j)) else {
                    continue;
                };
                let offset = [a[X] - b[X], a[Y] - b[Y]];
                let found = DomainViolation {
                    boid: i,
                    barrier: Barrier::Boid(j),
                    value: barrier_value(offset, two_rv),
                    actual: offset[0].hypot(offset[1]),
                    limit: two_rv,
                };
                let rounding = barrier_rounding(offset, two_rv, [a[X], a[Y]], [b[X], b[Y]]);
                if unresolved(&found, rounding) {
                    return Some(found);
                }
            }
        }
        None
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
                barriers.push(DomainViolation::not_finite(i));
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
            for repeller in self.repellers_at(self.time_of(state)) {
                let [ox, oy] = repeller.offset([s[X], s[Y]]);
                barriers.push(DomainViolation {
                    boid: i,
                    barrier: match repeller.kind {
                        RepellerKind::Disk(k) => Barrier::Obstacle(k),
                        RepellerKind::Wall(k) => Barrier::Wall(k),
                    },
                    value: barrier_value([ox, oy], repeller.ring),
                    actual: ox.hypot(oy),
                    limit: repeller.ring,
                });
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let (Some(a), Some(b)) = (block(i), block(j)) else {
                    continue;
                };
                let (dx, dy) = (a[X] - b[X], a[Y] - b[Y]);
                barriers.push(DomainViolation {
                    boid: i,
                    barrier: Barrier::Boid(j),
                    value: barrier_value([dx, dy], two_rv),
                    actual: dx.hypot(dy),
                    limit: two_rv,
                });
            }
        }
        barriers
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Scenario;

    #[test]
    fn every_barrier_is_worded_with_its_function_and_numbers() {
        let scenario = Scenario::default().validate().unwrap();
        let mut state = scenario.initial_state.clone();
        // Boid 2 onto boid 1, boid 3 over the speed limit.
        state[BOID_DIM] = state[0] + 0.1;
        state[BOID_DIM + 1] = state[1];
        state[2 * BOID_DIM + V] = 5.0;
        let violations = scenario.model.domain_violations(&state);
        let texts: Vec<String> = violations.iter().map(ToString::to_string).collect();
        assert!(
            texts
                .iter()
                .any(|t| t.starts_with("boids 1 and 2 overlap: V_1,2 = ")),
            "{texts:?}"
        );
        assert!(
            texts.iter().any(
                |t| t.starts_with("boid 3 is at or over the speed limit: U_3,1 = ")
                    && t.contains("(|v| = 5.0000 ≥ v_max = 3.0000)")
            ),
            "{texts:?}"
        );
        let approach = violations[0].describe_approach();
        assert!(approach.contains(" vs "), "{approach}");
        assert_eq!(
            DomainViolation::not_finite(4).to_string(),
            "boid 5 has a state component that is not a finite number"
        );
    }
}
