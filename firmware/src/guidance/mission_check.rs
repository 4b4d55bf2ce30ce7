//! Validation of a mission upload and its pages: what was wrong and where.
//!
//! The checks of an upload, in order (the first failure is reported, with its wire reason):
//! 1. look-aheads and acceptance radius finite (`NonFinite`), then > 0 (`BadGeometry`);
//! 2. at least [`MIN_WAYPOINTS`] way-points in the upload (`WaypointCount`), and no more than
//!    the mission's announced `total_waypoints` (`MoreThanAnnounced`, wire `WaypointCount`);
//! 3. every position and speed finite (`NonFinite`);
//! 4. the speed of every way-point after the first (the speed of the leg ending there) in
//!    (0, max] (`BadSpeed`; the first way-point's speed belongs to no leg);
//! 5. no leg shorter than the leg frame's 1 mm (`ZeroLengthLeg`).
//!
//! A page ([`check_waypoints`]) gets checks 3 to 5 for its way-points, with their indices in the
//! whole mission and the zero-length check across the page boundary; its place in the mission
//! and the room for it are checked by [`super::Mission::append`] (`PageOutOfOrder`,
//! `WindowFull`).

use super::leg::LegFrame;
use super::waypoint::{MissionStart, Waypoint};
use core::fmt;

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
    /// `waypoints[index].vertical` (its altitude).
    Altitude {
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
            Self::Altitude { index } => write!(f, "waypoints[{index}].vertical.altitude_m"),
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
    /// Fewer than `min` way-points in an upload (or an empty page).
    WaypointCount {
        /// Way-points given.
        count: usize,
        /// Fewest allowed.
        min: usize,
    },
    /// More way-points than the mission's `total_waypoints` announced.
    MoreThanAnnounced {
        /// Way-points the mission would have with this message.
        count: usize,
        /// The announced total.
        total: usize,
    },
    /// A page does not continue the way-points received so far.
    PageOutOfOrder {
        /// The page's first index.
        first_index: u32,
        /// The index it must have: the number of way-points received.
        expected: usize,
    },
    /// The vehicle's mission window has no room for the page yet.
    WindowFull {
        /// Way-points in the page.
        needed: usize,
        /// Free places in the window.
        free: usize,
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
    /// The altitude of the leg ending at way-point `index` is outside (0, max].
    BadAltitude {
        /// Way-point index.
        index: usize,
        /// The altitude, m.
        value_m: f32,
        /// Largest altitude, m.
        max_m: f32,
    },
    /// The altitude leg ending at way-point `index` is not level.
    SlopedAltitudeLeg {
        /// Way-point index.
        index: usize,
        /// Down coordinate of the leg's start, m.
        from_down_m: f32,
        /// Down coordinate of way-point `index`, m.
        to_down_m: f32,
    },
}

impl fmt::Display for MissionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { field, value } => write!(f, "{field} = {value} is not finite"),
            Self::WaypointCount { count, min } => {
                let noun = if count == 1 {
                    "way-point"
                } else {
                    "way-points"
                };
                write!(f, "waypoints has {count} {noun}; at least {min} are needed")
            }
            Self::MoreThanAnnounced { count, total } => write!(
                f,
                "waypoints: {count} way-points sent, more than the total_waypoints = {total} \
                 announced"
            ),
            Self::PageOutOfOrder {
                first_index,
                expected,
            } => write!(
                f,
                "page first_index = {first_index} does not continue the {expected} way-points \
                 received (expected {expected})"
            ),
            Self::WindowFull { needed, free } => write!(
                f,
                "page of {needed} way-points does not fit the mission window ({free} free)"
            ),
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
            Self::BadAltitude {
                index,
                value_m,
                max_m,
            } => write!(
                f,
                "waypoints[{index}].vertical.altitude_m = {value_m} is out of range (0, {max_m}]"
            ),
            Self::SlopedAltitudeLeg {
                index,
                from_down_m,
                to_down_m,
            } => write!(
                f,
                "waypoints[{index}].position_ned_m[2] = {to_down_m} differs from the leg start's \
                 {from_down_m}: an altitude leg must be level (its depth follows the seabed)"
            ),
        }
    }
}

/// Checks an upload (module doc) and returns the frame of its first leg.
pub fn check_upload(m: &MissionStart, max_speed_mps: f32) -> Result<LegFrame, MissionError> {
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
    let too_few = MissionError::WaypointCount {
        count,
        min: MIN_WAYPOINTS,
    };
    if count < MIN_WAYPOINTS {
        return Err(too_few);
    }
    let total = usize::try_from(m.total_waypoints).unwrap_or(usize::MAX);
    if count > total {
        return Err(MissionError::MoreThanAnnounced { count, total });
    }
    check_waypoints(None, 0, &m.waypoints, max_speed_mps)?;
    match (m.waypoints.first(), m.waypoints.get(1)) {
        (Some(a), Some(b)) => {
            LegFrame::new(a.position_ned_m, b.position_ned_m).ok_or(MissionError::ZeroLengthLeg {
                index: 1,
                position_ned_m: b.position_ned_m,
            })
        }
        _ => Err(too_few),
    }
}

/// Checks way-points `ws`, the mission's way-points `first_index ..`, that follow `previous`
/// (the way-point before them, when held): checks 3 to 5 of the module doc.
pub fn check_waypoints(
    previous: Option<&Waypoint>,
    first_index: usize,
    ws: &[Waypoint],
    max_speed_mps: f32,
) -> Result<(), MissionError> {
    for (k, w) in ws.iter().enumerate() {
        let index = first_index + k;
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
    for (k, w) in ws.iter().enumerate() {
        let index = first_index + k;
        // The mission's first way-point ends no leg: its speed is not used.
        if index > 0 && !(w.speed_mps > 0.0 && w.speed_mps <= max_speed_mps) {
            return Err(MissionError::BadSpeed {
                index,
                value_mps: w.speed_mps,
                max_mps: max_speed_mps,
            });
        }
    }
    let mut prev = previous;
    for (k, w) in ws.iter().enumerate() {
        if let Some(p) = prev {
            if LegFrame::new(p.position_ned_m, w.position_ned_m).is_none() {
                return Err(MissionError::ZeroLengthLeg {
                    index: first_index + k,
                    position_ned_m: w.position_ned_m,
                });
            }
        }
        prev = Some(w);
    }
    super::altitude::check_vertical(previous, first_index, ws)
}

#[cfg(test)]
#[path = "mission_check_tests.rs"]
mod tests;
