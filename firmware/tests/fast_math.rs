//! `firmware::math`'s fast `f32` functions against `std`'s `f64` functions of the same
//! (exactly representable) inputs: the documented maximum errors over the whole domain, by
//! strided sweeps over every `f32` bit pattern plus exhaustive or dense sweeps where the error
//! peaks (range-reduction boundaries, octant switches, the primary ranges), and the special
//! values. Each checker is also run on a deliberately worse approximation, which must fail.
//!
//! The test profile builds at `opt-level = 2`; the whole file runs in a few seconds.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use firmware::math::{
    asin, atan, atan2, cos, sin, sin_cos, sqrt, ATAN_MAX_ABS_ERROR, SIN_COS_MAX_ABS_ERROR,
};

/// Every `stride`-th `f32` bit pattern (an odd stride, so all low mantissa bits occur), finite
/// values only.
fn strided(stride: usize) -> impl Iterator<Item = f32> {
    (0..=u32::MAX)
        .step_by(stride)
        .map(f32::from_bits)
        .filter(|x| x.is_finite())
}

/// `n` consecutive `f32` on each side of `x` (and `x`).
fn around(x: f32, n: u32) -> impl Iterator<Item = f32> {
    let b = x.to_bits();
    (b.saturating_sub(n)..=b.saturating_add(n)).map(f32::from_bits)
}

/// Largest `|f(x) - reference(x)|` over `xs`, with its argument.
fn max_abs_error(
    xs: impl Iterator<Item = f32>,
    f: impl Fn(f32) -> f32,
    reference: impl Fn(f64) -> f64,
) -> (f64, f32) {
    xs.fold((0.0, 0.0), |(worst, at), x| {
        let e = (f64::from(f(x)) - reference(f64::from(x))).abs();
        // NaN errors (a NaN result for a finite input) count as infinitely bad.
        if e.is_nan() || e > worst {
            (if e.is_nan() { f64::INFINITY } else { e }, x)
        } else {
            (worst, at)
        }
    })
}

/// The sin/cos sweep, thinned by `thin` (1 for the bound, more for the checker test): every
/// (1021 `thin`)-th bit pattern (4.2 M values at `thin = 1`, all exponents: the Cody-Waite and
/// the Payne-Hanek path), 257 consecutive values around each of the 10,430 multiples of pi/4
/// below 4096 (quadrant switches and cancellation), 2^13 around the switch between the
/// reductions at 4096, and 2^19 evenly spaced values in [-2 pi, 2 pi].
fn sin_cos_inputs(thin: usize) -> impl Iterator<Item = f32> {
    let boundaries = (-10430i32..=10430)
        .step_by(thin)
        .map(|k| (f64::from(k) * core::f64::consts::FRAC_PI_4) as f32)
        .filter(|x| x.abs() < 4096.0)
        .flat_map(|x| around(x, 128));
    let switch = around(4096.0, 1 << 12).chain(around(-4096.0, 1 << 12));
    let n = 1u32 << 19;
    let even = (0..=n)
        .step_by(thin)
        .map(move |i| (2.0 * core::f64::consts::TAU * (f64::from(i) / f64::from(n) - 0.5)) as f32);
    strided(1021 * thin)
        .chain(boundaries)
        .chain(switch)
        .chain(even)
}

/// Largest sin and cos errors over `sin_cos_inputs(thin)`, with their arguments.
fn sin_cos_errors(
    thin: usize,
    sin: impl Fn(f32) -> f32,
    cos: impl Fn(f32) -> f32,
) -> ((f64, f32), (f64, f32)) {
    let mut worst = ((0.0, 0.0), (0.0, 0.0));
    let nan_is_inf = |e: f64| if e.is_nan() { f64::INFINITY } else { e };
    for x in sin_cos_inputs(thin) {
        let (rs, rc) = f64::from(x).sin_cos();
        let es = nan_is_inf((f64::from(sin(x)) - rs).abs());
        let ec = nan_is_inf((f64::from(cos(x)) - rc).abs());
        if es > worst.0 .0 {
            worst.0 = (es, x);
        }
        if ec > worst.1 .0 {
            worst.1 = (ec, x);
        }
    }
    worst
}

