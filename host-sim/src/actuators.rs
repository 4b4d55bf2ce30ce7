//! Actuator dynamics: propeller speed with a first-order lag and the RPM limit, rudders with
//! the deflection limit and slew rate (Børhaug & Pettersen (2005) section VI: +-230 RPM,
//! +-20 deg, +-10 deg/s).
//!
//! # Design
//! - A demand is accepted once per control period ([`Actuators::set_demand`]): non-finite
//!   values become neutral (0 RPM, 0 rad) and are counted per channel, finite values are
//!   clamped to the limits. The simulator never propagates NaN into the plant.
//! - [`Actuators::advance`] integrates one plant sub-step exactly: the propeller lag
//!   `n_dot = (n_c - n) / T_n` by its exponential solution, the rudder slew as a move of at
//!   most `rate * dt` towards the clamped demand. Within a sub-step the plant interpolates the
//!   positions linearly (exact for a slewing rudder).
//! - Thrust is quasi-static, `T = K_n n |n|` (params.rs, `thrust_per_rpm2`), acting along
//!   body x at the centre of buoyancy.
#![warn(missing_docs)]

use firmware::model::VehicleParams;

/// What the autopilot asks for (one control period), SI units, f64.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorDemand {
    /// Propeller speed, RPM (+ ahead).
    pub rpm: f64,
    /// Dive rudder (stern plane) delta_D, rad (+ trailing edge down: nose-down moment).
    pub dive_rudder_rad: f64,
    /// Steering rudder delta_S, rad (+ trailing edge to port: +Y force, nose to port).
    pub steering_rudder_rad: f64,
}

impl From<&protocol::ActuatorCommand> for ActuatorDemand {
    fn from(c: &protocol::ActuatorCommand) -> Self {
        Self {
            rpm: f64::from(c.rpm),
            dive_rudder_rad: f64::from(c.dive_rudder_rad),
            steering_rudder_rad: f64::from(c.steering_rudder_rad),
        }
    }
}

/// Where the actuators actually are (same units and signs as [`ActuatorDemand`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorPosition {
    /// Propeller speed, RPM.
    pub rpm: f64,
    /// Dive rudder delta_D, rad.
    pub dive_rudder_rad: f64,
    /// Steering rudder delta_S, rad.
    pub steering_rudder_rad: f64,
}

impl ActuatorPosition {
    /// Linear interpolation `self + s (other - self)`, `s` in [0, 1].
    pub fn lerp(&self, other: &Self, s: f64) -> Self {
        Self {
            rpm: self.rpm + s * (other.rpm - self.rpm),
            dive_rudder_rad: self.dive_rudder_rad
                + s * (other.dive_rudder_rad - self.dive_rudder_rad),
            steering_rudder_rad: self.steering_rudder_rad
                + s * (other.steering_rudder_rad - self.steering_rudder_rad),
        }
    }
}

/// Actuator limits and constants (f64 copies of the vehicle parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLimits {
    /// Propeller speed limit, RPM (> 0).
    pub rpm_max: f64,
    /// Propeller first-order time constant, s (> 0).
    pub propeller_time_constant_s: f64,
    /// Rudder deflection limit, rad (> 0).
    pub rudder_max_rad: f64,
    /// Rudder slew-rate limit, rad/s (> 0).
    pub rudder_rate_max_radps: f64,
}

impl ActuatorLimits {
    /// From (validated) vehicle parameters.
    pub fn from_params(p: &VehicleParams) -> Self {
        let a = &p.actuation;
        Self {
            rpm_max: f64::from(a.rpm_max),
            propeller_time_constant_s: f64::from(a.propeller_time_constant_s),
            rudder_max_rad: f64::from(a.rudder_max_rad),
            rudder_rate_max_radps: f64::from(a.rudder_rate_max_radps),
        }
    }
}

