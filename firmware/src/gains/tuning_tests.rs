//! Tests of the tuning range checks.
extern crate std;
use super::*;
use crate::config::DEFAULT_TUNING;
use crate::wire;
use protocol::{ControllerTuning, NackReason};
use std::format;

#[test]
fn default_tuning_is_valid_at_ten_hertz() {
    assert_eq!(validate_tuning(&wire::tuning(&DEFAULT_TUNING), 0.1), Ok(()));
}

#[test]
fn rate_limit_is_half_a_radian_per_period() {
    // At T = 0.1 s the limit is 5 rad/s: 4.99 passes, 5.0 (w T = 0.5) does not.
    let mut t = DEFAULT_TUNING;
    t.k_sigma_yaw = 4.99;
    assert_eq!(validate_tuning(&wire::tuning(&t), 0.1), Ok(()));
    t.k_sigma_yaw = 5.0;
    let e = validate_tuning(&wire::tuning(&t), 0.1).unwrap_err();
    assert_eq!(format!("{e}"), "k_sigma_yaw = 5 is out of range (0, 5)");
    assert_eq!(NackReason::from(e), NackReason::BadGain);
    // At 20 Hz the same value passes (limit 10 rad/s).
    assert_eq!(validate_tuning(&wire::tuning(&t), 0.05), Ok(()));
}

type Case = (fn(&mut ControllerTuning), &'static str, NackReason);

#[test]
fn each_kind_names_field_value_and_range() {
    let cases: [Case; 7] = [
        (
            |t| t.surge_pitch_poles[2] = f32::NAN,
            "surge_pitch_poles[2] = NaN is out of range (-5, 0)",
            NackReason::NonFinite,
        ),
        (
            |t| t.yaw_poles[1] = 0.05,
            "yaw_poles[1] = 0.05 is out of range (-5, 0)",
            NackReason::UnstablePoles,
        ),
        (
            |t| t.surge_pitch_poles[0] = -6.0,
            "surge_pitch_poles[0] = -6 is out of range (-5, 0)",
            NackReason::BadGain,
        ),
        (
            |t| t.k_sigma_pitch = 0.0,
            "k_sigma_pitch = 0 is out of range (0, 5)",
            NackReason::BadGain,
        ),
        (
            |t| t.speed_bandwidth_radps = 6.0,
            "speed_bandwidth_radps = 6 is out of range (0, 5)",
            NackReason::BadGain,
        ),
        (
            |t| t.pitch_reference_limit_rad = 1.5,
            "pitch_reference_limit_rad = 1.5 is out of range (0, 1.2]",
            NackReason::BadGain,
        ),
        (
            |t| t.integral_los_gain = -0.1,
            "integral_los_gain = -0.1 is out of range [0, 1]",
            NackReason::BadGain,
        ),
    ];
    for (edit, text, reason) in cases {
        let mut t = DEFAULT_TUNING;
        edit(&mut t);
        let e = validate_tuning(&wire::tuning(&t), 0.1).unwrap_err();
        assert_eq!(format!("{e}"), text);
        assert_eq!(NackReason::from(e), reason, "{text}");
    }
}

#[test]
fn non_finite_wins_over_other_faults() {
    // The wire reason of a tuning with several faults is the one it always was.
    let mut t = DEFAULT_TUNING;
    t.yaw_poles[0] = 1.0;
    t.integral_los_gain = f32::INFINITY;
    let e = validate_tuning(&wire::tuning(&t), 0.1).unwrap_err();
    assert_eq!(NackReason::from(e), NackReason::NonFinite);
    assert_eq!(e.parts().0, TuningField::IntegralLosGain);
}

#[test]
fn interval_ends() {
    let i = Interval::open_closed(0.0, 3.0);
    assert!(!i.contains(0.0) && i.contains(3.0) && i.contains(1e-6));
    assert!(!i.contains(f32::NAN) && !i.contains(3.0001));
    assert_eq!(format!("{i}"), "(0, 3]");
    let c = Interval::closed(-1.5, 2.25);
    assert!(c.contains(-1.5) && c.contains(2.25));
    assert_eq!(format!("{c}"), "[-1.5, 2.25]");
}
