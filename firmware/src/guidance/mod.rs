//! Guidance: the leg frame, Line-of-Sight angles (eqs. (8)-(13)), way-point switching,
//! circular-arc fillets between legs, integral LOS on both axes and altitude guidance.
pub mod altitude;
pub mod integral;
pub mod leg;
pub mod los;
pub mod mission;
pub mod mission_check;
pub mod route;
pub mod steering;
#[cfg(test)]
mod test_fixtures;
pub mod turn;
pub mod waypoint;
pub mod window;

pub use altitude::{AltitudeGuidance, VerticalTarget};
pub use integral::IntegralLos3d;
pub use leg::{LegFrame, PathErrors};
pub use los::{los_angles, los_rates, IntegralLos, LosAngles};
pub use mission::{LegSwitch, Mission, MissionGeometry, PageAccepted};
pub use mission_check::{MissionError, MissionField, MIN_WAYPOINTS};
pub use route::{PathReference, Route, RouteEvent, TurnLimits};
pub use steering::{steer, Steering, SteeringInput};
pub use turn::{turn_radius_m, ArcErrors, Turn};
pub use waypoint::{MissionStart, Vertical, Waypoint, WaypointPage, PAGE_WAYPOINTS};
pub use window::{WaypointWindow, MISSION_WINDOW_WAYPOINTS};
