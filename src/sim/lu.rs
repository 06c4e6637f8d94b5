//! The Rosenbrock methods' linear solves: W = s J + d I factorised in place, in
//! buffers made once per run.
//!
//! How it works: the elimination is nalgebra's own (`LU::new`'s partial
//! pivoting through `linalg::gauss_step` / `gauss_step_swap`, the same
//! `icamax` pivot choice, the row swaps kept in order as its
//! `PermutationSequence` does), and a solve is its `solve_mut` (the swaps, then
//! the unit lower and the upper triangular solves). So the numbers are
//! nalgebra's bit for bit; what goes is the allocation of an n × n matrix and
//! its permutation per trial step, and of a vector per stage.
//!
//! [`RosenbrockLu`] solves with W by blocks where J has the flock's shape. A
//! boid's kinematics (ẋ, ẏ, θ̇: eq. 2.1) read only its own θ, v and ω, so
//! the rows of x, y, θ are zero outside the boid's own block of five: W's
//! kinematic–kinematic part K is block diagonal (3 × 3 per boid) and so is its
//! kinematic–dynamic part B (3 × 2). Eliminating the kinematics leaves the
//! Schur complement S = D − C K⁻¹ B on the 2 n speeds (and any extra state,
//! such as the formation heading ψ), so the dense LU is 2 n + e square rather
//! than 5 n + e: (2/5)³ of the work. A solve is z = K⁻¹ b_K, S u_D = b_D − C z,
//! u_K = z − K⁻¹ B u_D. The shape is checked on every factorisation (the
//! entries must be exactly zero); where it does not hold, W is factorised
//! whole with [`InPlaceLu`].

use nalgebra::{DMatrix, DVector};

use crate::sim::state::BOID_DIM;

/// W = s J + d I factorised in place (see the module doc).
#[derive(Clone, Debug)]
pub struct InPlaceLu {
    lu: DMatrix<f64>,
    swaps: Vec<(usize, usize)>,
    rhs: DVector<f64>,
}

impl Default for InPlaceLu {
    fn default() -> Self {
        Self {
            lu: DMatrix::zeros(0, 0),
            swaps: Vec::new(),
            rhs: DVector::zeros(0),
        }
    }
}

impl InPlaceLu {
    /// Factorises `scale` · `jacobian` + `diagonal` · I (a square matrix) into the
    /// buffer, which grows only when the size does.
    pub fn factor(&mut self, jacobian: &DMatrix<f64>, scale: f64, diagonal: f64) {
        let n = jacobian.nrows();
        self.load(n, jacobian.ncols(), |lu| {
            for (w, j) in lu.iter_mut().zip(jacobian.iter()) {
                *w = scale * j;
            }
            for index in 0..n.min(jacobian.ncols()) {
                lu[(index, index)] += diagonal;
            }
        });
    }

    /// Fills the buffer (resized to `rows` × `cols`) with `fill` and factorises it.
    fn load(&mut self, rows: usize, cols: usize, fill: impl FnOnce(&mut DMatrix<f64>)) {
        if self.lu.shape() != (rows, cols) {
            self.lu = DMatrix::zeros(rows, cols);
            self.rhs = DVector::zeros(rows);
        }
        fill(&mut self.lu);
        let n = rows;
        self.swaps.clear();
        // nalgebra's `LU::new`, step for step.
        for i in 0..n.min(self.lu.ncols()) {
            let pivot = self.lu.view_range(i.., i).icamax() + i;
            let diag = self.lu[(pivot, i)];
            if diag == 0.0 {
                // No non-zero entries on this column.
                continue;
            }
            if pivot != i {
                self.swaps.push((i, pivot));
                self.lu.columns_range_mut(..i).swap_rows(i, pivot);
                nalgebra::linalg::gauss_step_swap(&mut self.lu, diag, i, pivot);
            } else {
                nalgebra::linalg::gauss_step(&mut self.lu, diag, i);
            }
        }
    }

    /// Solves W x = `b` into `x`; `false` if W is singular (`x` is then garbage).
    pub fn solve(&mut self, b: &[f64], x: &mut Vec<f64>) -> bool {
        let solved = self.solve_in_place(b);
        x.clear();
        x.extend_from_slice(self.rhs.as_slice());
        solved
    }

    /// Solves into the buffer `rhs`; `false` if singular.
    fn solve_in_place(&mut self, b: &[f64]) -> bool {
        self.rhs.as_mut_slice().copy_from_slice(b);
        for &(i, j) in &self.swaps {
            self.rhs.swap_rows(i, j);
        }
        let _ = self
            .lu
            .solve_lower_triangular_with_diag_mut(&mut self.rhs, 1.0);
        self.lu.solve_upper_triangular_mut(&mut self.rhs)
    }
}

