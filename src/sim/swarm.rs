//! Large flocks that are well posed: `flockfield generate --boids N
//! [--layout lattice|ring|wedge|packed]` and the built-in swarms.
//!
//! How it works: the followers' slots (a_i, b_i) are laid out first, spaced
//! s = (2 + c) r_v apart with c = [`REST_CLEARANCE`], so that at rest in the
//! formation (every G_i = 0, which switches the pair barriers' weight off) two
//! neighbours are c r_v apart, edge to edge. Every boid starts in its own
//! slot, at rest, facing the target: the only error at t = 0 is the leader's
//! distance to its target. The world is then scaled with the flock: two disks
//! (Table 1's pair, radius 0.15 of the flock's half width) stand 17 ahead of
//! its front, at ± half the half width, so that the flock splits into three
//! streams around them and rejoins behind; the target is far enough past them
//! that the whole flock has cleared them when the leader parks.
//!
//! The gains are Table 1's but for the followers' damping δ: the leader
//! carries the sum of its followers' attraction, so in steady motion at speed
//! u each follower lags about δ_f u / a behind its slot and the leader moves
//! at u ≈ D / (δ_L + (n − 1) δ_f) — the flock's arrival slows in proportion
//! to n δ_f. The swarms use δ_f = [`FOLLOWER_DAMPING`] (Table 1: 2), and the
//! scenario's description says what was measured of that time constant
//! ([`arrival_text`]): it holds in free space from 10 boids on (102 s for
//! `swarm-100`, which rejoins at 131 s); the disks slow `swarm-1000` (1002 s)
//! to a median 0.44 of D/τ, and it has not rejoined by 900 s; below 10 boids
//! the leader rides v_max.
//!
//! Why a fix was needed: the lattice that `generate --boids N` wrote before
//! put each follower at the mirror image of its slot across the leader's line
//! (y_L + b_i instead of y_L − b_i), so the followers had to cross through one
//! another: 100 boids took 10 028 steps to t = 20 with clearances of 1e-3;
//! started in their slots they take 230.

use crate::sim::params::{FormationPreset, FormationSpec, Obstacle, PerBoid, SimParams, Target};
use crate::sim::scenario::{Scenario, SceneConfig};
use crate::sim::state::BoidState;

/// Edge-to-edge distance of neighbours at rest, in units of r_v.
pub const REST_CLEARANCE: f64 = 1.0;
/// The followers' δ_1 = δ_2 in the swarms (the leader keeps Table 1's 3).
pub const FOLLOWER_DAMPING: f64 = 1.0;
/// The leader's δ_1 = δ_2 in the swarms (Table 1's).
pub const LEADER_DAMPING: f64 = 3.0;
/// How far ahead of the flock's front the disks stand (Table 1: 17).
const OBSTACLE_AHEAD: f64 = 17.0;
/// How far past the disks the flock's rear is when the leader parks.
const TARGET_PAST: f64 = 25.0;

/// How the followers' slots are laid out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SwarmLayout {
    /// A square lattice behind the leader, ⌈√(n − 1)⌉ columns (`grid` formation).
    #[default]
    Lattice,
    /// Concentric rings round the leader, ⌊2π k⌋ slots on ring k.
    Ring,
    /// A wedge opening behind the leader (`arrowhead` formation).
    Wedge,
    /// Random slots in a disk round the leader, no two closer than s (from a seed).
    Packed,
}

impl SwarmLayout {
    /// Every layout, in the order a list shows them.
    pub const ALL: [Self; 4] = [Self::Lattice, Self::Ring, Self::Wedge, Self::Packed];

    /// The layout's name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Lattice => "lattice",
            Self::Ring => "ring",
            Self::Wedge => "wedge",
            Self::Packed => "packed",
        }
    }
}

impl std::fmt::Display for SwarmLayout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for SwarmLayout {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|layout| layout.name() == text)
            .ok_or_else(|| format!("unknown layout `{text}`: use lattice, ring, wedge or packed"))
    }
}

/// What to generate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SwarmSpec {
    /// Number of boids (1 ..= 1000).
    pub boids: usize,
    /// The followers' layout.
    pub layout: SwarmLayout,
    /// The seed of [`SwarmLayout::Packed`].
    pub seed: u64,
}

/// The slot spacing s = (2 + c) r_v of a body.
pub fn spacing(params: &SimParams) -> f64 {
    (2.0 + REST_CLEARANCE) * params.body.protective_radius()
}

