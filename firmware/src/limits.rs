//! Operational limits: validation at upload and the per-step envelope check.
//!
//! [`validate_limits`] checks every value of an [`OperationalLimits`] upload and names the
//! first bad one with its range; [`violation`] is the envelope check of one accepted sensor
//! frame while tracking. Both are pure; the autopilot's supervisor turns a violation into a
//! failsafe with its reason and runs the configured [`FailsafeAction`].

use crate::config::AutopilotConfig;
use crate::navigation::Rotation;
use core::fmt;
use protocol::{
    FailsafeAction, FailsafeReason, NackReason, OperatingArea, OperationalLimits, SensorFrame,
};

/// Largest accepted `max_pitch_rad` (the sensor-frame validation refuses |pitch| >= pi/2).
pub const MAX_PITCH_LIMIT_RAD: f32 = 1.5;
/// Largest accepted `max_depth_m`, m (the sensor-frame position range).
pub const MAX_DEPTH_LIMIT_M: f32 = 1.0e4;
/// Largest accepted `max_vertical_speed_mps`, m/s (the sensor-frame velocity range).
pub const MAX_VERTICAL_SPEED_LIMIT_MPS: f32 = 10.0;
/// Largest accepted `min_altitude_m`, m (beyond any DVL's bottom-track range).
pub const MAX_MIN_ALTITUDE_M: f32 = 500.0;
/// Largest accepted magnitude of an area bound, m (the sensor-frame position range).
pub const MAX_AREA_M: f32 = 1.0e6;
/// Depth below which the `Surface` action counts as surfaced and stops the propeller, m.
pub const SURFACED_DEPTH_M: f32 = 1.0;

/// A value of an [`OperationalLimits`] upload.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitField {
    /// `max_depth_m`.
    MaxDepth,
    /// `min_altitude_m`.
    MinAltitude,
    /// `max_pitch_rad`.
    MaxPitch,
    /// `max_vertical_speed_mps`.
    MaxVerticalSpeed,
    /// `area.north_m[index]` (index 0 min, 1 max).
    AreaNorth(usize),
    /// `area.east_m[index]`.
    AreaEast(usize),
    /// `action.rpm`.
    SurfaceRpm,
    /// `action.pitch_rad`.
    SurfacePitch,
}

impl fmt::Display for LimitField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::MaxDepth => f.write_str("max_depth_m"),
            Self::MinAltitude => f.write_str("min_altitude_m"),
            Self::MaxPitch => f.write_str("max_pitch_rad"),
            Self::MaxVerticalSpeed => f.write_str("max_vertical_speed_mps"),
            Self::AreaNorth(i) => write!(f, "area.north_m[{i}]"),
            Self::AreaEast(i) => write!(f, "area.east_m[{i}]"),
            Self::SurfaceRpm => f.write_str("action.rpm"),
            Self::SurfacePitch => f.write_str("action.pitch_rad"),
        }
    }
}

/// Why a limits upload was refused: the field, its value and the allowed range
/// (`min_exclusive` and `max_exclusive` tell whether the ends themselves are excluded).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitsError {
    /// The value's field.
    pub field: LimitField,
    /// The value.
    pub value: f32,
    /// Lower end of the range.
    pub min: f32,
    /// Upper end of the range.
    pub max: f32,
    /// True when the lower end is excluded.
    pub min_exclusive: bool,
    /// True when the upper end is excluded.
    pub max_exclusive: bool,
}

impl fmt::Display for LimitsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_exclusive { '(' } else { '[' };
        let close = if self.max_exclusive { ')' } else { ']' };
        write!(
            f,
            "{} = {} is out of range {open}{}, {}{close}",
            self.field, self.value, self.min, self.max
        )
    }
}

impl From<LimitsError> for NackReason {
    fn from(e: LimitsError) -> Self {
        if e.value.is_finite() {
            NackReason::BadLimits
        } else {
            NackReason::NonFinite
        }
    }
}

fn check(
    field: LimitField,
    value: f32,
    min: f32,
    max: f32,
    min_exclusive: bool,
) -> Result<(), LimitsError> {
    let above = if min_exclusive {
        value > min
    } else {
        value >= min
    };
    // NaN fails both comparisons.
    if above && value <= max {
        Ok(())
    } else {
        Err(LimitsError {
            field,
            value,
            min,
            max,
            min_exclusive,
            max_exclusive: false,
        })
    }
}