/// Numbers per boid that are kinematic (x, y, θ) and dynamic (v, ω).
const KINEMATIC: usize = 3;
const DYNAMIC: usize = BOID_DIM - KINEMATIC;

/// W = s J + d I for a flock's field, factorised by blocks where J has the
/// flock's shape and whole otherwise (see the module doc).
#[derive(Clone, Debug, Default)]
pub struct RosenbrockLu {
    /// Whether the last factorisation went by blocks.
    blocks: bool,
    /// W whole (the fallback).
    whole: InPlaceLu,
    /// The Schur complement S on the dynamic unknowns.
    schur: InPlaceLu,
    /// Per boid: K_i⁻¹ (3 × 3, row-major).
    k_inverse: Vec<[f64; 9]>,
    /// Per boid: E_i = K_i⁻¹ B_i (3 × 2, row-major).
    e: Vec<[f64; 6]>,
    /// C = W[dynamic, kinematic], row-major (m × 3 n).
    c: Vec<f64>,
    /// Scratch: z = K⁻¹ b_K, and the right-hand side of S.
    z: Vec<f64>,
    reduced: Vec<f64>,
    /// The state index of each dynamic unknown.
    dynamic_rows: Vec<usize>,
}

/// The index in the state of dynamic unknown `j` of a flock of `boids`.
fn dynamic_index(boids: usize, j: usize) -> usize {
    if j < DYNAMIC * boids {
        BOID_DIM * (j / DYNAMIC) + KINEMATIC + j % DYNAMIC
    } else {
        BOID_DIM * boids + (j - DYNAMIC * boids)
    }
}

/// The index in the state of kinematic unknown `k`.
fn kinematic_index(k: usize) -> usize {
    BOID_DIM * (k / KINEMATIC) + k % KINEMATIC
}

/// The inverse of a 3 × 3 matrix (row-major) by Gauss–Jordan with partial
/// pivoting; `None` if a pivot is zero or the result is not finite.
fn invert3(m: [f64; 9]) -> Option<[f64; 9]> {
    let mut a = m;
    let mut inv = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    for col in 0..3 {
        let pivot = (col..3)
            .max_by(|&p, &q| a[3 * p + col].abs().total_cmp(&a[3 * q + col].abs()))
            .unwrap_or(col);
        if a[3 * pivot + col] == 0.0 {
            return None;
        }
        for j in 0..3 {
            a.swap(3 * col + j, 3 * pivot + j);
            inv.swap(3 * col + j, 3 * pivot + j);
        }
        let p = 1.0 / a[3 * col + col];
        for j in 0..3 {
            a[3 * col + j] *= p;
            inv[3 * col + j] *= p;
        }
        for row in (0..3).filter(|&row| row != col) {
            let factor = a[3 * row + col];
            for j in 0..3 {
                a[3 * row + j] -= factor * a[3 * col + j];
                inv[3 * row + j] -= factor * inv[3 * col + j];
            }
        }
    }
    inv.iter().all(|x| x.is_finite()).then_some(inv)
}

impl RosenbrockLu {
    /// Factorises `scale` · `jacobian` + `diagonal` · I, the Jacobian of the
    /// field of a flock of `boids` (its state 5 `boids` numbers and any extra
    /// after them).
    pub fn factor(&mut self, jacobian: &DMatrix<f64>, scale: f64, diagonal: f64, boids: usize) {
        self.blocks = Self::has_flock_shape(jacobian, boids)
            && self.factor_blocks(jacobian, scale, diagonal, boids);
        if !self.blocks {
            self.whole.factor(jacobian, scale, diagonal);
        }
    }

    /// Whether the last factorisation went by blocks (J had the flock's shape).
    pub fn by_blocks(&self) -> bool {
        self.blocks
    }

    /// Whether the kinematic rows of J are zero outside their boid's block.
    fn has_flock_shape(jacobian: &DMatrix<f64>, boids: usize) -> bool {
        let len = jacobian.nrows();
        if boids == 0 || jacobian.ncols() != len || len < BOID_DIM * boids {
            return false;
        }
        // Column-major: each column is contiguous; boid b's kinematic rows are 5b..5b+3.
        let entries = jacobian.as_slice();
        entries.chunks_exact(len).enumerate().all(|(col, column)| {
            let own = (col < BOID_DIM * boids).then_some(col / BOID_DIM);
            column[..BOID_DIM * boids]
                .chunks_exact(BOID_DIM)
                .enumerate()
                .all(|(boid, block)| {
                    Some(boid) == own || (block[0] == 0.0 && block[1] == 0.0 && block[2] == 0.0)
                })
        })
    }

