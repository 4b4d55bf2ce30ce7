//! Directional message definitions (vehicle-bound and host-bound).
//!
//! Conventions for every field: SI units, angles in radians, positions in the local NED frame
//! (north, east, down; z positive down), velocities and rates in the body frame (x forward,
//! y starboard, z down). Floats are plain `f32`; no math-library types cross the wire.

use heapless::Vec;
use postcard_schema::Schema;
use serde::{Deserialize, Serialize};

pub use crate::auth::{Auth, AuthCounters, SignedRequest, VehicleHeartbeat};

/// Most way-points one mission message ([`MissionUpload`] or [`MissionPage`]) carries.
pub const MAX_PAGE_WAYPOINTS: usize = 16;

/// Way-points the vehicle holds at once (its mission window). A mission of any length is
/// streamed through it: the vehicle drops the way-points behind the active leg, and the host
/// sends the next [`MissionPage`] when the window has room for it (SPEC.md section 5.3).
pub const MISSION_WINDOW_WAYPOINTS: usize = 32;

/// Bit flags of [`SensorFrame::valid`]: which sensor groups hold fresh, trusted data.
pub mod valid {
    /// `position_ned_m` is valid.
    pub const POSITION: u8 = 1 << 0;
    /// `attitude_rad` is valid.
    pub const ATTITUDE: u8 = 1 << 1;
    /// `velocity_body_mps` is valid.
    pub const VELOCITY: u8 = 1 << 2;
    /// `rates_body_radps` is valid.
    pub const RATES: u8 = 1 << 3;
    /// All groups valid.
    pub const ALL: u8 = POSITION | ATTITUDE | VELOCITY | RATES;
}

/// One navigation sample: the tick of the control loop (one step per fresh frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct SensorFrame {
    /// Sequence number, incremented by one per frame by the sender.
    pub seq: u32,
    /// Sample time, milliseconds since the host's epoch (monotonic).
    pub time_ms: u32,
    /// Position (north, east, down) in metres, local NED frame.
    pub position_ned_m: [f32; 3],
    /// Euler angles (roll phi, pitch theta, yaw psi) in radians, zyx convention, NED to body.
    pub attitude_rad: [f32; 3],
    /// Body-frame velocity (u surge, v sway, w heave) in m/s relative to the ground (INS or
    /// DVL bottom track): what the guidance's track-error rates are computed from.
    pub velocity_body_mps: [f32; 3],
    /// Body-frame velocity (u, v, w) in m/s relative to the water (DVL water track), when the
    /// navigation system has it: what the control model's dynamics are written in (Fossen
    /// (2011) section 8.3). `None` when unavailable; the autopilot then subtracts its last
    /// current estimate from the over-ground velocity.
    pub water_velocity_body_mps: Option<[f32; 3]>,
    /// Body-frame angular rates (p roll, q pitch, r yaw) in rad/s.
    pub rates_body_radps: [f32; 3],
    /// Validity flags, see [`valid`].
    pub valid: u8,
    /// Altitude above the seabed in metres (>= 0) from the DVL's bottom track, measured along
    /// the vertical of the NED frame. `None` when the DVL has no bottom lock (out of range,
    /// dropout) or the vehicle has no DVL.
    pub altitude_m: Option<f32>,
}

/// Vertical reference of the leg that ends at a way-point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub enum VerticalReference {
    /// Follow the way-points' down coordinates: the paper's vertical path.
    Depth,
    /// Hold this altitude above the seabed in metres (> 0), as measured by the DVL. The leg's
    /// down coordinates are then not tracked; the way-point is reached in the horizontal plane.
    Altitude(f32),
}

/// One way-point of a mission.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct Waypoint {
    /// Position (north, east, down) in metres, local NED frame.
    pub position_ned_m: [f32; 3],
    /// Desired surge speed in m/s on the leg that ends at this way-point (> 0).
    pub speed_mps: f32,
    /// Vertical reference on the leg that ends at this way-point.
    pub vertical: VerticalReference,
}

/// A new mission: the guidance geometry, the mission's length and its first way-points. The
/// remaining way-points follow in [`MissionPage`]s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Schema)]
pub struct MissionUpload {
    /// Request sequence number, echoed in the ack/nack.
    pub seq: u32,
    /// Horizontal look-ahead distance Delta_y in metres (> 0), eq. (9).
    pub lookahead_horizontal_m: f32,
    /// Vertical look-ahead distance Delta_z in metres (> 0), eq. (8).
    pub lookahead_vertical_m: f32,
    /// Radius of the sphere of acceptance around each way-point, metres (> 0).
    pub acceptance_radius_m: f32,
    /// Number of way-points in the whole mission (at least 2; any length: the way-points after
    /// this message's follow in [`MissionPage`]s).
    pub total_waypoints: u32,
    /// The mission's first way-points in order (index 0 ..); the first is where the first leg
    /// starts. At least 2, at most `total_waypoints`.
    pub waypoints: Vec<Waypoint, MAX_PAGE_WAYPOINTS>,
}

