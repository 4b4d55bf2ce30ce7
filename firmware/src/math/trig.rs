//! `f32` sine and cosine: range reduction to `[-pi/4, pi/4]`, then minimax polynomials.
//!
//! # Design
//! libm's `sinf`/`cosf` evaluate in `f64`, which the Cortex-M4F does in software (about
//! 1,200 instructions per call, measured on the emulated board; CHANGELOG.md, session 3). Here
//! everything is `f32` arithmetic:
//!
//! - **Reduction** `x = k pi/2 + r`, `|r| <= pi/4` (plus rounding). For `|x| < 4096`
//!   (Cody-Waite): `k = round(x 2/pi)`, `r = ((x - k C1) - k C2) - k C3` with
//!   `C1 + C2 + C3 = pi/2` to 2^-49 relative; `C1` has 8 and `C2` 12 significant bits, so
//!   `k C1` and `k C2` are exact for `|k| < 2^12`, and `x - k C1` is exact (Sterbenz). For
//!   `|x| >= 4096` (cold: the loop's angles are bounded far below): Payne-Hanek in integer
//!   arithmetic with 256 bits of 2/pi, exact to 2^-60 for every finite `f32`.
//! - **Kernels** on `[-pi/4, pi/4]`: `sin r = r + r^3 (S1 + S2 r^2 + S3 r^4)` (relative error
//!   of the real-coefficient polynomial 3.8e-9) and `cos r = 1 + r^2 (C1 + ... + C4 r^6)`
//!   (absolute error 5.4e-11), coefficients fitted (Lawson's weighted least squares, mpmath)
//!   for this module and rounded to `f32`. Evaluation rounding (about 1 ulp) dominates.
//!
//! Accuracy, over every finite `f32` (tests in `firmware/tests/fast_math.rs`): absolute error
//! at most [`SIN_COS_MAX_ABS_ERROR`] against the exact `sin`/`cos`, results in `[-1, 1]`.
//! `sin(±0) = ±0`, `sin` is exact (`= x`) for `|x| < 2^-12`; NaN and ±infinity give NaN.

/// Documented bound on `|sin(x) - sin_exact(x)|` and `|cos(x) - cos_exact(x)|` for every
/// finite `f32` x: 2 ulp of the results in `[0.5, 1)` (measured maximum 8.7e-8).
pub const SIN_COS_MAX_ABS_ERROR: f32 = 1.2e-7;

/// Upper end (exclusive) of the Cody-Waite fast path, `|x|`.
const FAST_REDUCTION_LIMIT: f32 = 4096.0;

// pi/2 = C1 + C2 + C3 (+ 1.7e-15): C1 8 significant bits, C2 12, C3 rounded to f32.
const PIO2_C1: f32 = 1.570_312_5;
const PIO2_C2: f32 = 4.837_513e-4;
const PIO2_C3: f32 = 7.549_79e-8;
/// 1.5 * 2^23: adding and subtracting it rounds an `|v| < 2^22` to the nearest integer, whose
/// low bits are then the low bits of the sum's representation.
const ROUND_MAGIC: f32 = 12_582_912.0;

// Minimax coefficients on [-pi/4, pi/4] (see the module docs).
const S1: f32 = -0.166_666_55;
const S2: f32 = 8.332_161e-3;
const S3: f32 = -1.951_528_4e-4;
const K1: f32 = -0.5;
const K2: f32 = 4.166_662_3e-2;
const K3: f32 = -1.388_676_3e-3;
const K4: f32 = 2.439_045_2e-5;

/// 2/pi in binary, 32 bits a word, most significant first, behind one zero word (bits of
/// weight 2^0 and above, which are 0): word `j >= 1` holds the bits of weight
/// 2^-(32(j-1)+1) ..= 2^-32j.
const TWO_OVER_PI: [u32; 9] = [
    0x0000_0000,
    0xA2F9_836E,
    0x4E44_1529,
    0xFC27_57D1,
    0xF534_DDC0,
    0xDB62_9599,
    0x3C43_9041,
    0xFE51_63AB,
    0xDEBB_C561,
];
/// round(pi/2 * 2^61).
const PIO2_FIXED_2P61: i128 = 0x3243_F6A8_885A_308D;

/// `sin r` for `|r| <~ pi/4`; `sin(-0) = -0` (the sum alone would give +0).
fn sin_kernel(r: f32) -> f32 {
    if r == 0.0 {
        return r;
    }
    let z = r * r;
    r + r * z * (S1 + z * (S2 + z * S3))
}

/// `cos r` for `|r| <~ pi/4`.
fn cos_kernel(r: f32) -> f32 {
    let z = r * r;
    1.0 + z * (K1 + z * (K2 + z * (K3 + z * K4)))
}

