//! Failsafes and robustness of the loop (docs/design.md, Modes and failsafes): staleness in frame
//! time and board time with clean recovery, the invalid-sensor grace, out-of-order frames, the
//! operating envelope, rudder slew, and two property tests: `step()` for any input sequence and
//! `FirmwareLink::on_bytes` for any byte stream.
mod common;

use std::cell::Cell;
use std::sync::OnceLock;

use firmware::link::FirmwareLink;
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use protocol::{
    status, valid, ActuatorCommand, Command, CommandRequest, ControllerTuning, FailsafeReason,
    HostBound, MissionUpload, Mode, ParamUpload, SensorFrame, Telemetry, VehicleBound, Waypoint,
    HEARTBEAT,
};

// ---------------------------------------------------------------- fixtures

fn cfg() -> AutopilotConfig {
    AutopilotConfig::default()
}

/// A freshly booted autopilot (synthesis runs once; clones are cheap).
fn autopilot() -> Autopilot {
    static TEMPLATE: OnceLock<Autopilot> = OnceLock::new();
    TEMPLATE
        .get_or_init(|| {
            Autopilot::new(common::hugin(), cfg(), DEFAULT_TUNING).expect("autopilot builds")
        })
        .clone()
}

/// Actuator limits, from the vehicle file (independent of the controller's copy).
struct Limits {
    rpm_max: f32,
    rudder_max: f32,
    rudder_rate: f32,
}

fn limits() -> Limits {
    let a = common::hugin().actuation;
    Limits {
        rpm_max: a.rpm_max,
        rudder_max: a.rudder_max_rad,
        rudder_rate: a.rudder_rate_max_radps,
    }
}

/// The answer to a request: the ack or nack, which is always the last reply (an accepted
/// abort sends a neutral actuator command before it).
fn request(ap: &mut Autopilot, msg: VehicleBound) -> Option<HostBound> {
    ap.handle(&msg).last().cloned()
}

fn command(ap: &mut Autopilot, command: Command) -> bool {
    let reply = request(
        ap,
        VehicleBound::Command(CommandRequest { seq: 9, command }),
    );
    reply == Some(HostBound::Ack(9))
}

