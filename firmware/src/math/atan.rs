//! `f32` arctangent, two-argument arctangent and arcsine.
//!
//! # Design
//! Octant reduction, then one minimax polynomial: `atan2(y, x)` reduces to
//! `t = min(|x|, |y|) / max(|x|, |y|)` in `[0, 1]`, `atan t = t + t^3 P(t^2)` with `P` of
//! degree 7 (relative error of the real-coefficient polynomial 1.7e-8 on `[0, 1]`, fitted by
//! Lawson's weighted least squares in mpmath for this module, rounded to `f32`), and the octant
//! is undone with `pi/2 - a`, `pi/2 + a` or `pi - a`, each constant split in a high and a
//! low `f32` part so that the final rounding dominates. One division, no `f64`.
//! `asin x = atan2(x, sqrt((1 - x)(1 + x)))`, which stays well conditioned near `|x| = 1`.
//!
//! Accuracy over every `f32` input (pair), tests in `firmware/tests/fast_math.rs`: absolute
//! error at most [`ATAN_MAX_ABS_ERROR`] (`atan`, `atan2`, `asin`) against the exact function
//! of the exact inputs; special values as IEEE 754 / C99 `atan2` (signed zeros, infinities),
//! NaN in gives NaN out; `asin` clamps its argument to `[-1, 1]`.

use super::sqrt;

/// Documented bound on the absolute error (rad) of [`atan`], [`atan2`] and [`asin`] over
/// their whole domain; about 1 ulp of pi.
pub const ATAN_MAX_ABS_ERROR: f32 = 2.5e-7;

const A1: f32 = -0.333_331_53;
const A2: f32 = 0.199_937_73;
const A3: f32 = -0.142_110_54;
const A4: f32 = 0.106_660_02;
const A5: f32 = -0.075_522_09;
const A6: f32 = 0.043_211_79;
const A7: f32 = -0.016_367_882;
const A8: f32 = 0.002_920_680_4;

// pi and pi/2 as high + low f32 parts.
const PI_HI: f32 = core::f32::consts::PI;
const PI_LO: f32 = -8.742_278e-8;
const PIO2_HI: f32 = core::f32::consts::FRAC_PI_2;
const PIO2_LO: f32 = -4.371_139e-8;

/// `atan t` for `t` in `[0, 1]`.
fn atan_kernel(t: f32) -> f32 {
    let z = t * t;
    let p = A1 + z * (A2 + z * (A3 + z * (A4 + z * (A5 + z * (A6 + z * (A7 + z * A8))))));
    t + t * z * p
}

/// Arctangent of `x`, in `[-pi/2, pi/2]` (rad). Absolute error at most
/// [`ATAN_MAX_ABS_ERROR`] for every `f32`; `atan(±0) = ±0`, `atan(±inf) = ±pi/2`,
/// `atan(NaN) = NaN`.
pub fn atan(x: f32) -> f32 {
    if x.is_nan() {
        return f32::NAN;
    }
    let ax = x.abs();
    let a = if ax > 1.0 {
        PIO2_HI - (atan_kernel(1.0 / ax) - PIO2_LO)
    } else {
        atan_kernel(ax)
    };
    a.copysign(x)
}

/// Four-quadrant arctangent of `y / x`, in `[-pi, pi]` (rad). Absolute error at most
/// [`ATAN_MAX_ABS_ERROR`] for every pair of `f32`. Special values as C99 `atan2`:
/// `atan2(±0, +0) = ±0`, `atan2(±0, -0) = ±pi`, `atan2(±0, x<0) = ±pi`,
/// `atan2(y≠0, ±0) = ±pi/2`, `atan2(±inf, +inf) = ±pi/4`, `atan2(±inf, -inf) = ±3pi/4`,
/// `atan2(±inf, finite) = ±pi/2`, `atan2(±finite, +inf) = ±0`, `atan2(±finite, -inf) = ±pi`
/// (sign of `y` throughout); NaN in either argument gives NaN.
pub fn atan2(y: f32, x: f32) -> f32 {
    if x.is_nan() || y.is_nan() {
        return f32::NAN;
    }
    let (ax, ay) = (x.abs(), y.abs());
    let x_neg = x.is_sign_negative();
    if ax.is_infinite() || ay.is_infinite() {
        let a = match (ax.is_infinite(), ay.is_infinite(), x_neg) {
            (true, true, false) => core::f32::consts::FRAC_PI_4,
            (true, true, true) => 3.0 * core::f32::consts::FRAC_PI_4,
            (false, true, _) => PIO2_HI,
            (_, false, false) => 0.0,
            (_, false, true) => PI_HI,
        };
        return a.copysign(y);
    }
    if ay == 0.0 {
        // y = ±0: the x axis (x = ±0 included), by the sign of x.
        return if x_neg { PI_HI.copysign(y) } else { y };
    }
    if ax == 0.0 {
        return PIO2_HI.copysign(y);
    }
    let steep = ay > ax;
    let t = if steep { ax / ay } else { ay / ax };
    let a = atan_kernel(t);
    // Undo the octant with one rounding of the result after the constant's low part.
    let r = match (steep, x_neg) {
        (false, false) => a,
        (true, false) => PIO2_HI - (a - PIO2_LO),
        (true, true) => PIO2_HI + (a + PIO2_LO),
        (false, true) => PI_HI - (a - PI_LO),
    };
    r.copysign(y)
}

/// Arcsine of `x`, in `[-pi/2, pi/2]` (rad). Absolute error at most [`ATAN_MAX_ABS_ERROR`]
/// for `|x| <= 1`; `asin(±0) = ±0`, `asin(±1) = ±pi/2`. Total, unlike IEEE: `|x| > 1`
/// (including ±infinity) is clamped to ±1 and gives ±pi/2 (a sine that rounded past 1 is a
/// sine of 1); NaN gives NaN.
pub fn asin(x: f32) -> f32 {
    if x.is_nan() {
        return f32::NAN;
    }
    let x = super::clamp(x, -1.0, 1.0);
    // 1 - x is exact for x >= 1/2 (Sterbenz), so the cosine is accurate where asin is steep.
    atan2(x, sqrt((1.0 - x) * (1.0 + x)))
}
