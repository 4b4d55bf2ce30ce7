//! Parameter uploads off the step path (docs/design.md, Parameter uploads): while tracking, an
//! accepted tuning is synthesised one slice at a time between steps and swapped in at a step
//! boundary; until then the previous gains act. Outside Tracking and Failsafe it takes effect
//! at once, as before.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use common::tracking::{command, cruise, start_tracking, tracking};
use common::{autopilot, step};
use firmware::autopilot::GainsProgress;
use firmware::gains::ScheduleBuilder;
use firmware::{Autopilot, DEFAULT_TUNING};
use protocol::{ActuatorCommand, Command, ControllerTuning, HostBound, ParamUpload, Request};

/// A valid tuning other than the default (other poles and yaw sliding gain).
fn retuned() -> ControllerTuning {
    ControllerTuning {
        k_sigma_yaw: 0.6,
        surge_pitch_poles: [-0.25, -0.4, -0.5, -0.8],
        ..DEFAULT_TUNING
    }
}

fn upload(ap: &mut Autopilot, tuning: ControllerTuning) -> Option<HostBound> {
    ap.handle(&common::signed(Request::Params(ParamUpload {
        seq: 41,
        tuning,
    })))
    .last()
    .cloned()
}

/// The command and the sliding surfaces (which the gain table's h1, h2 set) of each frame.
fn run(
    ap: &mut Autopilot,
    frames: std::ops::RangeInclusive<u32>,
) -> Vec<(ActuatorCommand, [f32; 2])> {
    frames
        .map(|k| {
            let (c, t) = step(ap, &cruise(k));
            (c, t.sliding)
        })
        .collect()
}

#[test]
fn while_tracking_the_old_gains_act_until_the_last_slice_and_the_swap_is_at_a_step() {
    let mut reference = tracking();
    let expected = run(&mut reference, 1..=60);

    let mut ap = tracking();
    assert_eq!(run(&mut ap, 1..=20), expected[..20]);
    assert_eq!(upload(&mut ap, retuned()), Some(HostBound::Ack(41)));
    assert!(
        ap.gains_pending(),
        "accepted while tracking: synthesised later"
    );
    assert_eq!(
        *ap.tuning(),
        retuned(),
        "tuning() reports the tuning last accepted"
    );
    // No slice yet: every step still runs the previous gains.
    assert_eq!(run(&mut ap, 21..=30), expected[20..30]);
    // Slices between steps: the old gains act while the table is incomplete.
    let mut progress = Vec::new();
    for k in 31..31 + ScheduleBuilder::SLICES as u32 {
        progress.push(ap.synthesis_slice());
        assert!(ap.gains_pending());
        if progress.last() != Some(&GainsProgress::Ready) {
            assert_eq!(run(&mut ap, k..=k), expected[k as usize - 1..k as usize]);
        }
    }
    let working = [GainsProgress::Working; ScheduleBuilder::SLICES - 1];
    assert_eq!(progress[..ScheduleBuilder::SLICES - 1], working[..]);
    assert_eq!(progress.last(), Some(&GainsProgress::Ready));
    // The next step swaps the new gains in at its start: from then on the commands differ.
    let first = 31 + ScheduleBuilder::SLICES as u32 - 1;
    let after = run(&mut ap, first..=60);
    assert!(!ap.gains_pending());
    assert_eq!(ap.synthesis_slice(), GainsProgress::InForce);
    let before = expected[first as usize - 1].1;
    // New surge-pitch poles: a new h1, so sigma1 moves at once; the yaw poles (h2) are the
    // same, and so is sigma2.
    assert_ne!(
        after[0].1[0], before[0],
        "sigma1 of the swap step: the new gains"
    );
    assert_eq!(after[0].1[1], before[1], "sigma2: same yaw poles");
    assert_ne!(after[..], expected[first as usize - 1..]);
}

