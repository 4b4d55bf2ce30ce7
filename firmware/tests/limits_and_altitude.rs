//! Operational limits and altitude legs through the autopilot's request handler: a limits
//! upload is checked and refused while tracking, a violation is a failsafe with its reason,
//! `stop` goes neutral, `surface` drives the ascent (and the PWM stage passes it through), the
//! drop-weight flag rides on every failsafe command, and an altitude leg tracks the DVL
//! altitude or falls back to depth hold without it.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::pwm::PwmCalibration;
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use protocol::{
    status, valid, ActuatorCommand, Command, CommandRequest, FailsafeAction, FailsafeReason,
    HostBound, LimitsUpload, MissionUpload, Mode, NackReason, OperatingArea, OperationalLimits,
    Request, SensorFrame, Telemetry, VehicleBound, VerticalMode, VerticalReference, Waypoint,
    HEARTBEAT,
};

fn reply(ap: &mut Autopilot, msg: VehicleBound) -> Result<(), NackReason> {
    match ap.handle(&msg).as_slice() {
        [.., HostBound::Ack(_)] => Ok(()),
        [.., HostBound::Nack { reason, .. }] => Err(*reason),
        other => panic!("a request gets an ack or a nack, got {other:?}"),
    }
}

fn limits(action: FailsafeAction, drop_weight: bool) -> OperationalLimits {
    OperationalLimits {
        max_depth_m: 120.0,
        min_altitude_m: 5.0,
        max_pitch_rad: 0.6,
        max_vertical_speed_mps: 1.0,
        area: OperatingArea::Box {
            north_m: [-100.0, 1000.0],
            east_m: [-100.0, 100.0],
        },
        action,
        drop_weight,
    }
}

fn upload_limits(ap: &mut Autopilot, l: OperationalLimits) -> Result<(), NackReason> {
    reply(
        ap,
        common::signed(Request::Limits(LimitsUpload { seq: 5, limits: l })),
    )
}

/// Armed and started on a north leg at 100 m; the leg into way-point 1 is `vertical`.
fn tracking(l: OperationalLimits, vertical: VerticalReference) -> Autopilot {
    let mut ap = Autopilot::new(common::hugin(), AutopilotConfig::default(), DEFAULT_TUNING)
        .map(common::keyed)
        .expect("builds");
    let _ = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    upload_limits(&mut ap, l).expect("limits");
    let wp = |n: f32, vertical| Waypoint {
        position_ned_m: [n, 0.0, 100.0],
        speed_mps: 1.5,
        vertical,
    };
    let mission = MissionUpload {
        seq: 1,
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m: 10.0,
        total_waypoints: 2,
        waypoints: [wp(0.0, VerticalReference::Depth), wp(900.0, vertical)]
            .into_iter()
            .collect(),
    };
    reply(&mut ap, common::signed(Request::Mission(mission))).expect("mission");
    for command in [Command::Arm, Command::Start] {
        reply(
            &mut ap,
            common::signed(Request::Command(CommandRequest { seq: 3, command })),
        )
        .expect("cmd");
    }
    ap
}

fn frame(k: u32, pos: [f32; 3], altitude_m: Option<f32>) -> SensorFrame {
    SensorFrame {
        seq: k,
        time_ms: k * 100,
        position_ned_m: pos,
        attitude_rad: [0.0, 0.0, 0.2],
        velocity_body_mps: [1.5, 0.0, 0.0],
        water_velocity_body_mps: None,
        rates_body_radps: [0.0; 3],
        valid: valid::ALL,
        altitude_m,
    }
}

fn step(ap: &mut Autopilot, f: &SensorFrame) -> (ActuatorCommand, Telemetry) {
    match ap.handle(&VehicleBound::Sensor(*f)).as_slice() {
        [HostBound::Actuator(c), HostBound::Telemetry(t)] => (*c, *t),
        other => panic!("actuator + telemetry expected, got {other:?}"),
    }
}

#[test]
fn limits_are_checked_at_upload_and_not_taken_while_tracking() {
    let mut ap = tracking(
        limits(FailsafeAction::Stop, false),
        VerticalReference::Depth,
    );
    let good = limits(FailsafeAction::Stop, false);
    assert_eq!(upload_limits(&mut ap, good), Err(NackReason::WrongMode));
    let mut ap = Autopilot::new(common::hugin(), AutopilotConfig::default(), DEFAULT_TUNING)
        .map(common::keyed)
        .expect("builds");
    let bad_pitch = OperationalLimits {
        max_pitch_rad: 2.0,
        ..good
    };
    assert_eq!(
        upload_limits(&mut ap, bad_pitch),
        Err(NackReason::BadLimits)
    );
    let nan_depth = OperationalLimits {
        max_depth_m: f32::NAN,
        ..good
    };
    assert_eq!(
        upload_limits(&mut ap, nan_depth),
        Err(NackReason::NonFinite)
    );
    // A surfacing rpm beyond the vehicle's propeller (230 rpm).
    let fast = limits(
        FailsafeAction::Surface {
            rpm: 300.0,
            pitch_rad: 0.3,
        },
        false,
    );
    assert_eq!(upload_limits(&mut ap, fast), Err(NackReason::BadLimits));
    assert_eq!(upload_limits(&mut ap, good), Ok(()));
}

