//! Altitude guidance: the vertical LOS law on the altitude error, from the DVL alone.
//!
//! The firmware has no map. On a leg with `Vertical::Altitude(a_d)` it estimates the
//! seabed depth `D = depth + altitude` (altitude along the NED vertical, from the sensor frame)
//! and its rate with a critically damped alpha-beta observer of bandwidth
//! [`SEABED_FILTER_BANDWIDTH_RADPS`] (a type-2 loop: no steady-state error on a constant
//! slope). The desired depth is `z_d = D - a_d`, so the vertical-track error of eq. (8) is
//! `z = depth - z_d = a_d - altitude` (positive when too low), its rate for the eq. (12)
//! feed-forward is `depth_rate - D_dot`, and the path's elevation is the seabed's climb angle
//! `atan2(-D_dot, U_h)` over the horizontal ground speed `U_h`.
//!
//! Without bottom lock the guidance holds the depth it had at the last locked step less
//! [`BOTTOM_LOCK_MARGIN_M`] (shallower: away from a seabed it cannot see) and reports
//! `VerticalMode::BottomLockLost`; the observer restarts from the first measurement when the
//! lock returns.

use super::mission_check::{MissionError, MissionField};
use super::waypoint::{Vertical, Waypoint};
use crate::math::{atan2, clamp};

/// Largest commanded altitude, m (beyond the bottom-track range of any DVL).
pub const MAX_ALTITUDE_M: f32 = 500.0;
/// Bandwidth of the seabed observer, rad/s: fast enough to follow a 10 deg slope's start
/// within a few seconds, slow enough to average DVL noise of a few decimetres.
pub const SEABED_FILTER_BANDWIDTH_RADPS: f32 = 0.5;
/// Depth hold without bottom lock: this much shallower than the last locked depth, m.
pub const BOTTOM_LOCK_MARGIN_M: f32 = 2.0;
/// Lowest horizontal speed used for the seabed's climb angle, m/s.
const MIN_GROUND_SPEED_MPS: f32 = 0.3;

/// Checks the vertical references of way-points `ws` (mission indices `first_index ..`) that
/// follow `previous`: an altitude is finite and in (0, [`MAX_ALTITUDE_M`]], and an altitude
/// leg is level (both ends at the same down coordinate: its depth is not tracked, so a slope
/// in it would mean nothing).
pub fn check_vertical(
    previous: Option<&Waypoint>,
    first_index: usize,
    ws: &[Waypoint],
) -> Result<(), MissionError> {
    let mut prev = previous;
    for (k, w) in ws.iter().enumerate() {
        let index = first_index + k;
        if let Vertical::Altitude(a) = w.vertical {
            let field = MissionField::Altitude { index };
            if !a.is_finite() {
                return Err(MissionError::NonFinite { field, value: a });
            }
            if !(a > 0.0 && a <= MAX_ALTITUDE_M) {
                return Err(MissionError::BadAltitude {
                    index,
                    value_m: a,
                    max_m: MAX_ALTITUDE_M,
                });
            }
            if let Some(p) = prev {
                let (from, to) = (p.position_ned_m[2], w.position_ned_m[2]);
                if from != to {
                    return Err(MissionError::SlopedAltitudeLeg {
                        index,
                        from_down_m: from,
                        to_down_m: to,
                    });
                }
            }
        }
        prev = Some(w);
    }
    Ok(())
}

/// What the vertical guidance tracks in a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VerticalMode {
    /// The leg's depth path.
    Depth,
    /// The DVL altitude.
    Altitude,
    /// An altitude leg without bottom lock: depth hold.
    BottomLockLost,
}

/// The vertical reference of one step, in the terms of eqs. (8) and (12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalTarget {
    /// Vertical-track error z, m (positive below the desired depth).
    pub error_m: f32,
    /// Rate of z, m/s.
    pub error_rate_mps: f32,
    /// Elevation of the path followed (positive climbing), rad.
    pub elevation_rad: f32,
    /// What is being tracked.
    pub mode: VerticalMode,
}

