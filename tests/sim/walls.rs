//! the built-in `tunnel` (a column through a corridor, then
//! an arrowhead again), the wall gain that makes a corridor passable, and
//! wall errors in scenario files.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::path::Path;

use flockfield::config;
use flockfield::sim::Flock;
use flockfield::sim::params::PerPair;
use flockfield::simulate::{self, SimulateOptions};

#[test]
fn the_tunnel_column_passes_every_boid_and_re_forms_the_arrowhead() {
    let valid = common::builtin("tunnel");
    let model = &valid.model;
    assert_eq!(model.wall_count(), 2);
    let exit_x = model.walls.iter().map(|w| w[2]).fold(f64::MIN, f64::max) + model.wall_rings[0];
    let mut flock = Flock::new(&valid).unwrap();
    let n = model.boid_count;
    let mut exited = vec![false; n];
    let mut re_formed_at = None;
    flock
        .advance_to_with(300.0, |flock| {
            for (i, done) in exited.iter_mut().enumerate() {
                *done |= flock.boid(i).unwrap().x > exit_x;
            }
            let events = flock.applied_events().len();
            let error = flock.metrics().formation_error;
            if events == 1 && error < 0.5 {
                re_formed_at.get_or_insert(flock.time_secs());
            } else if error >= 0.5 {
                re_formed_at = None;
            }
        })
        .unwrap();
    assert!(
        exited.iter().all(|&e| e),
        "every boid leaves the corridor: {exited:?}"
    );
    let metrics = flock.metrics();
    assert!(
        metrics.min_wall_clearance > 0.0,
        "{}",
        metrics.min_wall_clearance
    );
    assert!(metrics.min_boid_clearance > 0.0);
    // L never rises between steps beyond the integrator's error on it (rtol
    // 1e-6 of L, which is 661 just after the event).
    let after_event = flock.applied_events()[0].lyapunov_after;
    assert!(
        metrics.max_l_increase <= 1e-6 * after_event,
        "L rose by {} between steps",
        metrics.max_l_increase
    );
    let converged = metrics.converged_since.unwrap();
    let re_formed = re_formed_at.unwrap();
    assert!(
        re_formed < converged,
        "re-formed at {re_formed} s, converged at {converged} s"
    );
    assert!(
        (150.0..250.0).contains(&converged),
        "converged at {converged} s"
    );
    // The event is the arrowhead, applied after the last boid is out.
    let event = &flock.applied_events()[0];
    assert_eq!(event.time_secs, 65.0);
    assert_eq!(event.text, "formation.preset = \"arrowhead\"");
    assert_eq!(
        flock.params().unwrap().formation.preset,
        flockfield::sim::FormationPreset::Arrowhead
    );
    // The summary has the wall clearance.
    let summary = simulate::run(
        &valid,
        &SimulateOptions {
            t_end_secs: 100.0,
            ..SimulateOptions::default()
        },
        |_| {},
    )
    .unwrap();
    assert!(summary.min_wall_clearance.unwrap() > 0.0);
    assert_eq!(summary.min_obstacle_clearance, None, "no disks");
}

/// Four boids of the column (Table 1's first four starts) with `alpha_wall`.
fn four_in_the_corridor(alpha_wall: f64) -> flockfield::sim::ValidScenario {
    let mut scenario = common::builtin("tunnel").scenario;
    scenario.scene.boids.truncate(4);
    scenario.events.clear();
    scenario.params.gains.alpha_wall = PerPair::All(alpha_wall);
    scenario.validate().unwrap()
}

#[test]
fn a_corridor_is_passable_below_a_critical_wall_gain_and_not_above() {
    let options = SimulateOptions {
        t_end_secs: 400.0,
        ..SimulateOptions::default()
    };
    let passes = simulate::run(&four_in_the_corridor(0.07), &options, |_| {}).unwrap();
    let converged = passes.converged_at.unwrap();
    assert!(
        (75.0..95.0).contains(&converged),
        "α_wall = 0.07 converges at {converged} s"
    );
    let stalls = simulate::run(&four_in_the_corridor(0.08), &options, |_| {}).unwrap();
    assert_eq!(stalls.converged_at, None);
    assert!(
        stalls.final_leader_distance > 20.0,
        "α_wall = 0.08 stalls at the entrance: {} from the target",
        stalls.final_leader_distance
    );
}

#[test]
fn wall_errors_name_the_file_the_key_and_the_fix() {
    let text = config::BUILTIN_SCENARIOS
        .iter()
        .find(|builtin| builtin.name == "tunnel")
        .unwrap()
        .text;
    let thin = text.replacen("half_thickness = 0.25", "half_thickness = 0.0", 1);
    let error = config::parse(&thin, Path::new("thin.toml"))
        .unwrap_err()
        .to_string();
    for part in ["thin.toml", "params.walls[0].half_thickness", "> 0"] {
        assert!(error.contains(part), "`{part}` missing from: {error}");
    }
    // A wall across boid 2's start (8, 27).
    let across = text.replacen("from = [20.0, 26.0]", "from = [8.0, 26.0]", 1);
    let error = config::parse(&across, Path::new("across.toml"))
        .unwrap_err()
        .to_string();
    for part in [
        "across.toml",
        "scene.boids[1]",
        "avoidance ring of wall 1",
        "segment",
    ] {
        assert!(error.contains(part), "`{part}` missing from: {error}");
    }
    let gains = text.replacen("alpha_wall = 0.05", "alpha_wall = [0.05, 0.05]", 1);
    let error = config::parse(&gains, Path::new("gains.toml"))
        .unwrap_err()
        .to_string();
    assert!(error.contains("params.gains.alpha_wall"), "{error}");
}
