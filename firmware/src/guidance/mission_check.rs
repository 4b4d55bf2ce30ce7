//! Validation of a mission upload: what was wrong and where.
//!
//! The checks, in order (the first failure is reported, and its wire reason is the one the
//! autopilot has always sent):
//! 1. look-aheads and acceptance radius finite (`NonFinite`), then > 0 (`BadGeometry`);
//! 2. at least [`MIN_WAYPOINTS`] and at most `MAX_WAYPOINTS` way-points (`WaypointCount`);
//! 3. every position and speed finite (`NonFinite`);
//! 4. the speed of every way-point after the first (the speed of the leg ending there) in
//!    (0, max] (`BadSpeed`; the first way-point's speed belongs to no leg);
//! 5. no leg shorter than the leg frame's 1 mm (`ZeroLengthLeg`).

use super::leg::LegFrame;
use core::fmt;
use protocol::{MissionUpload, NackReason, MAX_WAYPOINTS};

/// Fewest way-points of a mission (one leg).
pub const MIN_WAYPOINTS: usize = 2;

/// A value of a mission upload.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissionField {
    /// `lookahead_horizontal_m`.
    LookaheadHorizontal,
    /// `lookahead_vertical_m`.
    LookaheadVertical,
    /// `acceptance_radius_m`.
    AcceptanceRadius,
    /// `waypoints[index].position_ned_m[axis]` (axis 0 north, 1 east, 2 down).
    Position {
        /// Way-point index.
        index: usize,
        /// Axis index.
        axis: usize,
    },
    /// `waypoints[index].speed_mps`.
    Speed {
        /// Way-point index.
        index: usize,
    },
}

impl fmt::Display for MissionField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::LookaheadHorizontal => f.write_str("lookahead_horizontal_m"),
            Self::LookaheadVertical => f.write_str("lookahead_vertical_m"),
            Self::AcceptanceRadius => f.write_str("acceptance_radius_m"),
            Self::Position { index, axis } => {
                write!(f, "waypoints[{index}].position_ned_m[{axis}]")
            }
            Self::Speed { index } => write!(f, "waypoints[{index}].speed_mps"),
        }
    }
}

/// Why a mission was refused, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MissionError {
    /// A value is NaN or infinite.
    NonFinite {
        /// The value's field.
        field: MissionField,
        /// The value.
        value: f32,
    },
    /// Fewer than `min` or more than `max` way-points.
    WaypointCount {
        /// Way-points given.
        count: usize,
        /// Fewest allowed.
        min: usize,
        /// Most allowed.
        max: usize,
    },
    /// Way-point `index` coincides with way-point `index - 1` (a leg needs a length).
    ZeroLengthLeg {
        /// Index of the way-point that ends the zero-length leg.
        index: usize,
        /// Its position, NED m.
        position_ned_m: [f32; 3],
    },
    /// A look-ahead or the acceptance radius is not positive.
    BadGeometry {
        /// The field.
        field: MissionField,
        /// Its value, m.
        value: f32,
    },
    /// The speed of the leg ending at way-point `index` is outside (0, max].
    BadSpeed {
        /// Way-point index (>= 1).
        index: usize,
        /// The speed, m/s.
        value_mps: f32,
        /// The vehicle's top speed, m/s.
        max_mps: f32,
    },
}

impl fmt::Display for MissionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { field, value } => write!(f, "{field} = {value} is not finite"),
            Self::WaypointCount { count, min, max } => {
                let noun = if count == 1 {
                    "way-point"
                } else {
                    "way-points"
                };
                if count < min {
                    write!(f, "waypoints has {count} {noun}; at least {min} are needed")
                } else {
                    write!(
                        f,
                        "waypoints has {count} {noun}; at most {max} fit one upload"
                    )
                }
            }
            Self::ZeroLengthLeg {
                index,
                position_ned_m: [n, e, d],
            } => write!(
                f,
                "waypoints[{index}].position_ned_m = [{n}, {e}, {d}] repeats the way-point \
                 before it (a leg must be longer than 0.001 m)"
            ),
            Self::BadGeometry { field, value } => {
                write!(f, "{field} = {value} is out of range (0, inf)")
            }
            Self::BadSpeed {
                index,
                value_mps,
                max_mps,
            } => write!(
                f,
                "waypoints[{index}].speed_mps = {value_mps} is out of range (0, {max_mps}]"
            ),
        }
    }
}

impl From<MissionError> for NackReason {
    fn from(e: MissionError) -> Self {
        match e {
            MissionError::NonFinite { .. } => NackReason::NonFinite,
            MissionError::WaypointCount { .. } => NackReason::WaypointCount,
            MissionError::ZeroLengthLeg { .. } => NackReason::ZeroLengthLeg,
            MissionError::BadGeometry { .. } => NackReason::BadGeometry,
            MissionError::BadSpeed { .. } => NackReason::BadSpeed,
        }
    }
}

