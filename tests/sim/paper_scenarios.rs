//! The paper's Section 5 scenarios, asserted with numbers.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use flockfield::sim::{Flock, PassageSide, potential};

/// L(0) as measured with an independent implementation (the reference values the paper's scenarios are checked against).
const L0: [(&str, f64); 4] = [
    ("arrowhead-log", 36.96597),
    ("arrowhead", 979.95888),
    ("circular-log", 59.04023),
    ("circular", 1637.44030),
];

#[test]
fn protective_radius_and_turn_rate_limit() {
    let model = common::builtin("arrowhead").model;
    assert!(
        (model.protective_radius - 1.171_537).abs() < 1e-6,
        "{}",
        model.protective_radius
    );
    assert!(
        (model.omega_max - 21.428_571).abs() < 1e-6,
        "{}",
        model.omega_max
    );
}

#[test]
fn lyapunov_at_t0_matches_the_independent_values() {
    for (name, expected) in L0 {
        let scenario = common::builtin(name);
        let l0 = potential::lyapunov(&scenario.model, &scenario.initial_state).unwrap();
        assert!(
            (l0 - expected).abs() < 5e-6,
            "{name}: L(0) = {l0}, expected {expected}"
        );
    }
}

/// Which passage the formation must have formed by.
enum Crossing {
    First,
    Last,
}

/// Everything the quadratic runs must show, over t ∈ [0, 300].
fn check_split_rejoin(name: &str, formed_by: Crossing) {
    let scenario = common::builtin(name);
    let model = scenario.model.clone();
    let mut flock = Flock::new(&scenario).unwrap();
    let l0 = flock.lyapunov();
    let trace = common::trace(&mut flock, 300.0, 0.5);
    let metrics = flock.metrics().clone();

    // L never increases (up to the integrator's rounding).
    assert!(
        metrics.max_l_increase <= 1e-9 * l0,
        "{name}: L rose by {}",
        metrics.max_l_increase
    );
    assert!(
        flock.lyapunov() < 1e-3,
        "{name}: L(300) = {}",
        flock.lyapunov()
    );

    // Inside the domain throughout: no collision, limits respected.
    assert!(
        metrics.min_obstacle_clearance > 0.0,
        "{name}: {}",
        metrics.min_obstacle_clearance
    );
    assert!(
        metrics.min_boid_clearance > 0.0,
        "{name}: {}",
        metrics.min_boid_clearance
    );
    assert!(
        metrics.max_abs_v < model.v_max,
        "{name}: max |v| = {}",
        metrics.max_abs_v
    );
    assert!(
        metrics.max_abs_omega < model.omega_max,
        "{name}: max |ω| = {}",
        metrics.max_abs_omega
    );

    // The formation forms (formation error < 1.5, three times rt1) before the
    // first (arrowhead) or the last (circle) boid crosses the obstacles' line.
    let crossings: Vec<f64> = metrics
        .passages
        .iter()
        .filter_map(|p| p.time_secs)
        .collect();
    let deadline = match formed_by {
        Crossing::First => crossings.iter().copied().fold(f64::INFINITY, f64::min),
        Crossing::Last => crossings.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    };
    let initial_error = trace.formation_error[0];
    let formed = trace
        .times
        .iter()
        .zip(&trace.formation_error)
        .filter(|(t, _)| **t < deadline)
        .map(|(_, error)| *error)
        .fold(f64::INFINITY, f64::min);
    assert!(
        formed < 1.5,
        "{name}: formation error before t = {deadline} falls only to {formed} (from {initial_error})"
    );

    // It splits: some boids above the upper disk, some below the lower one, some through the gap.
    let sides: Vec<PassageSide> = metrics.passages.iter().map(|p| p.side).collect();
    for side in [PassageSide::Left, PassageSide::Right, PassageSide::Gap] {
        assert!(
            sides.contains(&side),
            "{name}: no boid passed {side:?}: {sides:?}"
        );
    }
    assert!(
        !sides.contains(&PassageSide::DidNotPass),
        "{name}: {sides:?}"
    );

    // It rejoins: once every boid is past x = 30 the formation error drops below 1 and stays there.
    let past = trace
        .xs
        .iter()
        .position(|xs| xs.iter().all(|&x| x > 30.0))
        .unwrap_or_else(|| panic!("{name}: not every boid passed x = 30"));
    let rejoined = (past..trace.times.len())
        .find(|&k| trace.formation_error[k] < 1.0)
        .unwrap_or_else(|| panic!("{name}: the formation never rejoined"));
    assert!(
        trace.formation_error[rejoined..].iter().all(|&e| e < 1.0),
        "{name}: the formation broke up again after t = {}",
        trace.times[rejoined]
    );

    // It parks: converged (leader within rt1, formation error < rt1, at rest) and θ → 0.
    let converged = metrics
        .converged_since
        .unwrap_or_else(|| panic!("{name}: never converged"));
    assert!(converged < 300.0);
    assert!(metrics.leader_distance < model.target_radius);
    for i in 0..model.boid_count {
        let theta = flock.boid(i).unwrap().theta;
        assert!(
            theta.abs() < 0.01,
            "{name}: θ_{} = {theta} at t = 300",
            i + 1
        );
    }
}

