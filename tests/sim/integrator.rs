//! The integrators against the numerical facts of the paper's scenarios.

#![allow(clippy::unwrap_used, clippy::needless_range_loop)] // Test helpers: a panic is the failure report.

use crate::common;

use flockfield::sim::domain::Barrier;
use flockfield::sim::{DomainViolation, Flock, Method, Model, Solver, Workspace, control};

/// Classic fixed-step RK4; returns the time at which a stage or a step left D(L).
fn rk4_until_domain_exit(
    model: &Model,
    mut state: Vec<f64>,
    dt: f64,
    t_end: f64,
) -> Option<(f64, DomainViolation)> {
    let len = state.len();
    let mut ws = Workspace::new(model.boid_count);
    let mut k = vec![vec![0.0; len]; 4];
    let mut t = 0.0;
    while t < t_end {
        let mut stage = state.clone();
        for index in 0..4 {
            if let Err(violation) = control::derivative(model, &stage, &mut ws, &mut k[index]) {
                return Some((t, violation));
            }
            let weight = if index < 2 { 0.5 } else { 1.0 };
            if index < 3 {
                for j in 0..len {
                    stage[j] = state[j] + weight * dt * k[index][j];
                }
            }
        }
        for j in 0..len {
            state[j] += dt / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
        }
        t += dt;
        if let Err(violation) = model.check_domain(&state) {
            return Some((t, violation));
        }
    }
    None
}

#[test]
fn fixed_step_rk4_leaves_the_domain_where_the_facts_say() {
    // log: the stiff system leaves at its first step.
    let log = common::builtin("arrowhead-log");
    let (t, _) = rk4_until_domain_exit(&log.model, log.initial_state.clone(), 0.01, 1.0)
        .expect("RK4 must fail");
    assert!(t <= 0.01, "log left the domain at t = {t}");

    // quadratic: in the step to t = 0.04 the leader, accelerating at about
    // 70 units/s², overshoots v_max (U_11 < 0) with dt = 0.01 …
    let quadratic = common::builtin("arrowhead");
    let (t, violation) =
        rk4_until_domain_exit(&quadratic.model, quadratic.initial_state.clone(), 0.01, 1.0)
            .expect("RK4 must fail");
    assert!(
        (0.025..=0.045).contains(&t),
        "quadratic left the domain at t = {t}"
    );
    assert_eq!(
        (violation.boid, violation.barrier),
        (0, Barrier::Speed),
        "{violation}"
    );
    // … and a smaller step survives there. (This RK4 also checks its stages, so
    // dt = 0.005 still fails in the step to 0.04; dt = 0.0025 does not.)
    let survived = rk4_until_domain_exit(
        &quadratic.model,
        quadratic.initial_state.clone(),
        0.0025,
        0.5,
    );
    assert!(survived.is_none(), "dt = 0.0025 left at {survived:?}");
}

#[test]
fn the_adaptive_integrators_stay_inside_where_rk4_fails() {
    for name in ["arrowhead", "arrowhead-log"] {
        let scenario = common::builtin(name);
        let mut flock = Flock::new(&scenario).unwrap();
        flock.advance_to(1.0).unwrap();
        assert!(flock.metrics().max_abs_v < 3.0, "{name}");
    }
}

fn run_with(name: &str, method: Solver, rtol: f64, t_end: f64) -> Flock {
    let mut scenario = common::builtin(name);
    scenario.model.method = method;
    scenario.model.rtol = rtol;
    let mut flock = Flock::new(&scenario).unwrap();
    flock.advance_to(t_end).unwrap();
    flock
}

fn max_position_difference(a: &Flock, b: &Flock) -> f64 {
    (0..a.model().boid_count)
        .map(|i| {
            let (p, q) = (a.boid(i).unwrap(), b.boid(i).unwrap());
            (p.x - q.x).hypot(p.y - q.y)
        })
        .fold(0.0, f64::max)
}

#[test]
fn dopri5_and_rosenbrock_agree() {
    for (name, method) in [
        ("arrowhead", Solver::Rosenbrock),
        ("arrowhead-log", Solver::Rosenbrock),
        ("arrowhead", Solver::Rodas4),
        ("arrowhead-log", Solver::Rodas4),
    ] {
        let explicit = run_with(name, Solver::Dopri5, 1e-8, 5.0);
        let implicit = run_with(name, method, 1e-8, 5.0);
        let difference = max_position_difference(&explicit, &implicit);
        assert!(
            difference < 1e-4,
            "{name}: positions differ by {difference}"
        );
        let l = (explicit.lyapunov() - implicit.lyapunov()).abs();
        assert!(l < 1e-5 * explicit.lyapunov(), "{name}: L differs by {l}");
    }
}

#[test]
fn tighter_tolerances_converge() {
    for method in [Solver::Dopri5, Solver::Rosenbrock, Solver::Rodas4] {
        let coarse = run_with("circular", method, 1e-5, 8.0);
        let fine = run_with("circular", method, 1e-9, 8.0);
        let finer = run_with("circular", method, 1e-11, 8.0);
        let coarse_error = max_position_difference(&coarse, &finer);
        let fine_error = max_position_difference(&fine, &finer);
        assert!(
            fine_error < coarse_error,
            "{method:?}: {fine_error} ≥ {coarse_error}"
        );
        assert!(fine_error < 1e-4, "{method:?}: {fine_error}");
    }
}

