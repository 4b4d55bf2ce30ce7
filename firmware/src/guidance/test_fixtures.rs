//! Shared fixtures of the guidance unit tests.
use super::{MissionStart, Vertical, Waypoint};

/// A mission start with every point as a depth way-point at 1.5 m/s, 20 m look-ahead both
/// ways and the given acceptance radius.
pub(crate) fn mission_start(points: &[[f32; 3]], acceptance_radius_m: f32) -> MissionStart {
    let mut waypoints = heapless::Vec::new();
    for p in points {
        waypoints
            .push(Waypoint {
                vertical: Vertical::Depth,
                position_ned_m: *p,
                speed_mps: 1.5,
            })
            .unwrap();
    }
    MissionStart {
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m,
        total_waypoints: points.len() as u32,
        waypoints,
    }
}
