//! A dense Cholesky solve in place, without allocating (the IK solver's normal equations and the
//! forward simulator's mass matrix, solved every iteration or evaluation).

use nalgebra::DMatrix;

/// Solves `A x = b` for the leading `n x n` block of a symmetric positive definite `a`, with
/// `n = b.len()`: `a`'s lower triangle is overwritten by its Cholesky factor and `b` by `x`. Only
/// the lower triangle of `a` is read. Returns false (with `a` and `b` partly overwritten) if the
/// block is not positive definite or a pivot is not finite.
pub fn cholesky_solve_in_place(a: &mut DMatrix<f64>, b: &mut [f64]) -> bool {
    let n = b.len();
    debug_assert!(a.nrows() >= n && a.ncols() >= n);
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[(i, k)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[(k, i)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    true
}

/// Solves `A x = b` with the factor [`cholesky_solve_in_place`] left in `l`'s lower triangle
/// (`n = b.len()`), `b` overwritten by `x`: further right-hand sides of the same matrix.
pub fn cholesky_solve_factored(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = b.len();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_leading_block_and_refuses_an_indefinite_one() {
        // Leading 2 x 2 block [[4, 2], [2, 3]]; the third row and column are not read.
        let mut a = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 9.0, 2.0, 3.0, 9.0, 9.0, 9.0, -1.0]);
        let mut b = [2.0, 5.0];
        assert!(cholesky_solve_in_place(&mut a, &mut b));
        // x = A^-1 b = [-0.5, 2].
        assert!((b[0] + 0.5).abs() < 1e-15 && (b[1] - 2.0).abs() < 1e-15, "{b:?}");
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(!cholesky_solve_in_place(&mut a, &mut [1.0, 1.0]));
        let mut a = DMatrix::from_row_slice(1, 1, &[f64::INFINITY]);
        assert!(!cholesky_solve_in_place(&mut a, &mut [1.0]));
    }
}