#[test]
fn rosenbrock_takes_far_fewer_steps_on_the_stiff_log_system() {
    // The whole stalled run: the explicit pair stays pinned at its stability limit.
    let explicit = run_with("arrowhead-log", Solver::Dopri5, 1e-6, 200.0);
    let implicit = run_with("arrowhead-log", Solver::Rosenbrock, 1e-6, 200.0);
    let (e, i) = (explicit.integrator_stats(), implicit.integrator_stats());
    assert!(
        i.accepted * 20 < e.accepted,
        "Rosenbrock {} steps vs Dopri5 {}",
        i.accepted,
        e.accepted
    );
    assert!(i.field_evals < e.field_evals, "{i:?} vs {e:?}");
}

/// The state of a run with `atol` tightened with `rtol` (for global errors).
fn state_with(name: &str, method: Solver, rtol: f64, t_end: f64) -> (Vec<f64>, u64) {
    let mut scenario = common::builtin(name);
    scenario.model.method = method;
    scenario.model.rtol = rtol;
    scenario.model.atol = scenario.model.atol.min(1e-3 * rtol);
    let mut flock = Flock::new(&scenario).unwrap();
    flock.advance_to(t_end).unwrap();
    (flock.state().to_vec(), flock.integrator_stats().accepted)
}

#[test]
fn rodas4_is_accurate_where_the_second_order_pair_is_not() {
    // Against Dopri5 at rtol 1e-13 (262 793 steps to t = 40; 10 s here), at rtol 1e-10.
    let t = 10.0;
    let (reference, _) = state_with("arrowhead-log", Solver::Dopri5, 1e-13, t);
    let error = |state: &[f64]| {
        reference
            .iter()
            .zip(state)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (rodas, rodas_steps) = state_with("arrowhead-log", Solver::Rodas4, 1e-10, t);
    let (ros, ros_steps) = state_with("arrowhead-log", Solver::Rosenbrock, 1e-10, t);
    let (rodas_error, ros_error) = (error(&rodas), error(&ros));
    assert!(rodas_error <= 1e-7, "Rodas4's global error {rodas_error:e}");
    assert!(
        rodas_error * 10.0 < ros_error,
        "Rodas4 {rodas_error:e} ({rodas_steps} steps) vs Rosenbrock 2(3) {ros_error:e} ({ros_steps} steps)"
    );
    assert!(rodas_steps < ros_steps, "{rodas_steps} vs {ros_steps}");
}

#[test]
fn auto_gives_the_log_system_rodas4_and_it_is_cheaper_than_the_second_order_pair() {
    let scenario = common::builtin("arrowhead-log");
    assert_eq!(scenario.model.method, Solver::Rodas4);
    let rodas = run_with("arrowhead-log", Solver::Rodas4, 1e-6, 200.0);
    let ros = run_with("arrowhead-log", Solver::Rosenbrock, 1e-6, 200.0);
    let (a, b) = (rodas.integrator_stats(), ros.integrator_stats());
    // Steps (and so LUs and Jacobians) 5× fewer; full field evaluations (six
    // stages against three, plus about three per Jacobian) 2.9× fewer.
    assert!(a.accepted * 4 < b.accepted, "{a:?} vs {b:?}");
    assert!(a.jacobians * 4 < b.jacobians, "{a:?} vs {b:?}");
    assert!(a.field_evals * 2 < b.field_evals, "{a:?} vs {b:?}");
    // The same stall (the printed scheme's finding), to the tolerance.
    let d = max_position_difference(&rodas, &ros);
    assert!(d < 1e-2, "the stalls differ by {d}");
}

#[test]
fn the_dense_output_is_within_the_tolerance_of_a_step_landed_inside() {
    for (name, method) in [
        ("arrowhead", Method::Dopri5),
        ("arrowhead", Method::Rosenbrock),
        ("arrowhead", Method::Rodas4),
        ("arrowhead-log", Method::Rodas4),
        ("crossing", Method::Dopri5),
    ] {
        let mut scenario = common::builtin(name).scenario;
        scenario.params.integrator.method = method;
        let valid = scenario.validate().unwrap();
        let mut flock = Flock::new(&valid).unwrap();
        // Into the split, where the field bends the paths most.
        flock.advance_to(14.0).unwrap();
        for _ in 0..5 {
            let before = flock.clone();
            let h = flock.step(f64::INFINITY).unwrap();
            let dense = flock.dense().clone();
            assert_eq!(dense.h, h, "{name} {method:?}");
            let model = flock.model().clone();
            for theta in [0.2, 0.5, 0.8] {
                let mut landed = before.clone();
                landed.step(theta * h).unwrap();
                assert_eq!(landed.time_secs(), before.time_secs() + theta * h);
                let mut interpolated = Vec::new();
                dense.state_at(theta, &mut interpolated);
                // The weighted RMS difference in the integrator's own norm.
                let sum: f64 = landed
                    .state()
                    .iter()
                    .zip(&interpolated)
                    .map(|(a, b)| {
                        ((a - b) / (model.atol + model.rtol * a.abs().max(b.abs()))).powi(2)
                    })
                    .sum();
                let norm = (sum / interpolated.len() as f64).sqrt();
                // Each is within the tolerance of the true solution (≤ 1 in this
                // norm), so they are within 2 of each other.
                assert!(norm <= 2.0, "{name} {method:?} θ = {theta}: {norm}");
            }
            // Its ends are the step's ends, bit for bit.
            let mut end = Vec::new();
            dense.state_at(1.0, &mut end);
            assert_eq!(end, flock.state(), "{name} {method:?}");
        }
    }
}
