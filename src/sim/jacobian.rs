//! The Jacobian of the closed-loop field by structured finite differences.
//!
//! How it works: column k of J is (F(y + δ e_k) − F(y)) / δ, as in a plain
//! forward difference, but each perturbed field is not evaluated from
//! scratch. The evaluation at y keeps, per boid, what the field is built
//! from: the offsets to its (ghost) target, G_i, the pair sums
//! Σ_j β_ij/V_ij and Σ_j (G_i β_ij + G_j β_ji)/V_ij² (x_i − x_j), and the
//! obstacle sums Σ_k α_ik/W_ik and Σ_k α_ik/W_ik² (x_i − o_k1). A move of one
//! of boid j's numbers changes only:
//! - v_j, ω_j: boid j's speed barriers and attraction (and through a_j the
//!   leader's f_1, f_2): O(1) work;
//! - x_j, y_j, θ_j: G_j, boid j's obstacle sums and the n − 1 pairs (i, j), whose
//!   old share is taken out of each pair sum and the new one put in: O(n + m);
//! - the leader's x_0, y_0: every ghost target, so these two columns are full
//!   evaluations, O(n²).
//!
//! Every boid's controls (4.1)–(4.2) are then finished from its sums in O(1),
//! so a whole Jacobian costs about three field evaluations plus O(n² + n m)
//! instead of 5 n evaluations. The step δ, the step away from a barrier, and the
//! formulas are those of the plain difference
//! ([`dense_forward_difference`], kept as the reference the tests compare with);
//! only the rounding of the sums differs.

use nalgebra::DMatrix;

use crate::sim::control;
use crate::sim::domain::DomainViolation;
use crate::sim::model::{Model, barrier_value};
use crate::sim::potential::Workspace;
use crate::sim::state::{BOID_DIM, OMEGA, THETA, V, X, Y};

/// The step of column k: √ε max(|y_k|, 1). The floor is the state's unit
/// scale (a length unit, a radian, a unit of speed): θ, v and ω are often
/// near 0, where a step relative to |y_k| alone would be so small that the
/// rounding of F (≈ ε |F| / δ) swamped the difference.
pub fn difference_step(value: f64) -> f64 {
    f64::EPSILON.sqrt() * value.abs().max(1.0)
}

/// What the field at one state is built from, per boid.
#[derive(Clone, Debug, Default)]
struct Sums {
    dx: Vec<f64>,
    dy: Vec<f64>,
    dtheta: Vec<f64>,
    g: Vec<f64>,
    /// Σ_j β_ij / V_ij.
    pair_repulsion: Vec<f64>,
    /// Σ_j (G_i β_ij + G_j β_ji) / V_ij² (x_i − x_j).
    pair_x: Vec<f64>,
    /// Same in y.
    pair_y: Vec<f64>,
    /// Σ_k α_ik / W_ik.
    obstacle_repulsion: Vec<f64>,
    /// Σ_k α_ik / W_ik² (x_i − o_k1).
    obstacle_x: Vec<f64>,
    /// Same in y.
    obstacle_y: Vec<f64>,
    /// c_i + R_i of each boid (a_i).
    a: Vec<f64>,
    /// f_1 … f_5 of each boid, the leader's f_1, f_2 without the ghost-target sum.
    f: Vec<[f64; 5]>,
    /// −Σ_{i≥1} a_i (Δx_i, Δy_i): what the ghost targets add to the leader's f_1, f_2.
    leader_sum: [f64; 2],
    /// sin θ_i and cos θ_i.
    sin: Vec<f64>,
    cos: Vec<f64>,
    /// The closed-loop field F.
    field: Vec<f64>,
}

