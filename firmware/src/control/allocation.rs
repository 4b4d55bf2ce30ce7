//! Actuator mapping: generalised forces `tau = (T, delta_D, delta_S)` to propeller RPM and
//! rudder angles, with the limits known to the controller.
//!
//! Thrust map `T = K_n n|n|` (vehicle parameters) inverted as `n = sign(T) sqrt(|T| / K_n)`.
//! Rudder commands are clamped to the deflection limit and slewed at the rate limit, so the
//! command equals what the actuator will do and the anti-windup logic sees real saturation.

use crate::math::{clamp, sqrt};
use crate::model::ActuationParams;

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

impl ActuatorLimits {
    /// The limits of a vehicle's actuation parameters.
    pub fn of_vehicle(a: &ActuationParams) -> Self {
        Self {
            thrust_per_rpm2: a.thrust_per_rpm2,
            rpm_max: a.rpm_max,
            rudder_max_rad: a.rudder_max_rad,
            rudder_rate_radps: a.rudder_rate_max_radps,
        }
    }
}

/// Which actuator could not do what was asked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Saturation {
    /// The RPM command was limited (or the thrust was negative with no reversal).
    pub rpm: bool,
    /// The dive rudder was clamped or slew-limited.
    pub dive_rudder: bool,
    /// The steering rudder was clamped or slew-limited.
    pub steering_rudder: bool,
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
    /// What saturated.
    pub saturated: Saturation,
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
    let step = limits.rudder_rate_radps * dt;
    let slew = |cmd: f32, prev: f32| -> (f32, bool) {
        let lim = limits.rudder_max_rad;
        let c = clamp(cmd, -lim, lim);
        let s = clamp(c, prev - step, prev + step);
        let s = clamp(s, -lim, lim);
        (s, (s - cmd).abs() > 1e-4)
    };
    let (dd, dive_rudder) = slew(tau[1], previous.dive_rudder_rad);
    let (ds, steering_rudder) = slew(tau[2], previous.steering_rudder_rad);
    Allocation {
        rpm,
        thrust_n: k * rpm * rpm.abs(),
        dive_rudder_rad: dd,
        steering_rudder_rad: ds,
        saturated: Saturation {
            rpm: (rpm - n).abs() > 1e-3,
            dive_rudder,
            steering_rudder,
        },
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
        assert_eq!(a.saturated, Saturation::default());
    }

    #[test]
    fn no_reversal_and_limits() {
        let a = allocate([-50.0, 1.0, -1.0], &LIM, &Allocation::default(), false, 0.1);
        assert_eq!(a.rpm, 0.0);
        assert!(a.saturated.rpm);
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

    /// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG).
    fn noise(seed: &mut u64) -> f32 {
        *seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((*seed >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }

    #[test]
    fn rudders_stay_within_the_limit_and_slew_at_most_rate_times_dt() {
        let mut seed = 7u64;
        let mut prev = Allocation::default();
        let mut flagged = [0usize; 2];
        for k in 0..20_000 {
            // Commands up to 3x the limit, frame intervals 0.02..0.2 s, some held commands.
            let dt = 0.11 + 0.09 * noise(&mut seed);
            let cmd = if k % 7 == 0 {
                [prev.dive_rudder_rad, prev.steering_rudder_rad]
            } else {
                [1.05 * noise(&mut seed), 1.05 * noise(&mut seed)]
            };
            let a = allocate([50.0, cmd[0], cmd[1]], &LIM, &prev, false, dt);
            let pairs = [
                (a.dive_rudder_rad, prev.dive_rudder_rad, cmd[0]),
                (a.steering_rudder_rad, prev.steering_rudder_rad, cmd[1]),
            ];
            let bits = [a.saturated.dive_rudder, a.saturated.steering_rudder];
            for (((out, before, want), bit), n) in pairs.into_iter().zip(bits).zip(&mut flagged) {
                assert!(out.abs() <= LIM.rudder_max_rad, "{out} beyond the limit");
                let slew = (out - before).abs();
                assert!(
                    slew <= LIM.rudder_rate_radps * dt * (1.0 + 1e-5) + 1e-7,
                    "moved {slew} in {dt} s"
                );
                // Exactly the reachable command: the clamp, or the slew-limited step toward it.
                let reach = want.clamp(-LIM.rudder_max_rad, LIM.rudder_max_rad).clamp(
                    before - LIM.rudder_rate_radps * dt,
                    before + LIM.rudder_rate_radps * dt,
                );
                assert!((out - reach).abs() < 1e-6, "{out} vs reachable {reach}");
                // Flagged exactly when the actuator cannot do what was asked.
                let saturated = (out - want).abs() > 1e-4;
                assert_eq!(bit, saturated, "flag for {want} -> {out}");
                *n += usize::from(saturated);
            }
            prev = a;
        }
        // Both branches were exercised.
        assert!(
            flagged.iter().all(|&n| n > 1000 && n < 19_000),
            "{flagged:?}"
        );
    }

    #[test]
    fn a_reachable_rudder_command_is_reached_and_held() {
        let mut prev = Allocation::default();
        for _ in 0..40 {
            prev = allocate([0.0, 0.3, -0.2], &LIM, &prev, false, 0.1);
        }
        assert_eq!(prev.dive_rudder_rad, 0.3);
        assert_eq!(prev.steering_rudder_rad, -0.2);
        assert!(!prev.saturated.dive_rudder && !prev.saturated.steering_rudder);
    }

    #[test]
    fn propeller_never_reverses_while_tracking_and_flags_its_limits() {
        let mut seed = 11u64;
        let k = LIM.thrust_per_rpm2;
        let t_max = k * LIM.rpm_max * LIM.rpm_max;
        let specials = [
            f32::NEG_INFINITY,
            f32::INFINITY,
            f32::NAN,
            -0.0,
            0.0,
            -1e-30,
        ];
        for j in 0..10_000 {
            let t = specials
                .get(j)
                .copied()
                .unwrap_or_else(|| 1.5 * t_max * noise(&mut seed));
            let a = allocate([t, 0.0, 0.0], &LIM, &Allocation::default(), false, 0.1);
            assert!(
                (0.0..=LIM.rpm_max).contains(&a.rpm),
                "rpm {} for {t}",
                a.rpm
            );
            assert!(a.thrust_n >= 0.0 && (a.thrust_n - k * a.rpm * a.rpm).abs() <= 1e-3);
            let exact = t.is_finite() && (0.0..=t_max).contains(&t);
            if exact {
                assert!(
                    (a.thrust_n - t).abs() <= 1e-4 * t_max,
                    "{} for {t}",
                    a.thrust_n
                );
            }
            // Flagged when the thrust cannot be given (a negative one, or beyond the maximum).
            let short = t.is_finite() && (t < -1e-3 * t_max || t > t_max * (1.0 + 1e-4));
            if short {
                assert!(a.saturated.rpm, "no flag for {t}");
            }
            if exact && t > 1e-3 * t_max {
                assert!(!a.saturated.rpm, "flag for {t}");
            }
            // With reversal allowed, a negative thrust is given backwards.
            let r = allocate([t, 0.0, 0.0], &LIM, &Allocation::default(), true, 0.1);
            if t.is_finite() && t < -1e-3 * t_max {
                assert!(r.rpm < 0.0 && r.rpm >= -LIM.rpm_max);
            }
        }
    }
}
