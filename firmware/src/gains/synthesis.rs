//! Pole placement and zero-eigenvalue sliding surfaces, section V of the paper.
//!
//! Surge/pitch, eqs. (28)-(33): `x1 = (int u, u, w, q, theta)`, `u1 = (T, delta_D)`,
//! `K1bar = (K1 0)` places the poles of the upper-left 4x4 block of
//! `A1c = A1bar - B1bar K1bar`; `h1` is the unit vector with `A1c^T h1 = 0`.
//! Yaw, eqs. (34)-(35): `x2 = (v, r, psi)`, `u2 = delta_S`, `k2bar = (k2 0)`, `A2c^T h2 = 0`.
//!
//! Design choices where the paper is silent, and why:
//! - Multi-input placement of K1 is not unique. We use parametric eigenvector assignment
//!   `v_i = (lambda_i I - A)^-1 B f_i`, `K1 = -F V^-1`, with `f_i = e_T` for the first two
//!   poles (the surge pair: int u, u) and `f_i = e_deltaD` for the last two (heave/pitch), so
//!   each actuator is mainly responsible for the modes it physically drives. Poles are real
//!   and distinct (checked), which keeps V real.
//! - `h` is computed in closed form instead of by an eigen-solver: the last column of `A1c`
//!   is zero and its last row is `e_q^T`, so `h = (h_a, 1)/|.|` with
//!   `A11c^T h_a = -e_q`; `A11c` is Hurwitz by construction, hence invertible.
//! - The auxiliary input of eq. (33) uses a weighted pseudo-inverse
//!   `u10 = W B1bar^T h1 (h1^T B1bar W B1bar^T h1)^-1 (...)`, `W = diag(w_T, 1)`. `w_T = 1` is
//!   the paper; `w_T = 0` keeps the pitch surface off the thruster (the paper's form turns a
//!   saturated dive rudder into thrust changes and, unguarded, into propeller reversal).
//! - The speed-error integral is taken out of the pitch surface: `h1 = (0, h_u, h_w, h_q,
//!   h_theta)/|.|` is the zero-eigenvector with its first component removed. Why: the
//!   integral settles wherever it must to supply the thrust the model does not predict (drag
//!   error, current); with it in `sigma1`, that steady value becomes a steady pitch error
//!   `theta~ = -h_int/h_theta int(u~)` and hence a vertical-track offset (measured 2 m at
//!   150 s in the case study before this change). The price is that `h1^T A1c` is no longer
//!   zero; its row `h1^T A1c` (stored as `h1_a1c`) is compensated in the bracket of eq. (33),
//!   so `sigma1_dot = -k_sigma1 sigma1` still holds exactly on the model, and synthesis
//!   checks that the full 5-state sliding-mode closed loop is Hurwitz (Routh-Hurwitz).
//! - Synthesis verifies its own result: the characteristic polynomial of the placed blocks
//!   (Faddeev-LeVerrier) must match the requested poles.

use super::linalg::{char_poly, poly_from_roots, solve, top_left, SolveError};
use crate::model::control_model::ControlModel;
use nalgebra::{convert, RealField, SMatrix, SVector};

/// Human-level synthesis settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthesisTuning<T> {
    /// Poles (1/s) for (int u, u) [0..2] and (w, q) [2..4]; real, < 0, distinct.
    pub surge_pitch_poles: [T; 4],
    /// Poles (1/s) for (v, r); real, < 0, distinct.
    pub yaw_poles: [T; 2],
    /// Thrust weight w_T in [0, 1] of the eq. (33) pseudo-inverse (1 = paper).
    pub thrust_weight: T,
    /// Sliding-surface gain k_sigma1 (> 0), needed for the closed-loop stability check.
    pub k_sigma_pitch: T,
}