fn mission(points: &[[f32; 3]]) -> MissionUpload {
    MissionUpload {
        seq: 3,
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

/// 2 km north at 100 m depth, then 1 km east while climbing 100 m (a 3-D leg).
fn test_mission() -> MissionUpload {
    mission(&[
        [0.0, 0.0, 100.0],
        [2000.0, 0.0, 100.0],
        [2000.0, 1000.0, 0.0],
    ])
}

fn start_tracking(ap: &mut Autopilot) {
    let _ = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    assert_eq!(
        request(ap, VehicleBound::Mission(test_mission())),
        Some(HostBound::Ack(3))
    );
    assert!(command(ap, Command::Arm));
    assert!(command(ap, Command::Start));
    assert_eq!(ap.mode(), Mode::Tracking);
}

fn tracking() -> Autopilot {
    let mut ap = autopilot();
    start_tracking(&mut ap);
    ap
}

/// Frame k of a plausible run near the first leg at 0.4 m/s (engaged, propeller running after
/// a few seconds): seq k, time 100 k ms.
fn cruise(k: u32) -> SensorFrame {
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

fn step(ap: &mut Autopilot, f: &SensorFrame) -> (ActuatorCommand, Telemetry) {
    match ap.handle(&VehicleBound::Sensor(*f)).as_slice() {
        [HostBound::Actuator(c), HostBound::Telemetry(t)] => (*c, *t),
        other => panic!("a sensor frame gets actuator + telemetry, got {other:?}"),
    }
}

fn run(ap: &mut Autopilot, frames: impl IntoIterator<Item = SensorFrame>) -> Vec<ActuatorCommand> {
    frames.into_iter().map(|f| step(ap, &f).0).collect()
}

fn is_neutral(c: &ActuatorCommand) -> bool {
    c.rpm == 0.0 && c.dive_rudder_rad == 0.0 && c.steering_rudder_rad == 0.0
}

fn outputs(c: &ActuatorCommand) -> [f32; 3] {
    [c.rpm, c.dive_rudder_rad, c.steering_rudder_rad]
}

/// One step as compared for "same state": the command, the references and sliding surfaces.
type Trace = (ActuatorCommand, [f32; 3], [f32; 2]);

/// Commands plus controller internals for a state comparison.
fn trace(ap: &mut Autopilot, frames: impl IntoIterator<Item = SensorFrame>) -> Vec<Trace> {
    frames
        .into_iter()
        .map(|f| {
            let (c, t) = step(ap, &f);
            (c, t.reference, t.sliding)
        })
        .collect()
}

/// `frames` on a fresh autopilot: what a clean controller state gives.
fn fresh_trace(frames: impl IntoIterator<Item = SensorFrame>) -> Vec<Trace> {
    trace(&mut tracking(), frames)
}

/// Frames k in `range` with their time shifted by `shift_ms` (seq unchanged).
fn shifted(
    range: std::ops::RangeInclusive<u32>,
    shift_ms: u32,
) -> impl Iterator<Item = SensorFrame> {
    range.map(move |k| SensorFrame {
        time_ms: cruise(k).time_ms + shift_ms,
        ..cruise(k)
    })
}

// ---------------------------------------------------------------- staleness

#[test]
fn frame_time_gap_beyond_the_timeout_is_stale_and_recovers_clean() {
    let c = cfg();
    let mut ap = tracking();
    let _ = run(&mut ap, (1..=40).map(cruise));
    // A gap of exactly the timeout is still fresh.
    let at_limit = SensorFrame {
        time_ms: cruise(40).time_ms + c.stale_timeout_ms,
        ..cruise(41)
    };
    let (cmd, _) = step(&mut ap, &at_limit);
    assert_eq!(cmd.mode, Mode::Tracking);
    // One millisecond more is stale: failsafe on that very frame, neutral output.
    let stale = SensorFrame {
        time_ms: at_limit.time_ms + c.stale_timeout_ms + 1,
        ..cruise(42)
    };
    // Frames 43.. follow `stale` at 100 ms.
    let shift = stale.time_ms - cruise(42).time_ms;
    let (cmd, tel) = step(&mut ap, &stale);
    assert_eq!(ap.mode(), Mode::Failsafe);
    assert_eq!(ap.failsafe_reason(), FailsafeReason::StaleSensor);
    assert_eq!(tel.failsafe_reason, FailsafeReason::StaleSensor);
    assert!(is_neutral(&cmd) && cmd.mode == Mode::Failsafe, "{cmd:?}");

    // recovery_frames - 1 good frames: still failsafe, neutral.
    let n = u32::from(c.recovery_frames);
    for cmd in run(&mut ap, shifted(43..=41 + n, shift)) {
        assert!(is_neutral(&cmd) && cmd.mode == Mode::Failsafe, "{cmd:?}");
    }
    // The recovery_frames-th good frame resumes tracking, from a clean controller state:
    // from here on the trace equals that of a fresh autopilot given the same frames.
    let resumed = trace(&mut ap, shifted(42 + n..=42 + n + 30, shift));
    assert_eq!(resumed[0].0.mode, Mode::Tracking);
    assert_eq!(ap.failsafe_reason(), FailsafeReason::None);
    assert_eq!(resumed, fresh_trace(shifted(42 + n..=42 + n + 30, shift)));
}

/// Frame-time staleness is measured from Start, as board time is: frames while armed, then a
/// pause longer than the timeout (the operator takes a while), then Start: no failsafe.
#[test]
fn pause_before_start_is_not_stale() {
    let c = cfg();
    let mut ap = autopilot();
    let _ = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    let _ = request(&mut ap, VehicleBound::Mission(test_mission()));
    assert!(command(&mut ap, Command::Arm));
    for cmd in run(&mut ap, (1..=10).map(cruise)) {
        assert!(is_neutral(&cmd) && cmd.mode == Mode::Armed);
    }
    assert!(command(&mut ap, Command::Start));
    let later = shifted(11..=30, 10 * c.stale_timeout_ms);
    for cmd in run(&mut ap, later) {
        assert_eq!(cmd.mode, Mode::Tracking, "{cmd:?}");
    }
    // While tracking the same gap is stale.
    let (cmd, _) = step(
        &mut ap,
        &shifted(31..=31, 20 * c.stale_timeout_ms).next().expect("f"),
    );
    assert_eq!(cmd.mode, Mode::Failsafe);
    assert_eq!(ap.failsafe_reason(), FailsafeReason::StaleSensor);
}

#[test]
fn board_time_watchdog_fires_without_frames_and_recovers_clean() {
    let c = cfg();
    let mut ap = autopilot();
    // Not armed / not tracking: the watchdog stays quiet however long the silence.
    assert_eq!(ap.board_tick(1_000_000), None);
    // The board timer keeps ticking; Start takes the latest tick as its reference.
    let board0 = 2_000_000u32;
    assert_eq!(ap.board_tick(board0), None);
    start_tracking(&mut ap);
    for k in 1..=30 {
        assert_eq!(ap.board_tick(board0 + k * 100), None);
        let (cmd, _) = step(&mut ap, &cruise(k));
        assert_eq!(cmd.mode, Mode::Tracking);
    }
    // Frames stop. The last frame arrived at board time board0 + 3000.
    let last = board0 + 3000;
    assert_eq!(ap.board_tick(last + 250), None);
    assert_eq!(ap.board_tick(last + c.stale_timeout_ms), None);
    assert_eq!(ap.mode(), Mode::Tracking);
    let fired = ap
        .board_tick(last + c.stale_timeout_ms + 1)
        .expect("watchdog fires");
    assert!(
        is_neutral(&fired) && fired.mode == Mode::Failsafe,
        "{fired:?}"
    );
    assert_eq!(ap.mode(), Mode::Failsafe);
    assert_eq!(ap.failsafe_reason(), FailsafeReason::StaleSensor);
    assert_eq!(ap.telemetry().mode, Mode::Failsafe);
    assert_eq!(ap.board_tick(last + 2000), None, "fires once");

    // Frames resume 2 s later: recovery_frames - 1 neutral, then tracking from clean state.
    let n = u32::from(c.recovery_frames);
    let shift = 2000;
    for k in 31..30 + n {
        assert_eq!(ap.board_tick(board0 + k * 100 + shift), None);
        let (cmd, _) = step(&mut ap, &shifted(k..=k, shift).next().expect("frame"));
        assert!(is_neutral(&cmd) && cmd.mode == Mode::Failsafe, "{cmd:?}");
    }
    let mut resumed = Vec::new();
    for f in shifted(30 + n..=60 + n, shift) {
        assert_eq!(ap.board_tick(board0 + f.time_ms), None);
        resumed.extend(trace(&mut ap, [f]));
    }
    assert_eq!(resumed[0].0.mode, Mode::Tracking);
    assert_eq!(resumed, fresh_trace(shifted(30 + n..=60 + n, shift)));

    // Frames keep the watchdog quiet, and after the recovery it guards again.
    let last = board0 + (60 + n) * 100 + shift;
    assert_eq!(ap.mode(), Mode::Tracking);
    assert_eq!(ap.board_tick(last + c.stale_timeout_ms), None);
    assert!(ap.board_tick(last + c.stale_timeout_ms + 1).is_some());
}

// ---------------------------------------------------------------- invalid input

/// Ways a frame is invalid: non-finite, out of range, flagged invalid.
fn spoil(f: SensorFrame, how: usize) -> SensorFrame {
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

#[test]
fn invalid_sensor_grace_holds_the_last_command_then_failsafes() {
    let c = cfg();
    let grace = u32::from(c.invalid_grace_frames);
    let mut ap = tracking();
    let good = run(&mut ap, (1..=40).map(cruise));
    let held = *good.last().expect("commands");
    assert!(held.rpm > 1.0 && !is_neutral(&held), "{held:?}");

    // `grace` rejected frames: the last command is held, flagged, still tracking.
    let mut k = 41;
    for i in 0..grace {
        let (cmd, tel) = step(&mut ap, &spoil(cruise(k), i as usize));
        assert_eq!(outputs(&cmd), outputs(&held), "held output");
        assert_ne!(cmd.status & status::INPUT_REJECTED, 0);
        assert_eq!((cmd.seq, cmd.mode), (k, Mode::Tracking));
        assert_eq!(tel.rejected_frames, i + 1);
        k += 1;
    }
    // A good frame resets the count: another `grace` bad frames are tolerated.
    let (cmd, _) = step(&mut ap, &cruise(k));
    assert_eq!(cmd.status & status::INPUT_REJECTED, 0);
    assert_eq!(cmd.mode, Mode::Tracking);
    let held = cmd;
    k += 1;
    for i in 0..grace {
        let (cmd, _) = step(&mut ap, &spoil(cruise(k), (i + 3) as usize));
        assert_eq!(outputs(&cmd), outputs(&held));
        assert_eq!(cmd.mode, Mode::Tracking);
        k += 1;
    }
    // One more: failsafe, neutral.
    let (cmd, tel) = step(&mut ap, &spoil(cruise(k), 0));
    assert_eq!(ap.mode(), Mode::Failsafe);
    assert_eq!(ap.failsafe_reason(), FailsafeReason::InvalidSensor);
    assert!(is_neutral(&cmd) && cmd.mode == Mode::Failsafe, "{cmd:?}");
    assert_ne!(cmd.status & status::INPUT_REJECTED, 0);
    assert_eq!(tel.rejected_frames, 2 * grace + 1);
    k += 1;
    // Bad frames in failsafe stay neutral; good ones recover after recovery_frames.
    let (cmd, _) = step(&mut ap, &spoil(cruise(k), 1));
    assert!(is_neutral(&cmd));
    k += 1;
    let n = u32::from(c.recovery_frames);
    for cmd in run(&mut ap, (k..k + n - 1).map(cruise)) {
        assert!(is_neutral(&cmd) && cmd.mode == Mode::Failsafe, "{cmd:?}");
    }
    k += n - 1;
    let resumed = trace(&mut ap, (k..=k + 30).map(cruise));
    assert_eq!(resumed[0].0.mode, Mode::Tracking);
    assert_eq!(resumed, fresh_trace((k..=k + 30).map(cruise)));
}

#[test]
fn out_of_order_frames_are_rejected_and_do_not_move_the_clock() {
    let mut ap = tracking();
    let _ = run(&mut ap, (1..=30).map(cruise));
    let rejected = |ap: &mut Autopilot, f: SensorFrame| {
        let (cmd, _) = step(ap, &f);
        cmd.status & status::INPUT_REJECTED != 0
    };
    let last = cruise(30);
    let next = cruise(31);
    assert!(rejected(&mut ap, last), "duplicate");
    assert!(
        rejected(&mut ap, SensorFrame { seq: 29, ..next }),
        "seq backwards"
    );
    assert!(
        rejected(
            &mut ap,
            SensorFrame {
                time_ms: last.time_ms - 1,
                ..next
            }
        ),
        "time backwards"
    );
    assert!(!rejected(&mut ap, next));
    assert!(
        rejected(
            &mut ap,
            SensorFrame {
                time_ms: next.time_ms,
                ..cruise(32)
            }
        ),
        "time not increasing"
    );
    assert!(
        rejected(
            &mut ap,
            SensorFrame {
                seq: next.seq,
                ..cruise(32)
            }
        ),
        "seq not increasing"
    );
    // A rejected frame from the future (new seq, old time) must not advance the sequence.
    assert!(rejected(
        &mut ap,
        SensorFrame {
            seq: 1_000_000,
            time_ms: 100,
            ..cruise(32)
        }
    ));
    assert!(!rejected(&mut ap, cruise(32)));
    assert_eq!(ap.mode(), Mode::Tracking);
    assert_eq!(ap.telemetry().rejected_frames, 6);
}

/// A rejected frame right after Start holds a neutral output reported as Tracking: not the
/// command of whatever ran before the re-arm (its outputs would be stale controller state, and
/// a host stopping on `Complete` or reacting to `Failsafe` would be misled by its mode).
#[test]
fn rejected_first_frame_after_start_holds_neutral() {
    for frame_between in [true, false] {
        let mut ap = tracking();
        let before = run(&mut ap, (1..=40).map(cruise));
        assert!(!is_neutral(before.last().expect("commands")));
        assert!(command(&mut ap, Command::Abort));
        let mut k = 41;
        if frame_between {
            let (cmd, _) = step(&mut ap, &cruise(k));
            assert!(is_neutral(&cmd) && cmd.mode == Mode::Failsafe);
            k += 1;
        }
        // With no frame between: Abort, Arm and Start back to back.
        assert!(command(&mut ap, Command::Arm));
        assert!(command(&mut ap, Command::Start));
        let (cmd, tel) = step(&mut ap, &spoil(cruise(k), 0));
        assert_eq!(ap.mode(), Mode::Tracking);
        assert_eq!(cmd.mode, Mode::Tracking, "{cmd:?}");
        assert_eq!(tel.mode, Mode::Tracking);
        assert_ne!(cmd.status & status::INPUT_REJECTED, 0);
        assert!(
            is_neutral(&cmd),
            "holds neutral, not the pre-abort command: {cmd:?}"
        );
    }
}

/// A restarted host starts its seq and time again. The running vehicle rejects those frames as
/// out of order, but a new run (Arm, Start) accepts the new clock.
#[test]
fn rearm_accepts_a_restarted_host_clock() {
    let mut ap = tracking();
    let _ = run(&mut ap, (1..=500).map(cruise));
    assert!(command(&mut ap, Command::Abort));
    let (cmd, _) = step(&mut ap, &cruise(1));
    assert_ne!(
        cmd.status & status::INPUT_REJECTED,
        0,
        "old clock still guards"
    );
    assert!(command(&mut ap, Command::Arm));
    assert!(command(&mut ap, Command::Start));
    for cmd in run(&mut ap, (2..=30).map(cruise)) {
        assert_eq!(cmd.status & status::INPUT_REJECTED, 0, "{cmd:?}");
        assert_eq!(cmd.mode, Mode::Tracking);
    }
    // And the new clock is enforced from then on.
    let (cmd, _) = step(&mut ap, &cruise(30));
    assert_ne!(cmd.status & status::INPUT_REJECTED, 0);
}

// ---------------------------------------------------------------- envelope

#[test]
fn leaving_the_envelope_latches_failsafe() {
    let c = cfg();
    // Puts the frame at `x` times the limit.
    type Setter = fn(&mut SensorFrame, f32);
    let cases: [(&str, Setter, FailsafeReason); 3] = [
        (
            "depth",
            |f, x| f.position_ned_m[2] = x * 1000.0,
            FailsafeReason::DepthLimit,
        ),
        (
            "pitch up",
            |f, x| f.attitude_rad[1] = x * 1.2,
            FailsafeReason::PitchLimit,
        ),
        (
            "pitch down",
            |f, x| f.attitude_rad[1] = -x * 1.2,
            FailsafeReason::PitchLimit,
        ),
    ];
    assert_eq!((c.max_depth_m, c.max_pitch_rad), (1000.0, 1.2));
    for (what, set, reason) in cases {
        let mut ap = tracking();
        let _ = run(&mut ap, (1..=20).map(cruise));
        // Just inside: still tracking.
        let mut inside = cruise(21);
        set(&mut inside, 0.995);
        let (cmd, _) = step(&mut ap, &inside);
        assert_eq!(cmd.mode, Mode::Tracking, "{what}");
        let mut outside = cruise(22);
        set(&mut outside, 1.005);
        let (cmd, tel) = step(&mut ap, &outside);
        assert!(
            is_neutral(&cmd) && cmd.mode == Mode::Failsafe,
            "{what}: {cmd:?}"
        );
        assert_eq!(tel.failsafe_reason, reason, "{what}");
        // Back inside for many frames: no automatic recovery.
        let n = 3 * u32::from(c.recovery_frames);
        for cmd in run(&mut ap, (23..23 + n).map(cruise)) {
            assert!(
                is_neutral(&cmd) && cmd.mode == Mode::Failsafe,
                "{what}: {cmd:?}"
            );
        }
        assert_eq!(ap.failsafe_reason(), reason);
        // An operator re-arm is the way out.
        assert!(command(&mut ap, Command::Arm), "{what}");
        assert!(command(&mut ap, Command::Start), "{what}");
        let (cmd, _) = step(&mut ap, &cruise(23 + n));
        assert_eq!(cmd.mode, Mode::Tracking, "{what}");
    }
}

// ---------------------------------------------------------------- rudder slew

#[test]
fn rudder_commands_respect_the_slew_rate_for_the_actual_frame_interval() {
    let l = limits();
    let mut ap = tracking();
    // Big errors that swing both rudders: start 60 m left and 40 m below the leg, then jump
    // 120 m to the other side; frame intervals 25..=200 ms (inside the loop's dt range).
    let mut time_ms = 0u32;
    let mut prev: Option<ActuatorCommand> = None;
    let mut at_limit = [0usize; 2];
    for k in 1..=600u32 {
        let gap = 25 + (k * 37) % 176;
        time_ms += gap;
        let side = if (k / 150) % 2 == 0 { -60.0 } else { 60.0 };
        let f = SensorFrame {
            altitude_m: None,
            seq: k,
            time_ms,
            position_ned_m: [100.0 + 0.1 * k as f32, side, 100.0 - side * 0.66],
            attitude_rad: [
                0.0,
                0.1 * (0.05 * k as f32).sin(),
                0.5 * (0.03 * k as f32).sin(),
            ],
            velocity_body_mps: [1.2, 0.0, 0.0],
            water_velocity_body_mps: None,
            rates_body_radps: [0.0, 0.0, 0.0],
            valid: valid::ALL,
        };
        let (cmd, _) = step(&mut ap, &f);
        assert_eq!(cmd.mode, Mode::Tracking);
        if let Some(p) = prev {
            let max_step = l.rudder_rate * gap as f32 / 1000.0;
            for (i, (now, before)) in [
                (cmd.dive_rudder_rad, p.dive_rudder_rad),
                (cmd.steering_rudder_rad, p.steering_rudder_rad),
            ]
            .into_iter()
            .enumerate()
            {
                let d = (now - before).abs();
                assert!(
                    d <= max_step + 1e-6,
                    "frame {k} rudder {i}: {d} > {max_step}"
                );
                if d > max_step - 1e-5 {
                    at_limit[i] += 1;
                }
            }
        }
        prev = Some(cmd);
    }
    // The limit was reached, so the check above was binding.
    assert!(at_limit.iter().all(|&n| n >= 20), "{at_limit:?}");
}

// ---------------------------------------------------------------- water track

/// A frame 20 m starboard of the leg, heading 0.3 rad off it, at 1.2 m/s over ground.
fn water_frame(k: u32, water: Option<[f32; 3]>) -> SensorFrame {
    SensorFrame {
        altitude_m: None,
        seq: k,
        time_ms: 100 * k,
        position_ned_m: [100.0 + 0.12 * k as f32, 20.0, 100.0],
        attitude_rad: [0.0, 0.0, 0.3],
        velocity_body_mps: [1.2, 0.1, 0.0],
        water_velocity_body_mps: water,
        rates_body_radps: [0.0, 0.0, 0.0],
        valid: valid::ALL,
    }
}

#[test]
fn an_unusable_water_track_is_ignored_like_a_missing_one() {
    // NaN, infinite or out-of-range water-track values change nothing against frames without
    // a water track: the same commands, bit for bit, and the frame is not rejected.
    let run = |water: Option<[f32; 3]>| {
        let mut ap = tracking();
        (1..=200u32)
            .map(|k| step(&mut ap, &water_frame(k, water)).0)
            .collect::<Vec<_>>()
    };
    let none = run(None);
    assert!(none
        .iter()
        .all(|c| c.mode == Mode::Tracking && c.status & status::INPUT_REJECTED == 0));
    for bad in [
        [f32::NAN, 0.0, 0.0],
        [1.0, f32::INFINITY, 0.0],
        [1.0, 0.0, f32::NEG_INFINITY],
        [1.0, 10.5, 0.0],
        [-1e30, 0.0, 0.0],
    ] {
        assert_eq!(run(Some(bad)), none, "{bad:?}");
    }
    // A usable water track that differs from the over-ground velocity (a current) does change
    // the commands: the field reaches the controller.
    assert_ne!(run(Some([1.1, -0.1, 0.0])), none);
    // And one equal to the over-ground velocity (no current) gives the frames' old meaning.
    assert_eq!(run(Some([1.2, 0.1, 0.0])), none);
}

// ---------------------------------------------------------------- property: step()

/// One element of a random input sequence.
#[derive(Debug, Clone)]
enum Input {
    /// Plausible motion: the running state moves by a small step (scaled unit values).
    Walk([f32; 12]),
    /// Jump to a new plausible state.
    Jump([f32; 12]),
    /// The running state with one field replaced by a special value.
    Poison(usize, f32),
    /// Every field at any value, any flags.
    Garbage([f32; 12], u8),
    /// Finite values spread over (and a little beyond) the whole accepted range.
    Edge([f32; 12]),
    /// An operator request in the middle of the run.
    Request(Req),
}

#[derive(Debug, Clone)]
enum Req {
    Abort,
    SetSpeed(f32),
    Tuning(ControllerTuning),
}

/// How seq and time move for one frame.
#[derive(Debug, Clone, Copy)]
enum Clock {
    /// seq + 1, time + 80..=120 ms.
    Next(u32),
    /// Same seq and time as the last accepted frame.
    Repeat,
    /// Both go backwards.
    Back(u32),
    /// A gap of 0.6..5 s.
    Gap(u32),
    /// Arbitrary values.
    Wild(u32, u32),
}

fn special_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(-f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(f32::MAX),
        Just(f32::MIN),
        Just(f32::MIN_POSITIVE),
        Just(f32::from_bits(1)),
        Just(-f32::from_bits(0x007f_ffff)),
        Just(-0.0f32),
        Just(1.0e30f32),
        Just(-1.0e7f32),
        proptest::num::f32::ANY,
        -20.0f32..20.0,
    ]
}

fn unit12() -> impl Strategy<Value = [f32; 12]> {
    proptest::array::uniform12(-1.0f32..=1.0)
}

fn tuning_strategy() -> impl Strategy<Value = ControllerTuning> {
    (
        proptest::array::uniform4(-2.0f32..0.1),
        proptest::array::uniform2(-2.0f32..0.1),
        proptest::array::uniform4(-0.2f32..1.5),
        prop_oneof![Just(f32::NAN), 0.0f32..1.3],
    )
        .prop_map(|(sp, yaw, g, lim)| ControllerTuning {
            surge_pitch_poles: sp,
            yaw_poles: yaw,
            k_sigma_pitch: g[0],
            k_sigma_yaw: g[1],
            reference_bandwidth_radps: g[2],
            speed_bandwidth_radps: g[3].abs(),
            pitch_reference_limit_rad: lim,
            integral_los_gain: (g[0] * 0.3).abs(),
        })
}

fn input_strategy() -> impl Strategy<Value = Input> {
    prop_oneof![
        75 => unit12().prop_map(Input::Walk),
        3 => unit12().prop_map(Input::Jump),
        10 => (0usize..12, special_f32()).prop_map(|(i, x)| Input::Poison(i, x)),
        4 => (proptest::array::uniform12(special_f32()), any::<u8>())
            .prop_map(|(v, fl)| Input::Garbage(v, fl)),
        4 => unit12().prop_map(Input::Edge),
        1 => prop_oneof![
            Just(Req::Abort),
            special_f32().prop_map(Req::SetSpeed),
            (0.0f32..3.0).prop_map(Req::SetSpeed),
            tuning_strategy().prop_map(Req::Tuning),
        ]
        .prop_map(Input::Request),
    ]
}

fn clock_strategy() -> impl Strategy<Value = Clock> {
    prop_oneof![
        192 => (0u32..=40).prop_map(Clock::Next),
        3 => Just(Clock::Repeat),
        3 => (1u32..5000).prop_map(Clock::Back),
        1 => (600u32..5000).prop_map(Clock::Gap),
        1 => (0u32..1 << 31, 0u32..1 << 31).prop_map(|(s, t)| Clock::Wild(s, t)),
    ]
}

/// Plausible state box around the test mission's first leg, per field (lo, hi):
/// position NED, attitude, body velocity, body rates.
const BOX: [(f32, f32); 12] = [
    (-50.0, 2100.0),
    (-150.0, 150.0),
    (20.0, 250.0),
    (-0.3, 0.3),
    (-0.6, 0.6),
    (-3.5, 3.5),
    (0.0, 2.5),
    (-0.5, 0.5),
    (-0.5, 0.5),
    (-0.3, 0.3),
    (-0.3, 0.3),
    (-0.3, 0.3),
];
/// Walk step per field for a unit input.
const WALK: [f32; 12] = [
    2.0, 2.0, 1.0, 0.05, 0.05, 0.1, 0.2, 0.05, 0.05, 0.05, 0.05, 0.05,
];
/// Accepted range of each field (validation) times 1.1, so edges fall on both sides.
const EDGE: [f32; 12] = [
    1.1e6, 1.1e6, 1.1e6, 3.5, 1.73, 13.9, 11.0, 11.0, 11.0, 5.5, 5.5, 5.5,
];

fn in_box(unit: &[f32; 12]) -> [f32; 12] {
    std::array::from_fn(|i| {
        let (lo, hi) = BOX[i];
        lo + (unit[i] + 1.0) * 0.5 * (hi - lo)
    })
}

fn frame_of(seq: u32, time_ms: u32, x: &[f32; 12], flags: u8) -> SensorFrame {
    SensorFrame {
        altitude_m: None,
        seq,
        time_ms,
        position_ned_m: [x[0], x[1], x[2]],
        attitude_rad: [x[3], x[4], x[5]],
        velocity_body_mps: [x[6], x[7], x[8]],
        // Every kind of water track, by sequence number: none, plausible (a small current),
        // non-finite and out of range (both must be ignored, crate::navigation).
        water_velocity_body_mps: match seq % 4 {
            0 => None,
            1 => Some([x[6] - 0.1, x[7] + 0.15, x[8]]),
            2 => Some([f32::NAN, x[7], f32::INFINITY]),
            _ => Some([x[6], 50.0, x[8]]),
        },
        rates_body_radps: [x[9], x[10], x[11]],
        valid: flags,
    }
}

/// What the property run saw, summed over all cases.
#[derive(Default, Clone, Copy, Debug)]
struct Seen {
    frames: usize,
    tracked: usize,
    engaged: usize,
    rejected: usize,
    nonfinite: usize,
    failsafes: usize,
    rearms: usize,
    slew_checks: usize,
}

/// Runs one input sequence against a tracking autopilot and checks every command.
fn check_sequence(inputs: &[(Input, Clock)], seen: &Cell<Seen>) -> Result<(), TestCaseError> {
    let l = limits();
    let c = cfg();
    let mut s = seen.get();
    let mut ap = tracking();
    let mut x = in_box(&[0.0; 12]);
    x[1] = 30.0; // start 30 m off the leg
    x[6] = 1.0;
    // The clock of the last accepted frame (None before the first).
    let (mut seq, mut time_ms) = (0u32, 0u32);
    let mut any_accepted = false;
    let mut prev: Option<ActuatorCommand> = None;
    for (input, clock) in inputs {
        // Operator: re-arm when the mission ended or a latched failsafe holds.
        let latched = matches!(
            ap.failsafe_reason(),
            FailsafeReason::Abort | FailsafeReason::DepthLimit | FailsafeReason::PitchLimit
        );
        if ap.mode() == Mode::Complete || (ap.mode() == Mode::Failsafe && latched) {
            prop_assert!(command(&mut ap, Command::Arm));
            prop_assert!(command(&mut ap, Command::Start));
            s.rearms += 1;
            prev = None;
            any_accepted = false; // Start forgets the clock (a new run may restart it)
            x = in_box(&[0.0; 12]);
        }
        let flags = match input {
            Input::Walk(d) => {
                for i in 0..12 {
                    x[i] = (x[i] + d[i] * WALK[i]).clamp(BOX[i].0, BOX[i].1);
                }
                valid::ALL
            }
            Input::Jump(u) => {
                x = in_box(u);
                valid::ALL
            }
            Input::Request(r) => {
                let msg = match r {
                    Req::Abort => Command::Abort,
                    Req::SetSpeed(v) => Command::SetSpeed(*v),
                    Req::Tuning(t) => {
                        let up = ParamUpload { seq: 1, tuning: *t };
                        let reply = request(&mut ap, VehicleBound::Params(up));
                        let answered = matches!(
                            reply,
                            Some(HostBound::Ack(1) | HostBound::Nack { seq: 1, .. })
                        );
                        prop_assert!(answered, "{:?}", reply);
                        continue;
                    }
                };
                let reply = request(
                    &mut ap,
                    VehicleBound::Command(CommandRequest {
                        seq: 2,
                        command: msg,
                    }),
                );
                let answered = matches!(
                    reply,
                    Some(HostBound::Ack(2) | HostBound::Nack { seq: 2, .. })
                );
                prop_assert!(answered, "{:?}", reply);
                continue;
            }
            _ => valid::ALL,
        };
        let (fseq, ftime) = match *clock {
            Clock::Next(j) => (seq.wrapping_add(1), time_ms.wrapping_add(80 + j)),
            Clock::Repeat => (seq, time_ms),
            Clock::Back(b) => (seq.saturating_sub(b / 100 + 1), time_ms.saturating_sub(b)),
            Clock::Gap(g) => (seq.wrapping_add(1), time_ms.wrapping_add(g)),
            Clock::Wild(a, b) => (a, b),
        };
        let f = match input {
            Input::Poison(i, v) => {
                let mut y = x;
                y[*i] = *v;
                frame_of(fseq, ftime, &y, flags)
            }
            Input::Garbage(v, fl) => frame_of(fseq, ftime, v, *fl),
            Input::Edge(u) => {
                let y: [f32; 12] = std::array::from_fn(|i| u[i] * EDGE[i]);
                frame_of(fseq, ftime, &y, valid::ALL)
            }
            _ => frame_of(fseq, ftime, &x, flags),
        };
        let nonfinite = [
            f.position_ned_m,
            f.attitude_rad,
            f.velocity_body_mps,
            f.rates_body_radps,
        ]
        .iter()
        .flatten()
        .any(|v| !v.is_finite());
        let mode_before = ap.mode();
        let last_accepted_ms = any_accepted.then_some(time_ms);
        let (cmd, tel) = step(&mut ap, &f);
        s.frames += 1;

        // Always: finite and within the actuator limits.
        let out = outputs(&cmd);
        prop_assert!(out.iter().all(|v| v.is_finite()), "{cmd:?} for {f:?}");
        prop_assert!(cmd.rpm.abs() <= l.rpm_max, "{cmd:?}");
        prop_assert!(cmd.dive_rudder_rad.abs() <= l.rudder_max, "{cmd:?}");
        prop_assert!(cmd.steering_rudder_rad.abs() <= l.rudder_max, "{cmd:?}");
        prop_assert_eq!(cmd.seq, f.seq);
        prop_assert_eq!(cmd.mode, ap.mode());
        prop_assert_eq!(tel.mode, ap.mode());
        let rejected = cmd.status & status::INPUT_REJECTED != 0;
        if rejected {
            s.rejected += 1;
        } else {
            // Accepted frames move the clock.
            seq = f.seq;
            time_ms = f.time_ms;
            any_accepted = true;
        }
        // A non-finite value never reaches an actuator: the frame is rejected, and while
        // tracking the previous output is held unchanged.
        if nonfinite {
            s.nonfinite += 1;
            prop_assert!(rejected, "non-finite frame accepted: {f:?}");
            if let (Some(p), Mode::Tracking) = (prev, ap.mode()) {
                prop_assert_eq!(outputs(&cmd), outputs(&p));
            }
        }
        match ap.mode() {
            Mode::Tracking => {
                s.tracked += 1;
                prop_assert!(
                    cmd.rpm >= 0.0,
                    "no propeller reversal while tracking: {cmd:?}"
                );
                if !rejected && cmd.status & status::LOW_AUTHORITY == 0 {
                    s.engaged += 1;
                }
            }
            _ => prop_assert!(is_neutral(&cmd), "neutral outside tracking: {cmd:?}"),
        }
        if mode_before == Mode::Tracking && ap.mode() == Mode::Failsafe {
            s.failsafes += 1;
        }
        // Rudder slew between consecutive tracking commands, with the loop's dt: the frame
        // interval clamped to [0.2, 2] loop periods (`rudder_commands_respect_the_slew_rate_...`
        // checks the unclamped interval inside that range).
        if let Some(p) = prev {
            if p.mode == Mode::Tracking && cmd.mode == Mode::Tracking && !rejected {
                // The first frame ever counts as one nominal period.
                let gap_s = last_accepted_ms.map_or(c.loop_period_s, |t| {
                    f.time_ms.wrapping_sub(t) as f32 / 1000.0
                });
                let dt = gap_s.clamp(0.2 * c.loop_period_s, 2.0 * c.loop_period_s);
                let max_step = l.rudder_rate * dt + 1e-6;
                let dd = (cmd.dive_rudder_rad - p.dive_rudder_rad).abs();
                let ds = (cmd.steering_rudder_rad - p.steering_rudder_rad).abs();
                prop_assert!(
                    dd <= max_step && ds <= max_step,
                    "slew {dd}, {ds} > {max_step} (dt {dt}): {p:?} -> {cmd:?} for {f:?}"
                );
                s.slew_checks += 1;
            }
        }
        prev = Some(cmd);
    }
    seen.set(s);
    Ok(())
}

const STEP_CASES: u32 = 256;
const STEP_FRAMES: std::ops::Range<usize> = 150..250;

/// docs/design.md, Modes and failsafes, "Outputs": `step()` output is finite and within the
/// actuator limits for any input, and while tracking the propeller never reverses; >= 10^4 frames
/// in total.
#[test]
fn step_output_is_finite_and_within_limits_for_any_input_sequence() {
    let seen = Cell::new(Seen::default());
    let mut runner = TestRunner::new(Config {
        cases: STEP_CASES,
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = proptest::collection::vec((input_strategy(), clock_strategy()), STEP_FRAMES);
    if let Err(e) = runner.run(&strategy, |inputs| check_sequence(&inputs, &seen)) {
        panic!("{e}");
    }
    // The run exercised what it claims to (summed over cases; shrinking runs do not count
    // because only passing cases store their counts).
    let s = seen.get();
    println!("{s:?}");
    assert!(s.frames >= 10_000, "{s:?}");
    // Garbage frames that are finite and in range can trip an operational limit (depth,
    // pitch, vertical speed), and those failsafes latch for the rest of the case; measured
    // over 4 runs: 49-53 % of the frames engaged, 66-72 % tracking.
    assert!(
        s.engaged * 5 >= s.frames * 2,
        "controllers ran on at least 40 % of the frames: {s:?}"
    );
    assert!(s.rejected * 20 >= s.frames, "{s:?}");
    assert!(s.nonfinite * 20 >= s.frames, "{s:?}");
    assert!(s.failsafes >= 10 && s.rearms >= 10, "{s:?}");
    assert!(s.slew_checks * 2 >= s.frames, "{s:?}");
}

// ---------------------------------------------------------------- property: the link

use common::Sink;

fn encode(msg: &VehicleBound) -> Vec<u8> {
    let mut buf = [0u8; protocol::MAX_VEHICLE_BOUND_FRAME];
    protocol::encode_vehicle_bound(msg, &mut buf)
        .expect("encode")
        .to_vec()
}

/// One piece of the received byte stream.
#[derive(Debug, Clone)]
enum Piece {
    /// A well-formed sensor frame (plausible or garbage values, any seq/time).
    Sensor(SensorFrame),
    /// A well-formed request.
    Request(VehicleBound),
    /// A well-formed frame with one byte replaced.
    Damaged(VehicleBound, usize, u8),
    /// A frame cut short (its delimiter missing: it runs into the next piece).
    Truncated(VehicleBound, usize),
    /// Line noise.
    Noise(Vec<u8>),
}

fn sensor_strategy() -> impl Strategy<Value = SensorFrame> {
    let values = prop_oneof![
        4 => unit12().prop_map(|u| in_box(&u)),
        1 => proptest::array::uniform12(special_f32()),
    ];
    (
        values,
        0u32..400,
        0u32..400,
        prop_oneof![4 => Just(valid::ALL), 1 => any::<u8>()],
    )
        .prop_map(|(x, seq, t, flags)| frame_of(seq, t * 100, &x, flags))
}

fn request_strategy() -> impl Strategy<Value = VehicleBound> {
    let cmd = prop_oneof![
        Just(Command::Arm),
        Just(Command::Start),
        Just(Command::Abort),
        special_f32().prop_map(Command::SetSpeed),
    ];
    prop_oneof![
        4 => sensor_strategy().prop_map(VehicleBound::Sensor),
        2 => (any::<u32>(), cmd).prop_map(|(seq, command)| {
            VehicleBound::Command(CommandRequest { seq, command })
        }),
        1 => Just(VehicleBound::Mission(test_mission())),
        1 => Just(VehicleBound::Heartbeat(HEARTBEAT)),
        1 => (any::<u32>(), tuning_strategy())
            .prop_map(|(seq, tuning)| VehicleBound::Params(ParamUpload { seq, tuning })),
    ]
}

fn piece_strategy() -> impl Strategy<Value = Piece> {
    prop_oneof![
        5 => sensor_strategy().prop_map(Piece::Sensor),
        3 => request_strategy().prop_map(Piece::Request),
        2 => (request_strategy(), any::<usize>(), any::<u8>())
            .prop_map(|(m, i, b)| Piece::Damaged(m, i, b)),
        1 => (request_strategy(), any::<usize>()).prop_map(|(m, i)| Piece::Truncated(m, i)),
        1 => proptest::collection::vec(any::<u8>(), 0..80).prop_map(Piece::Noise),
    ]
}

fn bytes_of(p: &Piece) -> Vec<u8> {
    match p {
        Piece::Sensor(f) => encode(&VehicleBound::Sensor(*f)),
        Piece::Request(m) => encode(m),
        Piece::Damaged(m, i, b) => {
            let mut v = encode(m);
            let n = v.len();
            if let Some(x) = v.get_mut(i % n) {
                *x = *b;
            }
            v
        }
        Piece::Truncated(m, i) => {
            let mut v = encode(m);
            v.truncate(i % v.len());
            v
        }
        Piece::Noise(v) => v.clone(),
    }
}

/// Feeds the stream in the given chunk sizes and checks every reply.
fn check_link(
    pieces: &[Piece],
    chunks: &[usize],
    seen: &Cell<(usize, usize, usize)>,
) -> Result<(), TestCaseError> {
    let l = limits();
    let mut link = FirmwareLink::new(autopilot());
    // Setup arrives intact, so the stream that follows meets a tracking autopilot.
    let mut stream: Vec<u8> = [
        VehicleBound::Heartbeat(HEARTBEAT),
        VehicleBound::Mission(test_mission()),
        VehicleBound::Command(CommandRequest {
            seq: 1,
            command: Command::Arm,
        }),
        VehicleBound::Command(CommandRequest {
            seq: 2,
            command: Command::Start,
        }),
    ]
    .iter()
    .flat_map(encode)
    .collect();
    // Sensor frames mostly follow one clock (so the autopilot tracks), a tenth keep their
    // random seq and time.
    let mut k = 0u32;
    for p in pieces {
        let p = match p {
            Piece::Sensor(f) if f.seq % 10 != 0 => {
                k += 1;
                Piece::Sensor(SensorFrame {
                    seq: 1000 + k,
                    time_ms: 100_000 + 100 * k,
                    ..*f
                })
            }
            other => other.clone(),
        };
        stream.extend(bytes_of(&p));
    }
    stream.push(0); // flush a trailing partial frame
    let mut out = Vec::new();
    let mut handled = 0usize;
    let mut rest = stream.as_slice();
    let mut sizes = chunks.iter().cycle();
    while !rest.is_empty() {
        let n = (*sizes.next().unwrap_or(&1)).clamp(1, rest.len());
        let (chunk, tail) = rest.split_at(n);
        rest = tail;
        handled += link
            .on_bytes(chunk, &mut Sink(&mut out))
            .expect("sink never fails");
    }
    prop_assert!(handled >= 4, "the setup was handled");

    // Every byte written decodes: no CRC, COBS, decode or overflow error, nothing left over.
    let mut dec = protocol::HostDecoder::new();
    let mut replies = Vec::new();
    for r in dec.feed(&out) {
        match r {
            Ok(m) => replies.push(m),
            Err(e) => return Err(TestCaseError::fail(format!("undecodable reply: {e:?}"))),
        }
    }
    prop_assert!(!dec.is_mid_frame(), "output ends on a frame boundary");
    let mut actuators = 0usize;
    let mut tracking = 0usize;
    for r in &replies {
        if let HostBound::Actuator(c) = r {
            actuators += 1;
            let o = outputs(c);
            prop_assert!(o.iter().all(|v| v.is_finite()), "{c:?}");
            prop_assert!(c.rpm.abs() <= l.rpm_max, "{c:?}");
            prop_assert!(c.dive_rudder_rad.abs() <= l.rudder_max, "{c:?}");
            prop_assert!(c.steering_rudder_rad.abs() <= l.rudder_max, "{c:?}");
            if c.mode == Mode::Tracking {
                tracking += 1;
                prop_assert!(c.rpm >= 0.0, "{c:?}");
            } else {
                prop_assert!(is_neutral(c), "{c:?}");
            }
        }
    }
    // Each handled request gives exactly one non-actuator reply; sensor frames add one
    // actuator command in front of their telemetry.
    prop_assert_eq!(replies.len() - actuators, handled);
    let ctr = link.counters();
    prop_assert_eq!(ctr.frames_ok as usize, handled);
    let (h, a, t) = seen.get();
    seen.set((h + handled, a + actuators, t + tracking));
    Ok(())
}

const LINK_CASES: u32 = 256;

#[test]
fn link_never_panics_and_every_reply_decodes_within_limits() {
    let seen = Cell::new((0usize, 0usize, 0usize));
    let mut runner = TestRunner::new(Config {
        cases: LINK_CASES,
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = (
        proptest::collection::vec(piece_strategy(), 20..80),
        proptest::collection::vec(1usize..300, 1..16),
    );
    if let Err(e) = runner.run(&strategy, |(pieces, chunks)| {
        check_link(&pieces, &chunks, &seen)
    }) {
        panic!("{e}");
    }
    let (handled, actuators, tracking) = seen.get();
    println!("handled {handled}, actuator replies {actuators}, tracking {tracking}");
    let min = LINK_CASES as usize;
    assert!(
        handled >= 20 * min && actuators >= 10 * min && tracking >= 5 * min,
        "{seen:?}"
    );
}

/// A mission uploaded during a recoverable failsafe needs a new Arm: recovery must not start
/// tracking a mission nobody armed.
#[test]
fn mission_upload_during_failsafe_disarms_instead_of_recovering() {
    let c = cfg();
    let mut ap = tracking();
    let _ = run(&mut ap, (1..=20).map(cruise));
    let stale = SensorFrame {
        time_ms: cruise(20).time_ms + c.stale_timeout_ms + 1,
        ..cruise(21)
    };
    let shift = stale.time_ms - cruise(21).time_ms;
    let _ = step(&mut ap, &stale);
    assert_eq!(ap.mode(), Mode::Failsafe);
    assert_eq!(
        request(&mut ap, VehicleBound::Mission(test_mission())),
        Some(HostBound::Ack(3))
    );
    assert_eq!(ap.mode(), Mode::Idle);
    // Many good frames later: still idle and neutral, no auto-recovery.
    let n = u32::from(c.recovery_frames) * 3;
    for cmd in run(&mut ap, shifted(22..=21 + n, shift)) {
        assert!(is_neutral(&cmd) && cmd.mode == Mode::Idle, "{cmd:?}");
    }
    assert_eq!(ap.failsafe_reason(), FailsafeReason::None);
}

/// The rudders never move faster than the actuator can in real time: frames 5 ms apart slew
/// 5 ms worth (dt is not clamped up for the slew), and after a held (rejected) frame the next
/// command moves at most one loop period's worth, since the actuator held during the first.
#[test]
fn rudder_slew_is_physical_for_fast_frames_and_after_a_held_frame() {
    let l = limits();
    let c = cfg();
    let mut ap = tracking();
    let frame = |k: u32, time_ms: u32| SensorFrame {
        altitude_m: None,
        seq: k,
        time_ms,
        position_ned_m: [100.0 + 0.1 * k as f32, -60.0, 140.0],
        attitude_rad: [0.0, 0.0, 0.4],
        velocity_body_mps: [1.2, 0.0, 0.0],
        water_velocity_body_mps: None,
        rates_body_radps: [0.0, 0.0, 0.0],
        valid: valid::ALL,
    };
    let rudders = |c: &ActuatorCommand| [c.dive_rudder_rad, c.steering_rudder_rad];
    // Fast frames: 5 ms apart.
    let mut time_ms = 0;
    let mut prev = step(&mut ap, &frame(1, 100)).0;
    time_ms += 100;
    let mut moved = 0;
    for k in 2..=200u32 {
        time_ms += 5;
        let (cmd, _) = step(&mut ap, &frame(k, time_ms));
        for (now, before) in rudders(&cmd).into_iter().zip(rudders(&prev)) {
            assert!(
                (now - before).abs() <= l.rudder_rate * 0.005 + 1e-6,
                "{now} vs {before}"
            );
            moved += usize::from((now - before).abs() > 0.5 * l.rudder_rate * 0.005);
        }
        prev = cmd;
    }
    assert!(
        moved > 50,
        "the test must actually slew the rudders ({moved} moves)"
    );
    // Now at the nominal period, with every third frame rejected (held).
    let period_ms = (c.loop_period_s * 1000.0) as u32;
    let mut last_out = prev;
    let mut checked = 0;
    for k in 201..=400u32 {
        time_ms += period_ms;
        let f = if k % 3 == 0 {
            spoil(frame(k, time_ms), 0)
        } else {
            frame(k, time_ms)
        };
        let (cmd, _) = step(&mut ap, &f);
        assert_eq!(cmd.mode, Mode::Tracking);
        for (now, before) in rudders(&cmd).into_iter().zip(rudders(&last_out)) {
            assert!(
                (now - before).abs() <= l.rudder_rate * c.loop_period_s + 1e-6,
                "frame {k}: {now} vs {before}"
            );
        }
        checked += usize::from(k % 3 == 1);
        last_out = cmd;
    }
    assert!(checked > 60);
}
