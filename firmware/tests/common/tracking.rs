//! Fixtures of the failsafe and robustness tests (robustness_*.rs): an autopilot tracking a
//! three-way-point mission with a 3-D leg, and plausible frames near its first leg.
use super::{autopilot, mission, step};
use firmware::{Autopilot, AutopilotConfig};
use protocol::{
    valid, ActuatorCommand, Command, CommandRequest, HostBound, MissionUpload, Mode, Request,
    SensorFrame, VehicleBound, HEARTBEAT,
};

/// The default configuration.
pub fn cfg() -> AutopilotConfig {
    AutopilotConfig::default()
}

/// Actuator limits, from the vehicle file (independent of the controller's copy).
pub struct Limits {
    /// Propeller speed limit, rpm.
    pub rpm_max: f32,
    /// Rudder angle limit, rad.
    pub rudder_max: f32,
    /// Rudder rate limit, rad/s.
    pub rudder_rate: f32,
}

/// The vehicle file's actuator limits.
pub fn limits() -> Limits {
    let a = super::hugin().actuation;
    Limits {
        rpm_max: a.rpm_max,
        rudder_max: a.rudder_max_rad,
        rudder_rate: a.rudder_rate_max_radps,
    }
}

/// The answer to a request: the ack or nack, which is always the last reply (an accepted
/// abort sends a neutral actuator command before it).
pub fn request(ap: &mut Autopilot, msg: VehicleBound) -> Option<HostBound> {
    ap.handle(&msg).last().cloned()
}

/// Sends `command` (seq 9); true if it was acked.
pub fn command(ap: &mut Autopilot, command: Command) -> bool {
    let reply = request(
        ap,
        super::signed(Request::Command(CommandRequest { seq: 9, command })),
    );
    reply == Some(HostBound::Ack(9))
}

/// 2 km north at 100 m depth, then 1 km east while climbing 100 m (a 3-D leg).
pub fn test_mission() -> MissionUpload {
    MissionUpload {
        seq: 3,
        ..mission(&[
            [0.0, 0.0, 100.0],
            [2000.0, 0.0, 100.0],
            [2000.0, 1000.0, 0.0],
        ])
    }
}

/// Heartbeat, [`test_mission`], Arm, Start: the autopilot tracks.
pub fn start_tracking(ap: &mut Autopilot) {
    let _ = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    assert_eq!(
        request(ap, super::signed(Request::Mission(test_mission()))),
        Some(HostBound::Ack(3))
    );
    assert!(command(ap, Command::Arm));
    assert!(command(ap, Command::Start));
    assert_eq!(ap.mode(), Mode::Tracking);
}

/// A fresh autopilot tracking [`test_mission`].
pub fn tracking() -> Autopilot {
    let mut ap = autopilot();
    start_tracking(&mut ap);
    ap
}

/// Frame k of a plausible run near the first leg at 0.4 m/s (engaged, propeller running after
/// a few seconds): seq k, time 100 k ms.
pub fn cruise(k: u32) -> SensorFrame {
    let t = k as f32 * 0.1;
    SensorFrame {
        altitude_m: None,
        seq: k,
        time_ms: k * 100,
        position_ned_m: [40.0 + 0.4 * t, -20.0 + 0.05 * t, 90.0 + 0.02 * t],
        attitude_rad: [
            0.01,
            -0.05 + 0.02 * (0.3 * t).sin(),
            -0.3 + 0.1 * (0.2 * t).sin(),
        ],
        velocity_body_mps: [0.4, -0.04, 0.01],
        water_velocity_body_mps: None,
        rates_body_radps: [0.0, 0.006 * (0.3 * t).cos(), 0.02 * (0.2 * t).cos()],
        valid: valid::ALL,
    }
}

/// The commands of `frames`, one step each.
pub fn run(
    ap: &mut Autopilot,
    frames: impl IntoIterator<Item = SensorFrame>,
) -> Vec<ActuatorCommand> {
    frames.into_iter().map(|f| step(ap, &f).0).collect()
}

/// One step as compared for "same state": the command, the references and sliding surfaces.
pub type Trace = (ActuatorCommand, [f32; 3], [f32; 2]);

/// Commands plus controller internals for a state comparison.
pub fn trace(ap: &mut Autopilot, frames: impl IntoIterator<Item = SensorFrame>) -> Vec<Trace> {
    frames
        .into_iter()
        .map(|f| {
            let (c, t) = step(ap, &f);
            (c, t.reference, t.sliding)
        })
        .collect()
}

/// `frames` on a fresh autopilot: what a clean controller state gives.
pub fn fresh_trace(frames: impl IntoIterator<Item = SensorFrame>) -> Vec<Trace> {
    trace(&mut tracking(), frames)
}

/// Frames k in `range` with their time shifted by `shift_ms` (seq unchanged).
pub fn shifted(
    range: std::ops::RangeInclusive<u32>,
    shift_ms: u32,
) -> impl Iterator<Item = SensorFrame> {
    range.map(move |k| SensorFrame {
        time_ms: cruise(k).time_ms + shift_ms,
        ..cruise(k)
    })
}

/// Ways a frame is invalid: non-finite, out of range, flagged invalid.
pub fn spoil(f: SensorFrame, how: usize) -> SensorFrame {
    let mut f = f;
    match how % 6 {
        0 => f.position_ned_m[1] = f32::NAN,
        1 => f.velocity_body_mps[0] = f32::INFINITY,
        2 => f.rates_body_radps[2] = 50.0,
        3 => f.attitude_rad[1] = 1.6,
        4 => f.valid = valid::ALL & !valid::ATTITUDE,
        _ => f.position_ned_m[0] = 3.0e6,
    }
    f
}