#[test]
fn a_later_upload_replaces_a_pending_one() {
    let mut ap = tracking();
    let _ = run(&mut ap, 1..=10);
    assert_eq!(upload(&mut ap, retuned()), Some(HostBound::Ack(41)));
    let _ = ap.synthesis_slice();
    // Back to the default tuning before the first table is complete: the swap installs it,
    // so the run is the never-retuned one.
    assert_eq!(upload(&mut ap, DEFAULT_TUNING), Some(HostBound::Ack(41)));
    assert_eq!(*ap.tuning(), DEFAULT_TUNING);
    while ap.synthesis_slice() == GainsProgress::Working {}
    let mut reference = tracking();
    let _ = run(&mut reference, 1..=10);
    assert_eq!(run(&mut ap, 11..=40), run(&mut reference, 11..=40));
    assert!(!ap.gains_pending());
}

#[test]
fn outside_tracking_an_upload_takes_effect_at_once() {
    // In Idle: synthesised in the handler, nothing pending; the run equals one built with the
    // tuning from the start.
    let mut ap = autopilot();
    assert_eq!(upload(&mut ap, retuned()), Some(HostBound::Ack(41)));
    assert!(!ap.gains_pending());
    start_tracking(&mut ap);
    let mut built =
        common::keyed(Autopilot::new(common::hugin(), Default::default(), retuned()).unwrap());
    start_tracking(&mut built);
    assert_eq!(run(&mut ap, 1..=40), run(&mut built, 1..=40));
}

#[test]
fn arm_finishes_a_pending_table() {
    // Accepted while tracking, then aborted and re-armed before any slice ran: the new run
    // starts on the tuning last accepted.
    let mut ap = tracking();
    let _ = run(&mut ap, 1..=10);
    assert_eq!(upload(&mut ap, retuned()), Some(HostBound::Ack(41)));
    assert!(command(&mut ap, Command::Abort));
    assert!(ap.gains_pending(), "Failsafe: still pending");
    assert!(command(&mut ap, Command::Arm));
    assert!(!ap.gains_pending(), "Arm finished the table");
    assert!(command(&mut ap, Command::Start));
    let mut built =
        common::keyed(Autopilot::new(common::hugin(), Default::default(), retuned()).unwrap());
    start_tracking(&mut built);
    // Same frames from a clean controller state: the same commands.
    let frames = 11..=50;
    assert_eq!(run(&mut ap, frames.clone()), run(&mut built, frames));
}

/// A board loop that only calls `FirmwareLink::tick` (not `background`) still gets the new
/// gains: the tick runs the slices; one that calls `background` gets them from there only.
#[test]
fn a_board_that_only_ticks_still_swaps_the_gains() {
    use firmware::link::FirmwareLink;
    let mut link = FirmwareLink::new(tracking());
    let mut sink = Vec::new();
    let _ = run(&mut link.autopilot, 1..=10);
    assert_eq!(
        upload(&mut link.autopilot, retuned()),
        Some(HostBound::Ack(41))
    );
    for now_ms in 0..ScheduleBuilder::SLICES as u32 {
        assert!(link.autopilot.gains_pending());
        assert_eq!(link.tick(now_ms, &mut common::Sink(&mut sink)), Ok(false));
    }
    let _ = run(&mut link.autopilot, 11..=11);
    assert!(
        !link.autopilot.gains_pending(),
        "swapped in after six ticks"
    );

    let mut link = FirmwareLink::new(tracking());
    let _ = run(&mut link.autopilot, 1..=10);
    assert_eq!(link.background(), GainsProgress::InForce);
    assert_eq!(
        upload(&mut link.autopilot, retuned()),
        Some(HostBound::Ack(41))
    );
    for now_ms in 0..2 * ScheduleBuilder::SLICES as u32 {
        assert_eq!(link.tick(now_ms, &mut common::Sink(&mut sink)), Ok(false));
    }
    assert!(
        link.autopilot.gains_pending(),
        "ticks leave the slices to background()"
    );
}
