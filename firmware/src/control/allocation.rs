//! Actuator mapping: generalised forces `tau = (T, delta_D, delta_S)` to propeller RPM and
//! rudder angles, with the limits known to the controller.
//!
//! Thrust map `T = K_n n|n|` (vehicle parameters) inverted as `n = sign(T) sqrt(|T| / K_n)`.
//! Rudder commands are clamped to the deflection limit and slewed at the rate limit, so the
//! command equals what the actuator will do and the anti-windup logic sees real saturation.

use crate::math::{clamp, sqrt};
use protocol::status;

/// Actuator limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLimits {
    /// Thrust coefficient K_n, N/RPM^2.
    pub thrust_per_rpm2: f32,
    /// RPM limit.
    pub rpm_max: f32,
    /// Rudder deflection limit, rad.
    pub rudder_max_rad: f32,
    /// Rudder slew limit, rad/s.
    pub rudder_rate_radps: f32,
}

/// Allocated actuator commands and saturation flags.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Allocation {
    /// Propeller RPM command.
    pub rpm: f32,
    /// Thrust that RPM produces, N.
    pub thrust_n: f32,
    /// Dive rudder, rad.
    pub dive_rudder_rad: f32,
    /// Steering rudder, rad.
    pub steering_rudder_rad: f32,
    /// `protocol::status` saturation bits.
    pub status: u8,
}

/// Maps `tau` to actuator commands. `allow_reverse = false` keeps the propeller at or above
/// 0 RPM (no reversal while tracking). `previous` holds the last rudder commands for slewing.
pub fn allocate(
    tau: [f32; 3],
    limits: &ActuatorLimits,
    previous: &Allocation,
    allow_reverse: bool,
    dt: f32,
) -> Allocation {
    let k = limits.thrust_per_rpm2;
    let t = if tau[0].is_finite() { tau[0] } else { 0.0 };
    let n = if t >= 0.0 { sqrt(t / k) } else { -sqrt(-t / k) };
    let rpm_lo = if allow_reverse { -limits.rpm_max } else { 0.0 };
    let rpm = clamp(n, rpm_lo, limits.rpm_max);
    let mut flags = 0u8;
    if (rpm - n).abs() > 1e-3 {
        flags |= status::RPM_SATURATED;
    }
    let step = limits.rudder_rate_radps * dt;
    let slew = |cmd: f32, prev: f32, flag: u8, flags: &mut u8| -> f32 {
        let lim = limits.rudder_max_rad;
        let c = clamp(cmd, -lim, lim);
        let s = clamp(c, prev - step, prev + step);
        let s = clamp(s, -lim, lim);
        if (s - cmd).abs() > 1e-4 {
            *flags |= flag;
        }
        s
    };
    let dd = slew(
        tau[1],
        previous.dive_rudder_rad,
        status::DIVE_RUDDER_SATURATED,
        &mut flags,
    );
    let ds = slew(
        tau[2],
        previous.steering_rudder_rad,
        status::STEERING_RUDDER_SATURATED,
        &mut flags,
    );
    Allocation {
        rpm,
        thrust_n: k * rpm * rpm.abs(),
        dive_rudder_rad: dd,
        steering_rudder_rad: ds,
        status: flags,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIM: ActuatorLimits = ActuatorLimits {
        thrust_per_rpm2: 3.341e-3,
        rpm_max: 230.0,
        rudder_max_rad: 0.349,
        rudder_rate_radps: 0.1745,
    };

    #[test]
    fn thrust_map_inverts_the_propeller_curve() {
        let a = allocate([78.6, 0.0, 0.0], &LIM, &Allocation::default(), false, 0.1);
        assert!((a.rpm - (78.6f32 / 3.341e-3).sqrt()).abs() < 1e-2);
        assert!((a.thrust_n - 78.6).abs() < 1e-2);
        assert_eq!(a.status, 0);
    }

    #[test]
    fn no_reversal_and_limits() {
        let a = allocate([-50.0, 1.0, -1.0], &LIM, &Allocation::default(), false, 0.1);
        assert_eq!(a.rpm, 0.0);
        assert!(a.status & status::RPM_SATURATED != 0);
        // Slew: 0.1 s at 0.1745 rad/s.
        assert!((a.dive_rudder_rad - 0.01745).abs() < 1e-5);
        assert!((a.steering_rudder_rad + 0.01745).abs() < 1e-5);
        let r = allocate([-50.0, 0.0, 0.0], &LIM, &Allocation::default(), true, 0.1);
        assert!(r.rpm < 0.0);
        let big = allocate([1e6, 0.0, 0.0], &LIM, &Allocation::default(), false, 0.1);
        assert_eq!(big.rpm, 230.0);
        let nan = allocate([f32::NAN, f32::NAN, f32::INFINITY], &LIM, &a, false, 0.1);
        assert!(nan.rpm == 0.0 && nan.dive_rudder_rad.is_finite());
        assert!(nan.steering_rudder_rad.abs() <= 0.349);
    }
}
