//! Surge-force and pitch-torque sliding-mode controller, eqs. (28)-(33).
//!
//! `x1 = (int u, u, w, q, theta)`, `x1d = (int u_d, u_d, 0, q_d, theta_d)`,
//! `u1 = -K1 (x1 - x1d)[0..4] + u10` (eq. (29)) with
//! `u10 = g1 (-h1^T A1bar x1d - h1^T f1bar + h1^T x1d_dot - k_sigma1 sigma1)` (eq. (33),
//! `g1` the weighted pseudo-inverse from synthesis) and `sigma1 = h1^T (x1 - x1d)` (eq. (31)).
//! Deviations from the paper, each measured in the case study (docs/deviations.md):
//! - a surge feed-forward `T_ff = (u_d_dot - (A1 x1d)_u - f1_u) / B[u, T]` is added to the
//!   thrust (its effect on sigma1 is included in the bracket), so the drag is met by the
//!   model rather than by a wound-up integral;
//! - `x1d` carries the trim heave speed `w_d` that holds `theta_d` against the restoring
//!   moment (`ControlModel::pitch_trim`) instead of the paper's 0;
//! - `h1` carries no speed-integral component and the bracket compensates `h1^T A1c x1~`
//!   (see `gains::synthesis`).
//!
//! The first state is kept as the integral of the speed error `int (u - u_d)` (the paper's
//! difference of two integrals), with conditional-integration anti-windup: it does not
//! integrate while the thrust is saturated in the direction the error would push it.

use crate::gains::ScheduledGains;
use nalgebra::{SMatrix, SVector};

/// Controller state (cleared on arm and on recovery).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SurgePitchState {
    /// Integral of the speed error, m.
    pub speed_error_integral_m: f32,
}

/// Everything one step needs, already in the controller's frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurgePitchInput {
    /// Surge, heave speed (m/s), pitch rate (rad/s), pitch (rad).
    pub u: f32,
    /// Heave speed, m/s.
    pub w: f32,
    /// Pitch rate, rad/s.
    pub q: f32,
    /// Pitch, rad.
    pub theta: f32,
    /// Reference speed and its rate.
    pub u_d: f32,
    /// Reference speed rate, m/s^2.
    pub u_d_dot: f32,
    /// Pitch reference, rad.
    pub theta_d: f32,
    /// Pitch-rate reference, rad/s.
    pub q_d: f32,
    /// Pitch-acceleration reference, rad/s^2.
    pub q_d_dot: f32,
    /// Heave-speed reference (trim that holds theta_d), m/s.
    pub w_d: f32,
    /// Its rate, m/s^2.
    pub w_d_dot: f32,
    /// Model A1 rows/cols (u, w, q) at the scheduling speed.
    pub a1: SMatrix<f32, 3, 3>,
    /// f1 = rows (u, w, q) of the nonlinear term f, eq. (25).
    pub f1: SVector<f32, 3>,
    /// Thrust column of B1, rows (u, w, q).
    pub b1_thrust: SVector<f32, 3>,
    /// `B[u, T]` (= `b1_thrust[0]`, > 0): surge acceleration per newton.
    pub b_u_thrust: f32,
}

/// Output of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurgePitchOutput {
    /// Commanded `(T, delta_D)`: thrust in N, dive rudder in rad.
    pub tau: [f32; 2],
    /// Sliding surface sigma1.
    pub sigma: f32,
}

/// One controller step (eqs. (29), (31), (33)). Does not touch the state: the caller decides
/// whether the integral may advance (anti-windup) via [`SurgePitchState::integrate`].
pub fn step(
    gains: &ScheduledGains,
    k_sigma: f32,
    state: &SurgePitchState,
    i: &SurgePitchInput,
) -> SurgePitchOutput {
    let xbar = SVector::<f32, 5>::new(
        state.speed_error_integral_m,
        i.u - i.u_d,
        i.w - i.w_d,
        i.q - i.q_d,
        i.theta - i.theta_d,
    );
    let sigma = gains.h1.dot(&xbar);
    // A1bar x1d: the first and last columns of A1bar are zero, so int u_d and theta_d drop.
    let a_mid = i.a1 * SVector::<f32, 3>::new(i.u_d, i.w_d, i.q_d);
    let a1bar_x1d = SVector::<f32, 5>::new(i.u_d, a_mid.x, a_mid.y, a_mid.z, i.q_d);
    let f1bar = SVector::<f32, 5>::new(0.0, i.f1.x, i.f1.y, i.f1.z, 0.0);
    let x1d_dot = SVector::<f32, 5>::new(i.u_d, i.u_d_dot, i.w_d_dot, i.q_d_dot, i.q_d);
    // Surge feed-forward (deviation, module doc): the thrust that makes the model's surge row
    // follow u_d, so the speed integral only has to absorb model error.
    let t_ff = if i.b_u_thrust > 0.0 {
        (i.u_d_dot - a_mid.x - i.f1.x) / i.b_u_thrust
    } else {
        0.0
    };
    let b_ff = SVector::<f32, 5>::new(0.0, i.b1_thrust.x, i.b1_thrust.y, i.b1_thrust.z, 0.0);
    let bracket = -gains.h1.dot(&a1bar_x1d) - gains.h1.dot(&f1bar) + gains.h1.dot(&x1d_dot)
        - gains.h1_a1c.dot(&xbar)
        - gains.h1.dot(&b_ff) * t_ff
        - k_sigma * sigma;
    let u10 = gains.g1 * bracket;
    let fb = gains.k1 * xbar.fixed_rows::<4>(0);
    SurgePitchOutput {
        tau: [t_ff + u10.x - fb.x, u10.y - fb.y],
        sigma,
    }
}

impl SurgePitchState {
    /// Advances the speed-error integral unless `frozen`.
    pub fn integrate(&mut self, speed_error: f32, dt: f32, frozen: bool) {
        if !frozen && speed_error.is_finite() {
            let next = self.speed_error_integral_m + speed_error * dt;
            // Bound: 50 m of accumulated position lag is far beyond any sane mission.
            self.speed_error_integral_m = next.clamp(-50.0, 50.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_advances_only_when_not_frozen() {
        let mut s = SurgePitchState::default();
        s.integrate(-0.4, 0.1, false);
        assert!((s.speed_error_integral_m + 0.04).abs() < 1e-7);
        // Frozen (thrust saturated the way the error pushes): no change, whatever the error.
        for e in [-1.0, 0.0, 2.0] {
            let before = s;
            s.integrate(e, 0.1, true);
            assert_eq!(s, before);
        }
        s.integrate(0.2, 0.1, false);
        assert!((s.speed_error_integral_m + 0.02).abs() < 1e-7);
        // A non-finite error is skipped, not stored.
        s.integrate(f32::NAN, 0.1, false);
        s.integrate(f32::INFINITY, 0.1, false);
        assert!((s.speed_error_integral_m + 0.02).abs() < 1e-7);
    }

    #[test]
    fn integral_is_bounded_at_fifty_metres() {
        let mut s = SurgePitchState::default();
        for _ in 0..10_000 {
            s.integrate(3.0, 0.1, false);
        }
        assert_eq!(s.speed_error_integral_m, 50.0);
        for _ in 0..20_000 {
            s.integrate(-3.0, 0.1, false);
        }
        assert_eq!(s.speed_error_integral_m, -50.0);
        // And it comes back off the bound at once.
        s.integrate(1.0, 0.1, false);
        assert!((s.speed_error_integral_m + 49.9).abs() < 1e-5);
    }
}