#[test]
fn stop_goes_neutral_with_the_reason_and_the_drop_weight_flag() {
    let mut ap = tracking(limits(FailsafeAction::Stop, true), VerticalReference::Depth);
    let (c, _) = step(&mut ap, &frame(1, [0.0, 0.0, 100.0], None));
    assert_eq!(
        (c.mode, c.status & status::DROP_WEIGHT),
        (Mode::Tracking, 0)
    );
    // Leaving the box to the east.
    let (c, t) = step(&mut ap, &frame(2, [10.0, 100.5, 100.0], None));
    assert_eq!(
        (c.mode, t.failsafe_reason),
        (Mode::Failsafe, FailsafeReason::AreaLimit)
    );
    assert_eq!(
        (c.rpm, c.dive_rudder_rad, c.steering_rudder_rad),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(c.status, status::DROP_WEIGHT);
    // It stays so on the following frames, and the output stage is neutral.
    let (c, _) = step(&mut ap, &frame(3, [10.0, 101.0, 100.0], None));
    assert_eq!(c.status, status::DROP_WEIGHT);
    let pwm = PwmCalibration::standard(&common::hugin().actuation);
    assert_eq!(pwm.pulses(&c), pwm.neutral());
}

#[test]
fn surface_climbs_at_the_set_rpm_and_stops_at_the_surface() {
    let action = FailsafeAction::Surface {
        rpm: 120.0,
        pitch_rad: 0.3,
    };
    let mut ap = tracking(limits(action, false), VerticalReference::Depth);
    step(&mut ap, &frame(1, [0.0, 0.0, 100.0], None));
    // Beyond the depth limit.
    let (c, t) = step(&mut ap, &frame(2, [5.0, 0.0, 121.0], None));
    assert_eq!(
        (c.mode, t.failsafe_reason),
        (Mode::Failsafe, FailsafeReason::DepthLimit)
    );
    assert_eq!(t.vertical_mode, VerticalMode::Surfacing);
    assert_eq!(c.rpm, 120.0);
    assert_ne!(c.status & status::SURFACING, 0);
    // Level at 0 pitch with a 0.3 rad nose-up reference: trailing edge up (negative).
    let mut last = c;
    for k in 3..30 {
        (last, _) = step(&mut ap, &frame(k, [5.0 + k as f32, 0.0, 110.0], None));
    }
    assert!(last.dive_rudder_rad < 0.0, "{last:?}");
    // The output stage passes the ascent through (the thruster is not at its neutral pulse).
    let pwm = PwmCalibration::standard(&common::hugin().actuation);
    assert_ne!(pwm.pulses(&last).thruster_us, pwm.neutral().thruster_us);
    // Shallower than 1 m: stop.
    let (c, t) = step(&mut ap, &frame(30, [40.0, 0.0, 0.9], None));
    assert_eq!(
        (c.mode, c.rpm, c.status & status::SURFACING),
        (Mode::Failsafe, 0.0, 0)
    );
    assert_eq!(t.vertical_mode, VerticalMode::Depth);
}

#[test]
fn an_altitude_leg_tracks_the_dvl_and_falls_back_without_it() {
    let l = OperationalLimits {
        min_altitude_m: 0.0,
        ..limits(FailsafeAction::Stop, false)
    };
    let mut ap = tracking(l, VerticalReference::Altitude(10.0));
    // 14 m above the seabed: 4 m too high, so the vertical-track error is -4 m (above).
    let (_, t) = step(&mut ap, &frame(1, [0.0, 0.0, 100.0], Some(14.0)));
    assert_eq!(t.vertical_mode, VerticalMode::Altitude);
    assert!((t.path_error_m[2] + 4.0).abs() < 1e-4, "{t:?}");
    // Eq. (8): theta_LOS = atan(z / Delta_z), nose down for a vehicle above its reference.
    assert!((t.los_rad[0] - (-4.0f32 / 20.0).atan()).abs() < 1e-4);
    // No bottom lock: depth hold 2 m above the last locked depth.
    let (c, t) = step(&mut ap, &frame(2, [0.15, 0.0, 100.0], None));
    assert_eq!(
        (c.mode, t.vertical_mode),
        (Mode::Tracking, VerticalMode::BottomLockLost)
    );
    assert!((t.path_error_m[2] - 2.0).abs() < 1e-4, "{t:?}");
    let (_, t) = step(&mut ap, &frame(3, [0.3, 0.0, 100.0], Some(10.0)));
    assert_eq!(t.vertical_mode, VerticalMode::Altitude);
    assert!(t.path_error_m[2].abs() < 1e-4);
}