#[test]
fn sin_and_cos_meet_their_documented_bound_over_all_f32() {
    let ((es, xs), (ec, xc)) = sin_cos_errors(1, sin, cos);
    println!("sin: max abs error {es:.3e} at {xs:e}; cos: {ec:.3e} at {xc:e}");
    assert!(
        es <= f64::from(SIN_COS_MAX_ABS_ERROR),
        "sin({xs:e}): error {es:e}"
    );
    assert!(
        ec <= f64::from(SIN_COS_MAX_ABS_ERROR),
        "cos({xc:e}): error {ec:e}"
    );
}

#[test]
fn sin_cos_is_sin_and_cos_odd_even_and_bounded() {
    for x in strided(4093).chain(around(1.0, 1 << 16)) {
        let (s, c) = sin_cos(x);
        assert_eq!(s.to_bits(), sin(x).to_bits(), "{x:e}");
        assert_eq!(c.to_bits(), cos(x).to_bits(), "{x:e}");
        assert_eq!(sin(-x).to_bits(), (-s).to_bits(), "odd at {x:e}");
        assert_eq!(cos(-x).to_bits(), c.to_bits(), "even at {x:e}");
        assert!(
            (-1.0..=1.0).contains(&s) && (-1.0..=1.0).contains(&c),
            "{x:e}"
        );
    }
}

#[test]
fn sin_is_exact_for_tiny_arguments_and_keeps_the_sign_of_zero() {
    // |x| < 2^-12: sin x = x to within half an ulp, and the kernel returns x itself.
    let tiny = f32::from_bits(0x3980_0000); // 2^-12
    for x in (0..tiny.to_bits()).step_by(97).map(f32::from_bits) {
        assert_eq!(sin(x).to_bits(), x.to_bits(), "{x:e}");
        assert_eq!(sin(-x).to_bits(), (-x).to_bits(), "{x:e}");
    }
    assert_eq!(sin(-0.0).to_bits(), (-0.0f32).to_bits());
    assert_eq!(cos(0.0), 1.0);
    assert_eq!(cos(-0.0), 1.0);
}

#[test]
fn sin_cos_of_nan_and_infinities_is_nan() {
    for x in [f32::NAN, -f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert!(sin(x).is_nan() && cos(x).is_nan(), "{x}");
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}");
    }
    // Largest finite arguments: finite (the Payne-Hanek path), checked against f64.
    for x in [f32::MAX, -f32::MAX, f32::MIN_POSITIVE, 1.0e30] {
        let (s, c) = sin_cos(x);
        let (rs, rc) = f64::from(x).sin_cos();
        assert!(
            (f64::from(s) - rs).abs() <= f64::from(SIN_COS_MAX_ABS_ERROR),
            "{x:e}"
        );
        assert!(
            (f64::from(c) - rc).abs() <= f64::from(SIN_COS_MAX_ABS_ERROR),
            "{x:e}"
        );
    }
}

#[test]
fn sin_cos_checker_rejects_worse_approximations() {
    // A naive phase shift through the f32 pi/2 (4.4e-8 off, and huge after rounding at large
    // arguments), and the real thing shifted by 1.2 times the bound.
    let bound = f64::from(SIN_COS_MAX_ABS_ERROR);
    let naive = |x: f32| cos(x - core::f32::consts::FRAC_PI_2);
    assert!(sin_cos_errors(8, naive, cos).0 .0 > bound);
    let shifted = |x: f32| cos(x) - 1.2 * SIN_COS_MAX_ABS_ERROR;
    assert!(sin_cos_errors(8, sin, shifted).1 .0 > bound);
}

/// The atan sweep: every 1021st bit pattern, and every 31st `f32` in [0.5, 2) (the kernel's
/// upper end and the 1/x switch at 1), both signs; 4.8 M values.
fn atan_inputs() -> impl Iterator<Item = f32> {
    let dense = (0.5f32.to_bits()..2.0f32.to_bits())
        .step_by(31)
        .map(f32::from_bits)
        .flat_map(|x| [x, -x]);
    strided(1021).chain(dense)
}

fn atan_error(f: impl Fn(f32) -> f32) -> (f64, f32) {
    max_abs_error(atan_inputs(), f, f64::atan)
}

