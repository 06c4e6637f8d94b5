//! The structured finite-difference Jacobian of the closed-loop field against
//! the plain one (every column a full evaluation) and against central differences.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use flockfield::config;
use flockfield::sim::jacobian::{FieldJacobian, dense_forward_difference};
use flockfield::sim::model::BetaTable;
use flockfield::sim::state::{BOID_DIM, V};
use flockfield::sim::{Flock, Model, Workspace, control};
use nalgebra::DMatrix;

/// A built-in scenario's model and its state at `t`.
fn at(name: &str, t: f64) -> (Model, Vec<f64>) {
    let valid = config::builtin(name).unwrap().unwrap();
    let mut flock = Flock::new(&valid).unwrap();
    flock.advance_to(t).unwrap();
    (flock.model().clone(), flock.state().to_vec())
}

fn structured(model: &Model, y: &[f64]) -> DMatrix<f64> {
    let mut former = FieldJacobian::default();
    let mut jacobian = DMatrix::zeros(0, 0);
    former.form(model, y, &mut jacobian).unwrap();
    jacobian
}

/// Central differences with a step of 1e-6 of each entry's scale (column
/// `skip`, if any, left zero).
fn central_except(model: &Model, y: &[f64], skip: Option<usize>) -> DMatrix<f64> {
    let len = y.len();
    let mut ws = Workspace::new(model.boid_count);
    let (mut plus, mut minus) = (vec![0.0; len], vec![0.0; len]);
    let mut trial = y.to_vec();
    let mut jacobian = DMatrix::zeros(len, len);
    for index in (0..len).filter(|&index| Some(index) != skip) {
        let delta = 1e-6 * y[index].abs().max(1e-2);
        trial[index] = y[index] + delta;
        control::derivative(model, &trial, &mut ws, &mut plus).unwrap();
        trial[index] = y[index] - delta;
        control::derivative(model, &trial, &mut ws, &mut minus).unwrap();
        trial[index] = y[index];
        for row in 0..len {
            jacobian[(row, index)] = (plus[row] - minus[row]) / (2.0 * delta);
        }
    }
    jacobian
}

fn central(model: &Model, y: &[f64]) -> DMatrix<f64> {
    central_except(model, y, None)
}