/// Counts of non-finite demand values replaced by neutral, per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NonFiniteCounts {
    /// Propeller demands.
    pub rpm: u64,
    /// Dive rudder demands.
    pub dive_rudder: u64,
    /// Steering rudder demands.
    pub steering_rudder: u64,
}

impl NonFiniteCounts {
    /// Sum over the channels.
    pub fn total(&self) -> u64 {
        self.rpm + self.dive_rudder + self.steering_rudder
    }
}

/// The actuator states and the demand they are moving towards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuators {
    limits: ActuatorLimits,
    position: ActuatorPosition,
    /// The accepted (sanitised, clamped) demand.
    target: ActuatorPosition,
    non_finite: NonFiniteCounts,
}

/// Non-finite -> 0 (counted), else clamp to +-limit.
fn sanitise(v: f64, limit: f64, count: &mut u64) -> f64 {
    if v.is_finite() {
        v.clamp(-limit, limit)
    } else {
        *count += 1;
        0.0
    }
}

impl Actuators {
    /// Actuators at rest (propeller stopped, rudders neutral), neutral demand.
    pub fn new(limits: ActuatorLimits) -> Self {
        Self {
            limits,
            position: ActuatorPosition::default(),
            target: ActuatorPosition::default(),
            non_finite: NonFiniteCounts::default(),
        }
    }

    /// The limits in use.
    pub fn limits(&self) -> &ActuatorLimits {
        &self.limits
    }

    /// Current actuator positions.
    pub fn position(&self) -> ActuatorPosition {
        self.position
    }

    /// The accepted demand (after the NaN guard and clamping).
    pub fn target(&self) -> ActuatorPosition {
        self.target
    }

    /// Non-finite demand values seen so far.
    pub fn non_finite_counts(&self) -> NonFiniteCounts {
        self.non_finite
    }

    /// Sets the positions directly (initial conditions, e.g. a vehicle already cruising);
    /// values are sanitised like a demand but not counted, and the target is set to match.
    pub fn set_position(&mut self, p: ActuatorPosition) {
        let l = self.limits;
        let mut ignored = 0;
        self.position = ActuatorPosition {
            rpm: sanitise(p.rpm, l.rpm_max, &mut ignored),
            dive_rudder_rad: sanitise(p.dive_rudder_rad, l.rudder_max_rad, &mut ignored),
            steering_rudder_rad: sanitise(p.steering_rudder_rad, l.rudder_max_rad, &mut ignored),
        };
        self.target = self.position;
    }

    /// Accepts a demand for the coming control period: non-finite values become neutral and
    /// are counted, the rest are clamped to the limits.
    pub fn set_demand(&mut self, d: &ActuatorDemand) {
        let l = self.limits;
        let c = &mut self.non_finite;
        self.target = ActuatorPosition {
            rpm: sanitise(d.rpm, l.rpm_max, &mut c.rpm),
            dive_rudder_rad: sanitise(d.dive_rudder_rad, l.rudder_max_rad, &mut c.dive_rudder),
            steering_rudder_rad: sanitise(
                d.steering_rudder_rad,
                l.rudder_max_rad,
                &mut c.steering_rudder,
            ),
        };
    }

    /// Advances the actuator states by `dt_s` towards the accepted demand (exact solution of
    /// the lag and the slew limit) and returns the new positions.
    pub fn advance(&mut self, dt_s: f64) -> ActuatorPosition {
        let l = self.limits;
        let decay = (-dt_s / l.propeller_time_constant_s).exp();
        let max_move = l.rudder_rate_max_radps * dt_s;
        let slew = |from: f64, to: f64| from + (to - from).clamp(-max_move, max_move);
        self.position = ActuatorPosition {
            // n(t + dt) = n_c + (n - n_c) exp(-dt / T_n): exact first-order lag.
            rpm: self.target.rpm + (self.position.rpm - self.target.rpm) * decay,
            dive_rudder_rad: slew(self.position.dive_rudder_rad, self.target.dive_rudder_rad),
            steering_rudder_rad: slew(
                self.position.steering_rudder_rad,
                self.target.steering_rudder_rad,
            ),
        };
        self.position
    }
}

