//! Block-arrow factors of the iteration matrix `I − scale·J` for a circuit whose units
//! couple only through a few shared states.
//!
//! The digital circuit's state is `[shared | unit 0 | unit 1 | …]`: a unit's states
//! depend on its own and the shared ones (system pressure, shaft speed), the shared
//! states on everything. Its Jacobian is a block arrow: diagonal blocks `B_k`, coupling
//! columns `C_k` (unit rows, shared columns), coupling rows `R_k` (shared rows, unit
//! columns) and the shared corner `S`. Eliminating the unit blocks first leaves the small
//! Schur complement `S − Σ R_k·B_k⁻¹·C_k` and no fill-in anywhere else, so factorising
//! and solving cost O(units) instead of O(n³) and O(n²) (n = 19 for three units, 64
//! for twelve).
//!
//! The blocks are held as explicit inverses (Gauss–Jordan with partial pivoting within
//! each block): a solve is then a few independent matrix–vector products, where
//! triangular substitutions on 5 × 5 blocks would each wait on the previous row. A
//! Jacobian with entries outside the arrow, or a block (or Schur complement) whose pivot
//! is negligible against its entries, is handed to the dense, fully pivoted LU instead.

use super::linear::{DenseLu, LinearSolver};
use nalgebra::DMatrix;

/// A pivot below this fraction of its block's largest entry counts as zero.
const PIVOT_TOLERANCE: f64 = 1e-12;

/// Factors for `S` shared states followed by blocks of `B` states.
pub struct ArrowLu<const S: usize, const B: usize> {
    /// Per block: `B_k⁻¹`, `B_k⁻¹·C_k` and `R_k`.
    inverses: Vec<[[f64; B]; B]>,
    /// Per block: whether it is the identity with no coupling (a unit held out of the
    /// integration: zero rows and columns in J), so its factors are skipped.
    trivial: Vec<bool>,
    eliminated: Vec<[[f64; S]; B]>,
    coupling: Vec<[[f64; B]; S]>,
    /// The Schur complement's inverse.
    schur: [[f64; S]; S],
    /// Whether the block factors hold; when not, `dense` does.
    arrow: bool,
    /// Whether the Jacobian last analysed is an arrow (None: not analysed, so each
    /// factorisation checks), and which of its blocks have zero rows and columns.
    fits_analysed: Option<bool>,
    zero_blocks: Vec<bool>,
    dense: DenseLu,
}

impl<const S: usize, const B: usize> Default for ArrowLu<S, B> {
    fn default() -> Self {
        ArrowLu {
            inverses: Vec::new(),
            trivial: Vec::new(),
            eliminated: Vec::new(),
            coupling: Vec::new(),
            schur: [[0.0; S]; S],
            arrow: false,
            fits_analysed: None,
            zero_blocks: Vec::new(),
            dense: DenseLu::default(),
        }
    }
}

impl<const S: usize, const B: usize> ArrowLu<S, B> {
    /// Number of unit blocks of an `n × n` matrix, if it has the arrow's size.
    fn blocks(n: usize) -> Option<usize> {
        let rest = n.checked_sub(S)?;
        (B > 0 && rest.is_multiple_of(B)).then_some(rest / B)
    }

    /// Whether every entry of `jacobian` outside the arrow is exactly zero.
    pub fn fits(jacobian: &DMatrix<f64>) -> bool {
        let n = jacobian.nrows();
        Self::blocks(n).is_some()
            && jacobian.ncols() == n
            && (S..n).all(|j| {
                // Column j's unit rows outside its own block (column-major storage).
                let own = S + (j - S) / B * B;
                let column = &jacobian.as_slice()[j * n + S..(j + 1) * n];
                let (before, rest) = column.split_at(own - S);
                before.iter().chain(&rest[B..]).all(|&v| v == 0.0)
            })
    }

