//! Recovery from a stale- or invalid-sensor failsafe (docs/design.md, Riding through a bad
//! link): the staleness and invalid-sensor failsafes in frame time and board time, the warm
//! resume after a short one, the cold resume after a long one or when the vehicle moved, and
//! the recovery bank that ends a flapping link in one failsafe.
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
use protocol::{status, Command, FailsafeReason, Mode, SensorFrame};

/// A warm resume (docs/design.md, Riding through a bad link): the pitch and yaw references
/// go on from where they were held (`held`, the last step before the failsafe) by at most one
/// rate-limited step, where a clean state (`fresh`) restarts them from the measured attitude,
/// farther away; the rudders start from the neutral failsafe output.
fn assert_warm_resume(held: &Trace, resumed: &[Trace], fresh: &[Trace]) {
    // The resumed frames are `turned`: the yaw 0.1 rad from the held reference.
    let c = cfg();
    let l = limits();
    let step_max = [c.pitch_rate_max_radps, c.yaw_rate_max_radps].map(|r| r * c.loop_period_s);
    let off = |t: &Trace, i: usize| (t.1[i] - held.1[i]).abs();
    for (i, max) in step_max.iter().enumerate() {
        assert!(off(&resumed[0], i) <= max + 1e-6, "{i}: {resumed:?}");
    }
    assert!(off(&fresh[0], 1) > 2.0 * step_max[1], "{fresh:?}");
    let slew = l.rudder_rate * c.loop_period_s + 1e-6;
    let first = &resumed[0].0;
    assert!(first.dive_rudder_rad.abs() <= slew && first.steering_rudder_rad.abs() <= slew);
    assert_ne!(resumed, fresh);
}

/// `f` with the yaw turned by 0.1 rad (within `warm_resume_max_angle_rad`): the vehicle
/// moved a little during a failsafe.
fn turned(f: SensorFrame) -> SensorFrame {
    let [r, p, y] = f.attitude_rad;
    SensorFrame {
        attitude_rad: [r, p, y + 0.1],
        ..f
    }
}

#[test]
fn frame_time_gap_beyond_the_timeout_is_stale_and_recovers_warm() {
    let c = cfg();
    let mut ap = tracking();
    let before = trace(&mut ap, (1..=40).map(cruise));
    // A gap of exactly the timeout is still fresh.
    let at_limit = SensorFrame {
        time_ms: cruise(40).time_ms + c.stale_timeout_ms,
        ..cruise(41)
    };
    let (cmd, tel) = step(&mut ap, &at_limit);
    assert_eq!(cmd.mode, Mode::Tracking);
    let held = (cmd, tel.reference, tel.sliding);
    assert_ne!(held, before[39]);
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
    // The recovery_frames-th good frame resumes tracking, warm: the failsafe lasted
    // 0.5 s + n frames, well within warm_resume_max_ms.
    let resumed = trace(&mut ap, shifted(42 + n..=42 + n + 30, shift).map(turned));
    assert_eq!(resumed[0].0.mode, Mode::Tracking);
    assert_eq!(ap.failsafe_reason(), FailsafeReason::None);
    assert_eq!(ap.recovery().recoveries(), 1);
    let fresh = fresh_trace(shifted(42 + n..=42 + n + 30, shift).map(turned));
    assert_warm_resume(&held, &resumed, &fresh);
}

/// Stale frames ending a failsafe longer than `warm_resume_max_ms`, or with the attitude moved
/// beyond `warm_resume_max_angle_rad` from the held references: the resume is cold, from a
/// clean controller state (the trace equals that of a fresh autopilot given the same frames).
#[test]
fn a_long_failsafe_or_a_moved_vehicle_resumes_cold() {
    let c = cfg();
    let n = u32::from(c.recovery_frames);
    // The failsafe lasts from frame 40 to the n-th good frame after the gap.
    let cases = [
        ("just warm: at the limit", c.warm_resume_max_ms, 0.0, false),
        ("too long", c.warm_resume_max_ms + 1, 0.0, true),
        ("moved", 2_000, c.warm_resume_max_angle_rad + 0.05, true),
        (
            "moved, within",
            2_000,
            c.warm_resume_max_angle_rad - 0.05,
            false,
        ),
    ];
    for (what, lasted_ms, yaw_off, cold) in cases {
        let mut ap = tracking();
        let _ = run(&mut ap, (1..=40).map(cruise));
        let held_yaw = ap.telemetry().reference[1];
        // Frame 41 comes after a stale gap and starts the failsafe (entered at frame 40, at
        // 4000 ms); frames 42..=41 + n are the n good ones, the last ends it at
        // (41 + n) 100 + shift ms = 4000 + lasted_ms. The yaw is `yaw_off` from the held
        // reference from frame 41 on.
        let shift = lasted_ms - 100 * (n + 1);
        let frame = move |k: u32| {
            let f = shifted(k..=k, shift).next().expect("frame");
            let mut a = f.attitude_rad;
            a[2] = held_yaw + yaw_off;
            SensorFrame {
                attitude_rad: a,
                ..f
            }
        };
        let frames = |r: std::ops::RangeInclusive<u32>| r.map(frame);
        for cmd in run(&mut ap, frames(41..=40 + n)) {
            assert_eq!(cmd.mode, Mode::Failsafe, "{what}");
        }
        let resumed = trace(&mut ap, frames(41 + n..=71 + n));
        assert_eq!(resumed[0].0.mode, Mode::Tracking, "{what}");
        let fresh = fresh_trace(frames(41 + n..=71 + n));
        assert_eq!(resumed == fresh, cold, "{what}");
    }
}

