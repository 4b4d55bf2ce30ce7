//! The mode machine and the request path of `Autopilot::handle` (docs/design.md, Modes and
//! failsafes): arming rules, start/abort/re-arm, upload validation with "the previous mission and
//! parameters stay active" shown by behaviour, speed override, shutdown and mission completion.
//!
//! "Shown by behaviour" means: two autopilots fed identical sensor frames give identical
//! commands and telemetry, one of them having received the rejected request. Each such check is
//! paired with a control showing that an *accepted* change of the same kind does alter the
//! commands, so the comparison is able to fail.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use common::{autopilot, is_neutral, mission};

use std::sync::atomic::{AtomicU32, Ordering};

use firmware::link::FirmwareLink;
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use protocol::{
    valid, ActuatorCommand, Command, CommandRequest, ControllerTuning, FailsafeReason, Heartbeat,
    HostBound, MissionUpload, Mode, NackReason, ParamUpload, Request, SensorFrame, Telemetry,
    VehicleBound, VehicleHeartbeat, Waypoint, HEARTBEAT, MAX_PAGE_WAYPOINTS,
};
use serde::Serialize;

// ---------------------------------------------------------------- fixtures

/// Request sequence numbers: distinct per request, so an echoed seq is checked for real.
static REQUEST_SEQ: AtomicU32 = AtomicU32::new(7000);

fn next_seq() -> u32 {
    REQUEST_SEQ.fetch_add(1, Ordering::Relaxed)
}

/// Signs and sends one request and returns Ok on Ack, the reason on Nack; checks the echoed
/// seq.
fn request(ap: &mut Autopilot, req: Request) -> Result<(), NackReason> {
    let seq = req.seq();
    let is_abort = matches!(&req, Request::Command(c) if c.command == Command::Abort);
    let replies = ap.handle(&common::signed(req));
    let last = replies.last().expect("a request always gets a reply");
    if is_abort && matches!(last, HostBound::Ack(_)) {
        // An accepted abort also drives the actuators safe at once, before its ack.
        assert_eq!(
            replies.len(),
            2,
            "abort: neutral command + ack: {replies:?}"
        );
        match replies[0] {
            HostBound::Actuator(c) => {
                assert_eq!(
                    (c.rpm, c.dive_rudder_rad, c.steering_rudder_rad),
                    (0.0, 0.0, 0.0)
                );
                assert_eq!(c.mode, Mode::Failsafe);
            }
            ref other => panic!("abort must send a neutral actuator command first: {other:?}"),
        }
    } else {
        assert_eq!(replies.len(), 1, "one reply per request: {replies:?}");
    }
    match *last {
        HostBound::Ack(s) => {
            assert_eq!(s, seq, "ack echoes the request seq");
            Ok(())
        }
        HostBound::Nack { seq: s, reason } => {
            assert_eq!(s, seq, "nack echoes the request seq");
            Err(reason)
        }
        ref other => panic!("unexpected reply {other:?}"),
    }
}

fn command(ap: &mut Autopilot, command: Command) -> Result<(), NackReason> {
    let seq = next_seq();
    request(ap, Request::Command(CommandRequest { seq, command }))
}

fn upload_mission(ap: &mut Autopilot, m: &MissionUpload) -> Result<(), NackReason> {
    let mut m = m.clone();
    m.seq = next_seq();
    request(ap, Request::Mission(m))
}

fn upload_tuning(ap: &mut Autopilot, tuning: ControllerTuning) -> Result<(), NackReason> {
    let seq = next_seq();
    request(ap, Request::Params(ParamUpload { seq, tuning }))
}

fn heartbeat(ap: &mut Autopilot, hb: Heartbeat) {
    let replies = ap.handle(&VehicleBound::Heartbeat(hb));
    assert_eq!(
        replies.as_slice(),
        &[HostBound::Heartbeat(VehicleHeartbeat {
            schema: HEARTBEAT,
            key_id: common::TEST_KEY_ID,
            session: common::TEST_SESSION,
        })],
        "the vehicle answers every heartbeat with its own"
    );
}

/// A 2 km leg due north at 100 m depth.
fn north_leg() -> MissionUpload {
    mission(&[[0.0, 0.0, 100.0], [2000.0, 0.0, 100.0]])
}