/// Checks every value of `l` against its range (SPEC.md section 5.4); `rpm_max` is the
/// vehicle's propeller limit. The first bad value is returned.
pub fn validate_limits(l: &OperationalLimits, rpm_max: f32) -> Result<(), LimitsError> {
    check(
        LimitField::MaxDepth,
        l.max_depth_m,
        0.0,
        MAX_DEPTH_LIMIT_M,
        true,
    )?;
    check(
        LimitField::MinAltitude,
        l.min_altitude_m,
        0.0,
        MAX_MIN_ALTITUDE_M,
        false,
    )?;
    check(
        LimitField::MaxPitch,
        l.max_pitch_rad,
        0.0,
        MAX_PITCH_LIMIT_RAD,
        true,
    )?;
    check(
        LimitField::MaxVerticalSpeed,
        l.max_vertical_speed_mps,
        0.0,
        MAX_VERTICAL_SPEED_LIMIT_MPS,
        true,
    )?;
    if let OperatingArea::Box { north_m, east_m } = l.area {
        for (axis, b) in [(0, north_m), (1, east_m)] {
            let field = |i| {
                if axis == 0 {
                    LimitField::AreaNorth(i)
                } else {
                    LimitField::AreaEast(i)
                }
            };
            check(field(0), b[0], -MAX_AREA_M, MAX_AREA_M, false)?;
            // The maximum must lie above the minimum.
            check(field(1), b[1], b[0], MAX_AREA_M, true)?;
        }
    }
    if let FailsafeAction::Surface { rpm, pitch_rad } = l.action {
        check(LimitField::SurfaceRpm, rpm, 0.0, rpm_max, true)?;
        // Strictly inside the pitch limit, or the ascent itself would trip it.
        let inside = pitch_rad > 0.0 && pitch_rad < l.max_pitch_rad;
        if !inside {
            return Err(LimitsError {
                field: LimitField::SurfacePitch,
                value: pitch_rad,
                min: 0.0,
                max: l.max_pitch_rad,
                min_exclusive: true,
                max_exclusive: true,
            });
        }
    }
    Ok(())
}

/// The built-in limits before any upload: the configuration's depth and pitch envelope, no
/// altitude or area limit, a vertical speed the vehicle cannot reach, `Stop`.
pub fn default_limits(cfg: &AutopilotConfig) -> OperationalLimits {
    OperationalLimits {
        max_depth_m: cfg.max_depth_m,
        min_altitude_m: 0.0,
        max_pitch_rad: cfg.max_pitch_rad,
        max_vertical_speed_mps: 5.0,
        area: OperatingArea::Unlimited,
        action: FailsafeAction::Stop,
        drop_weight: false,
    }
}

/// Rate of change of depth over ground, m/s: the down component of the body velocity.
pub fn vertical_speed_mps(f: &SensorFrame) -> f32 {
    let [phi, theta, psi] = f.attitude_rad;
    Rotation::new(phi, theta, psi).body_to_ned(&f.velocity_body_mps)[2]
}

