//! Guidance: the leg frame, Line-of-Sight angles (eqs. (8)-(13)) and way-point switching.
pub mod leg;
pub mod los;
pub mod mission;
pub mod mission_check;

pub use leg::{LegFrame, PathErrors};
pub use los::{los_angles, los_rates, IntegralLos, LosAngles};
pub use mission::{LegSwitch, Mission, MissionGeometry};
pub use mission_check::{MissionError, MissionField, MIN_WAYPOINTS};
