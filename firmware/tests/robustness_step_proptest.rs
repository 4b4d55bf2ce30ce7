//! Property test of the loop (docs/design.md, Modes and failsafes, "Outputs"): `step()` output
//! is finite and within the actuator limits for any input sequence, requests included.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use common::strategies::*;
use common::tracking::*;
use common::*;
use std::cell::Cell;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use protocol::{
    status, valid, ActuatorCommand, Command, CommandRequest, ControllerTuning, FailsafeReason,
    HostBound, Mode, ParamUpload, Request,
};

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

/// Walk step per field for a unit input.
const WALK: [f32; 12] = [
    2.0, 2.0, 1.0, 0.05, 0.05, 0.1, 0.2, 0.05, 0.05, 0.05, 0.05, 0.05,
];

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
        // Between two inputs, as a board's loop between frames: one slice of a pending gain
        // synthesis (an accepted upload while tracking swaps in at a later step).
        let _ = ap.synthesis_slice();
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
                        let reply = request(&mut ap, common::signed(Request::Params(up)));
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
                    common::signed(Request::Command(CommandRequest {
                        seq: 2,
                        command: msg,
                    })),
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
