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

use nalgebra::{DMatrix, DVector};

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
        if self.lu.shape() != jacobian.shape() {
            self.lu = DMatrix::zeros(n, jacobian.ncols());
            self.rhs = DVector::zeros(n);
        }
        for (w, j) in self.lu.iter_mut().zip(jacobian.iter()) {
            *w = scale * j;
        }
        for index in 0..n.min(jacobian.ncols()) {
            self.lu[(index, index)] += diagonal;
        }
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
        self.rhs.as_mut_slice().copy_from_slice(b);
        for &(i, j) in &self.swaps {
            self.rhs.swap_rows(i, j);
        }
        let _ = self
            .lu
            .solve_lower_triangular_with_diag_mut(&mut self.rhs, 1.0);
        let solved = self.lu.solve_upper_triangular_mut(&mut self.rhs);
        x.clear();
        x.extend_from_slice(self.rhs.as_slice());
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

    #[test]
    fn a_singular_matrix_is_reported_not_solved() {
        let mut lu = InPlaceLu::default();
        let jacobian = DMatrix::from_element(4, 4, 1.0);
        lu.factor(&jacobian, 1.0, 0.0);
        let mut x = Vec::new();
        assert!(!lu.solve(&[1.0, 2.0, 3.0, 4.0], &mut x));
    }
}
