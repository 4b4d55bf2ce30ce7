//! 3-D cross-track autopilot for underactuated AUVs: Line-of-Sight guidance and two
//! sliding-mode controllers designed by pole placement and a zero-eigenvalue sliding surface.
//!
//! Method: E. Børhaug and K. Y. Pettersen, "Cross-track control for underactuated autonomous
//! vehicles", Proceedings of the 44th IEEE Conference on Decision and Control (CDC), 2005;
//! how this crate implements it: docs/design.md, deviations from it: docs/deviations.md.
//!
//! # Example
//!
//! Build the autopilot from a vehicle file with its link key, upload a mission, arm, start and
//! run one step; every request is signed (protocol SPEC.md section 9). A
//! board does the same with bytes through [`link::FirmwareLink`]; the host-runnable
//! `examples/host_autopilot.rs` shows both (`cargo run -p firmware --example host_autopilot`).
//!
//! ```rust
//! use firmware::model::VehicleParams;
//! use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
//! use protocol::auth::{LinkKey, Signer};
//! use protocol::{
//!     valid, Command, CommandRequest, HostBound, MissionUpload, Mode, Request, SensorFrame,
//!     VehicleBound, VerticalReference, Waypoint, HEARTBEAT,
//! };
//!
//! let toml = include_str!("../../vehicles/hugin-1000.toml");
//! let params: VehicleParams = toml::from_str(toml).expect("vehicle file parses");
//! // The session is this boot's nonce: a board draws it from its RNG.
//! let mut ap = Autopilot::new(params, AutopilotConfig::default(), DEFAULT_TUNING)
//!     .expect("vehicle and tuning are valid")
//!     .with_link_key(LinkKey::development(), 0x1234_5678);
//!
//! // Arming needs a compatible heartbeat from the host and a mission. The vehicle's heartbeat
//! // names its key id and session, which the host signs its requests for.
//! let reply = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
//! let Some(HostBound::Heartbeat(hb)) = reply.last() else { panic!("{reply:?}") };
//! let mut host = Signer::new(LinkKey::development(), hb.session);
//! let wp = |n: f32, e: f32| Waypoint {
//!     position_ned_m: [n, e, 20.0],
//!     speed_mps: 1.5,
//!     vertical: VerticalReference::Depth,
//! };
//! let mission = MissionUpload {
//!     seq: 1,
//!     lookahead_horizontal_m: 20.0,
//!     lookahead_vertical_m: 20.0,
//!     acceptance_radius_m: 10.0,
//!     total_waypoints: 2,
//!     waypoints: [wp(0.0, 0.0), wp(200.0, 0.0)].into_iter().collect(),
//! };
//! let reply = ap.handle(&host.sign(Request::Mission(mission)));
//! assert_eq!(reply.last(), Some(&HostBound::Ack(1)));
//! for (seq, command) in [(2, Command::Arm), (3, Command::Start)] {
//!     let reply = ap.handle(&host.sign(Request::Command(CommandRequest { seq, command })));
//!     assert_eq!(reply.last(), Some(&HostBound::Ack(seq)));
//! }
//!
//! // One sensor frame in: an actuator command and telemetry out.
//! let frame = SensorFrame {
//!     seq: 1,
//!     time_ms: 100,
//!     position_ned_m: [0.0, 5.0, 20.0],
//!     attitude_rad: [0.0; 3],
//!     velocity_body_mps: [1.5, 0.0, 0.0],
//!     water_velocity_body_mps: None,
//!     rates_body_radps: [0.0; 3],
//!     valid: valid::ALL,
//!     altitude_m: None,
//! };
//! let replies = ap.handle(&VehicleBound::Sensor(frame));
//! let Some(HostBound::Actuator(cmd)) = replies.first() else {
//!     panic!("a sensor frame is answered by an actuator command: {replies:?}");
//! };
//! let limits = &ap.params().actuation;
//! assert_eq!(cmd.mode, Mode::Tracking);
//! assert!(cmd.rpm.is_finite() && cmd.rpm.abs() <= limits.rpm_max);
//! assert!(cmd.dive_rudder_rad.abs() <= limits.rudder_max_rad);
//! assert!(cmd.steering_rudder_rad.abs() <= limits.rudder_max_rad);
//! assert!(matches!(replies.last(), Some(HostBound::Telemetry(_))));
//! ```
#![no_std]
// Lints: `[workspace.lints]` in the root Cargo.toml (unsafe code denied: `math::sqrt` is the
// one `allow`ed exception, the FPU's `vsqrt.f32`; no panic paths), and here no lossy casts
// outside the tests.
#![cfg_attr(
    not(test),
    deny(
        clippy::cast_possible_truncation,
        clippy::cast_possible_wrap,
        clippy::cast_sign_loss
    )
)]

pub mod autopilot;
pub mod config;
pub mod control;
pub mod gains;
pub mod guidance;
pub mod limits;
pub mod link;
pub mod math;
pub mod model;
pub mod navigation;
pub mod pwm;
pub mod wire;

pub use autopilot::{Autopilot, AutopilotError, Replies};
pub use config::{AutopilotConfig, DEFAULT_TUNING};