/// Seabed observer and bottom-lock fallback of an altitude leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AltitudeGuidance {
    seabed_m: f32,
    seabed_rate_mps: f32,
    observing: bool,
    hold_depth_m: Option<f32>,
}

impl AltitudeGuidance {
    /// Estimated seabed depth, m, and its rate, m/s (`None` before the first lock or while the
    /// lock is lost).
    pub fn seabed(&self) -> Option<(f32, f32)> {
        self.observing
            .then_some((self.seabed_m, self.seabed_rate_mps))
    }

    /// Forgets the seabed (a new leg in depth mode, a new start).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// One step: commanded altitude `altitude_d_m`, measured depth and its rate (NED down
    /// velocity), horizontal ground speed, the DVL altitude (`None` without lock), step `dt_s`.
    pub fn update(
        &mut self,
        altitude_d_m: f32,
        depth_m: f32,
        depth_rate_mps: f32,
        ground_speed_mps: f32,
        altitude_m: Option<f32>,
        dt_s: f32,
    ) -> VerticalTarget {
        let Some(a) = altitude_m else {
            self.observing = false;
            let hold = *self.hold_depth_m.get_or_insert(depth_m);
            return VerticalTarget {
                error_m: depth_m - hold,
                error_rate_mps: depth_rate_mps,
                elevation_rad: 0.0,
                mode: VerticalMode::BottomLockLost,
            };
        };
        let measured = depth_m + a;
        if self.observing {
            let w = SEABED_FILTER_BANDWIDTH_RADPS;
            self.seabed_m += self.seabed_rate_mps * dt_s;
            let residual = measured - self.seabed_m;
            self.seabed_m += 2.0 * w * dt_s * residual;
            self.seabed_rate_mps += w * w * dt_s * residual;
        } else {
            self.seabed_m = measured;
            self.seabed_rate_mps = 0.0;
            self.observing = true;
        }
        self.hold_depth_m = Some(clamp(depth_m - BOTTOM_LOCK_MARGIN_M, 0.0, f32::MAX));
        let desired_depth = self.seabed_m - altitude_d_m;
        VerticalTarget {
            error_m: depth_m - desired_depth,
            error_rate_mps: depth_rate_mps - self.seabed_rate_mps,
            elevation_rad: atan2(
                -self.seabed_rate_mps,
                ground_speed_mps.max(MIN_GROUND_SPEED_MPS),
            ),
            mode: VerticalMode::Altitude,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(d: f32, vertical: Vertical) -> Waypoint {
        Waypoint {
            position_ned_m: [0.0, 0.0, d],
            speed_mps: 1.5,
            vertical,
        }
    }

    #[test]
    fn altitude_references_are_checked_with_their_index() {
        let a = Vertical::Altitude;
        let ok = [wp(5.0, Vertical::Depth), wp(5.0, a(10.0)), wp(5.0, a(20.0))];
        assert_eq!(check_vertical(None, 0, &ok), Ok(()));
        let bad = [wp(5.0, Vertical::Depth), wp(5.0, a(0.0))];
        assert_eq!(
            check_vertical(None, 3, &bad),
            Err(MissionError::BadAltitude {
                index: 4,
                value_m: 0.0,
                max_m: MAX_ALTITUDE_M
            })
        );
        let nan = [wp(5.0, a(f32::NAN))];
        assert!(matches!(
            check_vertical(None, 7, &nan),
            Err(MissionError::NonFinite {
                field: MissionField::Altitude { index: 7 },
                ..
            })
        ));
        let sloped = [wp(5.0, a(10.0))];
        assert_eq!(
            check_vertical(Some(&wp(8.0, Vertical::Depth)), 2, &sloped),
            Err(MissionError::SlopedAltitudeLeg {
                index: 2,
                from_down_m: 8.0,
                to_down_m: 5.0
            })
        );
    }

    #[test]
    fn on_a_flat_seabed_the_error_is_commanded_minus_measured_altitude() {
        let mut g = AltitudeGuidance::default();
        // Seabed at 80 m, vehicle at 65 m (altitude 15 m), 10 m commanded: 5 m too high.
        for _ in 0..10 {
            let t = g.update(10.0, 65.0, 0.0, 1.5, Some(15.0), 0.1);
            assert!((t.error_m - (10.0 - 15.0)).abs() < 1e-4);
            assert!(t.error_rate_mps.abs() < 1e-6 && t.elevation_rad.abs() < 1e-6);
            assert_eq!(t.mode, VerticalMode::Altitude);
        }
    }

    /// A constant slope: the observer's rate converges to the seabed's (a type-2 loop), the
    /// elevation to its climb angle, and the error of a vehicle flying the slope at the
    /// commanded altitude to zero.
    #[test]
    fn on_a_constant_slope_the_observer_converges_to_the_slope() {
        let slope = 10f64.to_radians().tan();
        let (u, dt) = (1.5f64, 0.1f64);
        let seabed_rate = slope * u; // descending seabed: D grows
        let mut g = AltitudeGuidance::default();
        let mut last = None;
        for k in 0..600 {
            let t = k as f64 * dt;
            let seabed = 100.0 + seabed_rate * t;
            let depth = seabed - 10.0; // flying the slope exactly at 10 m
            last = Some(g.update(
                10.0,
                depth as f32,
                seabed_rate as f32,
                u as f32,
                Some(10.0),
                dt as f32,
            ));
        }
        let t = last.unwrap();
        let (_, rate) = g.seabed().unwrap();
        assert!((f64::from(rate) - seabed_rate).abs() < 1e-4, "{rate}");
        assert!(t.error_m.abs() < 1e-3, "{}", t.error_m);
        assert!(t.error_rate_mps.abs() < 1e-4);
        let climb = (-seabed_rate).atan2(u);
        assert!((f64::from(t.elevation_rad) - climb).abs() < 1e-4);
    }

    /// The observer's response to a seabed step matches the discrete closed form of the
    /// critically damped loop, recomputed in f64 from its characteristic roots.
    #[test]
    fn step_response_matches_the_f64_recursion() {
        let (w, dt) = (f64::from(SEABED_FILTER_BANDWIDTH_RADPS), 0.1);
        let mut g = AltitudeGuidance::default();
        g.update(10.0, 50.0, 0.0, 1.5, Some(10.0), 0.1); // seabed 60
        let (mut x, mut v) = (60.0f64, 0.0f64);
        for _ in 0..200 {
            g.update(10.0, 50.0, 0.0, 1.5, Some(12.0), dt as f32); // seabed 62
            x += v * dt;
            let r = 62.0 - x;
            x += 2.0 * w * dt * r;
            v += w * w * dt * r;
            let (s, sr) = g.seabed().unwrap();
            assert!((f64::from(s) - x).abs() < 1e-3 && (f64::from(sr) - v).abs() < 1e-4);
        }
        // Converged: both error and rate back to zero, the seabed at 62 m.
        assert!((x - 62.0).abs() < 1e-3 && v.abs() < 1e-3);
    }

    #[test]
    fn lost_lock_holds_the_last_depth_less_the_margin_and_resumes() {
        let mut g = AltitudeGuidance::default();
        g.update(10.0, 40.0, 0.0, 1.5, Some(10.0), 0.1);
        let t = g.update(10.0, 41.0, 0.2, 1.5, None, 0.1);
        assert_eq!(t.mode, VerticalMode::BottomLockLost);
        assert!((t.error_m - (41.0 - (40.0 - BOTTOM_LOCK_MARGIN_M))).abs() < 1e-6);
        assert_eq!(t.error_rate_mps, 0.2);
        assert!(g.seabed().is_none());
        // The hold depth stays put while the lock is lost.
        let t = g.update(10.0, 39.0, 0.0, 1.5, None, 0.1);
        assert!((t.error_m - (39.0 - 38.0)).abs() < 1e-6);
        // Lock back: the observer restarts at the new measurement.
        let t = g.update(10.0, 38.0, 0.0, 1.5, Some(12.0), 0.1);
        assert_eq!(t.mode, VerticalMode::Altitude);
        assert!((t.error_m - (10.0 - 12.0)).abs() < 1e-5);
    }
}
