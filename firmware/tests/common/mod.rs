//! Shared test fixtures of the firmware's integration tests: the vehicle, a booted autopilot,
//! mission uploads, one step through `handle`, and a byte sink for `FirmwareLink`.
//! [`tracking`] holds the failsafe and robustness tests' tracking set-up.
#![allow(dead_code)]
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
pub mod strategies;
pub mod tracking;

use std::sync::OnceLock;

use firmware::model::VehicleParams;
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use protocol::{
    ActuatorCommand, HostBound, MissionUpload, SensorFrame, Telemetry, VehicleBound, Waypoint,
};

/// The shipped HUGIN-1000 approximation (vehicles/hugin-1000.toml).
pub fn hugin() -> VehicleParams {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../vehicles/hugin-1000.toml");
    let text = std::fs::read_to_string(path).expect("vehicle file");
    let p: VehicleParams = toml::from_str(&text).expect("vehicle parses");
    p.validate().expect("vehicle valid");
    p
}

/// Byte sink for `FirmwareLink` output in tests: appends everything written.
pub struct Sink<'a>(pub &'a mut Vec<u8>);

impl embedded_io::ErrorType for Sink<'_> {
    type Error = core::convert::Infallible;
}

impl embedded_io::Write for Sink<'_> {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.0.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// A freshly booted autopilot with the default configuration and tuning (synthesis runs
/// once; clones are cheap).
pub fn autopilot() -> Autopilot {
    static TEMPLATE: OnceLock<Autopilot> = OnceLock::new();
    TEMPLATE
        .get_or_init(|| {
            Autopilot::new(hugin(), AutopilotConfig::default(), DEFAULT_TUNING)
                .expect("autopilot builds")
        })
        .clone()
}

/// A mission upload (seq 0) through `points` at 1.5 m/s, depth references, 20 m look-ahead.
pub fn mission(points: &[[f32; 3]]) -> MissionUpload {
    MissionUpload {
        seq: 0,
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m: 10.0,
        total_waypoints: points.len() as u32,
        waypoints: points
            .iter()
            .map(|p| Waypoint {
                vertical: protocol::VerticalReference::Depth,
                position_ned_m: *p,
                speed_mps: 1.5,
            })
            .collect(),
    }
}

/// One sensor frame through `handle`: the actuator command and the telemetry of the step.
pub fn step(ap: &mut Autopilot, f: &SensorFrame) -> (ActuatorCommand, Telemetry) {
    match ap.handle(&VehicleBound::Sensor(*f)).as_slice() {
        [HostBound::Actuator(c), HostBound::Telemetry(t)] => (*c, *t),
        other => panic!("a sensor frame gets actuator + telemetry, got {other:?}"),
    }
}

/// Propeller stopped and both rudders at zero.
pub fn is_neutral(c: &ActuatorCommand) -> bool {
    c.rpm == 0.0 && c.dive_rudder_rad == 0.0 && c.steering_rudder_rad == 0.0
}

/// (rpm, dive rudder, steering rudder) of a command.
pub fn outputs(c: &ActuatorCommand) -> [f32; 3] {
    [c.rpm, c.dive_rudder_rad, c.steering_rudder_rad]
}