/// Per column, largest |a − b| over (1 + that column's largest |b|).
fn column_errors(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Vec<f64> {
    assert_eq!(a.shape(), b.shape());
    a.column_iter()
        .zip(b.column_iter())
        .map(|(a, b)| {
            let scale = 1.0 + b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            a.iter()
                .zip(b.iter())
                .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
                / scale
        })
        .collect()
}

fn check(model: &Model, y: &[f64], label: &str) {
    check_within(model, y, label, 2e-3);
}

/// [`check`] with the worst column allowed `worst_limit` against central
/// differences (a forward difference loses digits next to a barrier).
fn check_within(model: &Model, y: &[f64], label: &str, worst_limit: f64) {
    let fast = structured(model, y);
    assert!(fast.iter().all(|v| v.is_finite()), "{label}: not finite");
    let plain = dense_forward_difference(model, y).unwrap();
    let reference = central(model, y);
    let fast_errors = column_errors(&fast, &reference);
    let plain_errors = column_errors(&plain, &reference);
    // A forward difference is only as good as its step allows (√ε, so about
    // 1e-8 of a column where F is smooth, worse where a barrier is near); the
    // structured one must be as good as the plain one it replaced in every
    // column, and it is better where the plain one loses digits to the
    // rounding of L's sums. It has a rounding of its own: a moved boid's old
    // share is taken out of each pair sum and the new one put in, which costs
    // up to 2.5e-5 of a column in the log runs (measured over t = 29 … 31 s
    // with boid 7 leading), hence the floor.
    for (column, (fast, plain)) in fast_errors.iter().zip(&plain_errors).enumerate() {
        assert!(
            *fast <= (2.0 * plain).max(5e-5),
            "{label}: column {column}: {fast:e} vs central differences, the plain forward difference {plain:e}"
        );
    }
    let worst = fast_errors.iter().copied().fold(0.0, f64::max);
    assert!(worst < worst_limit, "{label}: worst column {worst:e}");
    // The structure is real: a follower's v column touches only itself and the leader (σ, ω rows).
    let column = BOID_DIM * 2 + V;
    assert_ne!(model.leader, 2, "boid 3 is a follower here");
    let leader_v = BOID_DIM * model.leader + V;
    for (row, value) in fast.column(column).iter().enumerate() {
        let boid = row / BOID_DIM;
        if boid != 2 && row != leader_v && row != leader_v + 1 {
            assert_eq!(*value, 0.0, "{label}: row {row} of v_3's column");
        }
    }
    assert!(fast[(column, column)] != 0.0, "{label}: ∂σ_3/∂v_3 is zero");
}

#[test]
fn structured_jacobian_matches_full_differences_on_the_paper_scenarios() {
    for name in ["arrowhead", "arrowhead-log", "circular", "circular-log"] {
        for t in [0.0, 25.0, 60.0] {
            let (model, y) = at(name, t);
            check(&model, &y, &format!("{name} t={t}"));
        }
    }
}

/// With boid 5 leading (after the `handover` scenario's event) the full
/// columns are boid 5's position, and the ghost-target sums land on it.
#[test]
fn structured_jacobian_matches_with_another_leader() {
    for t in [201.0, 215.0] {
        let (model, y) = at("handover", t);
        assert_eq!(model.leader, 4, "boid 5 leads from t = 200");
        check(&model, &y, &format!("handover t={t}"));
    }
    // And a leader in the middle of the state vector from the start, away from rest.
    for t in [29.0, 30.0, 31.0] {
        let (model, y) = at("arrowhead-log", t);
        let params = flockfield::sim::SimParams {
            attraction: flockfield::sim::Attraction::Log,
            ..flockfield::sim::SimParams::default()
        }
        .handed_over(6, model.boid_count)
        .unwrap();
        let handed = params.validate(model.boid_count).unwrap();
        assert_eq!(handed.leader, 6);
        check(&handed, &y, &format!("boid 7 leads, t={t}"));
    }
}

/// Walls add to the obstacle sums of the moved boid (in the corridor and past its end caps).
#[test]
fn structured_jacobian_matches_with_walls() {
    for t in [8.0, 15.0, 30.0] {
        let (model, y) = at("tunnel", t);
        assert_eq!(model.wall_count(), 2);
        // In the corridor every boid is within 0.6 of a wall's ring: the
        // plain forward difference is off by ~1e-2 there too, and the
        // structured one must be as good as it in every column.
        check_within(&model, &y, &format!("tunnel t={t}"), 5e-2);
    }
}

#[test]
fn structured_jacobian_matches_with_dense_gains() {
    let (mut model, y) = at("arrowhead-log", 30.0);
    let n = model.boid_count;
    let rows: Vec<f64> = (0..n * n)
        .map(|k| 0.002 + 0.001 * ((k * 7) % 11) as f64)
        .collect();
    model.beta = BetaTable::dense(rows, n);
    for (k, alpha) in model.alpha.iter_mut().enumerate() {
        *alpha *= 0.5 + 0.1 * (k % 7) as f64;
    }
    for (i, gamma) in model.gamma.iter_mut().enumerate() {
        gamma[1] *= 1.0 + 0.3 * i as f64;
    }
    check(&model, &y, "dense β");
}

#[test]
fn next_to_a_barrier_the_columns_step_away_from_it() {
    let (model, mut y) = at("arrowhead", 10.0);
    // Boid 4 a hair under v_max: the forward step in v would leave D(L).
    let index = BOID_DIM * 3 + V;
    y[index] = model.v_max * (1.0 - 1e-12);
    let fast = structured(&model, &y);
    let plain = dense_forward_difference(&model, &y).unwrap();
    assert!(fast.iter().all(|v| v.is_finite()));
    // That column steps backward in both; boid 4's own rows are full
    // evaluations in both, the others' rows do not depend on v_4.
    let errors = column_errors(&fast, &plain);
    assert!(errors[index] < 1e-6, "{:e}", errors[index]);
    // The other columns do not cross the barrier: central differences check
    // them, except where boid 4's barrier term (γ/U ≈ 1e11) swamps a change
    // in a full evaluation's rounding, so that both references read exactly 0.
    let reference = central_except(&model, &y, Some(index));
    for column in (0..y.len()).filter(|&column| column != index) {
        let scale = 1.0 + reference.column(column).amax();
        for row in 0..y.len() {
            let (f, p, c) = (
                fast[(row, column)],
                plain[(row, column)],
                reference[(row, column)],
            );
            if p == 0.0 && c == 0.0 {
                continue;
            }
            let (fast_error, plain_error) = ((f - c).abs() / scale, (p - c).abs() / scale);
            assert!(
                fast_error <= (2.0 * plain_error).max(1e-5),
                "({row}, {column}): {f:e}, plain {p:e}, central {c:e}"
            );
        }
    }
    // One such entry, ∂σ_1/∂θ_2 (through G_2 in the pair (1, 2) only):
    // ∂f_11/∂θ_2 = −4 β Δθ_2 (x_1 − x_2)/w², w = d² − 4 r_v², likewise in y.
    let (leader, second) = (&y[..BOID_DIM], &y[BOID_DIM..2 * BOID_DIM]);
    let beta = model.beta.get(model.boid_count, 1, 0);
    let (dx, dy) = (leader[0] - second[0], leader[1] - second[1]);
    let w = dx * dx + dy * dy - 4.0 * model.protective_radius.powi(2);
    let dtheta = second[2] - model.final_theta[1];
    let (df1, df2) = (
        -4.0 * beta * dtheta * dx / (w * w),
        -4.0 * beta * dtheta * dy / (w * w),
    );
    let mut ws = Workspace::new(model.boid_count);
    let mut out = vec![0.0; y.len()];
    control::derivative(&model, &y, &mut ws, &mut out).unwrap();
    let (sin, cos) = leader[2].sin_cos();
    let exact = -(df1 * cos + df2 * sin) / ws.f4[0];
    let entry = fast[(V, BOID_DIM + 2)];
    assert!(
        (entry - exact).abs() <= 1e-6 * exact.abs(),
        "∂σ_1/∂θ_2 = {entry:e}, exact {exact:e}, plain {:e}",
        plain[(V, BOID_DIM + 2)]
    );
}

#[test]
fn outside_the_domain_is_refused() {
    let (model, mut y) = at("arrowhead", 0.0);
    y[BOID_DIM + V] = 2.0 * model.v_max;
    let mut former = FieldJacobian::default();
    let mut jacobian = DMatrix::zeros(0, 0);
    let error = former.form(&model, &y, &mut jacobian).unwrap_err();
    assert_eq!(error.boid, 1);
}

/// The Rosenbrock solves eliminate the kinematics per boid (`sim::lu`): that
/// needs every boid's ẋ, ẏ, θ̇ rows to read its own block alone, exactly, in
/// the Jacobian the integrator forms, and the block solve to agree with the
/// whole LU.
#[test]
fn the_formed_jacobian_has_the_flock_shape_the_block_solve_relies_on() {
    use flockfield::sim::lu::{InPlaceLu, RosenbrockLu};
    for (name, t) in [
        ("arrowhead-log", 30.0),
        ("circular", 12.0),
        ("turn", 40.0),
        ("tunnel", 70.0),
    ] {
        let (model, y) = at(name, t);
        let jacobian = structured(&model, &y);
        let mut blocks = RosenbrockLu::default();
        blocks.factor(&jacobian, -1.0, 4.0, model.boid_count);
        assert!(
            blocks.by_blocks(),
            "{name}: the Jacobian lost the flock's shape"
        );
        let mut whole = InPlaceLu::default();
        whole.factor(&jacobian, -1.0, 4.0);
        let b: Vec<f64> = (0..y.len()).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
        let (mut x, mut expected) = (Vec::new(), Vec::new());
        assert!(blocks.solve(&b, &mut x) && whole.solve(&b, &mut expected));
        let scale = expected.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let gap = x
            .iter()
            .zip(&expected)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            gap <= 1e-12 * scale,
            "{name}: block and whole solves differ by {gap:e}"
        );
    }
}