/// Heartbeat, mission, arm, start: the autopilot tracks `m`.
fn start_tracking(ap: &mut Autopilot, m: &MissionUpload) {
    heartbeat(ap, HEARTBEAT);
    upload_mission(ap, m).expect("mission accepted");
    command(ap, Command::Arm).expect("armed");
    command(ap, Command::Start).expect("started");
    assert_eq!(ap.mode(), Mode::Tracking);
}

/// Frame k of a made-up but plausible run near the north leg: 25 m right of it, 12 m below,
/// 0.4 m/s (above the fin-authority speed, and below the speed reference after about 3 s, so
/// the propeller runs), heading 20 deg off the leg and weaving, so every controller term is
/// active.
/// Frame time is k * 100 ms (the nominal loop period), seq is k.
fn cruise(k: u32) -> SensorFrame {
    let t = k as f32 * 0.1;
    SensorFrame {
        altitude_m: None,
        seq: k,
        time_ms: k * 100,
        position_ned_m: [40.0 + 0.4 * t, 25.0 - 0.05 * t, 112.0 - 0.02 * t],
        attitude_rad: [
            0.01,
            0.04 + 0.02 * (0.3 * t).sin(),
            0.35 + 0.1 * (0.2 * t).sin(),
        ],
        velocity_body_mps: [0.4, 0.05, 0.02],
        water_velocity_body_mps: None,
        rates_body_radps: [0.0, 0.006 * (0.3 * t).cos(), 0.02 * (0.2 * t).cos()],
        valid: valid::ALL,
    }
}

/// One sensor frame through `handle`: the actuator command and the telemetry of the step.
/// Checks that both answer the frame and report the mode after the step.
fn step(ap: &mut Autopilot, f: &SensorFrame) -> (ActuatorCommand, Telemetry) {
    let (c, t) = common::step(ap, f);
    assert_eq!(c.seq, f.seq, "command answers the frame");
    assert_eq!(t.seq, f.seq, "telemetry belongs to the frame");
    assert_eq!(c.mode, ap.mode(), "command reports the mode after the step");
    assert_eq!(
        t.mode,
        ap.mode(),
        "telemetry reports the mode after the step"
    );
    (c, t)
}

fn run(ap: &mut Autopilot, frames: impl IntoIterator<Item = u32>) -> Vec<ActuatorCommand> {
    frames.into_iter().map(|k| step(ap, &cruise(k)).0).collect()
}

/// One step as compared for "same state": the command and the telemetry's controller internals
/// (references, sliding surfaces, path errors).
type Trace = (ActuatorCommand, [f32; 3], [f32; 2], [f32; 3]);

/// Commands and the controller internals of telemetry (what must match for "same state").
fn run_full(ap: &mut Autopilot, frames: impl IntoIterator<Item = u32>) -> Vec<Trace> {
    frames
        .into_iter()
        .map(|k| {
            let (c, t) = step(ap, &cruise(k));
            (c, t.reference, t.sliding, t.path_error_m)
        })
        .collect()
}

/// The commands drive something: the propeller runs and both rudders move.
fn assert_active(cmds: &[ActuatorCommand]) {
    assert!(cmds.iter().any(|c| c.rpm > 1.0), "propeller runs: {cmds:?}");
    assert!(
        cmds.iter().any(|c| c.dive_rudder_rad.abs() > 1e-3),
        "{cmds:?}"
    );
    assert!(
        cmds.iter().any(|c| c.steering_rudder_rad.abs() > 1e-3),
        "{cmds:?}"
    );
}

// ---------------------------------------------------------------- arming

