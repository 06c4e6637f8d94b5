//! Large flocks: the generator's swarms are well posed (every boid in its
//! slot, neighbours apart), the built-ins are what it writes, and `swarm-100`
//! splits round its disks and rejoins with L never rising.

use flockfield::config;
use flockfield::sim::metrics::PassageSide;
use flockfield::sim::swarm::{SwarmLayout, SwarmSpec, swarm_scenario};
use flockfield::simulate::{self, SimulateOptions};

use crate::common;

#[test]
fn the_built_in_swarms_are_what_generate_writes() {
    for boids in [100, 1000] {
        let name = format!("swarm-{boids}");
        let builtin = common::builtin(&name);
        let generated = swarm_scenario(SwarmSpec {
            boids,
            layout: SwarmLayout::Lattice,
            seed: 1,
        });
        assert_eq!(builtin.scenario, generated, "{name}: regenerate the asset");
    }
}

/// The lattice `generate` wrote before put each follower at the mirror image
/// of its slot, so the followers had to cross through one another.
#[test]
fn every_boid_of_a_generated_swarm_starts_at_rest_in_its_slot() {
    for layout in SwarmLayout::ALL {
        let scenario = swarm_scenario(SwarmSpec {
            boids: 100,
            layout,
            seed: 3,
        });
        let text = config::to_toml(&scenario).unwrap();
        let valid = config::parse(&text, std::path::Path::new("swarm.toml"))
            .unwrap_or_else(|error| panic!("{layout}: {error}"));
        let model = &valid.model;
        let state = &valid.initial_state;
        let mut ws = flockfield::sim::Workspace::new(model.boid_count);
        flockfield::sim::potential::evaluate(model, state, &mut ws).unwrap();
        for boid in 1..model.boid_count {
            let (x, y) = (state[5 * boid], state[5 * boid + 1]);
            let off = (x - ws.target_x[boid]).hypot(y - ws.target_y[boid]);
            assert!(
                off < 1e-9,
                "{layout}: boid {} starts {off} from its slot",
                boid + 1
            );
            assert_eq!(&state[5 * boid + 3..5 * boid + 5], &[0.0, 0.0]);
        }
        // Neighbours r_v apart edge to edge (to rounding).
        let clearance = flockfield::sim::clearances_of(model, &ws).1;
        let r_v = model.protective_radius;
        assert!(
            clearance >= r_v * (1.0 - 1e-9),
            "{layout}: clearance {clearance}"
        );
    }
}

#[test]
fn swarm_100_splits_round_its_disks_rejoins_and_l_never_rises() {
    let valid = common::builtin("swarm-100");
    let summary = simulate::run(
        &valid,
        &SimulateOptions {
            t_end_secs: 300.0,
            ..SimulateOptions::default()
        },
        |_| {},
    )
    .unwrap();
    assert_eq!(summary.error, None);
    let moments = summary.moments;
    let split = moments.split_at.expect("the flock splits");
    let rejoined = moments.rejoined_at.expect("the flock rejoins");
    // Measured: split 25.9 s, passed 126.1 s, rejoined 131.3 s.
    assert!((20.0..40.0).contains(&split), "split at {split}");
    assert!((100.0..200.0).contains(&rejoined), "rejoined at {rejoined}");
    let sides = |side| summary.passages.iter().filter(|p| p.side == side).count();
    let (above, below, gap) = (
        sides(PassageSide::Left),
        sides(PassageSide::Right),
        sides(PassageSide::Gap),
    );
    assert!(
        above >= 10 && below >= 10 && gap >= 10,
        "{above} above, {below} below, {gap} between"
    );
    assert_eq!(summary.max_L_increase, 0.0, "L rose between accepted steps");
    let clearance = summary.min_boid_clearance.unwrap();
    assert!(clearance > 0.01, "the boids crushed to {clearance}");
    assert!(
        summary.final_formation_error < 0.1,
        "{}",
        summary.final_formation_error
    );
}

/// The summary says what limited the steps: every trial's largest scaled
/// error is some boid's, and every trial that left D(L) names its barrier.
#[test]
fn the_summary_names_what_limited_the_steps() {
    let valid = common::builtin("arrowhead");
    let mut flock = flockfield::sim::Flock::new(&valid).unwrap();
    flock.advance_to(300.0).unwrap();
    let stats = flock.integrator_stats();
    let limits = flock.step_limits();
    let domain: u64 = limits.domain.iter().map(|(_, _, count)| count).sum();
    assert_eq!(domain, stats.rejected_domain);
    let errors: u64 = limits.error_by_boid.iter().sum();
    let estimated = stats.accepted + stats.rejected_error + stats.rejected_rise;
    assert_eq!(
        errors, estimated,
        "one boid per trial whose error was estimated"
    );

    let summary = simulate::run(&valid, &SimulateOptions::default(), |_| {}).unwrap();
    let listed = &summary.limited_by;
    assert!(!listed.is_empty() && listed.len() <= simulate::LIMITS_LISTED);
    assert!(
        listed
            .windows(2)
            .all(|pair| pair[0].trials >= pair[1].trials)
    );
    // Measured: the leader's error limits 650 of 1 236 trials (it carries the
    // ghost targets' sum and moves fastest).
    assert_eq!(listed[0].what, "boid 1's error");
    assert!(listed[0].trials > estimated / 3, "{listed:?}");
}

/// The invariant checker over the built-in swarms: every accepted step
/// finite, inside D(L), and L not rising beyond its rounding (dL/dt ≤ 0);
/// here L never rose at all.
#[test]
fn the_built_in_swarms_keep_the_invariants() {
    for (name, horizon) in [("swarm-100", 300.0), ("swarm-1000", 20.0)] {
        let check = flockfield::invariants::check_scenario(name, &common::builtin(name), horizon);
        assert_eq!(check.violation, None, "{}", check.describe());
        assert_eq!(check.worst_l_rise, 0.0, "{}", check.describe());
        // At the horizon (swarm-1000's leader moves so slowly at first that
        // the stall rule reads it as stalled at 20 s), never stopped.
        assert!(
            check.ending != flockfield::sim::Ending::Error,
            "{}",
            check.describe()
        );
    }
}