impl Sums {
    fn resize(&mut self, n: usize) {
        for buffer in [
            &mut self.dx,
            &mut self.dy,
            &mut self.dtheta,
            &mut self.g,
            &mut self.pair_repulsion,
            &mut self.pair_x,
            &mut self.pair_y,
            &mut self.obstacle_repulsion,
            &mut self.obstacle_x,
            &mut self.obstacle_y,
            &mut self.a,
            &mut self.sin,
            &mut self.cos,
        ] {
            buffer.resize(n, 0.0);
        }
        self.f.resize(n, [0.0; 5]);
        self.field.resize(BOID_DIM * n, 0.0);
    }
}

/// A boid's part of the field, finished from its sums.
#[derive(Clone, Copy, Debug)]
struct Finished {
    a: f64,
    f: [f64; 5],
}

/// Outside D(L) (the caller finds out where with `Model::check_domain`).
#[derive(Clone, Copy, Debug)]
struct OutsideDomain;

/// One pair's share of boid i's sums from boid j: (β_ij/V, weight/V² Δx,
/// weight/V² Δy) and 1/V.
#[inline(always)]
fn pair_share(
    dx: f64,
    dy: f64,
    beta_ij: f64,
    weight: f64,
    four_rv2: f64,
) -> Result<[f64; 4], OutsideDomain> {
    // V = w / 2 with w = d² − 4 r_v².
    let w = dx * dx + dy * dy - four_rv2;
    if w <= 0.0 || w.is_nan() {
        return Err(OutsideDomain);
    }
    let inv = 1.0 / w;
    let coef = 4.0 * weight * inv * inv;
    Ok([2.0 * beta_ij * inv, coef * dx, coef * dy, 2.0 * inv])
}

/// Boid i's sums over the repellers (disks, then walls: `Model::repellers_at`)
/// at (x, y): Σ α/W and Σ α/W² (p − c(p)). The structured columns serve
/// fixed obstacles only (`form` takes full evaluations when one moves), so
/// the repellers are where they are at t = 0.
fn obstacle_sums(model: &Model, i: usize, x: f64, y: f64) -> Result<[f64; 3], OutsideDomain> {
    let mut sums = [0.0; 3];
    for repeller in model.repellers_at(0.0) {
        let [ox, oy] = repeller.offset([x, y]);
        let w = barrier_value([ox, oy], repeller.ring);
        if w <= 0.0 || w.is_nan() {
            return Err(OutsideDomain);
        }
        let alpha = model.repeller_gain(i, repeller.kind).ok_or(OutsideDomain)?;
        let inv = 1.0 / w;
        sums[0] += alpha * inv;
        sums[1] += alpha * inv * inv * ox;
        sums[2] += alpha * inv * inv * oy;
    }
    Ok(sums)
}

/// Boid i's a_i and f's from its state `s` and its sums (see `potential`).
#[allow(clippy::too_many_arguments)] // The scalars one boid's controls are made of.
#[inline(always)]
fn finish(
    model: &Model,
    i: usize,
    s: &[f64],
    [dx, dy, dtheta, g]: [f64; 4],
    pair: [f64; 3],
    obstacle: [f64; 3],
) -> Result<Finished, OutsideDomain> {
    let u1 = 0.5 * (model.v_max * model.v_max - s[V] * s[V]);
    let u2 = 0.5 * (model.omega_max * model.omega_max - s[OMEGA] * s[OMEGA]);
    if u1 <= 0.0 || u2 <= 0.0 || u1.is_nan() || u2.is_nan() {
        return Err(OutsideDomain);
    }
    let [gamma1, gamma2] = model.gamma[i];
    let repulsion = gamma1 / u1 + gamma2 / u2 + pair[0] + obstacle[0];
    let h = dx * dx + dy * dy + s[V] * s[V] + s[OMEGA] * s[OMEGA];
    let c = model.attraction.slope(h);
    let a = c + repulsion;
    Ok(Finished {
        a,
        f: [
            a * dx - pair[1] - g * obstacle[1],
            a * dy - pair[2] - g * obstacle[2],
            repulsion * dtheta,
            c + g * gamma1 / (u1 * u1),
            c + g * gamma2 / (u2 * u2),
        ],
    })
}

