//! Random scenarios from an explicit seed, for the invariant sweep and for
//! anyone who wants inputs no test author thought of (`flockfield generate
//! --random --seed S`).
//!
//! How it works: the seed drives one `fastrand` generator (the same seed gives
//! the same file on every machine). It draws the flock size, the obstacles and
//! walls, the formation, gains over several decades, the body and limits,
//! then places every boid by rejection: a draw is kept only if the boid's
//! protective disk clears every other boid, disk and wall ring by a margin
//! and its v, ω are inside the limits. Nothing is clamped into the domain's
//! boundary, so every start is inside D(L) with room to spare.

use crate::sim::model::Model;
use crate::sim::params::{
    FormationPreset, FormationSpec, Obstacle, PerBoid, PerPair, SimParams, Target, Wall,
};
use crate::sim::scenario::{Scenario, SceneConfig};
use crate::sim::state::BoidState;

/// What a random scenario may hold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RandomSpec {
    /// Number of boids (default: 1–50 at random).
    pub boids: Option<usize>,
    /// Number of disks (default: 0–10 at random).
    pub obstacles: Option<usize>,
    /// Number of walls (default: 0–3 at random).
    pub walls: Option<usize>,
    /// How the flock parks: with `Slide`, the final heading t_i3 (one for
    /// every boid) is drawn too, after everything else, so the paper's draws
    /// are unchanged.
    pub parking: crate::sim::parking::ParkingMode,
}

/// Least gap kept between a placed boid's protective disk and anything it must avoid.
const PLACEMENT_MARGIN: f64 = 0.2;
/// Draws per boid before the placement gives up.
const PLACEMENT_TRIES: usize = 20_000;

/// A random scenario from `seed`, every start inside the domain of L; an
/// error names what could not be placed.
pub fn random_scenario(seed: u64, spec: RandomSpec) -> Result<Scenario, String> {
    use crate::sim::params::{MAX_OBSTACLES, check_boid_count};
    if let Some(n) = spec.boids {
        check_boid_count("--boids", n)?;
    }
    for (flag, count) in [("--obstacles", spec.obstacles), ("--walls", spec.walls)] {
        if let Some(count) = count.filter(|&count| count > MAX_OBSTACLES) {
            return Err(format!("{flag} is {count}; give 0..={MAX_OBSTACLES}"));
        }
    }
    // The draws in a fixed order: the counts, the parameters, the starts.
    let mut rng = fastrand::Rng::with_seed(seed);
    let n = spec.boids.unwrap_or_else(|| rng.usize(1..=50));
    let m = spec.obstacles.unwrap_or_else(|| rng.usize(0..=10));
    let wall_count = spec.walls.unwrap_or_else(|| rng.usize(0..=3));
    let mut scenario = Scenario::default();
    draw_params(&mut rng, &mut scenario.params, m, wall_count);
    let model = scenario.params.validate(n).map_err(|problems| {
        format!("seed {seed}: the drawn parameters are not valid: {problems}")
    })?;
    let boids = place_boids(&mut rng, &model, n, seed)?;
    scenario.scene = SceneConfig {
        name: format!("random-{seed}"),
        description: format!(
            "Random scenario (seed {seed}): {n} boids, {m} disks, {wall_count} walls"
        ),
        boids,
    };
    if spec.parking == crate::sim::parking::ParkingMode::Slide {
        let params = &mut scenario.params;
        params.parking = spec.parking;
        params.final_theta = crate::sim::params::PerBoid::All(uniform(
            &mut rng,
            -std::f64::consts::PI,
            std::f64::consts::PI,
        ));
        // A slide that would cross a disk is halved until it does not (at most 8 times).
        for _ in 0..8 {
            if params.validate(n).is_ok() {
                break;
            }
            params.slide.distance *= 0.5;
        }
    }
    Ok(scenario)
}

/// A number drawn evenly from `low..high`.
fn uniform(rng: &mut fastrand::Rng, low: f64, high: f64) -> f64 {
    low + (high - low) * rng.f64()
}

/// A number drawn evenly in log10 from 10^`low` to 10^`high`.
fn decade(rng: &mut fastrand::Rng, low: f64, high: f64) -> f64 {
    10f64.powf(low + (high - low) * rng.f64())
}

