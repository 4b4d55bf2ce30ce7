//! Motion through the water and over the ground: body/NED rotation and the ocean-current
//! estimate.
//!
//! The paper's model (eq. (25)) and the control model are written in the velocity relative to
//! the water `nu_r` (Fossen (2011) section 8.3: under an irrotational current the dynamics
//! depend on `nu_r` only), while the guidance's track-error rates are motion over the ground.
//! The two differ by the current `v_c` (NED): `v_ground = v_r + R^T v_c` in body axes. Feeding
//! the over-ground velocity into the dynamics makes the yaw surface fight the current (a
//! 0.2 m/s cross current drove the vehicle 370 m off the track; docs/deviations.md, item 11).
//!
//! # Design
//! - The sensor frame carries the over-ground body velocity (INS, DVL bottom track) and, when
//!   the navigation system has it, the water-relative one (DVL water track).
//! - With the water track: the controller uses it as it is, and the current is measured as
//!   `v_c = R (v_ground - v_water)` and low-pass filtered with time constant
//!   [`CURRENT_FILTER_TIME_S`] (the first measurement initialises the filter).
//! - Without it (lost or never present): the controller uses `v_ground - R^T v_c_hat` with the
//!   last estimate held, and with no estimate yet that is the over-ground velocity (the
//!   paper's no-current assumption).
//! - A water-track value that is non-finite or out of range is treated as absent: a glitching
//!   DVL water track must not failsafe a vehicle that still has its over-ground velocity.

use crate::math::{clamp, sin_cos};

/// Time constant of the current estimate's low-pass filter, s: currents change over minutes,
/// the DVL water track is noisy, and the estimate only bridges water-track outages.
pub const CURRENT_FILTER_TIME_S: f32 = 20.0;
/// Largest accepted water-track speed per axis, m/s (the same range as the over-ground
/// velocity's input validation).
pub const MAX_WATER_SPEED_MPS: f32 = 10.0;
/// Largest current the estimate can hold per NED axis, m/s.
pub const MAX_CURRENT_MPS: f32 = 5.0;

/// The rotation matrix `R(phi, theta, psi)` (zyx Euler, body to NED; Fossen (2011) eq. (2.18)),
/// built once per frame and applied both ways.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation {
    r: [[f32; 3]; 3],
}

impl Rotation {
    /// `R(phi, theta, psi)` from the Euler angles, rad.
    pub fn new(phi: f32, theta: f32, psi: f32) -> Self {
        let (sf, cf) = sin_cos(phi);
        let (st, ct) = sin_cos(theta);
        let (sp, cp) = sin_cos(psi);
        Self {
            r: [
                [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                [-st, ct * sf, ct * cf],
            ],
        }
    }

    /// `R v`: a body-frame vector in NED axes.
    pub fn body_to_ned(&self, v: &[f32; 3]) -> [f32; 3] {
        let [x, y, z] = *v;
        self.r.map(|row| row[0] * x + row[1] * y + row[2] * z)
    }

    /// `R^T v`: a NED vector in body axes.
    pub fn ned_to_body(&self, v: &[f32; 3]) -> [f32; 3] {
        let r = &self.r;
        let [x, y, z] = *v;
        [
            r[0][0] * x + r[1][0] * y + r[2][0] * z,
            r[0][1] * x + r[1][1] * y + r[2][1] * z,
            r[0][2] * x + r[1][2] * y + r[2][2] * z,
        ]
    }
}

/// `R(phi, theta, psi) v`: a body-frame vector in NED axes (see [`Rotation`]).
pub fn body_to_ned(phi: f32, theta: f32, psi: f32, v: &[f32; 3]) -> [f32; 3] {
    Rotation::new(phi, theta, psi).body_to_ned(v)
}

/// `R(phi, theta, psi)^T v`: a NED vector in body axes (see [`Rotation`]).
pub fn ned_to_body(phi: f32, theta: f32, psi: f32, v: &[f32; 3]) -> [f32; 3] {
    Rotation::new(phi, theta, psi).ned_to_body(v)
}

/// A water-track velocity the controller may use: present, finite and within
/// [`MAX_WATER_SPEED_MPS`] on every axis; anything else is `None` (module docs).
pub fn usable_water_velocity(v: Option<[f32; 3]>) -> Option<[f32; 3]> {
    v.filter(|v| {
        v.iter()
            .all(|x| x.is_finite() && x.abs() <= MAX_WATER_SPEED_MPS)
    })
}

/// The low-pass filtered ocean-current estimate, NED, m/s (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurrentEstimate {
    current_ned_mps: Option<[f32; 3]>,
}

impl CurrentEstimate {
    /// The estimate, NED m/s; `None` until the first water-track measurement.
    pub fn current_ned_mps(&self) -> Option<[f32; 3]> {
        self.current_ned_mps
    }

    /// Updates the estimate from one frame and returns the body velocity relative to the
    /// water for the controller. `rotation` is the frame's attitude; `ground_body_mps` the
    /// over-ground body velocity (validated, finite); `water_body_mps` the water track (pass
    /// it through [`usable_water_velocity`]); `dt` the time since the last update, s (> 0).
    pub fn update(
        &mut self,
        rotation: &Rotation,
        ground_body_mps: &[f32; 3],
        water_body_mps: Option<[f32; 3]>,
        dt: f32,
    ) -> [f32; 3] {
        match water_body_mps {
            Some(water) => {
                let diff = [
                    ground_body_mps[0] - water[0],
                    ground_body_mps[1] - water[1],
                    ground_body_mps[2] - water[2],
                ];
                let measured = rotation.body_to_ned(&diff);
                // Exact discretisation of a first-order lag would be 1 - exp(-dt/T); dt/(T+dt)
                // is its stable (for every dt >= 0) first-order Pade form.
                let alpha = clamp(dt / (CURRENT_FILTER_TIME_S + dt), 0.0, 1.0);
                let next = match self.current_ned_mps {
                    None => measured,
                    Some(c) => [
                        c[0] + alpha * (measured[0] - c[0]),
                        c[1] + alpha * (measured[1] - c[1]),
                        c[2] + alpha * (measured[2] - c[2]),
                    ],
                };
                self.current_ned_mps =
                    Some(next.map(|x| clamp(x, -MAX_CURRENT_MPS, MAX_CURRENT_MPS)));
                water
            }
            None => match self.current_ned_mps {
                None => *ground_body_mps,
                Some(c) => {
                    let c_body = rotation.ned_to_body(&c);
                    [
                        ground_body_mps[0] - c_body[0],
                        ground_body_mps[1] - c_body[1],
                        ground_body_mps[2] - c_body[2],
                    ]
                }
            },
        }
    }
}