/// σ_i and η_i (4.1)–(4.2) from boid i's state and f's.
#[inline(always)]
fn controls(model: &Model, i: usize, s: &[f64], f: [f64; 5]) -> [f64; 2] {
    let (sin, cos) = s[THETA].sin_cos();
    let half_l1 = 0.5 * model.l1;
    [
        -(model.delta1[i] * s[V] + f[0] * cos + f[1] * sin) / f[3],
        -(model.delta2[i] * s[OMEGA] + half_l1 * (-f[0] * sin + f[1] * cos) + f[2]) / f[4],
    ]
}

/// The kinematic rows (ẋ, ẏ, θ̇) of boid i (2.1).
#[inline(always)]
fn kinematics(model: &Model, s: &[f64]) -> [f64; 3] {
    let (sin, cos) = s[THETA].sin_cos();
    let half_l1 = 0.5 * model.l1;
    [
        s[V] * cos - half_l1 * s[OMEGA] * sin,
        s[V] * sin + half_l1 * s[OMEGA] * cos,
        s[OMEGA],
    ]
}

/// The whole evaluation at `y`, O(n² + n m).
fn evaluate(model: &Model, y: &[f64], sums: &mut Sums) -> Result<(), OutsideDomain> {
    let n = model.boid_count;
    sums.resize(n);
    if y.len() != BOID_DIM * n || y.iter().any(|value| !value.is_finite()) {
        return Err(OutsideDomain);
    }
    let leader = model.leader_position(y);
    for i in 0..n {
        let s = &y[BOID_DIM * i..BOID_DIM * (i + 1)];
        let [tx, ty] = model.target_of(i, leader);
        sums.dx[i] = s[X] - tx;
        sums.dy[i] = s[Y] - ty;
        sums.dtheta[i] = s[THETA] - model.final_theta[i];
        (sums.sin[i], sums.cos[i]) = s[THETA].sin_cos();
        sums.g[i] = 0.5 * (sums.dx[i].powi(2) + sums.dy[i].powi(2) + sums.dtheta[i].powi(2));
        let [r, ox, oy] = obstacle_sums(model, i, s[X], s[Y])?;
        sums.obstacle_repulsion[i] = r;
        sums.obstacle_x[i] = ox;
        sums.obstacle_y[i] = oy;
    }
    let four_rv2 = 4.0 * model.protective_radius * model.protective_radius;
    for i in 0..n {
        let (xi, yi, gi) = (y[BOID_DIM * i + X], y[BOID_DIM * i + Y], sums.g[i]);
        let mut row = [0.0; 3];
        for j in (0..n).filter(|&j| j != i) {
            let beta_ij = model.beta.get(n, i, j);
            let weight = gi * beta_ij + sums.g[j] * model.beta.get(n, j, i);
            let share = pair_share(
                xi - y[BOID_DIM * j + X],
                yi - y[BOID_DIM * j + Y],
                beta_ij,
                weight,
                four_rv2,
            )?;
            for (total, part) in row.iter_mut().zip(&share[..3]) {
                *total += part;
            }
        }
        sums.pair_repulsion[i] = row[0];
        sums.pair_x[i] = row[1];
        sums.pair_y[i] = row[2];
    }
    finish_all(model, y, sums)
}