#[test]
fn arm_requires_a_compatible_heartbeat() {
    let mut ap = autopilot();
    upload_mission(&mut ap, &north_leg()).expect("mission");
    assert_eq!(
        command(&mut ap, Command::Arm),
        Err(NackReason::SchemaMismatch),
        "no heartbeat yet"
    );
    let other_schema = Heartbeat {
        schema_fingerprint: HEARTBEAT.schema_fingerprint ^ 0x0100_0000,
        ..HEARTBEAT
    };
    heartbeat(&mut ap, other_schema);
    assert_eq!(
        command(&mut ap, Command::Arm),
        Err(NackReason::SchemaMismatch)
    );
    let other_version = Heartbeat {
        protocol_version: HEARTBEAT.protocol_version.wrapping_add(1),
        ..HEARTBEAT
    };
    heartbeat(&mut ap, other_version);
    assert_eq!(
        command(&mut ap, Command::Arm),
        Err(NackReason::SchemaMismatch)
    );
    assert_eq!(ap.mode(), Mode::Idle);

    heartbeat(&mut ap, HEARTBEAT);
    assert_eq!(command(&mut ap, Command::Arm), Ok(()));
    assert_eq!(ap.mode(), Mode::Armed);

    // The latest heartbeat counts: a peer that changed its schema cannot re-arm.
    heartbeat(&mut ap, other_schema);
    assert_eq!(
        command(&mut ap, Command::Arm),
        Err(NackReason::SchemaMismatch)
    );
}

#[test]
fn arm_requires_a_valid_mission() {
    let mut ap = autopilot();
    heartbeat(&mut ap, HEARTBEAT);
    assert_eq!(command(&mut ap, Command::Arm), Err(NackReason::NoMission));
    // A rejected upload does not count as a mission.
    let mut bad = north_leg();
    bad.waypoints[1].position_ned_m[0] = f32::NAN;
    assert_eq!(upload_mission(&mut ap, &bad), Err(NackReason::NonFinite));
    assert_eq!(command(&mut ap, Command::Arm), Err(NackReason::NoMission));
    assert_eq!(ap.mode(), Mode::Idle);
    upload_mission(&mut ap, &north_leg()).expect("mission");
    assert_eq!(command(&mut ap, Command::Arm), Ok(()));
    assert_eq!(ap.mode(), Mode::Armed);
}

#[test]
fn start_only_from_armed() {
    let mut ap = autopilot();
    heartbeat(&mut ap, HEARTBEAT);
    assert_eq!(command(&mut ap, Command::Start), Err(NackReason::WrongMode));
    upload_mission(&mut ap, &north_leg()).expect("mission");
    assert_eq!(
        command(&mut ap, Command::Start),
        Err(NackReason::WrongMode),
        "Idle with a mission is not Armed"
    );
    command(&mut ap, Command::Arm).expect("arm");
    // A new mission while armed disarms: the operator must confirm the new plan.
    upload_mission(&mut ap, &north_leg()).expect("mission");
    assert_eq!(ap.mode(), Mode::Idle);
    assert_eq!(command(&mut ap, Command::Start), Err(NackReason::WrongMode));
    command(&mut ap, Command::Arm).expect("arm");
    assert_eq!(command(&mut ap, Command::Start), Ok(()));
    assert_eq!(ap.mode(), Mode::Tracking);
    assert_eq!(command(&mut ap, Command::Start), Err(NackReason::WrongMode));
    assert_eq!(command(&mut ap, Command::Arm), Err(NackReason::WrongMode));
    assert_eq!(ap.mode(), Mode::Tracking);
    command(&mut ap, Command::Abort).expect("abort");
    assert_eq!(
        command(&mut ap, Command::Start),
        Err(NackReason::WrongMode),
        "Failsafe needs a new Arm"
    );
    assert_eq!(ap.mode(), Mode::Failsafe);
}

#[test]
fn outputs_are_neutral_before_start() {
    let mut ap = autopilot();
    for k in 1..=5 {
        let (c, _) = step(&mut ap, &cruise(k));
        assert!(is_neutral(&c) && c.mode == Mode::Idle, "{c:?}");
    }
    heartbeat(&mut ap, HEARTBEAT);
    upload_mission(&mut ap, &north_leg()).expect("mission");
    command(&mut ap, Command::Arm).expect("arm");
    for k in 6..=10 {
        let (c, t) = step(&mut ap, &cruise(k));
        assert!(is_neutral(&c) && c.mode == Mode::Armed, "{c:?}");
        // Path errors are reported while armed (cruise is 25 m right of the leg).
        assert!((t.path_error_m[1] - 25.0).abs() < 1.0, "{t:?}");
    }
    command(&mut ap, Command::Start).expect("start");
    let cmds = run(&mut ap, 11..=40);
    assert!(cmds.iter().all(|c| c.mode == Mode::Tracking));
    assert_active(&cmds);
}