#[test]
fn arrowhead_forms_splits_rejoins_and_parks() {
    check_split_rejoin("arrowhead", Crossing::First);
}

#[test]
fn circular_forms_splits_rejoins_and_parks() {
    // The κ = 7 circle is still closing when its front reaches the disks.
    check_split_rejoin("circular", Crossing::Last);
}

/// The leader's own repulsion term G_1 Σ_k α_1k / W_1k at the gap centre (25, 24), θ = 0.
fn leader_term_at_gap_centre(model: &flockfield::sim::Model) -> f64 {
    let (x, y) = (25.0, 24.0);
    let g = 0.5 * ((x - model.target[0]).powi(2) + (y - model.target[1]).powi(2));
    let repulsion: f64 = model
        .obstacles
        .iter()
        .zip(&model.obstacle_rings)
        .map(|(o, ring)| 0.6 / (0.5 * ((x - o[0]).powi(2) + (y - o[1]).powi(2) - ring * ring)))
        .sum();
    g * repulsion
}

/// With the printed `log` attraction and gains, L(0) is smaller than the leader's own
/// obstacle term at the gap, and L never increases: the leader cannot get there. It stalls.
#[test]
fn log_attraction_stalls_before_the_obstacles() {
    for (name, stall_max_x) in [("arrowhead-log", 12.0), ("circular-log", 12.0)] {
        let scenario = common::builtin(name);
        let barrier = leader_term_at_gap_centre(&scenario.model);
        assert!(
            (barrier - 84.6).abs() < 0.05,
            "{name}: G_1 Σ α/W at the gap = {barrier}"
        );
        let mut flock = Flock::new(&scenario).unwrap();
        let l0 = flock.lyapunov();
        assert!(barrier > l0, "{name}: {barrier} ≤ L(0) = {l0}");
        let trace = common::trace(&mut flock, 200.0, 1.0);
        let furthest = trace
            .leader_x
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (8.0..stall_max_x).contains(&furthest),
            "{name}: the leader got to x = {furthest}"
        );
        assert!(flock.metrics().max_l_increase <= 1e-9 * l0);
        assert!(
            flock
                .metrics()
                .passages
                .iter()
                .all(|p| p.side == PassageSide::DidNotPass),
            "{name}: a boid passed the obstacles"
        );
        assert!(flock.metrics().converged_since.is_none());
    }
}

#[test]
fn runs_are_bit_identical_on_the_parallel_path_and_across_save_restore() {
    use flockfield::sim::potential::PARALLEL_MIN_BOIDS;
    use flockfield::sim::{Checkpoint, Scenario};
    let boid_count = 200;
    assert!(
        boid_count >= PARALLEL_MIN_BOIDS,
        "the pair rows run on rayon"
    );
    let scenario = Scenario::scaled_table_1(boid_count).validate().unwrap();
    let bits = |flock: &Flock| -> Vec<u64> { flock.state().iter().map(|v| v.to_bits()).collect() };
    // Two runs of the same scenario give the same bits.
    let run = || {
        let mut flock = Flock::new(&scenario).unwrap();
        flock.advance_to(0.2).unwrap();
        bits(&flock)
    };
    assert_eq!(run(), run());
    // A run saved at t = 0.1 (through serde), restored and stepped on equals
    // the run that went on without stopping (the lattice is tight: ~500 steps).
    let mut straight = Flock::new(&scenario).unwrap();
    straight.advance_to(0.1).unwrap();
    let straight_at_1 = straight.checkpoint();
    let saved = serde_json::to_string(&straight_at_1).unwrap();
    straight.advance_to(0.2).unwrap();
    let checkpoint: Checkpoint = serde_json::from_str(&saved).unwrap();
    assert_eq!(checkpoint, straight_at_1, "serde round-trips every bit");
    let mut restored = Flock::restore(scenario.model.clone(), &checkpoint).unwrap();
    restored.advance_to(0.2).unwrap();
    assert_eq!(bits(&restored), bits(&straight));
    assert_eq!(restored.integrator_stats(), straight.integrator_stats());
    // Without the integrator's step in the checkpoint the runs differ: the test can fail.
    let mut cold =
        Flock::from_state(scenario.model.clone(), checkpoint.state.clone(), 0.1).unwrap();
    cold.advance_to(0.2).unwrap();
    assert_ne!(bits(&cold), bits(&straight));
}