/// The next way-points of the mission being flown (or armed), appended to the vehicle's window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Schema)]
pub struct MissionPage {
    /// Request sequence number, echoed in the ack/nack.
    pub seq: u32,
    /// Mission index of the page's first way-point: the number of way-points sent before it.
    pub first_index: u32,
    /// Way-points in order (at least 1).
    pub waypoints: Vec<Waypoint, MAX_PAGE_WAYPOINTS>,
}

/// Controller tuning: the human settings that gain synthesis turns into coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct ControllerTuning {
    /// Closed-loop poles of the surge/heave/pitch subsystem (int u, u, w, q), 1/s, real, < 0,
    /// distinct.
    pub surge_pitch_poles: [f32; 4],
    /// Closed-loop poles of the sway/yaw subsystem (v, r), 1/s, real, < 0, distinct.
    pub yaw_poles: [f32; 2],
    /// Sliding-surface gain k_sigma1 of eq. (33), 1/s (> 0).
    pub k_sigma_pitch: f32,
    /// Sliding-surface gain k_sigma2 of the yaw controller, 1/s (> 0).
    pub k_sigma_yaw: f32,
    /// Natural frequency of the pitch/yaw reference filters, rad/s (> 0).
    pub reference_bandwidth_radps: f32,
    /// Natural frequency of the surge-speed reference filter, rad/s (> 0).
    pub speed_bandwidth_radps: f32,
    /// Magnitude limit of the pitch reference theta_d, radians (0, 1.2].
    pub pitch_reference_limit_rad: f32,
    /// Integral-LOS gain (1/s); 0 disables integral LOS.
    pub integral_los_gain: f32,
}

/// What the autopilot does when an operational limit is violated (or on any failsafe).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub enum FailsafeAction {
    /// Propeller stopped, rudders neutral (a positively buoyant vehicle rises by itself).
    Stop,
    /// Controlled ascent: propeller at `rpm` (> 0), dive rudder driving the pitch to
    /// `pitch_rad` (nose up, > 0), heading held, until the depth is below 1 m; then as `Stop`.
    Surface {
        /// Propeller speed during the ascent, revolutions per minute.
        rpm: f32,
        /// Pitch reference of the ascent, radians (nose up).
        pitch_rad: f32,
    },
}

/// Where the vehicle may be, in the local NED frame's horizontal plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub enum OperatingArea {
    /// No horizontal limit.
    Unlimited,
    /// An axis-aligned box: north within `north_m` = [min, max] and east within `east_m`,
    /// metres, min < max.
    Box {
        /// North bounds [min, max], metres.
        north_m: [f32; 2],
        /// East bounds [min, max], metres.
        east_m: [f32; 2],
    },
}

/// Operational limits: the envelope whose violation is a failsafe, and the failsafe action.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct OperationalLimits {
    /// Maximum depth, metres (> 0).
    pub max_depth_m: f32,
    /// Minimum altitude above the seabed while the DVL has bottom lock, metres (>= 0; 0 never
    /// trips).
    pub min_altitude_m: f32,
    /// Maximum |pitch|, radians (0, 1.5].
    pub max_pitch_rad: f32,
    /// Maximum |vertical speed| (rate of change of depth over ground), m/s (> 0).
    pub max_vertical_speed_mps: f32,
    /// Horizontal operating area.
    pub area: OperatingArea,
    /// What a failsafe does.
    pub action: FailsafeAction,
    /// Release the drop weight on failsafe (status bit [`status::DROP_WEIGHT`]).
    pub drop_weight: bool,
}

/// An operational-limits upload request.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct LimitsUpload {
    /// Request sequence number, echoed in the ack/nack.
    pub seq: u32,
    /// The new limits; validated before they take effect.
    pub limits: OperationalLimits,
}

/// Operator commands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub enum Command {
    /// Idle -> Armed: checks mission, tuning and schema, clears controller state.
    Arm,
    /// Armed -> Tracking(leg 0).
    Start,
    /// Any mode -> Failsafe (propeller stopped, rudders neutral).
    Abort,
    /// Stop the loop and leave (emulated boards exit).
    Shutdown,
    /// Override the desired surge speed in m/s (> 0) from now on; 0 returns to per-leg speeds.
    SetSpeed(f32),
}

/// A command request.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct CommandRequest {
    /// Request sequence number, echoed in the ack/nack.
    pub seq: u32,
    /// What to do.
    pub command: Command,
}

/// A parameter upload request.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct ParamUpload {
    /// Request sequence number, echoed in the ack/nack.
    pub seq: u32,
    /// The new tuning; validated and synthesised before it takes effect.
    pub tuning: ControllerTuning,
}