// ---------------------------------------------------------------- abort and re-arm

#[test]
fn abort_gives_neutral_outputs_and_does_not_recover() {
    let mut ap = autopilot();
    start_tracking(&mut ap, &north_leg());
    let cmds = run(&mut ap, 1..=30);
    assert_active(&cmds);
    assert_eq!(command(&mut ap, Command::Abort), Ok(()));
    assert_eq!(ap.mode(), Mode::Failsafe);
    assert_eq!(ap.failsafe_reason(), FailsafeReason::Abort);
    // Many more good frames than a stale/invalid failsafe needs to recover.
    let n = 3 * u32::from(AutopilotConfig::default().recovery_frames);
    for k in 31..=30 + n {
        let (c, t) = step(&mut ap, &cruise(k));
        assert!(is_neutral(&c), "failsafe output: {c:?}");
        assert_eq!(c.mode, Mode::Failsafe);
        assert_eq!(t.failsafe_reason, FailsafeReason::Abort);
    }
    // Abort works from Idle too.
    let mut idle = autopilot();
    assert_eq!(command(&mut idle, Command::Abort), Ok(()));
    assert_eq!(idle.mode(), Mode::Failsafe);
    assert_eq!(idle.failsafe_reason(), FailsafeReason::Abort);
}

#[test]
fn rearm_after_abort_starts_from_clean_controller_state() {
    // b: tracks 50 frames (integrators, filters and rudder slew memory all loaded), aborts,
    // sees 5 failsafe frames, is re-armed and started, then gets frames 56..=90.
    let mut b = autopilot();
    start_tracking(&mut b, &north_leg());
    assert_active(&run(&mut b, 1..=50));
    command(&mut b, Command::Abort).expect("abort");
    assert!(run(&mut b, 51..=55).iter().all(is_neutral));
    command(&mut b, Command::Arm).expect("re-arm");
    assert_eq!(b.failsafe_reason(), FailsafeReason::None);
    command(&mut b, Command::Start).expect("start");
    let rearmed = run_full(&mut b, 56..=90);

    // a: a fresh autopilot given the same frames.
    let mut a = autopilot();
    start_tracking(&mut a, &north_leg());
    let fresh = run_full(&mut a, 56..=90);
    assert_eq!(rearmed, fresh, "re-armed == fresh, step by step");

    // Control: without the abort the history does change these commands, so the equality
    // above is evidence of a reset and not of a memoryless controller.
    let mut c = autopilot();
    start_tracking(&mut c, &north_leg());
    let _ = run(&mut c, 1..=55);
    let continued = run_full(&mut c, 56..=90);
    assert_ne!(continued[0].0, fresh[0].0);
    assert_ne!(continued, fresh);
}

// ---------------------------------------------------------------- missions

