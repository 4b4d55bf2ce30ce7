//! The mission as guidance takes it: way-points, the start of a mission and its pages (the
//! wire's upload and page messages are converted to these in `crate::wire`).

use heapless::Vec;

/// Way-points of one page (the start of a mission or a later page), at most.
pub const PAGE_WAYPOINTS: usize = 16;

/// One way-point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// Position, NED m.
    pub position_ned_m: [f32; 3],
    /// Speed of the leg ending here, m/s (the first way-point's is unused).
    pub speed_mps: f32,
    /// Vertical reference of the leg ending here.
    pub vertical: Vertical,
}

/// Vertical reference of a leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Vertical {
    /// Follow the way-points' down coordinates.
    Depth,
    /// Hold this altitude above the seabed, m (> 0), from the DVL (`guidance::altitude`).
    Altitude(f32),
}

/// The start of a mission: its guidance geometry, its length and its first way-points.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionStart {
    /// Horizontal look-ahead Delta_y, m.
    pub lookahead_horizontal_m: f32,
    /// Vertical look-ahead Delta_z, m.
    pub lookahead_vertical_m: f32,
    /// Sphere-of-acceptance radius, m.
    pub acceptance_radius_m: f32,
    /// Way-points in the whole mission.
    pub total_waypoints: u32,
    /// Way-points `0 ..` of the mission.
    pub waypoints: Vec<Waypoint, PAGE_WAYPOINTS>,
}

/// Further way-points of a mission.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointPage {
    /// Mission index of the first way-point.
    pub first_index: u32,
    /// Way-points `first_index ..`.
    pub waypoints: Vec<Waypoint, PAGE_WAYPOINTS>,
}