/// Liveness and schema identity, sent by both sides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct Heartbeat {
    /// Protocol version, see [`crate::PROTOCOL_VERSION`].
    pub protocol_version: u16,
    /// Schema fingerprint, see [`crate::SCHEMA_FINGERPRINT`].
    pub schema_fingerprint: u32,
}

/// What the key authorises: every host-to-vehicle request that changes the vehicle's state.
/// It crosses the link only inside a [`SignedRequest`] (SPEC.md section 9).
// No heap on the vehicle, so the way-points stay inline: one decoded message is at most
// `size_of::<VehicleBound>()` (one page of way-points), which is the point of a fixed-size
// decoder.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Schema)]
pub enum Request {
    /// A new mission.
    Mission(MissionUpload),
    /// New controller tuning.
    Params(ParamUpload),
    /// An operator command.
    Command(CommandRequest),
    /// The next way-points of the loaded mission.
    MissionPage(MissionPage),
    /// New operational limits.
    Limits(LimitsUpload),
}

impl Request {
    /// The request's sequence number, echoed in its ack or nack.
    pub fn seq(&self) -> u32 {
        match self {
            Self::Mission(m) => m.seq,
            Self::Params(p) => p.seq,
            Self::Command(c) => c.seq,
            Self::MissionPage(p) => p.seq,
            Self::Limits(l) => l.seq,
        }
    }
}

/// Messages from the host (simulator or navigation computer) to the vehicle autopilot.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Schema)]
pub enum VehicleBound {
    /// A navigation sample; the autopilot answers with one actuator command. Not signed
    /// (SPEC.md section 9.4).
    Sensor(SensorFrame),
    /// A request with its authentication tag; answered by ack or nack.
    Request(SignedRequest),
    /// The host's schema identity.
    Heartbeat(Heartbeat),
}

/// Autopilot modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Schema)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Mode {
    /// Powered, not armed: outputs neutral.
    Idle,
    /// Armed, waiting for Start: outputs neutral.
    Armed,
    /// Following the mission.
    Tracking,
    /// Last way-point reached: propeller stopped, rudders neutral.
    Complete,
    /// Safe state: the failsafe action of the operational limits, `Stop` by default (propeller
    /// stopped, rudders neutral; a positively buoyant AUV surfaces) or `Surface`.
    Failsafe,
}

/// Why the autopilot is in failsafe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Schema)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FailsafeReason {
    /// Not in failsafe.
    None,
    /// Sensor frames stopped arriving (frame time or board time).
    StaleSensor,
    /// Non-finite or out-of-range sensor values for longer than the grace period.
    InvalidSensor,
    /// Operator abort.
    Abort,
    /// Depth beyond the operating envelope.
    DepthLimit,
    /// Pitch beyond the operating envelope.
    PitchLimit,
    /// Altitude above the seabed below the minimum (with bottom lock).
    AltitudeLimit,
    /// Vertical speed beyond the operating envelope.
    VerticalSpeedLimit,
    /// Position outside the operating area.
    AreaLimit,
}

/// Which vertical reference the guidance is tracking.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Schema)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum VerticalMode {
    /// The leg's depth path.
    Depth,
    /// Altitude above the seabed from the DVL.
    Altitude,
    /// Altitude leg without bottom lock: depth hold at the last safe depth.
    BottomLockLost,
    /// Controlled ascent of the `Surface` failsafe action.
    Surfacing,
}

/// Bit flags of [`ActuatorCommand::status`].
pub mod status {
    /// Propeller command is at its RPM limit.
    pub const RPM_SATURATED: u8 = 1 << 0;
    /// Dive rudder command is at its deflection limit.
    pub const DIVE_RUDDER_SATURATED: u8 = 1 << 1;
    /// Steering rudder command is at its deflection limit.
    pub const STEERING_RUDDER_SATURATED: u8 = 1 << 2;
    /// The sensor frame answered was rejected (the output is the hold/failsafe output).
    pub const INPUT_REJECTED: u8 = 1 << 3;
    /// Fin authority is too low for attitude control (start-up from rest).
    pub const LOW_AUTHORITY: u8 = 1 << 4;
    /// The active leg's end way-point is reached but the next way-points of the mission have
    /// not arrived yet: the vehicle holds the active leg's line beyond its end.
    pub const MISSION_STARVED: u8 = 1 << 5;
    /// Release the drop weight (failsafe with `OperationalLimits::drop_weight`).
    pub const DROP_WEIGHT: u8 = 1 << 6;
    /// Failsafe with the `Surface` action: the command drives the controlled ascent (an
    /// output stage passes it through instead of going neutral).
    pub const SURFACING: u8 = 1 << 7;
}