/// Finishes every boid from its sums and writes the field.
fn finish_all(model: &Model, y: &[f64], sums: &mut Sums) -> Result<(), OutsideDomain> {
    let n = model.boid_count;
    let mut leader_sum = [0.0; 2];
    for i in 0..n {
        let s = &y[BOID_DIM * i..BOID_DIM * (i + 1)];
        let done = finish(
            model,
            i,
            s,
            [sums.dx[i], sums.dy[i], sums.dtheta[i], sums.g[i]],
            [sums.pair_repulsion[i], sums.pair_x[i], sums.pair_y[i]],
            [
                sums.obstacle_repulsion[i],
                sums.obstacle_x[i],
                sums.obstacle_y[i],
            ],
        )?;
        if i != model.leader {
            leader_sum[0] -= done.a * sums.dx[i];
            leader_sum[1] -= done.a * sums.dy[i];
        }
        sums.a[i] = done.a;
        sums.f[i] = done.f;
    }
    sums.leader_sum = leader_sum;
    for i in 0..n {
        let s = &y[BOID_DIM * i..BOID_DIM * (i + 1)];
        let mut f = sums.f[i];
        if i == model.leader {
            f[0] += leader_sum[0];
            f[1] += leader_sum[1];
        }
        let out = &mut sums.field[BOID_DIM * i..BOID_DIM * (i + 1)];
        let [dx, dy, dtheta] = kinematics(model, s);
        out[X] = dx;
        out[Y] = dy;
        out[THETA] = dtheta;
        let [sigma, eta] = controls(model, i, s, f);
        out[V] = sigma;
        out[OMEGA] = eta;
    }
    Ok(())
}

/// Forms the Jacobian of the closed-loop field, reusing its buffers.
#[derive(Clone, Debug, Default)]
pub struct FieldJacobian {
    base: Sums,
    trial: Sums,
    state: Vec<f64>,
    base_state: Vec<f64>,
    /// F(y + δ e_k) − F(y) of the column being formed.
    change: Vec<f64>,
    /// Change of (f_1, f_2, f_3) of each boid but the moved one.
    gradient_change: Vec<[f64; 3]>,
    /// Full evaluations done (the base and the leader's x, y columns, with retries).
    full_evaluations: u64,
}

impl FieldJacobian {
    /// Full field evaluations so far (each column of the leader's position
    /// is one; the other columns cost O(n + m) and are not counted).
    pub fn full_evaluations(&self) -> u64 {
        self.full_evaluations
    }

    /// Writes dF/dy at `y` into `jacobian` (resized to its length squared).
    pub fn form(
        &mut self,
        model: &Model,
        y: &[f64],
        jacobian: &mut DMatrix<f64>,
    ) -> Result<(), DomainViolation> {
        let len = y.len();
        if model.rotation != crate::sim::model::Rotation::Fixed
            || model.moving()
            || model.slide.is_some()
            || model.flock_count() > 1
        {
            // A turning formation couples every follower to the leader's
            // heading (or ψ), and moving obstacles add the clock's column
            // (∂F/∂t, which a Rosenbrock step of the non-autonomous system
            // needs): the sums above cover neither, so every column is a
            // full evaluation.
            self.full_evaluations += len as u64 + 1;
            *jacobian = dense_forward_difference(model, y)?;
            return Ok(());
        }
        if jacobian.nrows() != len || jacobian.ncols() != len {
            *jacobian = DMatrix::zeros(len, len);
        }
        self.full_evaluations += 1;
        if evaluate(model, y, &mut self.base).is_err() {
            return Err(violation_at(model, y));
        }
        for buffer in [&mut self.state, &mut self.base_state] {
            buffer.clear();
            buffer.extend_from_slice(y);
        }
        self.change.resize(len, 0.0);
        self.gradient_change.resize(model.boid_count, [0.0; 3]);
        for (index, column) in jacobian.as_mut_slice().chunks_exact_mut(len).enumerate() {
            let value = y[index];
            let mut delta = difference_step(value);
            let mut result = self.column(model, index, value + delta);
            if result.is_err() {
                // Next to a barrier: difference away from it.
                delta = -delta;
                result = self.column(model, index, value + delta);
            }
            if result.is_err() {
                self.state[index] = value + delta;
                let violation = violation_at(model, &self.state);
                self.state[index] = value;
                return Err(violation);
            }
            self.state[index] = value;
            let inv = 1.0 / delta;
            for (entry, change) in column.iter_mut().zip(&self.change) {
                *entry = change * inv;
            }
        }
        Ok(())
    }

