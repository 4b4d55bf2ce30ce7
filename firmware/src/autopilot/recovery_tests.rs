//! The recovery rule on its own: bank, warm/cold decision, final failsafe.

use super::{Recovery, Resume};
use crate::config::AutopilotConfig;

fn cfg() -> AutopilotConfig {
    AutopilotConfig::default()
}

/// `n` good frames at 100 ms from `t0_ms`; the resume of the first frame that ends the
/// failsafe, with its index, or `None`.
fn good_frames(r: &mut Recovery, t0_ms: u32, n: u32) -> Option<(u32, Resume)> {
    (0..n).find_map(|k| r.good_frame(t0_ms.wrapping_add(100 * k)).map(|x| (k, x)))
}

#[test]
fn recovers_on_the_recovery_frames_th_good_frame() {
    let c = cfg();
    let mut r = Recovery::new(&c);
    r.entered(Some(1_000));
    let got = good_frames(&mut r, 1_600, 40);
    assert_eq!(got, Some((u32::from(c.recovery_frames) - 1, Resume::Warm)));
    assert_eq!(r.recoveries(), 1);
}

#[test]
fn a_rejected_frame_restarts_the_count_of_good_frames() {
    let c = cfg();
    let n = u32::from(c.recovery_frames);
    let mut r = Recovery::new(&c);
    r.entered(Some(0));
    assert_eq!(good_frames(&mut r, 100, n - 1), None);
    r.rejected();
    assert_eq!(good_frames(&mut r, 2_000, n - 1), None);
    assert!(r.good_frame(3_000).is_some());
}

#[test]
fn warm_up_to_the_limit_cold_beyond_and_cold_without_a_known_start() {
    let c = cfg();
    let n = u32::from(c.recovery_frames);
    // The n-th good frame arrives at t_end; the failsafe lasted t_end - entered.
    let resume_after = |lasted_ms: u32, entered: Option<u32>| {
        let mut r = Recovery::new(&c);
        r.entered(entered);
        let t0 = entered.unwrap_or(0).wrapping_add(lasted_ms - 100 * (n - 1));
        good_frames(&mut r, t0, n).map(|(_, x)| x)
    };
    let limit = c.warm_resume_max_ms;
    assert_eq!(resume_after(limit, Some(5_000)), Some(Resume::Warm));
    assert_eq!(resume_after(limit + 1, Some(5_000)), Some(Resume::Cold));
    assert_eq!(resume_after(2_000, None), Some(Resume::Cold));
    // Across the u32 wrap of the frame clock.
    assert_eq!(
        resume_after(2_000, Some(u32::MAX - 500)),
        Some(Resume::Warm)
    );
}

/// Back-to-back failsafes with `tracked_ms` of tracking between them: how many recover
/// before one is final, counted independently of the bank arithmetic.
fn recoveries_until_final(c: &AutopilotConfig, tracked_ms: u32, limit: u32) -> Option<u32> {
    let mut r = Recovery::new(c);
    let mut t = 0u32;
    for k in 0..limit {
        // Tracking in frames of 100 ms, then a failsafe.
        for _ in 0..tracked_ms / 100 {
            r.tracked(100);
            t += 100;
        }
        r.entered(Some(t));
        if r.is_final() {
            assert_eq!(
                good_frames(&mut r, t + 100, 100),
                None,
                "final: no recovery"
            );
            return Some(k);
        }
        let (frames, _) = good_frames(&mut r, t + 100, 100).expect("recovers");
        t += 100 * (frames + 1);
    }
    None
}

#[test]
fn the_bank_bounds_the_recoveries_of_a_flapping_link() {
    let c = cfg();
    let budget = u32::from(c.recovery_budget);
    // No tracking in between: exactly the budget, then final.
    assert_eq!(recoveries_until_final(&c, 0, 1000), Some(budget));
    // Tracking 1/4 of a credit between failsafes: each cycle costs 3/4 of one recovery, so
    // the budget lasts budget / (3/4) cycles (rounded down), and one more that the bank's
    // remainder still pays for. Checked against the closed form of the running balance.
    let quarter = c.recovery_credit_ms / 4;
    let closed = {
        // Balance before failsafe k (in quarters of a credit): 4 budget - 3 k + 1 (the
        // tracking before it), capped at 4 budget; final when below 4.
        let b = 4 * budget as i64;
        (0..)
            .find(|&k: &i64| (b - 4 * k + (k + 1)).min(b) < 4)
            .map(|k| k as u32)
    };
    assert_eq!(recoveries_until_final(&c, quarter, 1000), closed);
    // Tracking a full credit between failsafes pays for each: no end.
    assert_eq!(recoveries_until_final(&c, c.recovery_credit_ms, 1000), None);
}

#[test]
fn the_bank_is_capped_and_start_refills_it() {
    let c = cfg();
    let mut r = Recovery::new(&c);
    assert_eq!(r.banked(), u32::from(c.recovery_budget));
    // A long clean run banks no more than the budget.
    for _ in 0..10_000 {
        r.tracked(100);
    }
    assert_eq!(r.banked(), u32::from(c.recovery_budget));
    for k in 0..c.recovery_budget {
        r.entered(Some(u32::from(k) * 10_000));
        assert!(!r.is_final());
        assert!(good_frames(&mut r, u32::from(k) * 10_000 + 100, 20).is_some());
    }
    assert_eq!(r.banked(), 0);
    r.entered(Some(1_000_000));
    assert!(r.is_final());
    r.start();
    assert!(!r.is_final());
    assert_eq!(r.banked(), u32::from(c.recovery_budget));
    assert_eq!(r.recoveries(), 0);
}

#[test]
fn zero_credit_means_no_limit() {
    let c = AutopilotConfig {
        recovery_credit_ms: 0,
        ..cfg()
    };
    assert_eq!(recoveries_until_final(&c, 0, 500), None);
}
