//! Guidance: the leg frame, Line-of-Sight angles (eqs. (8)-(13)) and way-point switching.
pub mod leg;
pub mod los;
pub mod mission;
pub mod window;

pub use leg::{LegFrame, PathErrors};
pub use los::{los_angles, los_rates, IntegralLos, LosAngles};
pub use mission::{LegSwitch, Mission, MissionError, MissionGeometry, PageAccepted};
pub use window::WaypointWindow;
