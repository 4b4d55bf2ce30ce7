//! Line-of-Sight guidance, eqs. (8)-(13), with an optional integral term for currents.

use crate::math::{atan, cos};

/// LOS angles relative to the leg frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LosAngles {
    /// theta_LOS = atan(z / Delta_z), eq. (8), rad (before the pitch-reference limit).
    pub pitch_rad: f32,
    /// psi_LOS = atan(-y / Delta_y), eq. (9), rad.
    pub yaw_rad: f32,
}

/// Eqs. (8)-(9): LOS angles from the cross-track errors and the look-ahead distances.
/// `y_eff` may include an integral-LOS offset.
pub fn los_angles(y_m: f32, z_m: f32, lookahead_y_m: f32, lookahead_z_m: f32) -> LosAngles {
    LosAngles {
        pitch_rad: atan(z_m / lookahead_z_m),
        yaw_rad: atan(-y_m / lookahead_y_m),
    }
}

/// Eqs. (12)-(13): `theta_LOS_dot = Delta z_dot / (Delta^2 + z^2)` and
/// `psi_LOS_dot = -Delta y_dot / (Delta^2 + y^2)`; returns `(theta_LOS_dot, psi_LOS_dot)` in
/// rad/s. (The paper's eq. (13) writes `r_d = cos(theta) psi_LOS_dot` with the sign of y_dot
/// absorbed; the derivative of atan(-y/Delta) carries a minus sign.)
pub fn los_rates(
    y_m: f32,
    z_m: f32,
    y_rate_mps: f32,
    z_rate_mps: f32,
    lookahead_y_m: f32,
    lookahead_z_m: f32,
) -> (f32, f32) {
    let dz = lookahead_z_m;
    let dy = lookahead_y_m;
    let theta_dot = dz * z_rate_mps / (dz * dz + z_m * z_m);
    let psi_dot = -dy * y_rate_mps / (dy * dy + y_m * y_m);
    (theta_dot, psi_dot)
}

/// Yaw-rate reference of eq. (13): `r_d = cos(theta) psi_d_dot`.
pub fn yaw_rate_reference(psi_dot: f32, theta: f32) -> f32 {
    cos(theta) * psi_dot
}

/// Integral LOS (Børhaug, Pavlov & Pettersen 2008 form): `y_eff = y + sigma_y int`, with
/// `int_dot = Delta y / ((y + sigma int)^2 + Delta^2)`, bounded and reset outside a corridor.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IntegralLos {
    /// Integral state, m.
    pub state_m: f32,
}

impl IntegralLos {
    /// Largest magnitude of the integral offset, m.
    pub const LIMIT_M: f32 = 20.0;
    /// Outside |y| > this the integral is reset (it only makes sense near the path), m.
    pub const CORRIDOR_M: f32 = 15.0;

    /// Advances the integral by `dt_s` with gain `gain` and returns the effective error.
    pub fn update(&mut self, y_m: f32, lookahead_m: f32, gain: f32, dt_s: f32) -> f32 {
        self.update_held(y_m, lookahead_m, gain, dt_s, false)
    }

    /// As [`IntegralLos::update`], but with `hold` the integral keeps its value (anti-windup
    /// while the command it feeds is at a limit); bound and corridor reset still apply.
    pub fn update_held(
        &mut self,
        y_m: f32,
        lookahead_m: f32,
        gain: f32,
        dt_s: f32,
        hold: bool,
    ) -> f32 {
        if gain.is_nan() || gain <= 0.0 || !y_m.is_finite() {
            self.state_m = 0.0;
            return y_m;
        }
        if y_m.abs() > Self::CORRIDOR_M {
            self.state_m = 0.0;
            return y_m;
        }
        let y_eff = y_m + gain * self.state_m;
        let rate = lookahead_m * y_m / (y_eff * y_eff + lookahead_m * lookahead_m);
        let next = if hold {
            self.state_m
        } else {
            self.state_m + rate * dt_s
        };
        let lim = Self::LIMIT_M / gain;
        self.state_m = if next.is_finite() {
            next.max(-lim).min(lim)
        } else {
            0.0
        };
        y_m + gain * self.state_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn los_rates_match_finite_differences_of_los_angles() {
        // Straight-line motion y(t) = y0 + vy t, z(t) = z0 + vz t; compare analytic rates
        // with central differences of the LOS angles, in f64 and against the f32 code.
        for &(y0, z0, vy, vz, d) in &[
            (50.0f64, 30.0, -1.0, -0.6, 20.0),
            (-3.0, 0.5, 0.2, 0.1, 10.0),
            (200.0, -150.0, -1.5, 1.0, 35.0),
        ] {
            let h = 1e-4;
            let th = |t: f64| ((z0 + vz * t) / d).atan();
            let ps = |t: f64| (-(y0 + vy * t) / d).atan();
            let fd_theta = (th(h) - th(-h)) / (2.0 * h);
            let fd_psi = (ps(h) - ps(-h)) / (2.0 * h);
            let (at, ap) = los_rates(
                y0 as f32, z0 as f32, vy as f32, vz as f32, d as f32, d as f32,
            );
            assert!((f64::from(at) - fd_theta).abs() < 1e-5 * (1.0 + fd_theta.abs()));
            assert!((f64::from(ap) - fd_psi).abs() < 1e-5 * (1.0 + fd_psi.abs()));
            let a = los_angles(y0 as f32, z0 as f32, d as f32, d as f32);
            assert!((f64::from(a.pitch_rad) - th(0.0)).abs() < 1e-6);
            assert!((f64::from(a.yaw_rad) - ps(0.0)).abs() < 1e-6);
        }
    }

    #[test]
    fn los_steers_toward_the_path() {
        // Right of the path (y > 0): turn left (psi < 0). Below (z > 0): pitch up (theta > 0).
        let a = los_angles(50.0, 30.0, 20.0, 20.0);
        assert!(a.yaw_rad < 0.0 && a.pitch_rad > 0.0);
        assert!((a.pitch_rad - (1.5f32).atan()).abs() < 1e-6);
        // On the path both are zero; far away they approach +-90 deg but never reach it.
        assert_eq!(los_angles(0.0, 0.0, 20.0, 20.0), LosAngles::default());
        let far = los_angles(1e9, 1e9, 20.0, 20.0);
        assert!(far.yaw_rad > -core::f32::consts::FRAC_PI_2 - 1e-6);
    }

    #[test]
    fn integral_los_is_bounded_and_resets_outside_corridor() {
        let mut i = IntegralLos::default();
        for _ in 0..100_000 {
            i.update(2.0, 20.0, 0.05, 0.1);
        }
        assert!((i.state_m * 0.05 - IntegralLos::LIMIT_M).abs() < 1e-3);
        i.update(100.0, 20.0, 0.05, 0.1);
        assert_eq!(i.state_m, 0.0);
    }
}
