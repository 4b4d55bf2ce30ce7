//! Failsafes and robustness of the loop (docs/design.md, Modes and failsafes): staleness measured
//! from Start, out-of-order frames, the operating envelope, rudder slew and the water track (the
//! stale and invalid-sensor failsafes and their recovery: robustness_recovery.rs). The property
//! tests are in
//! robustness_step_proptest.rs (`step()` for any input sequence) and robustness_link_proptest.rs
//! (`FirmwareLink::on_bytes` for any byte stream).
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use common::tracking::*;
use common::*;

use firmware::Autopilot;
use protocol::{
    status, valid, ActuatorCommand, Command, FailsafeReason, HostBound, Mode, Request, SensorFrame,
    VehicleBound, HEARTBEAT,
};

// ---------------------------------------------------------------- staleness

/// Frame-time staleness is measured from Start, as board time is: frames while armed, then a
/// pause longer than the timeout (the operator takes a while), then Start: no failsafe.
#[test]
fn pause_before_start_is_not_stale() {
    let c = cfg();
    let mut ap = autopilot();
    let _ = ap.handle(&VehicleBound::Heartbeat(HEARTBEAT));
    let _ = request(&mut ap, common::signed(Request::Mission(test_mission())));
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

// ---------------------------------------------------------------- invalid input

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
        request(&mut ap, common::signed(Request::Mission(test_mission()))),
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