/// A link that drops out again right after every recovery: `recovery_budget` recoveries, then
/// the next stale failsafe is final (no recovery however many good frames); Arm and Start
/// begin again with a full bank.
#[test]
fn a_flapping_link_settles_into_one_failsafe_after_the_budget() {
    let c = cfg();
    let n = u32::from(c.recovery_frames);
    let mut ap = tracking();
    let mut k = 1;
    let mut t_ms = 0;
    let mut frame = |ap: &mut Autopilot, gap_ms: u32| {
        t_ms += gap_ms;
        let f = SensorFrame {
            time_ms: t_ms,
            ..cruise(k)
        };
        k += 1;
        step(ap, &f).0
    };
    for _ in 0..20 {
        assert_eq!(frame(&mut ap, 100).mode, Mode::Tracking);
    }
    for r in 1..=u32::from(c.recovery_budget) {
        let cmd = frame(&mut ap, c.stale_timeout_ms + 1);
        assert_eq!(cmd.mode, Mode::Failsafe, "recovery {r}");
        let back = (1..=n).map(|_| frame(&mut ap, 100)).collect::<Vec<_>>();
        assert!(back[..back.len() - 1]
            .iter()
            .all(|c| c.mode == Mode::Failsafe));
        assert_eq!(back[back.len() - 1].mode, Mode::Tracking, "recovery {r}");
        assert_eq!(ap.recovery().recoveries(), r);
    }
    // The bank is empty: this failsafe is final.
    assert_eq!(ap.recovery().banked(), 0);
    assert_eq!(frame(&mut ap, c.stale_timeout_ms + 1).mode, Mode::Failsafe);
    assert!(ap.recovery().is_final());
    for _ in 0..10 * n {
        let cmd = frame(&mut ap, 100);
        assert!(is_neutral(&cmd) && cmd.mode == Mode::Failsafe, "{cmd:?}");
    }
    assert_eq!(ap.failsafe_reason(), FailsafeReason::StaleSensor);
    assert_eq!(ap.recovery().recoveries(), u32::from(c.recovery_budget));
    // The operator's way out, with a full bank again.
    assert!(command(&mut ap, Command::Arm));
    assert!(command(&mut ap, Command::Start));
    assert_eq!(frame(&mut ap, 100).mode, Mode::Tracking);
    assert_eq!(ap.recovery().banked(), u32::from(c.recovery_budget));
    assert!(!ap.recovery().is_final());
}

#[test]
fn board_time_watchdog_fires_without_frames_and_recovers_warm() {
    let c = cfg();
    let mut ap = autopilot();
    // Not armed / not tracking: the watchdog stays quiet however long the silence.
    assert_eq!(ap.board_tick(1_000_000), None);
    // The board timer keeps ticking; Start takes the latest tick as its reference.
    let board0 = 2_000_000u32;
    assert_eq!(ap.board_tick(board0), None);
    start_tracking(&mut ap);
    let mut held = None;
    for k in 1..=30 {
        assert_eq!(ap.board_tick(board0 + k * 100), None);
        let t = trace(&mut ap, [cruise(k)]);
        assert_eq!(t[0].0.mode, Mode::Tracking);
        held = t.last().copied();
    }
    let held = held.expect("tracked");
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

    // Frames resume 2 s later: recovery_frames - 1 neutral, then tracking, warm.
    let n = u32::from(c.recovery_frames);
    let shift = 2000;
    for k in 31..30 + n {
        assert_eq!(ap.board_tick(board0 + k * 100 + shift), None);
        let (cmd, _) = step(&mut ap, &shifted(k..=k, shift).next().expect("frame"));
        assert!(is_neutral(&cmd) && cmd.mode == Mode::Failsafe, "{cmd:?}");
    }
    let mut resumed = Vec::new();
    for f in shifted(30 + n..=60 + n, shift).map(turned) {
        assert_eq!(ap.board_tick(board0 + f.time_ms), None);
        resumed.extend(trace(&mut ap, [f]));
    }
    assert_eq!(resumed[0].0.mode, Mode::Tracking);
    let fresh = fresh_trace(shifted(30 + n..=60 + n, shift).map(turned));
    assert_warm_resume(&held, &resumed, &fresh);

    // Frames keep the watchdog quiet, and after the recovery it guards again.
    let last = board0 + (60 + n) * 100 + shift;
    assert_eq!(ap.mode(), Mode::Tracking);
    assert_eq!(ap.board_tick(last + c.stale_timeout_ms), None);
    assert!(ap.board_tick(last + c.stale_timeout_ms + 1).is_some());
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
    let held_trace = (cmd, ap.telemetry().reference, ap.telemetry().sliding);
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
    let resumed = trace(&mut ap, (k..=k + 30).map(cruise).map(turned));
    assert_eq!(resumed[0].0.mode, Mode::Tracking);
    let fresh = fresh_trace((k..=k + 30).map(cruise).map(turned));
    assert_warm_resume(&held_trace, &resumed, &fresh);
}