/// Quasi-static propeller thrust `T = K_n n |n|`, N (params.rs `thrust_per_rpm2`).
pub fn thrust_n(thrust_per_rpm2: f64, rpm: f64) -> f64 {
    thrust_per_rpm2 * rpm * rpm.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> ActuatorLimits {
        ActuatorLimits {
            rpm_max: 230.0,
            propeller_time_constant_s: 1.0,
            rudder_max_rad: 20f64.to_radians(),
            rudder_rate_max_radps: 10f64.to_radians(),
        }
    }

    #[test]
    fn rudder_slews_at_the_rate_limit_and_stops_at_the_deflection_limit() {
        let mut a = Actuators::new(limits());
        a.set_demand(&ActuatorDemand {
            rpm: 0.0,
            dive_rudder_rad: 1.0, // beyond 20 deg
            steering_rudder_rad: -0.05,
        });
        let dt = 0.01;
        let mut t = 0.0;
        while t < 1.0 - 1e-12 {
            a.advance(dt);
            t += dt;
        }
        // After 1 s: 10 deg on the dive rudder (still slewing), steering has arrived.
        assert!((a.position().dive_rudder_rad - 10f64.to_radians()).abs() < 1e-12);
        assert!((a.position().steering_rudder_rad + 0.05).abs() < 1e-15);
        for _ in 0..300 {
            a.advance(dt);
        }
        assert!((a.position().dive_rudder_rad - 20f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn propeller_lag_matches_the_exponential_and_respects_the_limit() {
        let mut a = Actuators::new(limits());
        a.set_demand(&ActuatorDemand {
            rpm: 1000.0,
            ..Default::default()
        });
        // 37 steps of irregular sizes summing to 1.3 s: exact solution is step-size free.
        let mut t = 0.0;
        for k in 0..37 {
            let dt = if k % 2 == 0 {
                0.02
            } else {
                0.05222222222222222
            };
            a.advance(dt);
            t += dt;
        }
        let expected = 230.0 * (1.0 - (-t / 1.0f64).exp());
        assert!(
            (a.position().rpm - expected).abs() < 1e-9,
            "{} vs {expected}",
            a.position().rpm
        );
        for _ in 0..2000 {
            a.advance(0.1);
        }
        assert!(a.position().rpm <= 230.0 && a.position().rpm > 229.999);
    }

    #[test]
    fn non_finite_demands_are_neutral_and_counted() {
        let mut a = Actuators::new(limits());
        a.set_position(ActuatorPosition {
            rpm: 150.0,
            dive_rudder_rad: 0.1,
            steering_rudder_rad: 0.1,
        });
        a.set_demand(&ActuatorDemand {
            rpm: f64::NAN,
            dive_rudder_rad: f64::INFINITY,
            steering_rudder_rad: 0.05,
        });
        assert_eq!(
            a.target(),
            ActuatorPosition {
                rpm: 0.0,
                dive_rudder_rad: 0.0,
                steering_rudder_rad: 0.05
            }
        );
        a.set_demand(&ActuatorDemand {
            rpm: f64::NAN,
            ..Default::default()
        });
        let c = a.non_finite_counts();
        assert_eq!(
            (c.rpm, c.dive_rudder, c.steering_rudder, c.total()),
            (2, 1, 0, 3)
        );
        for _ in 0..100 {
            let p = a.advance(0.05);
            assert!(p.rpm.is_finite() && p.dive_rudder_rad.is_finite());
        }
        assert!(a.position().rpm.abs() < 150.0 * (-5.0f64).exp() + 1e-9);
    }

    #[test]
    fn thrust_is_odd_in_rpm() {
        assert_eq!(thrust_n(3.341e-3, 230.0), -thrust_n(3.341e-3, -230.0));
        assert!((thrust_n(3.341e-3, 230.0) - 176.74).abs() < 0.01);
    }
}
