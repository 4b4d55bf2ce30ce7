//! Small dense linear-algebra helpers for synthesis and its tests, generic over the scalar.
//!
//! Everything here is panic-free (no indexing, no views): synthesis runs in the request
//! handler and at start-up, which `cargo nopanic` proves cannot panic.

use nalgebra::{RealField, SMatrix, SVector};

/// Why [`solve`] found no solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveError {
    /// Every candidate pivot of elimination column `column` is zero: the matrix is singular.
    Singular {
        /// The column, 0-based.
        column: usize,
    },
    /// A pivot is NaN or infinite.
    NonFinite {
        /// The column, 0-based.
        column: usize,
    },
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting on fixed-size arrays.
///
/// Pivots are checked: a zero pivot is [`SolveError::Singular`], a non-finite one
/// [`SolveError::NonFinite`]. The operations and their order are those of nalgebra's
/// `a.lu().solve(b)` (pivot: the first row of largest |entry|; multipliers `a_ij * (1 / pivot)`;
/// forward then column-oriented backward substitution), so the result is bit-identical to it
/// where that succeeds.
pub fn solve<T: RealField + Copy, const N: usize>(
    a: &SMatrix<T, N, N>,
    b: &SVector<T, N>,
) -> Result<SVector<T, N>, SolveError> {
    // Row-major copy of `a` (nalgebra iterates column-major) and of `b`.
    let mut m = [[T::zero(); N]; N];
    for (k, &x) in a.iter().enumerate() {
        if let Some(slot) = m.get_mut(k % N).and_then(|row| row.get_mut(k / N)) {
            *slot = x;
        }
    }
    let mut r = [T::zero(); N];
    for (slot, &x) in r.iter_mut().zip(b.iter()) {
        *slot = x;
    }
    for col in 0..N {
        // Pivot: the first row at or below `col` with the largest |entry| in column `col`.
        let mut piv = col;
        let mut best = T::zero();
        for (i, row) in m.iter().enumerate().skip(col) {
            let v = row.get(col).copied().unwrap_or_else(T::zero).abs();
            if i == col || v > best {
                best = v;
                piv = i;
            }
        }
        swap_rows(&mut m, col, piv);
        swap_rows(&mut r, col, piv);
        let Some(pivot_row) = m.get(col).copied() else {
            return Err(SolveError::Singular { column: col });
        };
        let diag = pivot_row.get(col).copied().unwrap_or_else(T::zero);
        if !diag.is_finite() {
            return Err(SolveError::NonFinite { column: col });
        }
        if diag == T::zero() {
            return Err(SolveError::Singular { column: col });
        }
        let inv_diag = T::one() / diag;
        let r_col = r.get(col).copied().unwrap_or_else(T::zero);
        for (row, ri) in m.iter_mut().zip(r.iter_mut()).skip(col + 1) {
            let Some(entry) = row.get_mut(col) else {
                continue;
            };
            let l = *entry * inv_diag;
            *entry = l;
            for (x, &p) in row.iter_mut().zip(pivot_row.iter()).skip(col + 1) {
                *x = -p * l + *x;
            }
            *ri = -r_col * l + *ri;
        }
    }
    // Backward substitution, column by column (nalgebra's order).
    for i in (0..N).rev() {
        let diag = m
            .get(i)
            .and_then(|row| row.get(i))
            .copied()
            .unwrap_or_else(T::zero);
        let Some(ri) = r.get_mut(i) else {
            continue;
        };
        let x = *ri / diag;
        *ri = x;
        for (row, rj) in m.iter().zip(r.iter_mut()).take(i) {
            let u = row.get(i).copied().unwrap_or_else(T::zero);
            *rj = -x * u + *rj;
        }
    }
    Ok(SVector::<T, N>::from_fn(|i, _| {
        r.get(i).copied().unwrap_or_else(T::zero)
    }))
}

/// Swaps rows `i` and `j` of `rows` (no-op if either is out of range).
fn swap_rows<R: Copy>(rows: &mut [R], i: usize, j: usize) {
    if let (Some(&ri), Some(&rj)) = (rows.get(i), rows.get(j)) {
        if let Some(slot) = rows.get_mut(i) {
            *slot = rj;
        }
        if let Some(slot) = rows.get_mut(j) {
            *slot = ri;
        }
    }
}

/// The `R x C` block of `m` starting at row and column 0.
pub fn top_left<
    T: RealField + Copy,
    const R: usize,
    const C: usize,
    const M: usize,
    const K: usize,
>(
    m: &SMatrix<T, M, K>,
) -> SMatrix<T, R, C> {
    SMatrix::<T, R, C>::from_fn(|i, j| m.get((i, j)).copied().unwrap_or_else(T::zero))
}

/// Characteristic polynomial coefficients `c` of an n x n matrix by Faddeev-LeVerrier:
/// `det(sI - A) = s^n + c[n-1] s^(n-1) + ... + c[0]`. Returned as `[c0, ..., c(n-1)]`.
pub fn char_poly<T: RealField + Copy, const N: usize>(a: &SMatrix<T, N, N>) -> [T; N] {
    let mut c = [T::zero(); N];
    let mut mk = SMatrix::<T, N, N>::zeros();
    let ident = SMatrix::<T, N, N>::identity();
    let mut coef = T::one();
    // k as a `T`, counted up (exact: small integers), so no f64 conversion reaches an f32 image.
    let mut kk = T::zero();
    for k in 1..=N {
        mk = a * mk + ident * coef;
        let am = a * mk;
        kk += T::one();
        coef = -am.trace() / kk;
        if let Some(slot) = c.get_mut(N - k) {
            *slot = coef;
        }
    }
    c
}