    // A numerical kernel, long on purpose: one structured Jacobian column, the old share of
    // each touched sum taken out and the new one put in, in one pass.
    /// F with y_index = `value`, minus F(y), into `self.change`.
    ///
    /// The moved boid's rows are its new field minus the old. Every other
    /// boid i keeps f_4, f_5, its state and its target, so its rows change
    /// linearly with its (Δf_1, Δf_2, Δf_3), which come from the one pair (i, j)
    /// (and for the leader, the ghost-target sum): those are formed as
    /// differences, so their rounding is relative to the change, not to L's
    /// sums.
    fn column(&mut self, model: &Model, index: usize, value: f64) -> Result<(), OutsideDomain> {
        let (j, component) = (index / BOID_DIM, index % BOID_DIM);
        self.state[index] = value;
        self.change.fill(0.0);
        if j == model.leader && (component == X || component == Y) {
            // Every ghost target moves with the leader.
            self.full_evaluations += 1;
            evaluate(model, &self.state, &mut self.trial)?;
            let pairs = self.trial.field.iter().zip(&self.base.field);
            for (change, (new, old)) in self.change.iter_mut().zip(pairs) {
                *change = new - old;
            }
            return Ok(());
        }
        let (base, y, base_state) = (&self.base, &self.state, &self.base_state);
        let n = model.boid_count;
        let s = &y[BOID_DIM * j..BOID_DIM * (j + 1)];
        let [tx, ty] = model.target_of(j, model.leader_position(y));
        let (dx, dy, dtheta) = (s[X] - tx, s[Y] - ty, s[THETA] - model.final_theta[j]);
        let g = 0.5 * (dx * dx + dy * dy + dtheta * dtheta);
        let obstacle = if component == X || component == Y {
            obstacle_sums(model, j, s[X], s[Y])?
        } else {
            [
                base.obstacle_repulsion[j],
                base.obstacle_x[j],
                base.obstacle_y[j],
            ]
        };
        let mut pair = [base.pair_repulsion[j], base.pair_x[j], base.pair_y[j]];
        let mut leader_change = [0.0; 2];
        let moves_pairs = matches!(component, X | Y | THETA);
        if moves_pairs {
            let four_rv2 = 4.0 * model.protective_radius * model.protective_radius;
            let (old_x, old_y) = (base_state[BOID_DIM * j + X], base_state[BOID_DIM * j + Y]);
            let old_g = base.g[j];
            // ΔG_j of a turn, 0.5 (Δθ' − Δθ)(Δθ' + Δθ), without cancellation.
            let old_dtheta = base.dtheta[j];
            let change_g = 0.5 * (dtheta - old_dtheta) * (dtheta + old_dtheta);
            pair = [0.0; 3];
            for i in (0..n).filter(|&i| i != j) {
                let (xi, yi, gi) = (y[BOID_DIM * i + X], y[BOID_DIM * i + Y], base.g[i]);
                let (beta_ij, beta_ji) = (model.beta.get(n, i, j), model.beta.get(n, j, i));
                let new = pair_share(
                    xi - s[X],
                    yi - s[Y],
                    beta_ij,
                    gi * beta_ij + g * beta_ji,
                    four_rv2,
                )?;
                let change = if component == THETA {
                    // Only the weight moves, by β_ji ΔG_j: formed as a product.
                    let inv_w = 0.5 * new[3];
                    let coef = 4.0 * beta_ji * change_g * inv_w * inv_w;
                    [0.0, coef * (xi - s[X]), coef * (yi - s[Y])]
                } else {
                    let old = pair_share(
                        xi - old_x,
                        yi - old_y,
                        beta_ij,
                        gi * beta_ij + old_g * beta_ji,
                        four_rv2,
                    )?;
                    [new[0] - old[0], new[1] - old[1], new[2] - old[2]]
                };
                let change_a = change[0];
                let change_x = change_a * base.dx[i] - change[1];
                let change_y = change_a * base.dy[i] - change[2];
                self.gradient_change[i] = [change_x, change_y, change_a * base.dtheta[i]];
                if i != model.leader {
                    leader_change[0] -= change_a * base.dx[i];
                    leader_change[1] -= change_a * base.dy[i];
                }
                // j's share of the same pair: β_ji/V and the opposite force.
                pair[0] += beta_ji * new[3];
                pair[1] -= new[1];
                pair[2] -= new[2];
            }
        }
        let done = finish(model, j, s, [dx, dy, dtheta, g], pair, obstacle)?;
        if j != model.leader {
            // a_j Δx_j in the ghost-target sum, as a difference.
            let change_a = done.a - base.a[j];
            leader_change[0] -= change_a * dx + base.a[j] * (dx - base.dx[j]);
            leader_change[1] -= change_a * dy + base.a[j] * (dy - base.dy[j]);
        }
        // The moved boid: its new rows minus the old.
        let mut f = done.f;
        if j == model.leader {
            f[0] += base.leader_sum[0] + leader_change[0];
            f[1] += base.leader_sum[1] + leader_change[1];
        }
        let [kx, ky, ktheta] = kinematics(model, s);
        let [sigma, eta] = controls(model, j, s, f);
        let old = &base.field[BOID_DIM * j..BOID_DIM * (j + 1)];
        let out = &mut self.change[BOID_DIM * j..BOID_DIM * (j + 1)];
        for ((out, new), old) in out.iter_mut().zip([kx, ky, ktheta, sigma, eta]).zip(old) {
            *out = new - old;
        }
        // The others: linear in their gradient's change.
        let half_l1 = 0.5 * model.l1;
        for i in (0..n).filter(|&i| i != j) {
            let mut change = if moves_pairs {
                self.gradient_change[i]
            } else {
                [0.0; 3]
            };
            if i == model.leader {
                change[0] += leader_change[0];
                change[1] += leader_change[1];
            }
            if change == [0.0; 3] {
                continue;
            }
            let (sin, cos) = (base.sin[i], base.cos[i]);
            let [f4, f5] = [base.f[i][3], base.f[i][4]];
            self.change[BOID_DIM * i + V] = -(change[0] * cos + change[1] * sin) / f4;
            self.change[BOID_DIM * i + OMEGA] =
                -(half_l1 * (-change[0] * sin + change[1] * cos) + change[2]) / f5;
        }
        Ok(())
    }
}