/// Everything that must be refused, with the reason.
fn invalid_missions() -> Vec<(&'static str, MissionUpload, NackReason)> {
    // Each differs from the north leg in where it goes, so accepting it would show.
    let east = || mission(&[[0.0, 0.0, 100.0], [0.0, 2000.0, 100.0]]);
    let mut v = Vec::new();
    let mut m = east();
    m.waypoints[1].position_ned_m[1] = f32::NAN;
    v.push(("NaN way-point", m, NackReason::NonFinite));
    let mut m = east();
    m.waypoints[0].position_ned_m[2] = f32::INFINITY;
    v.push(("infinite way-point", m, NackReason::NonFinite));
    let mut m = east();
    m.waypoints[1].speed_mps = f32::NAN;
    v.push(("NaN speed", m, NackReason::NonFinite));
    let mut m = east();
    m.lookahead_vertical_m = f32::NAN;
    v.push(("NaN look-ahead", m, NackReason::NonFinite));
    v.push((
        "zero-length middle leg",
        mission(&[
            [0.0, 0.0, 100.0],
            [0.0, 500.0, 100.0],
            [0.0, 500.0, 100.0],
            [0.0, 900.0, 100.0],
        ]),
        NackReason::ZeroLengthLeg,
    ));
    v.push((
        "zero-length first leg",
        mission(&[[5.0, 5.0, 50.0], [5.0, 5.0, 50.0]]),
        NackReason::ZeroLengthLeg,
    ));
    // Too many way-points in one message (17) cannot be built: `MissionUpload::waypoints` is
    // a heapless Vec of capacity MAX_PAGE_WAYPOINTS = 16 (see
    // `seventeen_waypoints_never_reach_the_autopilot` for the wire). Too few can, and so can
    // a first page longer than the announced mission.
    v.push((
        "one way-point",
        mission(&[[0.0, 0.0, 100.0]]),
        NackReason::WaypointCount,
    ));
    v.push(("no way-points", mission(&[]), NackReason::WaypointCount));
    let mut m = east();
    m.total_waypoints = 1;
    v.push(("fewer announced than sent", m, NackReason::WaypointCount));
    let mut m = east();
    m.lookahead_horizontal_m = 0.0;
    v.push(("zero horizontal look-ahead", m, NackReason::BadGeometry));
    let mut m = east();
    m.lookahead_vertical_m = -20.0;
    v.push(("negative vertical look-ahead", m, NackReason::BadGeometry));
    let mut m = east();
    m.acceptance_radius_m = 0.0;
    v.push(("zero acceptance radius", m, NackReason::BadGeometry));
    let mut m = east();
    m.waypoints[1].speed_mps = 0.0;
    v.push(("zero leg speed", m, NackReason::BadSpeed));
    let mut m = east();
    m.waypoints[1].speed_mps = AutopilotConfig::default().max_speed_mps * 1.01;
    v.push(("leg speed above the maximum", m, NackReason::BadSpeed));
    v
}

#[test]
fn invalid_missions_are_nacked_and_the_previous_mission_stays_active() {
    let mut b = autopilot();
    heartbeat(&mut b, HEARTBEAT);
    upload_mission(&mut b, &north_leg()).expect("mission");
    command(&mut b, Command::Arm).expect("arm");
    for (what, m, reason) in invalid_missions() {
        assert_eq!(upload_mission(&mut b, &m), Err(reason), "{what}");
        assert_eq!(
            b.mode(),
            Mode::Armed,
            "a rejected upload does not disarm: {what}"
        );
    }
    command(&mut b, Command::Start).expect("start");
    let after_rejects = run_full(&mut b, 1..=60);

    let mut a = autopilot();
    start_tracking(&mut a, &north_leg());
    let reference = run_full(&mut a, 1..=60);
    assert_eq!(after_rejects, reference);
    // Telemetry is in the north leg's frame: 25 m right, 12 m below.
    let e = after_rejects[0].3;
    assert!(
        (e[1] - 25.0).abs() < 0.5 && (e[2] - 12.0).abs() < 0.5,
        "{e:?}"
    );

    // Control: the first invalid mission without its NaN is accepted and does change the
    // commands (and the path errors), so the comparison above can see a mission swap.
    let mut m = invalid_missions().remove(0).1;
    m.waypoints[1].position_ned_m[1] = 2000.0;
    let mut c = autopilot();
    start_tracking(&mut c, &m);
    let swapped = run_full(&mut c, 1..=60);
    assert_ne!(swapped[0].3, reference[0].3);
    assert_ne!(
        swapped.iter().map(|s| s.0).collect::<Vec<_>>(),
        reference.iter().map(|s| s.0).collect::<Vec<_>>()
    );
}

#[test]
fn mission_of_a_full_page_is_accepted() {
    let points: Vec<[f32; 3]> = (0..MAX_PAGE_WAYPOINTS)
        .map(|i| [100.0 * i as f32, 0.0, 100.0])
        .collect();
    let mut ap = autopilot();
    assert_eq!(upload_mission(&mut ap, &mission(&points)), Ok(()));
}

#[test]
fn mission_upload_while_tracking_is_refused() {
    let mut b = autopilot();
    start_tracking(&mut b, &north_leg());
    let mut out = run_full(&mut b, 1..=20);
    let east = mission(&[[0.0, 0.0, 100.0], [0.0, 2000.0, 100.0]]);
    assert_eq!(upload_mission(&mut b, &east), Err(NackReason::WrongMode));
    assert_eq!(b.mode(), Mode::Tracking);
    out.extend(run_full(&mut b, 21..=50));

    let mut a = autopilot();
    start_tracking(&mut a, &north_leg());
    assert_eq!(out, run_full(&mut a, 1..=50));
}

