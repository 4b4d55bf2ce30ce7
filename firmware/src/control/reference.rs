//! Reference model: smooth references and the derivatives the controllers need.
//!
//! The paper (section VI) low-pass filters the LOS references "to generate smooth
//! derivatives" without giving the filter. Choice: a critically damped second-order filter
//! with rate feed-forward, `x_ddot = w^2 (r - x) + 2 w (r_dot - x_dot)`, where `r` is the LOS
//! angle and `r_dot` its analytic rate, eqs. (12)-(13). With the feed-forward the filter adds
//! no steady lag on a ramp, yet `x_ddot` (needed for `q_d_dot`, `r_d_dot`) is bounded. The
//! rate and acceleration are limited (`rate_max`, `accel_max`) so the reference never asks for
//! more than the fins can give at the current speed. Integration: semi-implicit Euler at the
//! loop rate (stable for `w dt < 1`, checked at synthesis).

use crate::math::{clamp, wrap_pi};

/// Filter settings of an [`AngleReference`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleReferenceConfig {
    /// Natural frequency w, rad/s (`w dt < 1`).
    pub omega_radps: f32,
    /// Rate limit, rad/s.
    pub rate_max_radps: f32,
    /// Acceleration limit, rad/s^2.
    pub accel_max_radps2: f32,
    /// Treat the angle as periodic (yaw): the error is wrapped to (-pi, pi].
    pub wrap: bool,
}

/// Filter settings of a [`SpeedReference`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedReferenceConfig {
    /// Natural frequency w, rad/s.
    pub omega_radps: f32,
    /// Acceleration limit, m/s^2.
    pub accel_max_mps2: f32,
}

/// Second-order angle reference with rate and acceleration limits; angles may wrap.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AngleReference {
    /// Reference angle, rad.
    pub angle: f32,
    /// Its rate, rad/s.
    pub rate: f32,
    /// Its acceleration, rad/s^2.
    pub accel: f32,
}

impl AngleReference {
    /// Restarts at `angle` with rate `rate` (e.g. the measured attitude and body rate).
    pub fn reset(&mut self, angle: f32, rate: f32) {
        *self = Self {
            angle,
            rate,
            accel: 0.0,
        };
    }

    /// One step of `dt` s toward command `cmd` (with command rate `cmd_rate`).
    pub fn step(&mut self, cmd: f32, cmd_rate: f32, c: &AngleReferenceConfig, dt: f32) {
        let (omega, rate_max, accel_max, wrap) =
            (c.omega_radps, c.rate_max_radps, c.accel_max_radps2, c.wrap);
        let err = if wrap {
            wrap_pi(cmd - self.angle)
        } else {
            cmd - self.angle
        };
        let acc = omega * omega * err + 2.0 * omega * (cmd_rate - self.rate);
        let acc = clamp(acc, -accel_max, accel_max);
        let rate = clamp(self.rate + acc * dt, -rate_max, rate_max);
        let accel = (rate - self.rate) / dt;
        let angle = self.angle + rate * dt;
        self.angle = if wrap { wrap_pi(angle) } else { angle };
        self.rate = rate;
        self.accel = if accel.is_finite() { accel } else { 0.0 };
    }
}

/// Second-order surge-speed reference, plus the integral of the reference speed used by the
/// surge integral action of `x1d` (section V-A).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpeedReference {
    /// Reference speed u_d, m/s.
    pub speed: f32,
    /// Its rate u_d_dot, m/s^2.
    pub accel: f32,
}

impl SpeedReference {
    /// Restarts at `speed` with zero acceleration.
    pub fn reset(&mut self, speed: f32) {
        *self = Self { speed, accel: 0.0 };
    }

    /// One step of `dt` s toward `cmd`.
    pub fn step(&mut self, cmd: f32, c: &SpeedReferenceConfig, dt: f32) {
        let (omega, accel_max) = (c.omega_radps, c.accel_max_mps2);
        // Critically damped: states (speed, accel); jerk = w^2 (cmd - speed) - 2 w accel.
        let jerk = omega * omega * (cmd - self.speed) - 2.0 * omega * self.accel;
        let accel = clamp(self.accel + jerk * dt, -accel_max, accel_max);
        self.speed += accel * dt;
        self.accel = accel;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(omega: f32, rate_max: f32, accel_max: f32, wrap: bool) -> AngleReferenceConfig {
        AngleReferenceConfig {
            omega_radps: omega,
            rate_max_radps: rate_max,
            accel_max_radps2: accel_max,
            wrap,
        }
    }

    #[test]
    fn angle_reference_converges_without_overshoot_and_respects_limits() {
        let mut r = AngleReference::default();
        let mut max = 0.0f32;
        for _ in 0..2000 {
            r.step(1.0, 0.0, &cfg(0.5, 0.2, 0.1, false), 0.1);
            max = max.max(r.angle);
            assert!(r.rate.abs() <= 0.2 + 1e-6 && r.accel.abs() <= 0.1 + 1e-4);
        }
        assert!((r.angle - 1.0).abs() < 1e-3);
        assert!(max < 1.0 + 0.02, "overshoot {max}");
    }

    #[test]
    fn yaw_reference_takes_the_short_way_across_pi() {
        let mut r = AngleReference::default();
        r.reset(3.0, 0.0);
        for _ in 0..3000 {
            r.step(-3.0, 0.0, &cfg(0.5, 0.3, 0.2, true), 0.1);
        }
        // -3.0 is 0.283 rad away across +-pi; the reference must arrive there.
        assert!(wrap_pi(r.angle + 3.0).abs() < 1e-3, "{}", r.angle);
    }

    #[test]
    fn ramp_is_tracked_without_lag_thanks_to_rate_feedforward() {
        let mut r = AngleReference::default();
        let dt = 0.05;
        for k in 0..4000 {
            let t = k as f32 * dt;
            r.step(0.01 * t, 0.01, &cfg(0.5, 1.0, 1.0, false), dt);
        }
        let t_end = 4000.0 * dt;
        assert!((r.angle - 0.01 * (t_end - dt)).abs() < 2e-3);
        assert!((r.rate - 0.01).abs() < 1e-4);
    }

    #[test]
    fn speed_reference_reaches_a_step_with_bounded_accel() {
        let mut s = SpeedReference::default();
        for _ in 0..1000 {
            s.step(
                1.25,
                &SpeedReferenceConfig {
                    omega_radps: 0.3,
                    accel_max_mps2: 0.05,
                },
                0.1,
            );
            assert!(s.accel.abs() <= 0.05 + 1e-6);
        }
        assert!((s.speed - 1.25).abs() < 1e-3);
    }
}
