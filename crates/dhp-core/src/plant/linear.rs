//! The linear solves of the implicit integrator: factorise the iteration matrix
//! `I − scale·J` once, solve with it many times (every Newton iterate, the error filter).

use nalgebra::{DMatrix, DVector, Dyn, LU};

/// Factors of `I − scale·J`, refreshed when the Jacobian or the step changes.
pub trait LinearSolver: Default {
    /// A new Jacobian: what its factorisations share until the next one (its structure)
    /// is worked out here once, not at every step size. [`Self::factor`] is then given
    /// this Jacobian.
    fn analyse(&mut self, _jacobian: &DMatrix<f64>) {}
    /// Factorises `I − scale·J`; false when it is singular.
    fn factor(&mut self, jacobian: &DMatrix<f64>, scale: f64) -> bool;
    /// Solves `(I − scale·J)·x = r` in place (`x` holds `r` on entry); false when the
    /// factors cannot (no successful [`Self::factor`]).
    fn solve(&self, x: &mut [f64]) -> bool;
}

/// Dense LU with partial pivoting (nalgebra): any Jacobian.
#[derive(Default)]
pub struct DenseLu {
    lu: Option<LU<f64, Dyn, Dyn>>,
    scratch: std::cell::RefCell<DVector<f64>>,
}

impl LinearSolver for DenseLu {
    fn factor(&mut self, jacobian: &DMatrix<f64>, scale: f64) -> bool {
        let n = jacobian.nrows();
        let lu = (DMatrix::identity(n, n) - jacobian * scale).lu();
        self.lu = lu.is_invertible().then_some(lu);
        self.lu.is_some()
    }

    fn solve(&self, x: &mut [f64]) -> bool {
        let Some(lu) = &self.lu else {
            return false;
        };
        let mut v = self.scratch.borrow_mut();
        if v.len() != x.len() {
            *v = DVector::zeros(x.len());
        }
        v.as_mut_slice().copy_from_slice(x);
        let ok = lu.solve_mut(&mut v);
        x.copy_from_slice(v.as_slice());
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_solve_inverts_the_iteration_matrix() {
        let jac = DMatrix::from_row_slice(2, 2, &[-3.0, 1.0, 2.0, -5.0]);
        let mut lu = DenseLu::default();
        assert!(!lu.solve(&mut [1.0, 2.0]), "no factors yet");
        assert!(lu.factor(&jac, 0.5));
        // I − 0.5·J = [[2.5, −0.5], [−1, 3.5]]
        let mut x = [2.0, 2.5];
        assert!(lu.solve(&mut x));
        assert!((2.5 * x[0] - 0.5 * x[1] - 2.0).abs() < 1e-14);
        assert!((-x[0] + 3.5 * x[1] - 2.5).abs() < 1e-14);
        // I − J singular: J = I.
        assert!(!lu.factor(&DMatrix::identity(2, 2), 1.0));
    }
}
