//! Small dense linear-algebra helpers for synthesis and its tests, generic over the scalar.

use nalgebra::{RealField, SMatrix};

/// Characteristic polynomial coefficients `c` of an n x n matrix by Faddeev-LeVerrier:
/// `det(sI - A) = s^n + c[n-1] s^(n-1) + ... + c[0]`. Returned as `[c0, ..., c(n-1)]`.
pub fn char_poly<T: RealField + Copy, const N: usize>(a: &SMatrix<T, N, N>) -> [T; N] {
    let mut c = [T::zero(); N];
    let mut mk = SMatrix::<T, N, N>::zeros();
    let ident = SMatrix::<T, N, N>::identity();
    let mut coef = T::one();
    for k in 1..=N {
        mk = a * mk + ident * coef;
        let am = a * mk;
        let kk: T = nalgebra::convert(k as f64);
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
    use nalgebra::Matrix3;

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