/// A seventeen-way-point first page cannot be represented in `MissionUpload`; on the wire it
/// is a frame that no VehicleBound decodes from, so it never reaches the autopilot. Encoded
/// with a mirror of the wire types using an unbounded Vec (checked against 16 way-points).
#[test]
fn seventeen_waypoints_never_reach_the_autopilot() {
    #[derive(Serialize)]
    struct WideMission {
        seq: u32,
        lookahead_horizontal_m: f32,
        lookahead_vertical_m: f32,
        acceptance_radius_m: f32,
        total_waypoints: u32,
        waypoints: Vec<Waypoint>,
    }
    // Variant order mirrors `Request` and `VehicleBound` up to `Mission` and `Request`.
    #[derive(Serialize)]
    enum WideRequest {
        Mission(WideMission),
    }
    #[derive(Serialize)]
    struct WideSigned {
        request: WideRequest,
        auth: protocol::Auth,
    }
    #[derive(Serialize)]
    #[allow(dead_code)]
    enum WideVehicleBound {
        Sensor(SensorFrame),
        Request(WideSigned),
    }
    let wide = |seq: u32, n: usize| {
        let mission = WideMission {
            seq,
            lookahead_horizontal_m: 20.0,
            lookahead_vertical_m: 20.0,
            acceptance_radius_m: 10.0,
            total_waypoints: 100,
            waypoints: (0..n)
                .map(|i| Waypoint {
                    vertical: protocol::VerticalReference::Depth,
                    position_ned_m: [100.0 * i as f32, 0.0, 100.0],
                    speed_mps: 1.5,
                })
                .collect(),
        };
        // Signed as the real request when one holds it (up to 16 way-points); a longer one
        // is signed over the same bytes with the real tag of its first 16 (it never gets
        // that far: the decoder refuses it).
        let first = mission.waypoints.len().min(MAX_PAGE_WAYPOINTS);
        let real = Request::Mission(MissionUpload {
            seq,
            lookahead_horizontal_m: mission.lookahead_horizontal_m,
            lookahead_vertical_m: mission.lookahead_vertical_m,
            acceptance_radius_m: mission.acceptance_radius_m,
            total_waypoints: mission.total_waypoints,
            waypoints: heapless::Vec::from_slice(&mission.waypoints[..first]).expect("fits"),
        });
        let VehicleBound::Request(signed) = common::signed(real) else {
            unreachable!("signed() returns a request")
        };
        WideVehicleBound::Request(WideSigned {
            request: WideRequest::Mission(mission),
            auth: signed.auth,
        })
    };
    let mut link = FirmwareLink::new(autopilot());
    let mut buf = [0u8; 2048];
    let mut out = Vec::new();

    // The mirror is faithful: 16 way-points arrive and are acked.
    let frame = protocol::encode(&wide(41, MAX_PAGE_WAYPOINTS), &mut buf).expect("encode");
    let handled = link.on_bytes(frame, &mut Sink(&mut out)).expect("io");
    assert_eq!(handled, 1);
    let mut dec = protocol::HostDecoder::new();
    let replies: Vec<_> = dec.feed(&out).collect();
    assert_eq!(replies, vec![Ok(HostBound::Ack(41))]);
    assert_eq!(link.steps(), 0, "an upload is not a sensor step");
    let frame = protocol::encode(&VehicleBound::Sensor(cruise(0)), &mut buf).expect("encode");
    link.on_bytes(frame, &mut Sink(&mut out)).expect("io");
    assert_eq!(link.steps(), 1, "a sensor frame is one step");

    out.clear();
    let before = link.counters();
    let frame = protocol::encode(&wide(42, MAX_PAGE_WAYPOINTS + 1), &mut buf).expect("encode");
    let handled = link.on_bytes(frame, &mut Sink(&mut out)).expect("io");
    assert_eq!(handled, 0, "17 way-points are not a VehicleBound");
    assert!(out.is_empty(), "no reply: {out:?}");
    let after = link.counters();
    assert_eq!(after.frames_ok, before.frames_ok);
    let errors = |c: protocol::LinkCounters| {
        c.crc_errors + c.cobs_errors + c.decode_errors + c.overflow_errors
    };
    assert_eq!(errors(after), errors(before) + 1, "counted as a bad frame");
}

