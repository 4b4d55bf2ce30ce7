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

/// The shipped tuning and configuration as the f64 synthesis takes them, and the pole
/// reference speed (m/s) of the loop's pole scaling `min(u / u_ref, 1)` (as `Autopilot` does).
pub fn default_synthesis_tuning() -> (firmware::gains::synthesis::SynthesisTuning<f64>, f64) {
    let cfg = AutopilotConfig::default();
    let t = DEFAULT_TUNING;
    let base = firmware::gains::synthesis::SynthesisTuning {
        surge_pitch_poles: t.surge_pitch_poles.map(f64::from),
        yaw_poles: t.yaw_poles.map(f64::from),
        thrust_weight: f64::from(cfg.thrust_weight),
        k_sigma_pitch: f64::from(t.k_sigma_pitch),
    };
    (base, f64::from(cfg.pole_reference_speed_mps))
}

/// A freshly booted autopilot with the default configuration and tuning (synthesis runs
/// once; clones are cheap).
pub fn autopilot() -> Autopilot {
    static TEMPLATE: OnceLock<Autopilot> = OnceLock::new();
    TEMPLATE
        .get_or_init(|| {
            Autopilot::new(hugin(), AutopilotConfig::default(), DEFAULT_TUNING)
                .map(keyed)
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

/// The link key of the tests (key id [`TEST_KEY_ID`]).
pub const TEST_KEY: [u8; protocol::auth::KEY_LEN] = [0x5a; protocol::auth::KEY_LEN];
/// The key id of [`TEST_KEY`].
pub const TEST_KEY_ID: u8 = 7;
/// The vehicle session of the tests' autopilots.
pub const TEST_SESSION: u32 = 0x5e55_1017;

/// The tests' key.
pub fn test_key() -> protocol::auth::LinkKey {
    protocol::auth::LinkKey::new(TEST_KEY_ID, &TEST_KEY)
}

/// `ap` verifying with the tests' key in the tests' session.
pub fn keyed(ap: firmware::Autopilot) -> firmware::Autopilot {
    ap.with_link_key(test_key(), TEST_SESSION)
}

/// Counter of [`signed`]: one for the whole test binary, so it rises for every autopilot.
static COUNTER: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);

/// `request` signed with the tests' key and session and the next counter.
pub fn signed(request: protocol::Request) -> protocol::VehicleBound {
    let counter = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
    let tag = test_key().tag(TEST_SESSION, counter, &request);
    protocol::VehicleBound::Request(protocol::SignedRequest {
        request,
        auth: protocol::Auth {
            key_id: TEST_KEY_ID,
            session: TEST_SESSION,
            counter,
            tag,
        },
    })
}
