//! Small bounded `f32` helpers used by the loop.
//!
//! Every function here is total: finite inputs give finite outputs, and NaN inputs are
//! documented per function.

/// Wraps an angle to (-pi, pi]. NaN and infinities map to 0.
pub fn wrap_pi(a: f32) -> f32 {
    use core::f32::consts::PI;
    if !a.is_finite() {
        return 0.0;
    }
    let w = libm::remainderf(a, 2.0 * PI);
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// Clamps `x` to `[lo, hi]`; NaN maps to `lo.max(0).min(hi)` (0 when 0 is in range).
pub fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x.is_nan() {
        return 0.0f32.max(lo).min(hi);
    }
    x.max(lo).min(hi)
}

/// `sin(x)/x`, 1 at 0.
pub fn sinc(x: f32) -> f32 {
    if libm::fabsf(x) < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        libm::sinf(x) / x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f32::consts::PI;

    #[test]
    fn wrap_matches_atan2_of_sin_cos() {
        let mut a = -20.0f32;
        while a < 20.0 {
            let w = wrap_pi(a);
            let r = (a as f64).sin().atan2((a as f64).cos()) as f32;
            assert!(
                (w - r).abs() < 1e-5 || ((w - r).abs() - 2.0 * PI).abs() < 1e-5,
                "{a}"
            );
            assert!(w > -PI - 1e-6 && w <= PI + 1e-6);
            a += 0.0137;
        }
        assert_eq!(wrap_pi(f32::NAN), 0.0);
    }

    #[test]
    fn clamp_nan_is_neutral() {
        assert_eq!(clamp(f32::NAN, -1.0, 1.0), 0.0);
        assert_eq!(clamp(f32::NAN, 0.5, 1.0), 0.5);
        assert_eq!(clamp(3.0, -1.0, 1.0), 1.0);
    }
}