/// Gains of both sliding-mode controllers at one scheduling speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubsystemGains<T: RealField + Copy> {
    /// K1 (2x4): state feedback of (int u, u, w, q) onto (T, delta_D), eq. (29).
    pub k1: SMatrix<T, 2, 4>,
    /// h1: unit sliding-surface vector, eq. (31): the zero-eigenvector of A1c^T with the
    /// speed-integral component removed (module doc).
    pub h1: SVector<T, 5>,
    /// h1^T A1c (the residual the bracket of eq. (33) compensates).
    pub h1_a1c: SVector<T, 5>,
    /// g1 = W B1bar^T h1 / (h1^T B1bar W B1bar^T h1): u10 = g1 * (scalar bracket of eq. (33)).
    pub g1: SVector<T, 2>,
    /// k2: state feedback of (v, r) onto delta_S, eq. (35).
    pub k2: SVector<T, 2>,
    /// h2: unit sliding-surface vector with A2c^T h2 = 0, eq. (34).
    pub h2: SVector<T, 3>,
    /// 1 / (h2^T b2bar), the yaw auxiliary-input scale.
    pub g2: T,
}

/// Why synthesis failed; each names the offending parameter or subsystem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SynthesisError {
    /// A requested pole is not finite and strictly negative.
    UnstablePole(&'static str),
    /// Two requested poles of one subsystem coincide.
    RepeatedPole(&'static str),
    /// The thrust weight is outside [0, 1].
    ThrustWeightOutOfRange,
    /// The subsystem is not controllable at this speed (eigenvector matrix singular).
    Uncontrollable(&'static str),
    /// h^T B is zero: the sliding surface cannot be reached.
    SurfaceUnreachable(&'static str),
    /// The placed closed loop does not have the requested poles (numerical failure).
    PlacementInaccurate(&'static str),
    /// A result is NaN or infinite.
    NonFinite(&'static str),
    /// The sliding-mode closed loop (with `k_sigma`) is not Hurwitz.
    SlidingModeUnstable(&'static str),
}

impl core::fmt::Display for SynthesisError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::UnstablePole(p) => write!(f, "pole `{p}` must be finite and < 0"),
            Self::RepeatedPole(p) => write!(f, "poles of `{p}` must be distinct"),
            Self::ThrustWeightOutOfRange => write!(f, "thrust weight must be in [0, 1]"),
            Self::Uncontrollable(s) => write!(f, "`{s}` subsystem is not controllable"),
            Self::SurfaceUnreachable(s) => write!(f, "`{s}` sliding surface has h^T B = 0"),
            Self::PlacementInaccurate(s) => write!(f, "`{s}` pole placement is inaccurate"),
            Self::NonFinite(s) => write!(f, "`{s}` gains are not finite"),
            Self::SlidingModeUnstable(s) => write!(f, "`{s}` sliding-mode loop is unstable"),
        }
    }
}

/// The augmented surge/pitch system `(A1bar, B1bar)` of eq. (28) at speed `u_s`.
pub fn surge_pitch_system<T: RealField + Copy>(
    model: &ControlModel<T>,
    u_s: T,
) -> (SMatrix<T, 5, 5>, SMatrix<T, 5, 2>) {
    let (a, b) = model.surge_pitch_block(u_s);
    let mut a1 = SMatrix::<T, 5, 5>::zeros();
    let mut b1 = SMatrix::<T, 5, 2>::zeros();
    a1.fixed_view_mut::<3, 3>(1, 1).copy_from(&a);
    b1.fixed_view_mut::<3, 2>(1, 0).copy_from(&b);
    a1.m12 = T::one(); // d/dt int u = u
    a1.m54 = T::one(); // theta_dot = q, eq. (5)
    (a1, b1)
}

/// The augmented yaw system `(A2bar, b2bar)` at speed `u_s`.
pub fn yaw_system<T: RealField + Copy>(
    model: &ControlModel<T>,
    u_s: T,
) -> (SMatrix<T, 3, 3>, SVector<T, 3>) {
    let (a, b) = model.yaw_block(u_s);
    let mut a2 = SMatrix::<T, 3, 3>::zeros();
    a2.fixed_view_mut::<2, 2>(0, 0).copy_from(&a);
    a2.m32 = T::one(); // psi_dot = r (+ the cos(theta) term in f2bar)
    (a2, SVector::<T, 3>::new(b.x, b.y, T::zero()))
}

fn check_poles<T: RealField + Copy, const N: usize>(
    poles: &[T; N],
    name: &'static str,
) -> Result<(), SynthesisError> {
    for (i, p) in poles.iter().enumerate() {
        if !p.is_finite() || *p >= T::zero() {
            return Err(SynthesisError::UnstablePole(name));
        }
        for q in poles.iter().skip(i + 1) {
            let scale = p.abs().max(q.abs());
            if (*p - *q).abs() <= scale * convert(1e-3) {
                return Err(SynthesisError::RepeatedPole(name));
            }
        }
    }
    Ok(())
}

fn poly_matches<T: RealField + Copy, const N: usize>(got: &[T; N], want: &[T; N]) -> bool {
    got.iter().zip(want.iter()).all(|(g, w)| {
        let tol: T = convert::<f64, T>(1e-3) * (T::one() + w.abs());
        (*g - *w).abs() <= tol
    })
}

/// Places the poles of the 4-state, 2-input block `(a, b)`; see the module doc.
pub fn place_surge_pitch<T: RealField + Copy>(
    a: &SMatrix<T, 4, 4>,
    b: &SMatrix<T, 4, 2>,
    poles: &[T; 4],
) -> Result<SMatrix<T, 2, 4>, SynthesisError> {
    const NAME: &str = "surge_pitch_poles";
    check_poles(poles, NAME)?;
    let mut v = SMatrix::<T, 4, 4>::zeros();
    let mut f = SMatrix::<T, 2, 4>::zeros();
    for (i, &lambda) in poles.iter().enumerate() {
        let fi = if i < 2 {
            SVector::<T, 2>::new(T::one(), T::zero())
        } else {
            SVector::<T, 2>::new(T::zero(), T::one())
        };
        let shifted = SMatrix::<T, 4, 4>::identity() * lambda - a;
        let inv = shifted
            .try_inverse()
            .ok_or(SynthesisError::Uncontrollable("surge_pitch"))?;
        let vi = inv * (b * fi);
        v.set_column(i, &vi);
        f.set_column(i, &fi);
    }
    let v_inv = v
        .try_inverse()
        .ok_or(SynthesisError::Uncontrollable("surge_pitch"))?;
    let k = -(f * v_inv);
    if !k.iter().all(|x| x.is_finite()) {
        return Err(SynthesisError::NonFinite("surge_pitch"));
    }
    if !poly_matches(&char_poly(&(a - b * k)), &poly_from_roots(poles)) {
        return Err(SynthesisError::PlacementInaccurate("surge_pitch"));
    }
    Ok(k)
}

/// Places the poles of the 2-state, single-input block `(a, b)` by Ackermann's formula.
pub fn place_yaw<T: RealField + Copy>(
    a: &SMatrix<T, 2, 2>,
    b: &SVector<T, 2>,
    poles: &[T; 2],
) -> Result<SVector<T, 2>, SynthesisError> {
    const NAME: &str = "yaw_poles";
    check_poles(poles, NAME)?;
    let mut ctrb = SMatrix::<T, 2, 2>::zeros();
    ctrb.set_column(0, b);
    ctrb.set_column(1, &(a * b));
    let ctrb_inv = ctrb
        .try_inverse()
        .ok_or(SynthesisError::Uncontrollable("yaw"))?;
    let c = poly_from_roots(poles);
    let [c0, c1] = c;
    let p_a = a * a + a * c1 + SMatrix::<T, 2, 2>::identity() * c0;
    let row = SMatrix::<T, 1, 2>::new(T::zero(), T::one()) * ctrb_inv * p_a;
    let k = row.transpose();
    if !k.iter().all(|x| x.is_finite()) {
        return Err(SynthesisError::NonFinite("yaw"));
    }
    if !poly_matches(&char_poly(&(a - b * k.transpose())), &c) {
        return Err(SynthesisError::PlacementInaccurate("yaw"));
    }
    Ok(k)
}

/// A failed solve for the sliding surface of `subsystem`: a singular closed loop is not
/// controllable, a non-finite one a numerical failure.
fn solve_error(e: SolveError, subsystem: &'static str) -> SynthesisError {
    match e {
        SolveError::Singular { .. } => SynthesisError::Uncontrollable(subsystem),
        SolveError::NonFinite { .. } => SynthesisError::NonFinite(subsystem),
    }
}

/// The checks of [`synthesize`] that need no model: the thrust weight, the poles (finite,
/// negative, distinct) and `k_sigma_pitch` (finite, > 0). Cheap, so an upload can be refused
/// at once even when its synthesis runs later.
pub fn check_tuning<T: RealField + Copy>(
    tuning: &SynthesisTuning<T>,
) -> Result<(), SynthesisError> {
    let wt = tuning.thrust_weight;
    if !wt.is_finite() || wt < T::zero() || wt > T::one() {
        return Err(SynthesisError::ThrustWeightOutOfRange);
    }
    check_poles(&tuning.surge_pitch_poles, "surge_pitch_poles")?;
    let ks = tuning.k_sigma_pitch;
    if !(ks.is_finite() && ks > T::zero()) {
        return Err(SynthesisError::SlidingModeUnstable("k_sigma_pitch"));
    }
    check_poles(&tuning.yaw_poles, "yaw_poles")
}

/// Full synthesis at scheduling speed `u_s`.
pub fn synthesize<T: RealField + Copy>(
    model: &ControlModel<T>,
    u_s: T,
    tuning: &SynthesisTuning<T>,
) -> Result<SubsystemGains<T>, SynthesisError> {
    let wt = tuning.thrust_weight;
    if !wt.is_finite() || wt < T::zero() || wt > T::one() {
        return Err(SynthesisError::ThrustWeightOutOfRange);
    }
    // Surge + pitch.
    let (a1, b1) = surge_pitch_system(model, u_s);
    let a11: SMatrix<T, 4, 4> = top_left(&a1);
    let b11: SMatrix<T, 4, 2> = top_left(&b1);
    let k1 = place_surge_pitch(&a11, &b11, &tuning.surge_pitch_poles)?;
    let a11c = a11 - b11 * k1;
    let rhs = SVector::<T, 4>::new(T::zero(), T::zero(), T::zero(), -T::one());
    let h_a = solve(&a11c.transpose(), &rhs).map_err(|e| solve_error(e, "surge_pitch"))?;
    let h1_raw = SVector::<T, 5>::new(T::zero(), h_a.y, h_a.z, h_a.w, T::one());
    let h1 = h1_raw / h1_raw.norm();
    let mut k1bar = SMatrix::<T, 2, 5>::zeros();
    k1bar.fixed_view_mut::<2, 4>(0, 0).copy_from(&k1);
    let a1c = a1 - b1 * k1bar;
    let h1_a1c = a1c.transpose() * h1;
    let hb = b1.transpose() * h1; // (h1^T B1bar)^T
    let w = SMatrix::<T, 2, 2>::new(wt, T::zero(), T::zero(), T::one());
    let denom = hb.dot(&(w * hb));
    let scale = hb.norm() * hb.norm();
    if denom.abs() <= scale * convert(1e-9) || scale <= T::zero() || !denom.is_finite() {
        return Err(SynthesisError::SurfaceUnreachable("surge_pitch"));
    }
    let g1 = (w * hb) / denom;
    // Sliding-mode closed loop: u10 = g1 (-h1^T A1c x - k sigma) on top of -K1 x.
    let ks = tuning.k_sigma_pitch;
    if !(ks.is_finite() && ks > T::zero()) {
        return Err(SynthesisError::SlidingModeUnstable("k_sigma_pitch"));
    }
    let a_cl = a1c - b1 * g1 * (h1_a1c.transpose() + h1.transpose() * ks);
    if !hurwitz(&char_poly(&a_cl)) {
        return Err(SynthesisError::SlidingModeUnstable("surge_pitch"));
    }

    // Yaw.
    let (a2, b2) = yaw_system(model, u_s);
    let a22: SMatrix<T, 2, 2> = top_left(&a2);
    let b22 = SVector::<T, 2>::new(b2.x, b2.y);
    let k2 = place_yaw(&a22, &b22, &tuning.yaw_poles)?;
    let a22c = a22 - b22 * k2.transpose();
    let h_b = solve(
        &a22c.transpose(),
        &SVector::<T, 2>::new(T::zero(), -T::one()),
    )
    .map_err(|e| solve_error(e, "yaw"))?;
    let h2_raw = SVector::<T, 3>::new(h_b.x, h_b.y, T::one());
    let h2 = h2_raw / h2_raw.norm();
    let h2b = h2.dot(&b2);
    if h2b.abs() <= b2.norm() * convert(1e-9) || !h2b.is_finite() {
        return Err(SynthesisError::SurfaceUnreachable("yaw"));
    }
    let g2 = T::one() / h2b;

    let gains = SubsystemGains {
        k1,
        h1,
        h1_a1c,
        g1,
        k2,
        h2,
        g2,
    };
    let finite = gains.k1.iter().all(|x| x.is_finite())
        && gains.h1.iter().all(|x| x.is_finite())
        && gains.h1_a1c.iter().all(|x| x.is_finite())
        && gains.g1.iter().all(|x| x.is_finite())
        && gains.k2.iter().all(|x| x.is_finite())
        && gains.h2.iter().all(|x| x.is_finite())
        && gains.g2.is_finite();
    if !finite {
        return Err(SynthesisError::NonFinite("gains"));
    }
    Ok(gains)
}

/// Routh-Hurwitz test of the monic polynomial `s^n + c[n-1] s^(n-1) + ... + c[0]` (n <= 8):
/// true if every root has a negative real part.
pub fn hurwitz<T: RealField + Copy, const N: usize>(c: &[T; N]) -> bool {
    // Routh array rows, highest power first: row 0 = (1, c[N-2], c[N-4], ...),
    // row 1 = (c[N-1], c[N-3], ...).
    let coef = |k: usize| -> T {
        // coefficient of s^(N-k)
        if k == 0 {
            T::one()
        } else {
            N.checked_sub(k)
                .and_then(|i| c.get(i))
                .copied()
                .unwrap_or_else(T::zero)
        }
    };
    let mut r0 = [T::zero(); 5];
    let mut r1 = [T::zero(); 5];
    for (j, (a, b)) in r0.iter_mut().zip(r1.iter_mut()).enumerate() {
        *a = coef(2 * j);
        *b = coef(2 * j + 1);
    }
    // r1 holds row `idx` of the Routh array; the array has rows 0..=N.
    for idx in 1..=N {
        let (lead0, lead1) = (r0.first().copied(), r1.first().copied());
        let (Some(lead0), Some(lead1)) = (lead0, lead1) else {
            return false;
        };
        if lead0 <= T::zero() || lead1 <= T::zero() || !lead0.is_finite() || !lead1.is_finite() {
            return false;
        }
        if idx == N {
            return true;
        }
        let mut next = [T::zero(); 5];
        for (j, slot) in next.iter_mut().enumerate() {
            let a0 = r0.get(j + 1).copied().unwrap_or_else(T::zero);
            let a1 = r1.get(j + 1).copied().unwrap_or_else(T::zero);
            *slot = (lead1 * a0 - lead0 * a1) / lead1;
        }
        r0 = r1;
        r1 = next;
    }
    true
}