    /// The block factors of `I − scale·J`; false when a pivot is negligible.
    fn factor_blocks(&mut self, jacobian: &DMatrix<f64>, scale: f64, blocks: usize) -> bool {
        let entry = |i: usize, j: usize| f64::from(u8::from(i == j)) - scale * jacobian[(i, j)];
        self.inverses.resize(blocks, [[0.0; B]; B]);
        self.trivial.resize(blocks, false);
        self.eliminated.resize(blocks, [[0.0; S]; B]);
        self.coupling.resize(blocks, [[0.0; B]; S]);
        let mut schur: [[f64; S]; S] =
            std::array::from_fn(|i| std::array::from_fn(|j| entry(i, j)));
        for k in 0..blocks {
            if self.zero_blocks.get(k) == Some(&true) {
                // I − scale·J is the identity there, whatever the scale.
                self.trivial[k] = true;
                continue;
            }
            let o = S + k * B;
            let mut block: [[f64; B]; B] =
                std::array::from_fn(|i| std::array::from_fn(|j| entry(o + i, o + j)));
            self.eliminated[k] = std::array::from_fn(|i| std::array::from_fn(|j| entry(o + i, j)));
            self.coupling[k] = std::array::from_fn(|i| std::array::from_fn(|j| entry(i, o + j)));
            self.trivial[k] = block == identity::<B>()
                && self.eliminated[k].iter().flatten().all(|&v| v == 0.0)
                && self.coupling[k].iter().flatten().all(|&v| v == 0.0);
            if self.trivial[k] {
                continue;
            }
            let mut inverse = identity::<B>();
            if !gauss_jordan(&mut block, &mut inverse, &mut self.eliminated[k]) {
                return false;
            }
            self.inverses[k] = inverse;
            // S −= R_k · (B_k⁻¹ C_k)
            let (coupling, eliminated) = (&self.coupling[k], &self.eliminated[k]);
            for (row, r) in schur.iter_mut().zip(coupling) {
                for (l, &weight) in r.iter().enumerate() {
                    for (value, e) in row.iter_mut().zip(&eliminated[l]) {
                        *value -= weight * e;
                    }
                }
            }
        }
        let mut inverse = identity::<S>();
        if !gauss_jordan(&mut schur, &mut inverse, &mut [[0.0; 0]; S]) {
            return false;
        }
        self.schur = inverse;
        true
    }
}

impl<const S: usize, const B: usize> LinearSolver for ArrowLu<S, B> {
    fn analyse(&mut self, jacobian: &DMatrix<f64>) {
        // Checking every entry outside the arrow costs more than factorising it.
        self.fits_analysed = Some(Self::fits(jacobian));
        let n = jacobian.nrows();
        self.zero_blocks = match Self::blocks(n) {
            Some(blocks) => (0..blocks)
                .map(|k| {
                    let o = S + k * B;
                    let rows = (0..n).all(|j| (o..o + B).all(|i| jacobian[(i, j)] == 0.0));
                    let columns = jacobian.as_slice()[o * n..(o + B) * n]
                        .iter()
                        .all(|&v| v == 0.0);
                    rows && columns
                })
                .collect(),
            None => Vec::new(),
        };
    }

    fn factor(&mut self, jacobian: &DMatrix<f64>, scale: f64) -> bool {
        let fits = self.fits_analysed.unwrap_or_else(|| Self::fits(jacobian));
        self.arrow = match Self::blocks(jacobian.nrows()) {
            Some(blocks) if fits => self.factor_blocks(jacobian, scale, blocks),
            _ => false,
        };
        self.arrow || self.dense.factor(jacobian, scale)
    }

    fn solve(&self, x: &mut [f64]) -> bool {
        if !self.arrow {
            return self.dense.solve(x);
        }
        let blocks = self.inverses.len();
        if x.len() != S + blocks * B {
            return false;
        }
        let (shared, units) = x.split_at_mut(S);
        let mut reduced: [f64; S] = std::array::from_fn(|i| shared[i]);
        for (k, unit) in units.chunks_exact_mut(B).enumerate() {
            if self.trivial[k] {
                continue;
            }
            let y: [f64; B] = std::array::from_fn(|i| dot(&self.inverses[k][i], unit));
            unit.copy_from_slice(&y);
            for (value, row) in reduced.iter_mut().zip(&self.coupling[k]) {
                *value -= dot(row, &y);
            }
        }
        for (value, row) in shared.iter_mut().zip(&self.schur) {
            *value = dot(row, &reduced);
        }
        for (k, unit) in units.chunks_exact_mut(B).enumerate() {
            if self.trivial[k] {
                continue;
            }
            for (value, row) in unit.iter_mut().zip(&self.eliminated[k]) {
                *value -= dot(row, shared);
            }
        }
        true
    }
}