use common::Sink;

// ---------------------------------------------------------------- tuning

fn invalid_tunings() -> Vec<(&'static str, ControllerTuning, NackReason)> {
    let d = DEFAULT_TUNING;
    let mut v = Vec::new();
    let mut t = d;
    t.surge_pitch_poles[2] = f32::NAN;
    v.push(("NaN pole", t, NackReason::NonFinite));
    let mut t = d;
    t.k_sigma_yaw = f32::INFINITY;
    v.push(("infinite k_sigma_yaw", t, NackReason::NonFinite));
    let mut t = d;
    t.integral_los_gain = f32::NAN;
    v.push(("NaN integral-LOS gain", t, NackReason::NonFinite));
    let mut t = d;
    t.surge_pitch_poles[0] = 0.0;
    v.push(("pole at zero", t, NackReason::UnstablePoles));
    let mut t = d;
    t.yaw_poles[1] = 0.05;
    v.push(("right-half-plane yaw pole", t, NackReason::UnstablePoles));
    let mut t = d;
    t.surge_pitch_poles[3] = t.surge_pitch_poles[2];
    v.push(("repeated pole", t, NackReason::UnstablePoles));
    let mut t = d;
    t.k_sigma_pitch = 0.0;
    v.push(("k_sigma_pitch = 0", t, NackReason::BadGain));
    let mut t = d;
    t.k_sigma_yaw = -0.3;
    v.push(("k_sigma_yaw < 0", t, NackReason::BadGain));
    let mut t = d;
    t.reference_bandwidth_radps = 0.0;
    v.push(("zero reference bandwidth", t, NackReason::BadGain));
    let mut t = d;
    // w * T = 0.6 >= 0.5 at 10 Hz.
    t.speed_bandwidth_radps = 6.0;
    v.push(("speed bandwidth too high", t, NackReason::BadGain));
    let mut t = d;
    t.pitch_reference_limit_rad = 1.5;
    v.push(("pitch limit beyond 1.2", t, NackReason::BadGain));
    v
}

#[test]
fn invalid_tunings_are_nacked_and_the_previous_gains_stay_active() {
    // b gets every invalid tuning while tracking, a few frames apart; a gets none.
    let mut b = autopilot();
    start_tracking(&mut b, &north_leg());
    let mut out = Vec::new();
    let mut k = 1;
    for (what, t, reason) in invalid_tunings() {
        out.extend(run_full(&mut b, k..k + 5));
        k += 5;
        assert_eq!(upload_tuning(&mut b, t), Err(reason), "{what}");
        assert_eq!(*b.tuning(), DEFAULT_TUNING, "{what}");
    }
    out.extend(run_full(&mut b, k..k + 20));

    let mut a = autopilot();
    start_tracking(&mut a, &north_leg());
    let reference = run_full(&mut a, 1..k + 20);
    assert_eq!(out, reference);

    // Control: a valid new tuning is accepted mid-run and changes the commands from the next
    // frame on.
    let mut c = autopilot();
    start_tracking(&mut c, &north_leg());
    let mut swapped = run_full(&mut c, 1..=20);
    let mut t = DEFAULT_TUNING;
    t.k_sigma_yaw = 0.6;
    t.surge_pitch_poles = [-0.25, -0.4, -0.5, -0.8];
    assert_eq!(upload_tuning(&mut c, t), Ok(()));
    assert_eq!(*c.tuning(), t);
    // While tracking, the gains are synthesised between steps (one slice per frame here, as a
    // board's loop runs them) and swapped in at a step boundary.
    for j in 21..k + 20 {
        let _ = c.synthesis_slice();
        swapped.extend(run_full(&mut c, j..j + 1));
    }
    assert_eq!(swapped[..20], reference[..20]);
    assert_ne!(swapped[20..], reference[20..]);
}

// ---------------------------------------------------------------- speed, shutdown