/// A well-posed swarm scenario (see the module doc).
pub fn swarm_scenario(spec: SwarmSpec) -> Scenario {
    let mut params = SimParams::default();
    let s = spacing(&params);
    let followers = spec.boids.saturating_sub(1);
    let (formation, offsets) = layout(spec.layout, followers, s, spec.seed);
    params.formation = formation;
    params.gains.delta1 = PerBoid::Split(crate::sim::params::LeaderAndFollowers {
        leader: LEADER_DAMPING,
        followers: FOLLOWER_DAMPING,
    });
    params.gains.delta2 = params.gains.delta1.clone();
    // The flock's extent about its leader: ghost targets are (x_L − a, y_L − b).
    let front = offsets.iter().map(|[a, _]| -a).fold(0.0, f64::max);
    let back = offsets.iter().map(|[a, _]| *a).fold(0.0, f64::max);
    let half = offsets.iter().map(|[_, b]| b.abs()).fold(0.0, f64::max);
    let obstacle_x = front + OBSTACLE_AHEAD;
    let radius = (0.15 * half).max(1.5);
    let centre_y = (0.5 * half).max(radius + 2.5);
    params.obstacles = [centre_y, -centre_y]
        .into_iter()
        .map(|y| Obstacle {
            x: obstacle_x,
            y,
            radius,
            velocity: None,
            bounce_to: None,
            orbit: None,
        })
        .collect();
    params.target = Target {
        x: obstacle_x + radius + back + TARGET_PAST,
        y: 0.0,
        radius: params.target.radius,
    };
    let at_rest = |x: f64, y: f64| BoidState {
        x,
        y,
        theta: 0.0,
        v: 0.0,
        omega: 0.0,
    };
    let mut boids = vec![at_rest(0.0, 0.0)];
    boids.extend(offsets.iter().map(|[a, b]| at_rest(-a, -b)));
    let layout = spec.layout;
    Scenario {
        events: Vec::new(),
        scene: SceneConfig {
            name: format!("swarm-{}", spec.boids),
            description: format!(
                "{} boids in a {layout} ({}), {:.3} apart at rest; split round two disks; {}",
                spec.boids,
                if layout == SwarmLayout::Packed {
                    format!("seed {}", spec.seed)
                } else {
                    "every boid in its slot".to_owned()
                },
                s,
                arrival_text(spec.boids)
            ),
            boids,
        },
        params,
    }
}

/// Flocks from this size on arrive with the time constant δ_L + (n − 1) δ_f;
/// smaller ones have a leader that rides v_max (see [`arrival_text`]).
pub const TIME_CONSTANT_MIN_BOIDS: usize = 10;

/// What a swarm's description says of its arrival, as measured: fitted to the
/// leader's distance from its target in free space (the disks removed), the
/// time constant δ_L + (n − 1) δ_f holds to 1–7 % from 10 boids on (10: 1.06
/// of it; 20, 50, 100: 0.99), while below 10 boids the leader rides v_max
/// (within 2e-4 of it) and the fit is 1.2–3 times it; the disks slow
/// `swarm-1000` to a median 0.44 of D/τ (followers queued behind them), and
/// leave `swarm-100` at 1.01.
pub fn arrival_text(boids: usize) -> String {
    if boids >= TIME_CONSTANT_MIN_BOIDS {
        format!(
            "arrival time constant δ_L + (n − 1) δ_f = {:.0} s in free space",
            LEADER_DAMPING + boids.saturating_sub(1) as f64 * FOLLOWER_DAMPING
        )
    } else {
        format!(
            "with fewer than {TIME_CONSTANT_MIN_BOIDS} boids the leader rides v_max (no arrival time constant)"
        )
    }
}

/// The formation of a layout: a preset where one fits, else the listed slots.
fn formation_of(layout: SwarmLayout, followers: usize, s: f64, seed: u64) -> FormationSpec {
    let custom = |offsets| FormationSpec {
        preset: FormationPreset::Custom,
        offsets,
        ..FormationSpec::default()
    };
    match layout {
        SwarmLayout::Lattice => FormationSpec {
            preset: FormationPreset::Grid,
            spacing: s,
            columns: ((followers as f64).sqrt().ceil() as usize).max(1),
            ..FormationSpec::default()
        },
        SwarmLayout::Wedge => FormationSpec {
            // The arrowhead's nearest slots are diagonal, spacing √2 apart.
            preset: FormationPreset::Arrowhead,
            spacing: s / std::f64::consts::SQRT_2,
            ..FormationSpec::default()
        },
        SwarmLayout::Ring => custom(ring_offsets(followers, s)),
        SwarmLayout::Packed => custom(packed_offsets(followers, s, seed)),
    }
}