/// The autopilot's answer to one sensor frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct ActuatorCommand {
    /// Sequence number of the sensor frame this command answers.
    pub seq: u32,
    /// Propeller speed command, revolutions per minute (positive = ahead).
    pub rpm: f32,
    /// Dive rudder (stern plane) deflection command delta_D, radians (+ = trailing edge down).
    pub dive_rudder_rad: f32,
    /// Steering rudder deflection command delta_S, radians (+ = trailing edge to port).
    pub steering_rudder_rad: f32,
    /// Mode after this step.
    pub mode: Mode,
    /// Status flags, see [`status`].
    pub status: u8,
}

/// Link error counters of one receiver (saturating).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, Schema)]
pub struct LinkCounters {
    /// Frames decoded and accepted.
    pub frames_ok: u32,
    /// Frames dropped: CRC mismatch.
    pub crc_errors: u32,
    /// Frames dropped: invalid COBS encoding.
    pub cobs_errors: u32,
    /// Frames dropped: CRC good but the payload is not a valid message.
    pub decode_errors: u32,
    /// Frames dropped: longer than the receive buffer.
    pub overflow_errors: u32,
}

/// Controller internals, published for tuning and monitoring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Schema)]
pub struct Telemetry {
    /// Sequence number of the sensor frame this telemetry belongs to.
    pub seq: u32,
    /// Mode after the step.
    pub mode: Mode,
    /// Failsafe reason (None outside failsafe).
    pub failsafe_reason: FailsafeReason,
    /// Index of the active leg (way-point k to k+1) in the whole mission.
    pub active_leg: u32,
    /// Along-track, cross-track (y) and vertical-track (z) errors in the leg frame, metres.
    pub path_error_m: [f32; 3],
    /// LOS angles (theta_LOS, psi_LOS), radians, eqs. (8)-(9), psi in NED.
    pub los_rad: [f32; 2],
    /// Filtered references (theta_d, psi_d) in radians and u_d in m/s.
    pub reference: [f32; 3],
    /// Sliding surfaces (sigma1, sigma2), eqs. (31) and (34).
    pub sliding: [f32; 2],
    /// Sensor frames rejected by input validation.
    pub rejected_frames: u32,
    /// The vehicle-side receiver's link counters.
    pub link: LinkCounters,
    /// The vertical reference tracked in this step.
    pub vertical_mode: VerticalMode,
    /// Requests refused by authentication since boot, by cause (SPEC.md section 9); `None`
    /// until the first refusal, which keeps the four counters off the wire (and off the
    /// step's encoding cost) while nothing was refused.
    pub auth: Option<AuthCounters>,
}

/// Why a request was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Schema)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum NackReason {
    /// A value is NaN or infinite.
    NonFinite,
    /// Fewer than 2 or more than the maximum way-points.
    WaypointCount,
    /// Two consecutive way-points coincide (zero-length leg).
    ZeroLengthLeg,
    /// A look-ahead distance or acceptance radius is not positive.
    BadGeometry,
    /// A leg speed is not positive or beyond the vehicle's range.
    BadSpeed,
    /// A requested pole is not strictly negative, or poles are not distinct.
    UnstablePoles,
    /// A gain or limit is out of its range.
    BadGain,
    /// Gain synthesis failed (uncontrollable, h^T B = 0, singular).
    SynthesisFailed,
    /// The command is not allowed in the current mode.
    WrongMode,
    /// No valid mission loaded.
    NoMission,
    /// The host's schema fingerprint differs from the vehicle's.
    SchemaMismatch,
    /// A mission page does not continue the way-points received so far (its `first_index` is
    /// not their count), or no mission is loaded.
    PageOutOfOrder,
    /// The vehicle's mission window has no room for the page yet; send it again after the
    /// vehicle has moved on (at least one leg).
    WindowFull,
    /// An operational limit or failsafe-action value is out of its range.
    BadLimits,
    /// The request's key id is not the vehicle's (SPEC.md section 9).
    UnknownKey,
    /// The request names another session than the vehicle's current one: signed before the
    /// vehicle's last reboot, or for another vehicle (SPEC.md section 9.3).
    StaleSession,
    /// The authentication tag does not match the request (wrong key, or a modified request).
    BadTag,
    /// The tag is good but the counter is not above the last accepted one: a replay.
    Replayed,
}

/// Messages from the vehicle autopilot to the host.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Schema)]
pub enum HostBound {
    /// Answer to a sensor frame.
    Actuator(ActuatorCommand),
    /// Controller internals of the same step.
    Telemetry(Telemetry),
    /// Request accepted; carries the request's sequence number.
    Ack(u32),
    /// Request refused; the previous mission/parameters stay active.
    Nack {
        /// The request's sequence number.
        seq: u32,
        /// Why.
        reason: NackReason,
    },
    /// The vehicle's schema identity and its authentication session.
    Heartbeat(VehicleHeartbeat),
}