    /// The block factorisation; `false` if a boid's 3 × 3 block is singular.
    fn factor_blocks(
        &mut self,
        jacobian: &DMatrix<f64>,
        scale: f64,
        diagonal: f64,
        boids: usize,
    ) -> bool {
        let len = jacobian.nrows();
        let dynamic = len - KINEMATIC * boids;
        let kinematic = KINEMATIC * boids;
        let entries = jacobian.as_slice();
        let w = |row: usize, col: usize| {
            let value = scale * entries[col * len + row];
            if row == col { value + diagonal } else { value }
        };
        self.dynamic_rows.clear();
        self.dynamic_rows
            .extend((0..dynamic).map(|j| dynamic_index(boids, j)));
        let rows = &self.dynamic_rows;
        self.k_inverse.resize(boids, [0.0; 9]);
        self.e.resize(boids, [0.0; 6]);
        for boid in 0..boids {
            let base = BOID_DIM * boid;
            let k = std::array::from_fn(|index| w(base + index / 3, base + index % 3));
            let Some(inverse) = invert3(k) else {
                return false;
            };
            self.k_inverse[boid] = inverse;
            // E = K⁻¹ B, B = W[kinematic of boid, its v and ω].
            for row in 0..KINEMATIC {
                for col in 0..DYNAMIC {
                    self.e[boid][DYNAMIC * row + col] = (0..KINEMATIC)
                        .map(|m| inverse[3 * row + m] * w(base + m, base + KINEMATIC + col))
                        .sum();
                }
            }
        }
        self.c.resize(dynamic * kinematic, 0.0);
        for k in 0..kinematic {
            let state_col = kinematic_index(k);
            for (row, state_row) in rows.iter().enumerate() {
                self.c[row * kinematic + k] = w(*state_row, state_col);
            }
        }
        let (c, e) = (&self.c, &self.e);
        self.schur.load(dynamic, dynamic, |s| {
            for (col, state_col) in rows.iter().enumerate() {
                let out = &mut s.as_mut_slice()[col * dynamic..][..dynamic];
                for (value, state_row) in out.iter_mut().zip(rows) {
                    *value = w(*state_row, *state_col);
                }
                if col < DYNAMIC * boids {
                    // − C[:, K_i] E_i[:, col's own index]: only boid i's E reaches col.
                    let (boid, own) = (col / DYNAMIC, col % DYNAMIC);
                    let e = &e[boid];
                    for row in 0..dynamic {
                        let c = &c[row * kinematic + KINEMATIC * boid..][..KINEMATIC];
                        s[(row, col)] -=
                            c[0] * e[own] + c[1] * e[DYNAMIC + own] + c[2] * e[2 * DYNAMIC + own];
                    }
                }
            }
        });
        self.z.resize(kinematic, 0.0);
        self.reduced.resize(dynamic, 0.0);
        true
    }