#[test]
fn atan_meets_its_documented_bound_over_all_f32() {
    let (e, at) = atan_error(atan);
    println!("atan: max abs error {e:.3e} at {at:e}");
    assert!(
        e <= f64::from(ATAN_MAX_ABS_ERROR),
        "atan({at:e}): error {e:e}"
    );
    assert_eq!(atan(f32::INFINITY), core::f32::consts::FRAC_PI_2);
    assert_eq!(atan(f32::NEG_INFINITY), -core::f32::consts::FRAC_PI_2);
    assert_eq!(atan(-0.0).to_bits(), (-0.0f32).to_bits());
    assert_eq!(atan(0.0).to_bits(), 0);
    assert!(atan(f32::NAN).is_nan());
}

/// Values for the atan2 grid: signed zeros, subnormals, the normal extremes, infinities,
/// 1 and its neighbours, and `n` log-spaced magnitudes from 1e-40 to 3e38, both signs.
fn atan2_axis(n: u32) -> Vec<f32> {
    let mut v = vec![
        0.0,
        f32::from_bits(1),
        f32::from_bits(0x0000_0fff),
        f32::from_bits(0x007f_ffff),
        f32::MIN_POSITIVE,
        1.0,
        1.0 + f32::EPSILON,
        1.0 - f32::EPSILON / 2.0,
        f32::MAX,
        f32::INFINITY,
    ];
    v.extend((0..n).map(|i| (1.0e-40f64 * 10f64.powf(78.5 * f64::from(i) / f64::from(n))) as f32));
    let neg: Vec<f32> = v.iter().map(|x| -x).collect();
    v.extend(neg);
    v
}

/// Largest atan2 error on the grid `atan2_axis(n)`^2 and on `n_circle` points of the unit
/// circle (octant switches at the diagonals included).
fn atan2_error(f: impl Fn(f32, f32) -> f32, n: u32, n_circle: u32) -> (f64, f32, f32) {
    let axis = atan2_axis(n);
    let mut worst = (0.0, 0.0, 0.0);
    for &y in &axis {
        for &x in &axis {
            let r = f64::from(y).atan2(f64::from(x));
            let e = (f64::from(f(y, x)) - r).abs();
            let e = if e.is_nan() { f64::INFINITY } else { e };
            if e > worst.0 {
                worst = (e, y, x);
            }
        }
    }
    for i in 0..n_circle {
        let a = core::f64::consts::TAU * (f64::from(i) / f64::from(n_circle) - 0.5);
        let (y, x) = (a.sin() as f32, a.cos() as f32);
        let e = (f64::from(f(y, x)) - f64::from(y).atan2(f64::from(x))).abs();
        let e = if e.is_nan() { f64::INFINITY } else { e };
        if e > worst.0 {
            worst = (e, y, x);
        }
    }
    worst
}

#[test]
fn atan2_meets_its_documented_bound_on_a_dense_grid() {
    // 1,220^2 = 1.5 M grid pairs, 2^20 circle points.
    let (e, y, x) = atan2_error(atan2, 600, 1 << 20);
    println!("atan2: max abs error {e:.3e} at ({y:e}, {x:e})");
    assert!(
        e <= f64::from(ATAN_MAX_ABS_ERROR),
        "atan2({y:e}, {x:e}): error {e:e}"
    );
}

#[test]
fn atan2_special_values_are_c99s() {
    use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let bits = |v: f32| v.to_bits();
    let inf = f32::INFINITY;
    for s in [1.0f32, -1.0] {
        // Zeros: sign of y kept; x = -0 counts as negative.
        assert_eq!(bits(atan2(s * 0.0, 0.0)), bits(s * 0.0));
        assert_eq!(bits(atan2(s * 0.0, -0.0)), bits(s * PI));
        assert_eq!(bits(atan2(s * 0.0, -3.0)), bits(s * PI));
        assert_eq!(bits(atan2(s * 0.0, 3.0)), bits(s * 0.0));
        assert_eq!(bits(atan2(s * 3.0, 0.0)), bits(s * FRAC_PI_2));
        assert_eq!(bits(atan2(s * 3.0, -0.0)), bits(s * FRAC_PI_2));
        // Infinities.
        assert_eq!(bits(atan2(s * inf, inf)), bits(s * FRAC_PI_4));
        assert_eq!(atan2(s * inf, -inf), s * 3.0 * FRAC_PI_4);
        assert_eq!(bits(atan2(s * inf, 5.0)), bits(s * FRAC_PI_2));
        assert_eq!(bits(atan2(s * inf, -5.0)), bits(s * FRAC_PI_2));
        assert_eq!(bits(atan2(s * 5.0, inf)), bits(s * 0.0));
        assert_eq!(bits(atan2(s * 5.0, -inf)), bits(s * PI));
        // NaN in either place.
        assert!(atan2(s * f32::NAN, 1.0).is_nan() && atan2(1.0, s * f32::NAN).is_nan());
    }
    // The f32 constants are the correctly rounded values.
    assert_eq!((3.0 * core::f64::consts::FRAC_PI_4) as f32, 3.0 * FRAC_PI_4);
}