/// Coefficients `[c0, ..., c(n-1)]` of the monic polynomial with the given real roots.
pub fn poly_from_roots<T: RealField + Copy, const N: usize>(roots: &[T; N]) -> [T; N] {
    // Ascending coefficients p[0..=N] (p[N] = 1 at the end), N <= 8, by repeated
    // multiplication with (s - r).
    let mut p = [T::zero(); 9];
    if let Some(first) = p.first_mut() {
        *first = T::one();
    }
    for (deg, &r) in roots.iter().enumerate() {
        // multiply by (s - r): new[i] = old[i-1] - r old[i], from the top down
        for i in (1..=deg + 1).rev() {
            let prev = p.get(i - 1).copied().unwrap_or_else(T::zero);
            if let Some(slot) = p.get_mut(i) {
                *slot = prev - r * *slot;
            }
        }
        if let Some(slot) = p.get_mut(0) {
            *slot = -r * *slot;
        }
    }
    let mut c = [T::zero(); N];
    for (slot, v) in c.iter_mut().zip(p.iter()) {
        *slot = *v;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, SMatrix, SVector};

    /// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG).
    fn noise(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// 2,000 random `N x N` systems: bit for bit nalgebra's LU, and a solution; returns how
    /// many needed a row exchange.
    macro_rules! check_against_lu {
        ($n:literal, $seed:expr) => {{
            let seed: &mut u64 = $seed;
            let mut swapped = 0usize;
            for _ in 0..2000 {
                let a = SMatrix::<f64, $n, $n>::from_fn(|_, _| 10.0 * noise(seed));
                let b = SVector::<f64, $n>::from_fn(|_, _| noise(seed));
                let lu = a.lu();
                let old = lu.solve(&b).unwrap();
                let new = solve(&a, &b).unwrap();
                // Bit for bit nalgebra's result (the synthesis used it before).
                assert_eq!(old, new, "{a}");
                // And a solution: the residual is at rounding level.
                let res = (a * new - b).amax();
                assert!(
                    res <= 1e-12 * (1.0 + a.amax() * new.amax()),
                    "residual {res}"
                );
                swapped += usize::from(!lu.p().is_empty());
            }
            swapped
        }};
    }

    #[test]
    fn solve_is_nalgebras_lu_bit_for_bit_and_solves() {
        let mut seed = 3;
        // Row exchanges happen in most random systems: the pivoting path is exercised.
        assert!(check_against_lu!(2, &mut seed) > 500);
        assert!(check_against_lu!(3, &mut seed) > 500);
        assert!(check_against_lu!(4, &mut seed) > 500);
    }

    #[test]
    fn solve_closed_form_2x2_and_pivot_errors() {
        // Cramer's rule: [[0, 2], [3, 1]] x = [4, 5] -> x = (1, 2); the zero leading entry
        // needs the row exchange.
        let a = SMatrix::<f64, 2, 2>::new(0.0, 2.0, 3.0, 1.0);
        let x = solve(&a, &SVector::<f64, 2>::new(4.0, 5.0)).unwrap();
        assert_eq!(x, SVector::<f64, 2>::new(1.0, 2.0));
        // Singular: the second column is twice the first; reported at the column it shows.
        let s = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 0.0, 2.0, 4.0, 1.0, 3.0, 6.0, 5.0);
        let b = SVector::<f64, 3>::new(1.0, 1.0, 1.0);
        assert_eq!(solve(&s, &b), Err(SolveError::Singular { column: 1 }));
        assert!(s.lu().solve(&b).is_none());
        let z = SMatrix::<f64, 2, 2>::zeros();
        assert_eq!(
            solve(&z, &SVector::<f64, 2>::new(1.0, 0.0)),
            Err(SolveError::Singular { column: 0 })
        );
        let mut n = SMatrix::<f64, 2, 2>::identity();
        n[(1, 1)] = f64::NAN;
        assert_eq!(
            solve(&n, &SVector::<f64, 2>::new(1.0, 0.0)),
            Err(SolveError::NonFinite { column: 1 })
        );
    }

    #[test]
    fn top_left_is_the_leading_block() {
        let m = SMatrix::<f64, 5, 5>::from_fn(|i, j| (10 * i + j) as f64);
        let b: SMatrix<f64, 4, 2> = top_left(&m);
        assert_eq!(b, m.fixed_view::<4, 2>(0, 0).into_owned());
    }

    #[test]
    fn char_poly_of_triangular_matrix_has_its_diagonal_as_roots() {
        let a = Matrix3::new(-1.0, 2.0, 3.0, 0.0, -2.0, 5.0, 0.0, 0.0, -4.0);
        let c = char_poly(&a);
        // (s+1)(s+2)(s+4) = s^3 + 7 s^2 + 14 s + 8
        assert!((c[2] - 7.0f64).abs() < 1e-12);
        assert!((c[1] - 14.0).abs() < 1e-12);
        assert!((c[0] - 8.0).abs() < 1e-12);
        let p = poly_from_roots(&[-1.0f64, -2.0, -4.0]);
        assert_eq!(p, [8.0, 14.0, 7.0]);
    }
}