    /// Solves W x = `b` into `x`; `false` if W is singular (`x` is then garbage).
    pub fn solve(&mut self, b: &[f64], x: &mut Vec<f64>) -> bool {
        if !self.blocks {
            return self.whole.solve(b, x);
        }
        let boids = self.k_inverse.len();
        let kinematic = KINEMATIC * boids;
        let dynamic = self.reduced.len();
        for (boid, inverse) in self.k_inverse.iter().enumerate() {
            let b = &b[BOID_DIM * boid..][..KINEMATIC];
            for row in 0..KINEMATIC {
                self.z[KINEMATIC * boid + row] = inverse[3 * row] * b[0]
                    + inverse[3 * row + 1] * b[1]
                    + inverse[3 * row + 2] * b[2];
            }
        }
        for row in 0..dynamic {
            let c = &self.c[row * kinematic..][..kinematic];
            let cz: f64 = c.iter().zip(&self.z).map(|(c, z)| c * z).sum();
            self.reduced[row] = b[self.dynamic_rows[row]] - cz;
        }
        let solved = self.schur.solve_in_place(&self.reduced);
        let u = self.schur.rhs.as_slice();
        x.clear();
        x.resize(b.len(), 0.0);
        for (value, state_row) in u.iter().zip(&self.dynamic_rows) {
            x[*state_row] = *value;
        }
        for (boid, e) in self.e.iter().enumerate() {
            let base = BOID_DIM * boid;
            let (v, omega) = (x[base + KINEMATIC], x[base + KINEMATIC + 1]);
            for row in 0..KINEMATIC {
                x[base + row] = self.z[KINEMATIC * boid + row]
                    - e[DYNAMIC * row] * v
                    - e[DYNAMIC * row + 1] * omega;
            }
        }
        solved
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A matrix that needs row swaps, with entries of several magnitudes.
    fn awkward(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            let x = ((i * 7 + j * 13) % 17) as f64 - 8.0;
            if i == j {
                1e-3 * x
            } else {
                x / (1.0 + (i + 2 * j) as f64)
            }
        })
    }

    #[test]
    fn the_in_place_factor_and_solve_are_nalgebras_bit_for_bit() {
        let mut lu = InPlaceLu::default();
        for (n, scale, diagonal) in [(50, -0.37, 4.0), (7, -1.0, 1e3), (50, -2e-3, 1.0)] {
            let jacobian = awkward(n);
            let mut w = scale * &jacobian;
            for index in 0..n {
                w[(index, index)] += diagonal;
            }
            let theirs = w.lu();
            lu.factor(&jacobian, scale, diagonal);
            let b: Vec<f64> = (0..n).map(|i| (i as f64).sin() * 3.0 + 0.5).collect();
            let expected = theirs
                .solve(&DVector::from_vec(b.clone()))
                .expect("invertible");
            let mut x = Vec::new();
            assert!(lu.solve(&b, &mut x));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&x), bits(expected.as_slice()), "n = {n}");
        }
    }

    /// A Jacobian of the flock's shape: kinematic rows read only their boid's
    /// θ, v and ω; dynamic rows (and `extra` rows at the end) read everything.
    fn flock_shaped(boids: usize, extra: usize) -> DMatrix<f64> {
        let len = BOID_DIM * boids + extra;
        DMatrix::from_fn(len, len, |row, col| {
            let x = ((row * 7 + col * 13) % 17) as f64 - 8.0;
            let kinematic = row < BOID_DIM * boids && row % BOID_DIM < KINEMATIC;
            if kinematic {
                let own = col / BOID_DIM == row / BOID_DIM && col < BOID_DIM * boids;
                let reads = matches!(col % BOID_DIM, 2..=4) && row % BOID_DIM != 2
                    || matches!(col % BOID_DIM, 3 | 4);
                if own && reads { x * 0.3 } else { 0.0 }
            } else {
                x / (1.0 + (row + 2 * col) as f64)
            }
        })
    }

    fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
        let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        a.iter()
            .zip(b)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
            / scale
    }

    #[test]
    fn the_block_solve_agrees_with_the_whole_lu_on_a_flock_shaped_jacobian() {
        let mut blocks = RosenbrockLu::default();
        let mut whole = InPlaceLu::default();
        for (boids, extra, scale, diagonal) in [
            (10, 0, -0.37, 4.0),
            (3, 1, -1.0, 1e3),
            (10, 1, -2e-3, 1.0),
            (1, 0, -0.5, 2.0),
        ] {
            let jacobian = flock_shaped(boids, extra);
            blocks.factor(&jacobian, scale, diagonal, boids);
            assert!(blocks.blocks, "{boids} boids went whole");
            whole.factor(&jacobian, scale, diagonal);
            let len = jacobian.nrows();
            let b: Vec<f64> = (0..len).map(|i| (i as f64).sin() * 3.0 + 0.5).collect();
            let (mut x, mut expected) = (Vec::new(), Vec::new());
            assert!(blocks.solve(&b, &mut x));
            assert!(whole.solve(&b, &mut expected));
            let gap = relative_gap(&x, &expected);
            assert!(gap < 1e-12, "{boids} boids + {extra}: gap {gap:e}");
            // And W x = b holds.
            let mut w = scale * &jacobian;
            for index in 0..len {
                w[(index, index)] += diagonal;
            }
            let residual = &w * DVector::from_vec(x.clone()) - DVector::from_vec(b.clone());
            assert!(residual.amax() < 1e-11, "residual {:e}", residual.amax());
        }
    }

    #[test]
    fn a_jacobian_without_the_flock_shape_is_factorised_whole() {
        let mut blocks = RosenbrockLu::default();
        let mut jacobian = flock_shaped(4, 0);
        // Boid 0's ẋ reading boid 2's x: not a flock's kinematics.
        jacobian[(0, 10)] = 1e-9;
        blocks.factor(&jacobian, -0.5, 3.0, 4);
        assert!(!blocks.blocks);
        let mut whole = InPlaceLu::default();
        whole.factor(&jacobian, -0.5, 3.0);
        let b: Vec<f64> = (0..20).map(|i| i as f64 - 3.5).collect();
        let (mut x, mut expected) = (Vec::new(), Vec::new());
        assert!(blocks.solve(&b, &mut x) && whole.solve(&b, &mut expected));
        assert_eq!(x, expected);
    }

    #[test]
    fn a_singular_matrix_is_reported_not_solved() {
        let mut lu = InPlaceLu::default();
        let jacobian = DMatrix::from_element(4, 4, 1.0);
        lu.factor(&jacobian, 1.0, 0.0);
        let mut x = Vec::new();
        assert!(!lu.solve(&[1.0, 2.0, 3.0, 4.0], &mut x));
    }
}