/// The formation of a layout and its followers' offsets (a_i, b_i), from the
/// formation's own presets (the leader's (0, 0) left out). Empty only if the
/// formation were invalid, which `Scenario::validate` then reports.
fn layout(
    layout: SwarmLayout,
    followers: usize,
    s: f64,
    seed: u64,
) -> (FormationSpec, Vec<[f64; 2]>) {
    let formation = formation_of(layout, followers, s, seed);
    let offsets = formation
        .offsets(followers + 1)
        .map(|all| all[1..].to_vec())
        .unwrap_or_default();
    (formation, offsets)
}

/// Ring k (k ≥ 1) of radius k s holds ⌊2π k⌋ slots, evenly spaced, so that
/// neighbours on a ring are at least s apart and rings s apart.
fn ring_offsets(followers: usize, s: f64) -> Vec<[f64; 2]> {
    let mut offsets = Vec::with_capacity(followers);
    let mut ring = 1usize;
    while offsets.len() < followers {
        let count = (std::f64::consts::TAU * ring as f64).floor() as usize;
        // Each ring turned by half a slot against the last, for the look of it.
        let turn = 0.5 * (ring % 2) as f64;
        for slot in 0..count.min(followers - offsets.len()) {
            let angle = std::f64::consts::TAU * (slot as f64 + turn) / count as f64;
            let r = ring as f64 * s;
            offsets.push([r * angle.cos(), r * angle.sin()]);
        }
        ring += 1;
    }
    offsets
}

/// Random slots in a disk round the leader (from `seed`), no two closer than
/// s, nor nearer the leader: the disk grows until every slot fits.
fn packed_offsets(followers: usize, s: f64, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = fastrand::Rng::with_seed(seed);
    // Random close packing fills ~55 % of the area with disks of diameter s.
    let mut radius = s * ((followers + 1) as f64 / 0.55).sqrt() / 2.0 + s;
    let mut offsets: Vec<[f64; 2]> = Vec::with_capacity(followers);
    let mut misses = 0;
    while offsets.len() < followers {
        let (r, angle) = (radius * rng.f64().sqrt(), std::f64::consts::TAU * rng.f64());
        let slot = [r * angle.cos(), r * angle.sin()];
        let clear = std::iter::once(&[0.0, 0.0])
            .chain(&offsets)
            .all(|other| (slot[0] - other[0]).hypot(slot[1] - other[1]) >= s);
        if clear {
            offsets.push(slot);
            misses = 0;
        } else {
            misses += 1;
            if misses > 2_000 {
                radius *= 1.05;
                misses = 0;
            }
        }
    }
    offsets
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closest_pair(offsets: &[[f64; 2]]) -> f64 {
        let all: Vec<[f64; 2]> = std::iter::once([0.0, 0.0])
            .chain(offsets.iter().copied())
            .collect();
        let mut least = f64::INFINITY;
        for (i, p) in all.iter().enumerate() {
            for q in &all[i + 1..] {
                least = least.min((p[0] - q[0]).hypot(p[1] - q[1]));
            }
        }
        least
    }

    #[test]
    fn every_layout_keeps_its_slots_a_spacing_apart() {
        let s = spacing(&SimParams::default());
        for layout in SwarmLayout::ALL {
            for followers in [1, 9, 99, 299] {
                let (_, offsets) = super::layout(layout, followers, s, 7);
                assert_eq!(offsets.len(), followers, "{layout}");
                let least = closest_pair(&offsets);
                assert!(
                    least >= s * (1.0 - 1e-12),
                    "{layout} {followers}: {least} < {s}"
                );
            }
        }
    }

    #[test]
    fn a_layout_name_reads_back_and_a_typo_is_refused_with_the_choices() {
        for layout in SwarmLayout::ALL {
            assert_eq!(layout.name().parse::<SwarmLayout>(), Ok(layout));
        }
        let error = "grid".parse::<SwarmLayout>().unwrap_err();
        assert!(error.contains("lattice, ring, wedge or packed"), "{error}");
    }
}