#[test]
fn set_speed_is_validated_and_a_rejected_value_changes_nothing() {
    let max = AutopilotConfig::default().max_speed_mps;
    let mut b = autopilot();
    start_tracking(&mut b, &north_leg());
    let mut out = run_full(&mut b, 1..=10);
    for (v, reason) in [
        (f32::NAN, NackReason::NonFinite),
        (f32::INFINITY, NackReason::NonFinite),
        (f32::NEG_INFINITY, NackReason::NonFinite),
        (-0.5, NackReason::BadSpeed),
        (max + 0.1, NackReason::BadSpeed),
    ] {
        assert_eq!(command(&mut b, Command::SetSpeed(v)), Err(reason), "{v}");
    }
    out.extend(run_full(&mut b, 11..=200));
    let mut a = autopilot();
    start_tracking(&mut a, &north_leg());
    let reference = run_full(&mut a, 1..=200);
    assert_eq!(out, reference);

    // Control: an accepted override moves the speed reference (telemetry reference[2]) past
    // the leg speed of 1.5 m/s that the reference run settles at.
    let mut c = autopilot();
    start_tracking(&mut c, &north_leg());
    let _ = run_full(&mut c, 1..=10);
    assert_eq!(command(&mut c, Command::SetSpeed(2.5)), Ok(()));
    let fast = run_full(&mut c, 11..=200);
    let (u_fast, u_ref) = (fast[189].1[2], reference[199].1[2]);
    assert!((u_ref - 1.5).abs() < 0.05, "leg speed reference {u_ref}");
    assert!(u_fast > 2.0, "override reference {u_fast}");
}

#[test]
fn shutdown_sets_the_flag() {
    let mut ap = autopilot();
    start_tracking(&mut ap, &north_leg());
    let _ = run(&mut ap, 1..=5);
    assert!(!ap.shutdown_requested());
    assert_eq!(command(&mut ap, Command::Shutdown), Ok(()));
    assert!(ap.shutdown_requested());
    assert_ne!(ap.mode(), Mode::Tracking, "shutdown stops tracking");
    let (c, _) = step(&mut ap, &cruise(6));
    assert!(is_neutral(&c));
}

// ---------------------------------------------------------------- completion

#[test]
fn mission_completes_at_the_last_waypoint_with_neutral_outputs() {
    let m = mission(&[
        [0.0, 0.0, 100.0],
        [300.0, 0.0, 100.0],
        [300.0, 300.0, 120.0],
    ]);
    let mut ap = autopilot();
    start_tracking(&mut ap, &m);
    let at = |k: u32, pos: [f32; 3]| SensorFrame {
        position_ned_m: pos,
        ..cruise(k)
    };
    let (c, t) = step(&mut ap, &at(1, [100.0, 5.0, 100.0]));
    assert_eq!((c.mode, t.active_leg), (Mode::Tracking, 0));
    // Inside the 10 m sphere of way-point 1: next leg, still tracking.
    let (c, t) = step(&mut ap, &at(2, [295.0, 3.0, 101.0]));
    assert_eq!((c.mode, t.active_leg), (Mode::Tracking, 1));
    let (c, t) = step(&mut ap, &at(3, [298.0, 150.0, 110.0]));
    assert_eq!((c.mode, t.active_leg), (Mode::Tracking, 1));
    assert!(!is_neutral(&c), "{c:?}");
    // Inside the sphere of the last way-point: complete.
    let (c, _) = step(&mut ap, &at(4, [302.0, 294.0, 118.0]));
    assert_eq!(c.mode, Mode::Complete);
    assert!(is_neutral(&c), "{c:?}");
    for k in 5..=20 {
        let (c, _) = step(&mut ap, &at(k, [302.0, 280.0 + k as f32, 118.0]));
        assert_eq!(c.mode, Mode::Complete);
        assert!(is_neutral(&c), "{c:?}");
    }
    assert_eq!(command(&mut ap, Command::Start), Err(NackReason::WrongMode));
    // Re-arming restarts the mission at leg 0.
    command(&mut ap, Command::Arm).expect("arm");
    command(&mut ap, Command::Start).expect("start");
    let (c, t) = step(&mut ap, &at(21, [100.0, 5.0, 100.0]));
    assert_eq!((c.mode, t.active_leg), (Mode::Tracking, 0));
}
