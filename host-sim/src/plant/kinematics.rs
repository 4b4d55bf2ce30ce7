//! Euler-angle (zyx) kinematics, Fossen (2011) section 2.2:
//! `eta_dot = J(eta) nu`, `eta = (north, east, down, phi, theta, psi)`,
//! `nu = (u, v, w, p, q, r)` in the body frame (x fwd, y stbd, z down).
//!
//! # Design
//! The Euler-angle rate matrix T(Theta) is singular at theta = +-90 deg; the plant reports
//! that as an error instead of integrating through it (an AUV with BG restoring never gets
//! there in normal operation, and a quaternion state would hide a loss of control that the
//! tests should see).
#![warn(missing_docs)]

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Sines and cosines of the Euler angles, computed once per derivative evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerTrig {
    /// sin(phi).
    pub sphi: f64,
    /// cos(phi).
    pub cphi: f64,
    /// sin(theta).
    pub sth: f64,
    /// cos(theta).
    pub cth: f64,
    /// sin(psi).
    pub spsi: f64,
    /// cos(psi).
    pub cpsi: f64,
}

impl EulerTrig {
    /// From roll phi, pitch theta, yaw psi in radians.
    pub fn new(phi: f64, theta: f64, psi: f64) -> Self {
        let (sphi, cphi) = phi.sin_cos();
        let (sth, cth) = theta.sin_cos();
        let (spsi, cpsi) = psi.sin_cos();
        Self {
            sphi,
            cphi,
            sth,
            cth,
            spsi,
            cpsi,
        }
    }

    /// From the attitude part `eta[3..6]` of a pose.
    pub fn from_eta(eta: &Vector6<f64>) -> Self {
        Self::new(eta[3], eta[4], eta[5])
    }

    /// Rotation body -> NED, `R = Rz(psi) Ry(theta) Rx(phi)`, Fossen (2011) eq. (2.18).
    #[rustfmt::skip]
    pub fn rotation(&self) -> Matrix3<f64> {
        let Self { sphi, cphi, sth, cth, spsi, cpsi } = *self;
        Matrix3::new(
            cpsi * cth, -spsi * cphi + cpsi * sth * sphi,  spsi * sphi + cpsi * cphi * sth,
            spsi * cth,  cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,
            -sth,        cth * sphi,                        cth * cphi,
        )
    }

    /// Euler-angle rate matrix T(Theta), `Theta_dot = T omega`, Fossen (2011) eq. (2.28).
    /// Singular (entries +-inf or huge) at cos(theta) = 0.
    #[rustfmt::skip]
    pub fn euler_rate(&self) -> Matrix3<f64> {
        let Self { sphi, cphi, sth, cth, .. } = *self;
        let tth = sth / cth;
        Matrix3::new(
            1.0, sphi * tth,  cphi * tth,
            0.0, cphi,       -sphi,
            0.0, sphi / cth,  cphi / cth,
        )
    }
}

/// Rotation body -> NED for roll, pitch, yaw in radians, Fossen (2011) eq. (2.18).
pub fn rotation_body_to_ned(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    EulerTrig::new(phi, theta, psi).rotation()
}

/// The 6x6 kinematic transformation `J(eta) = diag(R(Theta), T(Theta))`, Fossen (2011)
/// eq. (2.40).
pub fn j_matrix(eta: &Vector6<f64>) -> Matrix6<f64> {
    let t = EulerTrig::from_eta(eta);
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&t.rotation());
    j.fixed_view_mut::<3, 3>(3, 3).copy_from(&t.euler_rate());
    j
}

/// `eta_dot = J(eta) nu` without forming J, Fossen (2011) eq. (2.40); `nu` is the
/// ground-relative body velocity.
pub fn eta_dot(trig: &EulerTrig, nu: &Vector6<f64>) -> Vector6<f64> {
    let p = trig.rotation() * nu.fixed_rows::<3>(0);
    let a = trig.euler_rate() * nu.fixed_rows::<3>(3);
    Vector6::new(p[0], p[1], p[2], a[0], a[1], a[2])
}

/// Skew-symmetric cross-product matrix, `S(a) b = a x b`, Fossen (2011) section 2.2.1.
#[rustfmt::skip]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        0.0, -a[2], a[1],
        a[2], 0.0, -a[0],
        -a[1], a[0], 0.0,
    )
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = a.rem_euclid(TAU); // [0, 2 pi)
    if w > PI {
        w - TAU
    } else {
        w
    }
}