#[inline(always)]
fn dot<const N: usize>(a: &[f64; N], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

fn identity<const N: usize>() -> [[f64; N]; N] {
    std::array::from_fn(|i| std::array::from_fn(|j| f64::from(u8::from(i == j))))
}

/// Gauss–Jordan elimination with partial pivoting: reduces `a` to the identity, applying
/// the same row operations to `inverse` (which starts as the identity and ends as
/// `a⁻¹`) and to `rhs` (which ends as `a⁻¹·rhs`). False when a pivot is negligible
/// against `a`'s largest entry, or not finite.
fn gauss_jordan<const N: usize, const M: usize>(
    a: &mut [[f64; N]; N],
    inverse: &mut [[f64; N]; N],
    rhs: &mut [[f64; M]; N],
) -> bool {
    let largest = a.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
    if !largest.is_finite() {
        return false;
    }
    for k in 0..N {
        let p = (k..N)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .expect("k < N");
        let pivot = a[p][k].abs();
        if !pivot.is_finite() || pivot <= PIVOT_TOLERANCE * largest {
            return false;
        }
        a.swap(k, p);
        inverse.swap(k, p);
        rhs.swap(k, p);
        let scale = 1.0 / a[k][k];
        a[k].iter_mut().for_each(|v| *v *= scale);
        inverse[k].iter_mut().for_each(|v| *v *= scale);
        rhs[k].iter_mut().for_each(|v| *v *= scale);
        let (pivot_a, pivot_inverse, pivot_rhs) = (a[k], inverse[k], rhs[k]);
        for i in (0..N).filter(|&i| i != k) {
            let factor = a[i][k];
            if factor == 0.0 {
                continue;
            }
            for (v, p) in a[i].iter_mut().zip(&pivot_a) {
                *v -= factor * p;
            }
            for (v, p) in inverse[i].iter_mut().zip(&pivot_inverse) {
                *v -= factor * p;
            }
            for (v, p) in rhs[i].iter_mut().zip(&pivot_rhs) {
                *v -= factor * p;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    /// A deterministic pseudo-random arrow Jacobian: stiff diagonal, dense shared rows.
    fn arrow_jacobian(shared: usize, block: usize, blocks: usize, seed: u64) -> DMatrix<f64> {
        let n = shared + blocks * block;
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        DMatrix::from_fn(n, n, |i, j| {
            if i >= shared && j >= shared && (i - shared) / block != (j - shared) / block {
                0.0
            } else if i == j {
                -1e4 * (1.0 + next().abs())
            } else {
                1e3 * next()
            }
        })
    }

    fn assert_solves_like_dense<L: LinearSolver>(jac: &DMatrix<f64>, scale: f64) {
        let n = jac.nrows();
        let mut solver = L::default();
        assert!(solver.factor(jac, scale));
        let dense = (DMatrix::identity(n, n) - jac * scale).lu();
        let r: Vec<f64> = (0..n)
            .map(|i| (i as f64 * 0.7).sin() * 10f64.powi(i as i32 % 7 - 3))
            .collect();
        let mut x = r.clone();
        assert!(solver.solve(&mut x));
        let reference = dense.solve(&DVector::from_vec(r)).unwrap();
        let tol = 1e-12 * reference.amax();
        for i in 0..n {
            assert!(
                (x[i] - reference[i]).abs() <= tol,
                "n = {n}: x[{i}] = {} vs {}",
                x[i],
                reference[i]
            );
        }
    }

    #[test]
    fn arrow_solve_matches_the_dense_lu() {
        for (blocks, seed) in [(0, 9), (1, 1), (3, 2), (8, 3), (12, 4)] {
            let jac = arrow_jacobian(4, 5, blocks, seed);
            assert!(ArrowLu::<4, 5>::fits(&jac));
            assert_solves_like_dense::<ArrowLu<4, 5>>(&jac, 1e-3);
            assert_solves_like_dense::<ArrowLu<4, 5>>(&jac, 1.0);
        }
    }

    /// Units held out of the integration have zero rows and columns in J: their blocks
    /// are skipped, the solve leaves their entries as they are and matches the dense LU,
    /// and a block that comes back is factorised again.
    #[test]
    fn held_blocks_are_skipped_and_solve_like_the_dense_lu() {
        let full = arrow_jacobian(4, 5, 6, 11);
        let mut jac = full.clone();
        for k in [0, 2, 3, 5] {
            let o = 4 + 5 * k;
            jac.rows_mut(o, 5).fill(0.0);
            jac.columns_mut(o, 5).fill(0.0);
        }
        assert!(ArrowLu::<4, 5>::fits(&jac));
        let mut solver = ArrowLu::<4, 5>::default();
        assert!(solver.factor(&jac, 1e-3));
        assert_eq!(solver.trivial, [true, false, true, true, false, true]);
        // Found once per Jacobian, as the integrator analyses it, the same.
        let mut analysed = ArrowLu::<4, 5>::default();
        analysed.analyse(&jac);
        assert_eq!(analysed.zero_blocks, solver.trivial);
        assert!(analysed.factor(&jac, 1e-3));
        let mut y: Vec<f64> = (0..jac.nrows()).map(|i| (i as f64).cos()).collect();
        let mut z = y.clone();
        assert!(solver.solve(&mut y) && analysed.solve(&mut z));
        assert_eq!(y, z);
        let mut x: Vec<f64> = (0..jac.nrows()).map(|i| i as f64 - 7.5).collect();
        let before = x.clone();
        assert!(solver.solve(&mut x));
        for k in [0, 2, 3, 5] {
            assert_eq!(x[4 + 5 * k..9 + 5 * k], before[4 + 5 * k..9 + 5 * k]);
        }
        assert_solves_like_dense::<ArrowLu<4, 5>>(&jac, 1e-3);
        assert!(solver.factor(&full, 1e-3));
        assert!(solver.trivial.iter().all(|&t| !t));
        assert_solves_like_dense::<ArrowLu<4, 5>>(&full, 1e-3);
    }

    #[test]
    fn entries_outside_the_arrow_go_to_the_dense_lu() {
        let mut jac = arrow_jacobian(4, 5, 3, 7);
        jac[(5, 10)] = 1e2; // unit 0's row, unit 1's column
        assert!(!ArrowLu::<4, 5>::fits(&jac));
        assert_solves_like_dense::<ArrowLu<4, 5>>(&jac, 1e-3);
        // The same when the check is made once, as the integrator does.
        let mut analysed = ArrowLu::<4, 5>::default();
        analysed.analyse(&jac);
        assert!(analysed.factor(&jac, 1e-3) && !analysed.arrow);
        // A size that is no whole number of blocks.
        let odd = arrow_jacobian(4, 5, 3, 7).resize(18, 18, 0.0);
        assert!(!ArrowLu::<4, 5>::fits(&odd));
        assert_solves_like_dense::<ArrowLu<4, 5>>(&(odd - DMatrix::identity(18, 18)), 1.0);
    }

    #[test]
    fn a_singular_block_hands_over_to_the_dense_lu() {
        // I − J = [[1, 1, 0], [1, 0, 0], [0, 0, 1]]: the first block [[0, 0], [0, 1]] is
        // singular, the whole matrix is regular through the shared row and column.
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        let jac = DMatrix::identity(3, 3) - &m;
        assert!(ArrowLu::<1, 2>::fits(&jac));
        let mut solver = ArrowLu::<1, 2>::default();
        assert!(!solver.factor_blocks(&jac, 1.0, 1));
        assert_solves_like_dense::<ArrowLu<1, 2>>(&jac, 1.0);
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        let mut solver = ArrowLu::<1, 2>::default();
        assert!(!solver.factor(&DMatrix::identity(3, 3), 1.0));
        assert!(!solver.solve(&mut [1.0, 2.0, 3.0]));
    }
}