#[test]
fn atan_checkers_reject_worse_approximations() {
    // A classic cheap rational approximation (error about 5e-3), and an offset of 1.2 times
    // the bound.
    let cheap = |x: f32| {
        let ax = x.abs();
        let a = if ax > 1.0 {
            core::f32::consts::FRAC_PI_2 - (1.0 / ax) / (1.0 + 0.28 / (ax * ax))
        } else {
            ax / (1.0 + 0.28 * ax * ax)
        };
        a.copysign(x)
    };
    assert!(atan_error(cheap).0 > f64::from(ATAN_MAX_ABS_ERROR));
    let shifted = |y: f32, x: f32| atan2(y, x) + 1.2 * ATAN_MAX_ABS_ERROR;
    assert!(atan2_error(shifted, 50, 1 << 10).0 > f64::from(ATAN_MAX_ABS_ERROR));
}

#[test]
fn asin_meets_its_documented_bound_and_clamps() {
    // Every 3rd f32 in [0.5, 1] (where asin is steep), every 1021st below, and the 4,097
    // closest to 1, both signs: 5.9 M values.
    let steep = (0.5f32.to_bits()..=1.0f32.to_bits()).step_by(3);
    let xs = (0..0.5f32.to_bits())
        .step_by(1021)
        .chain(steep)
        .chain(1.0f32.to_bits() - 4096..=1.0f32.to_bits())
        .map(f32::from_bits)
        .flat_map(|x| [x, -x]);
    let (e, at) = max_abs_error(xs, asin, f64::asin);
    println!("asin: max abs error {e:.3e} at {at:e}");
    assert!(
        e <= f64::from(ATAN_MAX_ABS_ERROR),
        "asin({at:e}): error {e:e}"
    );
    assert_eq!(asin(1.0), core::f32::consts::FRAC_PI_2);
    assert_eq!(asin(-1.0), -core::f32::consts::FRAC_PI_2);
    assert_eq!(asin(-0.0).to_bits(), (-0.0f32).to_bits());
    for x in [1.0 + f32::EPSILON, 7.0, f32::MAX, f32::INFINITY] {
        assert_eq!(asin(x), core::f32::consts::FRAC_PI_2, "{x}");
        assert_eq!(asin(-x), -core::f32::consts::FRAC_PI_2, "{x}");
    }
    assert!(asin(f32::NAN).is_nan());
}

#[test]
fn sqrt_is_correctly_rounded_over_all_f32() {
    // Every f32 in [1, 4) (both exponent parities, every mantissa) and every 1021st pattern:
    // (x as f64).sqrt() rounded to f32 is the correctly rounded square root (53 >= 2*24 + 2).
    let dense = (1.0f32.to_bits()..4.0f32.to_bits()).map(f32::from_bits);
    for x in strided(1021).chain(dense) {
        let s = sqrt(x);
        if x < 0.0 {
            assert!(s.is_nan(), "{x:e}");
        } else {
            assert_eq!(s.to_bits(), (f64::from(x).sqrt() as f32).to_bits(), "{x:e}");
        }
    }
    assert_eq!(sqrt(-0.0).to_bits(), (-0.0f32).to_bits());
    assert_eq!(sqrt(f32::INFINITY), f32::INFINITY);
    assert!(sqrt(f32::NEG_INFINITY).is_nan() && sqrt(f32::NAN).is_nan());
    // The check can fail: a square root one ulp high is caught.
    let x = 2.0f32;
    assert_ne!(
        f32::from_bits(sqrt(x).to_bits() + 1).to_bits(),
        (f64::from(x).sqrt() as f32).to_bits()
    );
}
