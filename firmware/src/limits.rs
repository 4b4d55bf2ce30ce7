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
#[path = "limits_tests.rs"]
mod tests;
