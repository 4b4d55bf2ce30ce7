//! Streamed missions through the autopilot's request handler (protocol SPEC.md section 5.3):
//! pages are accepted while tracking, a refused page changes nothing, a starved mission holds
//! its leg and says so, and a mission whose first way-points were dropped cannot be re-armed.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use protocol::{
    status, valid, ActuatorCommand, Command, CommandRequest, HostBound, MissionPage, MissionUpload,
    Mode, NackReason, Request, SensorFrame, Telemetry, VehicleBound, Waypoint, HEARTBEAT,
};

fn autopilot() -> Autopilot {
    Autopilot::new(common::hugin(), AutopilotConfig::default(), DEFAULT_TUNING)
        .map(common::keyed)
        .expect("builds")
}

fn reply(ap: &mut Autopilot, msg: VehicleBound) -> Result<(), NackReason> {
    // An abort also drives the actuators neutral at once: [Actuator, Ack].
    match ap.handle(&msg).as_slice() {
        [.., HostBound::Ack(_)] => Ok(()),
        [.., HostBound::Nack { reason, .. }] => Err(*reason),
        other => panic!("a request gets an ack or a nack, got {other:?}"),
    }
}

fn wp(p: [f32; 3]) -> Waypoint {
    Waypoint {
        vertical: protocol::VerticalReference::Depth,
        position_ned_m: p,
        speed_mps: 1.5,
    }
}

/// Way-point k: a staircase east, 200 m legs alternating north and east at 100 m depth.
fn stair(k: usize) -> [f32; 3] {
    let n = (k / 2 + k % 2) as f32 * 200.0;
    let e = (k / 2) as f32 * 200.0;
    [n, e, 100.0]
}

fn upload(total: usize, first: usize) -> VehicleBound {
    common::signed(Request::Mission(MissionUpload {
        seq: 1,
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m: 10.0,
        total_waypoints: total as u32,
        waypoints: (0..first).map(|k| wp(stair(k))).collect(),
    }))
}

fn page(first_index: usize, n: usize) -> VehicleBound {
    common::signed(Request::MissionPage(MissionPage {
        seq: 2,
        first_index: first_index as u32,
        waypoints: (first_index..first_index + n)
            .map(|k| wp(stair(k)))
            .collect(),
    }))
}

fn command(ap: &mut Autopilot, command: Command) -> Result<(), NackReason> {
    reply(
        ap,
        common::signed(Request::Command(CommandRequest { seq: 3, command })),
    )
}

/// Frame `k` with the vehicle at `pos`, cruising at 1.5 m/s.
fn frame(k: u32, pos: [f32; 3]) -> SensorFrame {
    SensorFrame {
        altitude_m: None,
        seq: k,
        time_ms: k * 100,
        position_ned_m: pos,
        attitude_rad: [0.0, 0.0, 0.3],
        velocity_body_mps: [1.5, 0.0, 0.0],
        water_velocity_body_mps: None,
        rates_body_radps: [0.0; 3],
        valid: valid::ALL,
    }
}

fn step(ap: &mut Autopilot, f: &SensorFrame) -> (ActuatorCommand, Telemetry) {
    match ap.handle(&VehicleBound::Sensor(*f)).as_slice() {
        [HostBound::Actuator(c), HostBound::Telemetry(t)] => (*c, *t),
        other => panic!("actuator + telemetry expected, got {other:?}"),
    }
}

fn tracking(total: usize, first: usize) -> Autopilot {
    let mut ap = autopilot();
    let _ = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    reply(&mut ap, upload(total, first)).expect("mission");
    command(&mut ap, Command::Arm).expect("arm");
    command(&mut ap, Command::Start).expect("start");
    ap
}

#[test]
fn pages_arrive_while_tracking_and_the_legs_follow_them() {
    let mut ap = tracking(40, 4);
    let mut k = 1;
    // Fly to way-points 1 and 2: legs 0 -> 1 -> 2, no starving.
    for target in 1..=2 {
        let (c, t) = step(&mut ap, &frame(k, stair(target)));
        k += 1;
        assert_eq!((c.mode, t.active_leg), (Mode::Tracking, target as u32));
        assert_eq!(c.status & status::MISSION_STARVED, 0);
    }
    // Way-point 3 is the last received: reaching it starves the mission on leg 2 (the step
    // that ends the turn onto leg 2 only ends it; the next one checks the leg's end).
    let _ = step(&mut ap, &frame(k, stair(3)));
    k += 1;
    let (c, t) = step(&mut ap, &frame(k, stair(3)));
    k += 1;
    assert_eq!((c.mode, t.active_leg), (Mode::Tracking, 2));
    assert_ne!(c.status & status::MISSION_STARVED, 0, "starved is flagged");
    // A page in the wrong place is refused and changes nothing; the right one is accepted.
    assert_eq!(reply(&mut ap, page(5, 3)), Err(NackReason::PageOutOfOrder));
    let (c, t) = step(&mut ap, &frame(k, stair(3)));
    k += 1;
    assert_eq!(t.active_leg, 2);
    assert_ne!(c.status & status::MISSION_STARVED, 0);
    assert_eq!(reply(&mut ap, page(4, 3)), Ok(()));
    // The resend of the same page (its ack lost) is acked again.
    assert_eq!(reply(&mut ap, page(4, 3)), Ok(()));
    let (c, t) = step(&mut ap, &frame(k, stair(3)));
    assert_eq!((c.mode, t.active_leg), (Mode::Tracking, 3));
    assert_eq!(c.status & status::MISSION_STARVED, 0);
    // Way-points 0 and 1 are gone: the mission cannot be armed again from the start.
    command(&mut ap, Command::Abort).expect("abort");
    assert_eq!(command(&mut ap, Command::Arm), Err(NackReason::NoMission));
}

#[test]
fn a_page_without_a_mission_or_past_the_total_is_refused() {
    let mut ap = autopilot();
    assert_eq!(reply(&mut ap, page(0, 2)), Err(NackReason::PageOutOfOrder));
    let mut ap = tracking(5, 4);
    assert_eq!(reply(&mut ap, page(4, 2)), Err(NackReason::WaypointCount));
    assert_eq!(reply(&mut ap, page(4, 1)), Ok(()));
}

#[test]
fn the_window_refuses_a_page_it_has_no_room_for_until_a_leg_is_done() {
    let mut ap = tracking(100, 16);
    assert_eq!(reply(&mut ap, page(16, 16)), Ok(()));
    assert_eq!(reply(&mut ap, page(32, 1)), Err(NackReason::WindowFull));
    // Legs 0 and 1 done: leg 2 keeps way-points 1.., so one place is free.
    let _ = step(&mut ap, &frame(1, stair(1)));
    let (_, t) = step(&mut ap, &frame(2, stair(2)));
    assert_eq!(t.active_leg, 2);
    assert_eq!(reply(&mut ap, page(32, 2)), Err(NackReason::WindowFull));
    assert_eq!(reply(&mut ap, page(32, 1)), Ok(()));
}