/// `x = q pi/2 + r` with `q` modulo 4 and `|r| <= pi/4` (plus rounding), finite `x`.
fn reduce(x: f32) -> (u32, f32) {
    if x.abs() < FAST_REDUCTION_LIMIT {
        let biased = x * core::f32::consts::FRAC_2_PI + ROUND_MAGIC;
        let k = biased - ROUND_MAGIC;
        // The sum's unit in the last place is 1, so its mantissa's low bits are k mod 4.
        let q = biased.to_bits() & 3;
        let r = ((x - k * PIO2_C1) - k * PIO2_C2) - k * PIO2_C3;
        (q, r)
    } else {
        reduce_large(x)
    }
}

/// Payne-Hanek reduction for `4096 <= |x| < inf`: `|x| 2/pi` from a 96-bit window of
/// [`TWO_OVER_PI`] in integer arithmetic, error below 2^-60 in `r`.
fn reduce_large(x: f32) -> (u32, f32) {
    let bits = x.to_bits();
    let biased_exp = (bits >> 23) & 0xff;
    let mantissa = u128::from((bits & 0x007f_ffff) | 0x0080_0000);
    // |x| = mantissa * 2^e, e = biased_exp - 150 (>= -11 here). Bits of 2/pi of weight
    // 2^-i with i <= e - 2 contribute multiples of 4 to |x| 2/pi and are dropped; the window
    // starts at i = e - 1, which is global bit index g = i + 31 counting from the MSB of
    // TWO_OVER_PI[0]: g = biased_exp - 120 (>= 19 for |x| >= 4096).
    let g = biased_exp.saturating_sub(120);
    let word = usize::try_from(g / 32).unwrap_or(0);
    let shift = g % 32;
    let w = |j: usize| u128::from(TWO_OVER_PI.get(word + j).copied().unwrap_or(0));
    let top = (w(0) << 96) | (w(1) << 64) | (w(2) << 32) | w(3);
    let window_128 = if shift == 0 {
        top
    } else {
        (top << shift) | (w(4) >> (32 - shift))
    };
    let window = window_128 >> 32; // 96 bits: |x| 2/pi (mod 4) = mantissa * window * 2^-94
    let p = mantissa * window; // < 2^120
    let mut q = u32::try_from((p >> 94) & 3).unwrap_or(0);
    let frac = p & ((1u128 << 94) - 1);
    // Round to the nearest quadrant: fraction in [-1/2, 1/2) of pi/2.
    let signed_frac: i128 = if frac >= (1u128 << 93) {
        q = (q + 1) & 3;
        i128::try_from(frac).unwrap_or(0) - (1i128 << 94)
    } else {
        i128::try_from(frac).unwrap_or(0)
    };
    // r = signed_frac 2^-94 pi/2, with 62 fraction bits times pi/2 in 2^-61 units: one
    // rounding, in the final conversion.
    let r_fixed = (signed_frac >> 32) * PIO2_FIXED_2P61; // 2^-123 units, |.| < 2^122
    let r_2p59 = i64::try_from(r_fixed >> 64).unwrap_or(0); // 2^-59 units, |.| < 2^59
    let r = r_2p59 as f32 * (1.0 / 576_460_752_303_423_488.0); // 2^-59, exact scaling
    if x < 0.0 {
        ((4 - q) & 3, -r)
    } else {
        (q, r)
    }
}

/// Sine and cosine of `x` (rad), sharing one range reduction. Absolute error at most
/// [`SIN_COS_MAX_ABS_ERROR`] for every finite `x`; results in `[-1, 1]`; NaN or ±infinity
/// give `(NaN, NaN)`.
pub fn sin_cos(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let (q, r) = reduce(x);
    let (s, c) = (sin_kernel(r), cos_kernel(r));
    let (s, c) = match q {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    (clamp_unit(s), clamp_unit(c))
}

/// Sine of `x` (rad): absolute error at most [`SIN_COS_MAX_ABS_ERROR`] for every finite
/// `x`, result in `[-1, 1]`, `sin(±0) = ±0`; NaN or ±infinity give NaN.
pub fn sin(x: f32) -> f32 {
    if !x.is_finite() {
        return f32::NAN;
    }
    let (q, r) = reduce(x);
    let v = match q {
        0 => sin_kernel(r),
        1 => cos_kernel(r),
        2 => -sin_kernel(r),
        _ => -cos_kernel(r),
    };
    clamp_unit(v)
}

/// Cosine of `x` (rad): absolute error at most [`SIN_COS_MAX_ABS_ERROR`] for every finite
/// `x`, result in `[-1, 1]`; NaN or ±infinity give NaN.
pub fn cos(x: f32) -> f32 {
    if !x.is_finite() {
        return f32::NAN;
    }
    let (q, r) = reduce(x);
    let v = match q {
        0 => cos_kernel(r),
        1 => -sin_kernel(r),
        2 => -cos_kernel(r),
        _ => sin_kernel(r),
    };
    clamp_unit(v)
}

/// Keeps a kernel value within `[-1, 1]` (the kernels can round to 1 + 1 ulp).
fn clamp_unit(v: f32) -> f32 {
    super::clamp(v, -1.0, 1.0)
}
