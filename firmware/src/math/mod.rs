//! Bounded `f32` math for the loop: angle helpers, and fast `sin`/`cos`, `atan`/`atan2`,
//! `asin` and `sqrt` that replace libm's on the step's path (docs/design.md, Loop functions).
//!
//! Every function here is total: finite inputs give finite outputs, and NaN and infinite
//! inputs are documented per function. Each approximation has a documented maximum error over
//! its whole domain ([`SIN_COS_MAX_ABS_ERROR`], [`ATAN_MAX_ABS_ERROR`], `sqrt` correctly
//! rounded), asserted against `f64` references in `firmware/tests/fast_math.rs`. Gain
//! synthesis (`f32`, start-up and parameter uploads only) keeps libm through nalgebra.

mod atan;
mod sqrt;
mod trig;

pub use atan::{asin, atan, atan2, ATAN_MAX_ABS_ERROR};
pub use sqrt::sqrt;
pub use trig::{cos, sin, sin_cos, SIN_COS_MAX_ABS_ERROR};

/// Wraps an angle to (-pi, pi]. NaN and infinities map to 0.
pub fn wrap_pi(a: f32) -> f32 {
    use core::f32::consts::PI;
    if -PI < a && a <= PI {
        // The common case, and what the remainder below returns for it, without libm's
        // integer division loop.
        return a;
    }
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
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        sin(x) / x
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
    fn in_range_shortcut_is_what_the_remainder_gives() {
        // The early return for (-pi, pi] must not change a bit of the result.
        let by_remainder = |a: f32| {
            let w = libm::remainderf(a, 2.0 * PI);
            if w <= -PI {
                w + 2.0 * PI
            } else {
                w
            }
        };
        let (lo, hi) = ((-PI).to_bits(), PI.to_bits());
        let positive = (0..=hi).step_by(251);
        let negative = (0x8000_0000u32..=lo).step_by(251);
        for a in positive.chain(negative).chain([lo, hi]).map(f32::from_bits) {
            assert_eq!(wrap_pi(a).to_bits(), by_remainder(a).to_bits(), "{a:e}");
        }
    }

    #[test]
    fn clamp_nan_is_neutral() {
        assert_eq!(clamp(f32::NAN, -1.0, 1.0), 0.0);
        assert_eq!(clamp(f32::NAN, 0.5, 1.0), 0.5);
        assert_eq!(clamp(3.0, -1.0, 1.0), 1.0);
    }
}