/// Why `state` is outside D(L) (a found violation, or "not finite").
fn violation_at(model: &Model, state: &[f64]) -> DomainViolation {
    match model.check_domain(state) {
        Err(violation) => violation,
        Ok(()) => DomainViolation::not_finite(0),
    }
}

/// The plain forward difference: each column a full evaluation of the field
/// with [`control::derivative`]. The reference the structured form is tested
/// against (and what it replaced, 5 n evaluations per Jacobian).
pub fn dense_forward_difference(model: &Model, y: &[f64]) -> Result<DMatrix<f64>, DomainViolation> {
    let len = y.len();
    let mut ws = Workspace::new(model.boid_count);
    let mut f0 = vec![0.0; len];
    control::derivative(model, y, &mut ws, &mut f0)?;
    let mut jacobian = DMatrix::zeros(len, len);
    let mut trial = y.to_vec();
    let mut out = vec![0.0; len];
    for (index, mut column) in jacobian.column_iter_mut().enumerate() {
        let value = y[index];
        let mut delta = difference_step(value);
        trial[index] = value + delta;
        if control::derivative(model, &trial, &mut ws, &mut out).is_err() {
            delta = -delta;
            trial[index] = value + delta;
            control::derivative(model, &trial, &mut ws, &mut out)?;
        }
        trial[index] = value;
        for (entry, (f, f0)) in column.iter_mut().zip(out.iter().zip(&f0)) {
            *entry = (f - f0) / delta;
        }
    }
    Ok(jacobian)
}