/// The first limit an accepted frame violates, in the order depth, altitude, pitch, vertical
/// speed, area; `None` inside the envelope. The altitude limit applies only with bottom lock.
pub fn violation(l: &OperationalLimits, f: &SensorFrame) -> Option<FailsafeReason> {
    let [n, e, d] = f.position_ned_m;
    if d > l.max_depth_m {
        return Some(FailsafeReason::DepthLimit);
    }
    if f.altitude_m.is_some_and(|a| a < l.min_altitude_m) {
        return Some(FailsafeReason::AltitudeLimit);
    }
    if f.attitude_rad[1].abs() > l.max_pitch_rad {
        return Some(FailsafeReason::PitchLimit);
    }
    if vertical_speed_mps(f).abs() > l.max_vertical_speed_mps {
        return Some(FailsafeReason::VerticalSpeedLimit);
    }
    if let OperatingArea::Box { north_m, east_m } = l.area {
        let inside = (north_m[0]..=north_m[1]).contains(&n) && (east_m[0]..=east_m[1]).contains(&e);
        if !inside {
            return Some(FailsafeReason::AreaLimit);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;
    use protocol::valid;

    fn limits() -> OperationalLimits {
        OperationalLimits {
            max_depth_m: 100.0,
            min_altitude_m: 5.0,
            max_pitch_rad: 0.5,
            max_vertical_speed_mps: 1.0,
            area: OperatingArea::Box {
                north_m: [-10.0, 500.0],
                east_m: [-50.0, 50.0],
            },
            action: FailsafeAction::Surface {
                rpm: 600.0,
                pitch_rad: 0.3,
            },
            drop_weight: false,
        }
    }

    fn frame() -> SensorFrame {
        SensorFrame {
            seq: 1,
            time_ms: 100,
            position_ned_m: [10.0, 0.0, 50.0],
            attitude_rad: [0.0, 0.0, 0.0],
            velocity_body_mps: [1.5, 0.0, 0.0],
            water_velocity_body_mps: None,
            rates_body_radps: [0.0; 3],
            valid: valid::ALL,
            altitude_m: Some(10.0),
        }
    }

    #[test]
    fn good_limits_pass_and_each_bad_value_is_named() {
        assert_eq!(validate_limits(&limits(), 1500.0), Ok(()));
        type Spoil = fn(&mut OperationalLimits);
        let cases: [(Spoil, LimitField, f32); 8] = [
            (|l| l.max_depth_m = 0.0, LimitField::MaxDepth, 0.0),
            (|l| l.min_altitude_m = -1.0, LimitField::MinAltitude, -1.0),
            (|l| l.max_pitch_rad = 1.6, LimitField::MaxPitch, 1.6),
            (
                |l| l.max_vertical_speed_mps = f32::NAN,
                LimitField::MaxVerticalSpeed,
                f32::NAN,
            ),
            (
                |l| {
                    l.area = OperatingArea::Box {
                        north_m: [5.0, 5.0],
                        east_m: [0.0, 1.0],
                    }
                },
                LimitField::AreaNorth(1),
                5.0,
            ),
            (
                |l| {
                    l.area = OperatingArea::Box {
                        north_m: [0.0, 5.0],
                        east_m: [2.0e6, 3.0e6],
                    }
                },
                LimitField::AreaEast(0),
                2.0e6,
            ),
            (
                |l| {
                    l.action = FailsafeAction::Surface {
                        rpm: 2000.0,
                        pitch_rad: 0.3,
                    }
                },
                LimitField::SurfaceRpm,
                2000.0,
            ),
            (
                |l| {
                    l.action = FailsafeAction::Surface {
                        rpm: 600.0,
                        pitch_rad: 0.5,
                    }
                },
                LimitField::SurfacePitch,
                0.5,
            ),
        ];
        for (spoil, field, value) in cases {
            let mut l = limits();
            spoil(&mut l);
            let err = validate_limits(&l, 1500.0).unwrap_err();
            assert_eq!(err.field, field);
            assert!(err.value == value || (err.value.is_nan() && value.is_nan()));
            let reason = NackReason::from(err);
            let want = if value.is_finite() {
                NackReason::BadLimits
            } else {
                NackReason::NonFinite
            };
            assert_eq!(reason, want);
        }
    }

    #[test]
    fn error_text_names_field_value_and_range() {
        let mut l = limits();
        l.max_pitch_rad = 2.0;
        let text = std::format!("{}", validate_limits(&l, 1500.0).unwrap_err());
        assert_eq!(text, "max_pitch_rad = 2 is out of range (0, 1.5]");
    }

    #[test]
    fn inside_the_envelope_is_no_violation() {
        assert_eq!(violation(&limits(), &frame()), None);
        // Without bottom lock the altitude limit cannot trip.
        let f = SensorFrame {
            altitude_m: None,
            ..frame()
        };
        assert_eq!(violation(&limits(), &f), None);
    }

    #[test]
    fn each_limit_trips_with_its_reason() {
        let l = limits();
        let cases = [
            (
                SensorFrame {
                    position_ned_m: [10.0, 0.0, 100.5],
                    ..frame()
                },
                FailsafeReason::DepthLimit,
            ),
            (
                SensorFrame {
                    altitude_m: Some(4.9),
                    ..frame()
                },
                FailsafeReason::AltitudeLimit,
            ),
            (
                SensorFrame {
                    attitude_rad: [0.0, -0.51, 0.0],
                    ..frame()
                },
                FailsafeReason::PitchLimit,
            ),
            (
                SensorFrame {
                    position_ned_m: [-10.5, 0.0, 50.0],
                    ..frame()
                },
                FailsafeReason::AreaLimit,
            ),
            (
                SensorFrame {
                    position_ned_m: [10.0, 50.5, 50.0],
                    ..frame()
                },
                FailsafeReason::AreaLimit,
            ),
        ];
        for (f, reason) in cases {
            assert_eq!(violation(&l, &f), Some(reason), "{f:?}");
        }
    }

    #[test]
    fn vertical_speed_is_the_down_component_of_the_body_velocity() {
        // Pitch 0.4 rad nose down (theta < 0) at 2 m/s: w_down = -u sin(theta) = 2 sin(0.4).
        let f = SensorFrame {
            attitude_rad: [0.0, -0.4, 0.7],
            velocity_body_mps: [2.0, 0.0, 0.0],
            ..frame()
        };
        let expected = 2.0 * libm_sin(0.4);
        assert!((vertical_speed_mps(&f) - expected).abs() < 1e-5);
        let mut l = limits();
        l.max_pitch_rad = 1.0;
        l.max_vertical_speed_mps = 0.7;
        assert_eq!(violation(&l, &f), Some(FailsafeReason::VerticalSpeedLimit));
        l.max_vertical_speed_mps = 0.8;
        assert_eq!(violation(&l, &f), None);
    }

    /// An independent sine (f64 series) for the closed form above.
    fn libm_sin(x: f64) -> f32 {
        let mut term = x;
        let mut sum = x;
        for k in 1..10 {
            term *= -x * x / ((2 * k) as f64 * (2 * k + 1) as f64);
            sum += term;
        }
        sum as f32
    }
}
