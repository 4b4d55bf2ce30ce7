//! Yaw-torque sliding-mode controller, eqs. (34)-(35).
//!
//! `x2 = (v, r, psi)`, `x2d = (0, r_d, psi_d)`, `u2 = -k2bar^T (x2 - x2d) + u20`,
//! `u20 = g2 (-h2^T A2bar x2d - h2^T f2bar + h2^T x2d_dot - k_sigma2 sigma2)`,
//! `sigma2 = h2^T (x2 - x2d)`. `f2bar = (f_v, f_r, (1 - cos theta)/cos theta r)`
//! (docs/deviations.md, item 2: the paper prints f1 in the second row). The heading error is
//! wrapped to (-pi, pi].

use crate::gains::ScheduledGains;
use crate::math::{cos, wrap_pi};
use nalgebra::{SMatrix, SVector};

/// Everything one step needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawInput {
    /// Sway speed, m/s.
    pub v: f32,
    /// Yaw rate, rad/s.
    pub r: f32,
    /// Yaw, rad.
    pub psi: f32,
    /// Pitch, rad (for the psi_dot = r / cos theta term).
    pub theta: f32,
    /// Yaw reference, rad.
    pub psi_d: f32,
    /// Yaw-reference rate psi_d_dot, rad/s.
    pub psi_d_dot: f32,
    /// Yaw-rate reference r_d, rad/s (eq. (13)).
    pub r_d: f32,
    /// Its rate r_d_dot, rad/s^2.
    pub r_d_dot: f32,
    /// Model A2 rows/cols (v, r) at the scheduling speed.
    pub a2: SMatrix<f32, 2, 2>,
    /// f2 = rows (v, r) of the nonlinear term f, eq. (25).
    pub f2: SVector<f32, 2>,
}

/// Output of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawOutput {
    /// Commanded delta_S, rad.
    pub tau: f32,
    /// Sliding surface sigma2.
    pub sigma: f32,
}

/// One controller step, eqs. (34)-(35).
pub fn step(gains: &ScheduledGains, k_sigma: f32, i: &YawInput) -> YawOutput {
    let xbar = SVector::<f32, 3>::new(i.v, i.r - i.r_d, wrap_pi(i.psi - i.psi_d));
    let sigma = gains.h2.dot(&xbar);
    let a_mid = i.a2 * SVector::<f32, 2>::new(0.0, i.r_d);
    let a2bar_x2d = SVector::<f32, 3>::new(a_mid.x, a_mid.y, i.r_d);
    let cos_t = cos(i.theta).max(0.1);
    let f2bar = SVector::<f32, 3>::new(i.f2.x, i.f2.y, (1.0 - cos_t) / cos_t * i.r);
    let x2d_dot = SVector::<f32, 3>::new(0.0, i.r_d_dot, i.psi_d_dot);
    let bracket =
        -gains.h2.dot(&a2bar_x2d) - gains.h2.dot(&f2bar) + gains.h2.dot(&x2d_dot) - k_sigma * sigma;
    let fb = gains.k2.dot(&SVector::<f32, 2>::new(xbar.x, xbar.y));
    YawOutput {
        tau: gains.g2 * bracket - fb,
        sigma,
    }
}