/// `simulate`'s summary of `scenario` to `t_end` with rows every `sample_dt`,
/// and the samples' own smallest (obstacle, boid) clearances.
fn summary_sampled_at(
    scenario: &flockfield::sim::ValidScenario,
    t_end: f64,
    sample_dt: f64,
) -> (flockfield::simulate::Summary, [f64; 2]) {
    use flockfield::simulate::{SimulateOptions, run};
    let options = SimulateOptions {
        t_end_secs: t_end,
        sample_dt_secs: sample_dt,
        ..SimulateOptions::default()
    };
    let model = &scenario.model;
    let mut sampled = [f64::INFINITY; 2];
    let summary = run(scenario, &options, |sample| {
        let boids: Vec<_> = (0..model.boid_count)
            .map(|i| sample.boid(i).unwrap())
            .collect();
        for (i, boid) in boids.iter().enumerate() {
            for (o, ring) in model
                .obstacles_at(sample.time_secs)
                .iter()
                .zip(&model.obstacle_rings)
            {
                sampled[0] = sampled[0].min((boid.x - o[0]).hypot(boid.y - o[1]) - ring);
            }
            for other in &boids[i + 1..] {
                let two_rv = 2.0 * model.protective_radius;
                sampled[1] = sampled[1].min((boid.x - other.x).hypot(boid.y - other.y) - two_rv);
            }
        }
    })
    .unwrap();
    (summary, sampled)
}

#[test]
fn a_run_reports_the_same_moments_and_minima_whatever_its_sampling() {
    for name in ["arrowhead", "circular", "crossing", "lane-merge"] {
        let scenario = common::builtin(name);
        let (reference, _) = summary_sampled_at(&scenario, 300.0, 300.0);
        for sample_dt in [0.01, 0.1, 1.0] {
            let (summary, sampled) = summary_sampled_at(&scenario, 300.0, sample_dt);
            // The same steps, so the same summary, bit for bit.
            assert_eq!(summary, reference, "{name} at {sample_dt} s");
            // Each minimum is the continuous one: at or below every sample.
            for (located, sampled) in [
                (summary.min_obstacle_clearance, sampled[0]),
                (summary.min_boid_clearance, sampled[1]),
            ] {
                if let Some(located) = located {
                    assert!(
                        located <= sampled,
                        "{name} at {sample_dt} s: {located} > {sampled}"
                    );
                }
            }
        }
        // In formation at some point: before the split, or after it (rejoined).
        assert!(
            reference
                .moments
                .formed_at
                .or(reference.moments.rejoined_at)
                .is_some(),
            "{name}: {:?}",
            reference.moments
        );
    }
}

#[test]
fn a_located_minimum_is_at_or_below_every_fine_sample_and_within_1e_6_of_them() {
    // Table 1 with α = 0.9, β = 0.02 at rtol 1e-12, sampled every millisecond
    // over its split (the minima fall at 17–33 s).
    let mut scenario = common::builtin("arrowhead").scenario;
    scenario.params.gains.alpha = flockfield::sim::params::PerPair::All(0.9);
    scenario.params.gains.beta = flockfield::sim::params::PerPair::All(0.02);
    scenario.params.integrator.rtol = 1e-12;
    scenario.params.integrator.atol = 1e-12;
    let scenario = scenario.validate().unwrap();
    let (summary, sampled) = summary_sampled_at(&scenario, 40.0, 0.001);
    let located = [
        summary.min_obstacle_clearance.unwrap(),
        summary.min_boid_clearance.unwrap(),
    ];
    for (located, sampled) in located.into_iter().zip(sampled) {
        assert!(located <= sampled, "{located} > {sampled}");
        assert!(sampled - located < 1e-6, "{located} vs {sampled}");
    }
}

#[test]
fn the_what_if_prediction_and_simulate_report_the_same_moments_and_minima() {
    use flockfield::runner::SimRunner;
    for name in ["arrowhead", "lane-merge"] {
        let scenario = common::builtin(name);
        let (summary, _) = summary_sampled_at(&scenario, 300.0, 0.1);
        let prediction = SimRunner::new(scenario).unwrap().predict_now();
        let outcome = &prediction.outcome;
        // (A moment at the prediction's start, lane-merge's formation at 0, is
        // behind it, not predicted.)
        let mut expected = summary.moments;
        expected.formed_at = expected.formed_at.filter(|&t| t > 0.0);
        assert_eq!(outcome.moments, expected, "{name}");
        assert_eq!(outcome.converged_at, summary.converged_at, "{name}");
        let clearance =
            |approach: Option<flockfield::sim::metrics::Approach>| approach.map(|a| a.clearance);
        assert_eq!(
            clearance(outcome.obstacle_approach),
            summary.min_obstacle_clearance,
            "{name}"
        );
        assert_eq!(
            clearance(outcome.wall_approach),
            summary.min_wall_clearance,
            "{name}"
        );
        assert_eq!(
            clearance(outcome.boid_approach),
            summary.min_boid_clearance,
            "{name}"
        );
        assert_eq!(outcome.max_abs_v, summary.max_abs_v, "{name}");
    }
}
