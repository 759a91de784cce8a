//! Symmetric positive semi-definite solve with diagonal pivoting (Cholesky with complete
//! symmetric pivoting), sized once and allocation-free afterwards: the constraint systems
//! `G M^-1 G^T` and `G G^T`, which are singular when constraints are redundant.

use nalgebra::DMatrix;

/// Pivoted Cholesky factor `P^T A P = L L^T` of the leading rank of a symmetric positive
/// semi-definite matrix; pivots below `rel_tol` times the largest diagonal end the factor
/// (the rank), and the dependent rows get zero in every solution.
#[derive(Clone, Debug)]
pub struct PivotedCholesky {
    l: DMatrix<f64>,
    perm: Vec<usize>,
    rank: usize,
    tmp: Vec<f64>,
}

impl PivotedCholesky {
    /// Buffers for `n x n` systems.
    pub fn new(n: usize) -> Self {
        PivotedCholesky { l: DMatrix::zeros(n, n), perm: (0..n).collect(), rank: 0, tmp: vec![0.0; n] }
    }

    /// Size of the systems.
    pub fn size(&self) -> usize {
        self.perm.len()
    }

    /// Rank found by the last [`Self::factor`].
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// Factors the leading `n x n` block of `a` (only its values are read, both triangles
    /// assumed equal). Returns the rank; non-finite entries give rank 0.
    pub fn factor(&mut self, a: &DMatrix<f64>, rel_tol: f64) -> usize {
        let n = self.perm.len();
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for j in 0..n {
            for i in 0..n {
                self.l[(i, j)] = a[(i, j)];
            }
        }
        let max_diag = (0..n).map(|i| a[(i, i)].abs()).fold(0.0f64, f64::max);
        if !max_diag.is_finite() {
            self.rank = 0;
            return 0;
        }
        let tol = rel_tol * max_diag;
        let mut rank = 0;
        for k in 0..n {
            // Largest remaining diagonal (the Schur complement's, kept in place).
            let mut best = k;
            for i in k + 1..n {
                if self.l[(i, i)] > self.l[(best, best)] {
                    best = i;
                }
            }
            let d = self.l[(best, best)];
            if !(d > tol && d > 0.0) {
                break;
            }
            if best != k {
                self.l.swap_rows(k, best);
                self.l.swap_columns(k, best);
                self.perm.swap(k, best);
            }
            let s = d.sqrt();
            self.l[(k, k)] = s;
            for i in k + 1..n {
                self.l[(i, k)] /= s;
            }
            for j in k + 1..n {
                let ljk = self.l[(j, k)];
                for i in j..n {
                    let v = self.l[(i, j)] - self.l[(i, k)] * ljk;
                    self.l[(i, j)] = v;
                    self.l[(j, i)] = v;
                }
            }
            rank += 1;
        }
        self.rank = rank;
        rank
    }

    /// Solves `A x = b` in place with the last factor (`b.len()` = size): the independent
    /// rows solved exactly, the dependent ones set to 0 (a solution when `b` is consistent).
    pub fn solve(&mut self, b: &mut [f64]) {
        let (n, r) = (self.perm.len(), self.rank);
        for i in 0..n {
            self.tmp[i] = b[self.perm[i]];
        }
        for i in 0..r {
            let mut s = self.tmp[i];
            for k in 0..i {
                s -= self.l[(i, k)] * self.tmp[k];
            }
            self.tmp[i] = s / self.l[(i, i)];
        }
        for i in (0..r).rev() {
            let mut s = self.tmp[i];
            for k in i + 1..r {
                s -= self.l[(k, i)] * self.tmp[k];
            }
            self.tmp[i] = s / self.l[(i, i)];
        }
        for v in &mut self.tmp[r..n] {
            *v = 0.0;
        }
        for i in 0..n {
            b[self.perm[i]] = self.tmp[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_full_rank_and_redundant_systems() {
        // Full rank: A = B B^T + I.
        let b = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.5, -1.0, 0.3, 2.0, 0.7, 0.1, -0.4]);
        let a = &b * b.transpose() + DMatrix::identity(3, 3);
        let x0 = [0.3, -1.2, 2.5];
        let mut rhs: Vec<f64> = (0..3).map(|i| (0..3).map(|j| a[(i, j)] * x0[j]).sum()).collect();
        let mut s = PivotedCholesky::new(3);
        assert_eq!(s.factor(&a, 1e-12), 3);
        s.solve(&mut rhs);
        let e = (0..3).map(|i| (rhs[i] - x0[i]).abs()).fold(0.0, f64::max);
        assert!(e < 1e-12, "full-rank error {e:e}");
        // Redundant: rows 0 and 2 equal (G with a repeated constraint), consistent right side.
        let g = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, 0.0, 1.0, 1.0, 2.0]);
        let a = &g * g.transpose();
        let lam = [0.4, -0.7, 0.1];
        let mut rhs: Vec<f64> = (0..3).map(|i| (0..3).map(|j| a[(i, j)] * lam[j]).sum()).collect();
        let want = rhs.clone();
        assert_eq!(s.factor(&a, 1e-12), 2);
        s.solve(&mut rhs);
        let e = (0..3).map(|i| ((0..3).map(|j| a[(i, j)] * rhs[j]).sum::<f64>() - want[i]).abs()).fold(0.0, f64::max);
        assert!(e < 1e-12, "redundant residual {e:e}");
    }
}
