//! Dense symmetric positive-definite algebra for the covariance matrix: a blocked Cholesky
//! factorisation, the inverse of its factor and the inverse of the matrix.
//!
//! Each is the textbook right-looking or recursive blocked algorithm (Golub & Van Loan 2013,
//! sections 4.2.9 and 3.1): nalgebra's `Cholesky` and triangular solves work on the `NB x NB`
//! diagonal blocks and nalgebra's `gemm` (which calls `matrixmultiply`) does the rest, so almost
//! all the `O(n^3)` work runs in a cache-blocked matrix product. At `n = 1000` this factorises in
//! about a quarter of the time of `Cholesky::new` on the whole matrix and inverts in a tenth of
//! the time of `Cholesky::inverse`, which is what makes the gradient (it needs `K^-1`) cheap
//! enough to refit a surrogate many times.

use nalgebra::{Cholesky, DMatrix};

/// Block size: large enough for `gemm` to run near its peak, small enough that the unblocked
/// work on the diagonal blocks stays a small share.
const NB: usize = 64;

/// The lower Cholesky factor `L` of the symmetric matrix `a` (`a = L L^T`; only its lower
/// triangle is read), or `None` when `a` is not numerically positive definite.
pub fn cholesky(mut a: DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let mut k = 0;
    while k < n {
        let b = NB.min(n - k);
        let l11 = Cholesky::new(a.view((k, k), (b, b)).clone_owned())?.unpack();
        a.view_mut((k, k), (b, b)).copy_from(&l11);
        let rest = n - k - b;
        if rest > 0 {
            // L21 = A21 L11^-T, solved as L11 L21^T = A21^T
            let mut l21t = a.view((k + b, k), (rest, b)).transpose();
            if !l11.solve_lower_triangular_mut(&mut l21t) {
                return None;
            }
            let l21 = l21t.transpose();
            a.view_mut((k + b, k), (rest, b)).copy_from(&l21);
            // A22 -= L21 L21^T, lower block columns only
            let mut j = 0;
            while j < rest {
                let bj = NB.min(rest - j);
                a.view_mut((k + b + j, k + b + j), (rest - j, bj)).gemm(
                    -1.0,
                    &l21.rows(j, rest - j),
                    &l21t.columns(j, bj),
                    1.0,
                );
                j += bj;
            }
        }
        k += b;
    }
    a.fill_upper_triangle(0.0, 1);
    Some(a)
}

/// The inverse of the lower-triangular `l` with a nonzero diagonal (lower triangular too), by
/// block rows: `X_II = L_II^-1` and `X[I, ..I] = -X_II L[I, ..I] X[..I, ..I]`.
pub fn lower_inverse(l: &DMatrix<f64>) -> DMatrix<f64> {
    let n = l.nrows();
    let mut x = DMatrix::zeros(n, n);
    let mut i = 0;
    while i < n {
        let b = NB.min(n - i);
        let mut xii = DMatrix::identity(b, b);
        l.view((i, i), (b, b)).clone_owned().solve_lower_triangular_mut(&mut xii);
        if i > 0 {
            let t = l.view((i, 0), (b, i)) * x.view((0, 0), (i, i));
            x.view_mut((i, 0), (b, i)).gemm(-1.0, &xii, &t, 0.0);
        }
        x.view_mut((i, i), (b, b)).copy_from(&xii);
        i += b;
    }
    x
}

/// `(L L^T)^-1 = L^-T L^-1` from the inverse factor `x = L^-1`, computing the lower block rows
/// only (`n^3/3` multiply-adds) and mirroring them.
pub fn spd_inverse_from_inverse_factor(x: &DMatrix<f64>) -> DMatrix<f64> {
    let n = x.nrows();
    let mut out = DMatrix::zeros(n, n);
    let mut i = 0;
    while i < n {
        let b = NB.min(n - i);
        // rows i..i+b of X^T X, columns 0..i+b: sum over k >= i of X[k, rows]^T X[k, cols]
        let left = x.view((i, i), (n - i, b)).transpose();
        out.view_mut((i, 0), (b, i + b)).gemm(1.0, &left, &x.view((i, 0), (n - i, i + b)), 0.0);
        i += b;
    }
    out.fill_upper_triangle_with_lower_triangle();
    out
}