/// Checks an upload (module doc) and returns the frame of its first leg.
pub fn check_upload(m: &MissionUpload, max_speed_mps: f32) -> Result<LegFrame, MissionError> {
    let geometry = [
        (MissionField::LookaheadHorizontal, m.lookahead_horizontal_m),
        (MissionField::LookaheadVertical, m.lookahead_vertical_m),
        (MissionField::AcceptanceRadius, m.acceptance_radius_m),
    ];
    if let Some(&(field, value)) = geometry.iter().find(|g| !g.1.is_finite()) {
        return Err(MissionError::NonFinite { field, value });
    }
    if let Some(&(field, value)) = geometry.iter().find(|g| g.1 <= 0.0) {
        return Err(MissionError::BadGeometry { field, value });
    }
    let count = m.waypoints.len();
    if !(MIN_WAYPOINTS..=MAX_WAYPOINTS).contains(&count) {
        return Err(MissionError::WaypointCount {
            count,
            min: MIN_WAYPOINTS,
            max: MAX_WAYPOINTS,
        });
    }
    for (index, w) in m.waypoints.iter().enumerate() {
        for (axis, &value) in w.position_ned_m.iter().enumerate() {
            if !value.is_finite() {
                let field = MissionField::Position { index, axis };
                return Err(MissionError::NonFinite { field, value });
            }
        }
        if !w.speed_mps.is_finite() {
            let field = MissionField::Speed { index };
            let value = w.speed_mps;
            return Err(MissionError::NonFinite { field, value });
        }
    }
    for (index, w) in m.waypoints.iter().enumerate().skip(1) {
        if !(w.speed_mps > 0.0 && w.speed_mps <= max_speed_mps) {
            return Err(MissionError::BadSpeed {
                index,
                value_mps: w.speed_mps,
                max_mps: max_speed_mps,
            });
        }
    }
    let mut first = None;
    for (k, pair) in m.waypoints.windows(2).enumerate() {
        if let [a, b] = pair {
            let frame = LegFrame::new(a.position_ned_m, b.position_ned_m).ok_or(
                MissionError::ZeroLengthLeg {
                    index: k + 1,
                    position_ned_m: b.position_ned_m,
                },
            )?;
            first.get_or_insert(frame);
        }
    }
    first.ok_or(MissionError::WaypointCount {
        count,
        min: MIN_WAYPOINTS,
        max: MAX_WAYPOINTS,
    })
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use protocol::Waypoint;
    use std::format;
    use std::string::String;

    fn upload(points: &[[f32; 3]]) -> MissionUpload {
        let mut waypoints = heapless::Vec::new();
        for p in points {
            waypoints
                .push(Waypoint {
                    position_ned_m: *p,
                    speed_mps: 1.5,
                })
                .unwrap();
        }
        MissionUpload {
            seq: 1,
            lookahead_horizontal_m: 20.0,
            lookahead_vertical_m: 20.0,
            acceptance_radius_m: 5.0,
            waypoints,
        }
    }

    fn message(m: &MissionUpload) -> String {
        format!("{}", check_upload(m, 3.0).unwrap_err())
    }

    #[test]
    fn each_refusal_names_field_value_and_range() {
        let three = || upload(&[[0.0; 3], [100.0, 0.0, 0.0], [100.0, 50.0, 0.0]]);
        let mut m = three();
        m.waypoints[2].speed_mps = 3.5;
        assert_eq!(
            message(&m),
            "waypoints[2].speed_mps = 3.5 is out of range (0, 3]"
        );
        m.waypoints[2].speed_mps = 0.0;
        assert_eq!(
            message(&m),
            "waypoints[2].speed_mps = 0 is out of range (0, 3]"
        );
        let mut m = three();
        m.waypoints[1].position_ned_m[2] = f32::INFINITY;
        assert_eq!(
            message(&m),
            "waypoints[1].position_ned_m[2] = inf is not finite"
        );
        let mut m = three();
        m.waypoints[2].position_ned_m = [100.0, 0.0, 0.0];
        assert_eq!(
            message(&m),
            "waypoints[2].position_ned_m = [100, 0, 0] repeats the way-point before it \
             (a leg must be longer than 0.001 m)"
        );
        let mut m = three();
        m.acceptance_radius_m = -1.0;
        assert_eq!(
            message(&m),
            "acceptance_radius_m = -1 is out of range (0, inf)"
        );
        let m = upload(&[[0.0; 3]]);
        assert_eq!(
            message(&m),
            "waypoints has 1 way-point; at least 2 are needed"
        );
        let e = check_upload(&upload(&[]), 3.0).unwrap_err();
        assert_eq!(
            e,
            MissionError::WaypointCount {
                count: 0,
                min: 2,
                max: 32
            }
        );
    }

    #[test]
    fn too_many_way_points_are_worded_with_the_limit() {
        // An upload cannot hold 33 way-points; a host that counts them reports this error.
        let e = MissionError::WaypointCount {
            count: 40,
            min: MIN_WAYPOINTS,
            max: MAX_WAYPOINTS,
        };
        assert_eq!(
            format!("{e}"),
            "waypoints has 40 way-points; at most 32 fit one upload"
        );
        assert_eq!(NackReason::from(e), NackReason::WaypointCount);
    }

    #[test]
    fn first_way_point_speed_belongs_to_no_leg() {
        let mut m = upload(&[[0.0; 3], [100.0, 0.0, 0.0]]);
        m.waypoints[0].speed_mps = 0.0;
        let f = check_upload(&m, 3.0).unwrap();
        // The first leg runs north, 100 m.
        assert!((f.length_m - 100.0).abs() < 1e-4 && f.azimuth_rad.abs() < 1e-6);
    }
}