/// The attraction form, body, limits, target, formation, gains over decades,
/// `m` disks and `wall_count` walls, drawn into `params`.
fn draw_params(rng: &mut fastrand::Rng, params: &mut SimParams, m: usize, wall_count: usize) {
    params.attraction = if rng.bool() {
        crate::sim::Attraction::Log
    } else {
        crate::sim::Attraction::Quadratic
    };
    params.body.l1 = uniform(rng, 0.8, 2.4);
    params.body.l2 = uniform(rng, 0.6, 2.0);
    params.limits.v_max = uniform(rng, 1.0, 5.0);
    params.limits.rho_min = uniform(rng, 0.1, 0.5);
    params.target = Target {
        x: uniform(rng, 40.0, 80.0),
        y: uniform(rng, 0.0, 50.0),
        radius: uniform(rng, 0.3, 1.5),
    };
    let presets: Vec<FormationPreset> = FormationPreset::ALL
        .into_iter()
        .filter(|preset| *preset != FormationPreset::Custom)
        .collect();
    params.formation = FormationSpec {
        preset: presets[rng.usize(0..presets.len())],
        spacing: uniform(rng, 2.5, 5.0),
        radius: uniform(rng, 3.0, 10.0),
        columns: rng.usize(1..=6),
        ..FormationSpec::default()
    };
    params.gains.alpha = PerPair::All(decade(rng, -2.0, 0.3));
    params.gains.beta = PerPair::All(decade(rng, -3.0, -1.0));
    params.gains.gamma = PerPair::All(decade(rng, -5.0, -3.0));
    params.gains.alpha_wall = PerPair::All(decade(rng, -3.0, -1.0));
    params.gains.delta1 = PerBoid::All(decade(rng, -0.5, 1.0));
    params.gains.delta2 = PerBoid::All(decade(rng, -0.5, 1.0));
    params.obstacles = (0..m)
        .map(|_| {
            Obstacle::fixed(
                uniform(rng, 15.0, 45.0),
                uniform(rng, 0.0, 50.0),
                uniform(rng, 0.5, 3.0),
            )
        })
        .collect();
    params.walls = (0..wall_count)
        .map(|_| {
            let from = [uniform(rng, 15.0, 45.0), uniform(rng, 0.0, 50.0)];
            let (length, angle) = (
                uniform(rng, 2.0, 10.0),
                uniform(rng, 0.0, std::f64::consts::TAU),
            );
            let to = [
                from[0] + length * angle.cos(),
                from[1] + length * angle.sin(),
            ];
            Wall::fixed(from, to, uniform(rng, 0.1, 0.5))
        })
        .collect();
}

/// `n` starts by rejection: each boid drawn until it is clear, by
/// [`PLACEMENT_MARGIN`], of the boids placed before, every disk's ring and
/// every wall's ring. The start region grows with the flock so that 50
/// boids always fit.
fn place_boids(
    rng: &mut fastrand::Rng,
    model: &Model,
    n: usize,
    seed: u64,
) -> Result<Vec<BoidState>, String> {
    let rv = model.protective_radius;
    let mut boids: Vec<BoidState> = Vec::with_capacity(n);
    let height = 50.0_f64.max(6.0 * rv * (n as f64).sqrt() * 2.0);
    for index in 0..n {
        let mut placed = None;
        for _ in 0..PLACEMENT_TRIES {
            let candidate = BoidState {
                x: uniform(rng, -30.0, 12.0),
                y: uniform(rng, 0.0, height),
                theta: uniform(rng, -std::f64::consts::PI, std::f64::consts::PI),
                v: uniform(rng, -0.9, 0.9) * model.v_max,
                omega: uniform(rng, -0.9, 0.9) * model.omega_max,
            };
            let p = [candidate.x, candidate.y];
            let clear_of_boids = boids
                .iter()
                .all(|b| (b.x - p[0]).hypot(b.y - p[1]) > 2.0 * rv + PLACEMENT_MARGIN);
            let clear_of_disks = model
                .obstacles
                .iter()
                .zip(&model.obstacle_rings)
                .all(|(o, ring)| (o[0] - p[0]).hypot(o[1] - p[1]) > ring + PLACEMENT_MARGIN);
            let clear_of_walls = model.walls.iter().zip(&model.wall_rings).all(|(w, ring)| {
                let [ox, oy] = crate::sim::wall::offset(w, p);
                ox.hypot(oy) > ring + PLACEMENT_MARGIN
            });
            if clear_of_boids && clear_of_disks && clear_of_walls {
                placed = Some(candidate);
                break;
            }
        }
        boids.push(placed.ok_or_else(|| {
            format!(
                "seed {seed}: boid {} found no free place in {PLACEMENT_TRIES} draws",
                index + 1
            )
        })?);
    }
    Ok(boids)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_gives_the_same_scenario_and_every_start_is_inside_the_domain() {
        for seed in 1..=40 {
            let scenario = random_scenario(seed, RandomSpec::default()).unwrap();
            assert_eq!(
                scenario,
                random_scenario(seed, RandomSpec::default()).unwrap()
            );
            let valid = scenario
                .validate()
                .unwrap_or_else(|problems| panic!("seed {seed}: {problems}"));
            valid.model.check_domain(&valid.initial_state).unwrap();
            let n = valid.model.boid_count;
            assert!((1..=50).contains(&n));
        }
        let big = random_scenario(
            7,
            RandomSpec {
                boids: Some(50),
                obstacles: Some(10),
                walls: Some(3),
                ..RandomSpec::default()
            },
        )
        .unwrap();
        assert_eq!(big.scene.boids.len(), 50);
        assert_eq!(big.params.obstacles.len(), 10);
        assert!(big.validate().is_ok());
        assert_ne!(
            random_scenario(1, RandomSpec::default()).unwrap(),
            random_scenario(2, RandomSpec::default()).unwrap()
        );
    }
}
