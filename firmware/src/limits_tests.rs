//! Tests of the operational limits (validation, envelope check).
extern crate std;

use super::*;
use protocol::valid;

fn limits() -> OperationalLimits {
    OperationalLimits {
        max_depth_m: 100.0,
        min_altitude_m: 5.0,
        max_pitch_rad: 0.5,
        max_vertical_speed_mps: 1.0,
        area: OperatingArea::Box {
            north_m: [-10.0, 500.0],
            east_m: [-50.0, 50.0],
        },
        action: FailsafeAction::Surface {
            rpm: 600.0,
            pitch_rad: 0.3,
        },
        drop_weight: false,
    }
}

fn frame() -> SensorFrame {
    SensorFrame {
        seq: 1,
        time_ms: 100,
        position_ned_m: [10.0, 0.0, 50.0],
        attitude_rad: [0.0, 0.0, 0.0],
        velocity_body_mps: [1.5, 0.0, 0.0],
        water_velocity_body_mps: None,
        rates_body_radps: [0.0; 3],
        valid: valid::ALL,
        altitude_m: Some(10.0),
    }
}

#[test]
fn good_limits_pass_and_each_bad_value_is_named() {
    assert_eq!(validate_limits(&limits(), 1500.0), Ok(()));
    type Spoil = fn(&mut OperationalLimits);
    let cases: [(Spoil, LimitField, f32); 8] = [
        (|l| l.max_depth_m = 0.0, LimitField::MaxDepth, 0.0),
        (|l| l.min_altitude_m = -1.0, LimitField::MinAltitude, -1.0),
        (|l| l.max_pitch_rad = 1.6, LimitField::MaxPitch, 1.6),
        (
            |l| l.max_vertical_speed_mps = f32::NAN,
            LimitField::MaxVerticalSpeed,
            f32::NAN,
        ),
        (
            |l| {
                l.area = OperatingArea::Box {
                    north_m: [5.0, 5.0],
                    east_m: [0.0, 1.0],
                }
            },
            LimitField::AreaNorth(1),
            5.0,
        ),
        (
            |l| {
                l.area = OperatingArea::Box {
                    north_m: [0.0, 5.0],
                    east_m: [2.0e6, 3.0e6],
                }
            },
            LimitField::AreaEast(0),
            2.0e6,
        ),
        (
            |l| {
                l.action = FailsafeAction::Surface {
                    rpm: 2000.0,
                    pitch_rad: 0.3,
                }
            },
            LimitField::SurfaceRpm,
            2000.0,
        ),
        (
            |l| {
                l.action = FailsafeAction::Surface {
                    rpm: 600.0,
                    pitch_rad: 0.5,
                }
            },
            LimitField::SurfacePitch,
            0.5,
        ),
    ];
    for (spoil, field, value) in cases {
        let mut l = limits();
        spoil(&mut l);
        let err = validate_limits(&l, 1500.0).unwrap_err();
        assert_eq!(err.field, field);
        assert!(err.value == value || (err.value.is_nan() && value.is_nan()));
        let reason = NackReason::from(err);
        let want = if value.is_finite() {
            NackReason::BadLimits
        } else {
            NackReason::NonFinite
        };
        assert_eq!(reason, want);
    }
}

#[test]
fn error_text_names_field_value_and_range() {
    let mut l = limits();
    l.max_pitch_rad = 2.0;
    let text = std::format!("{}", validate_limits(&l, 1500.0).unwrap_err());
    assert_eq!(text, "max_pitch_rad = 2 is out of range (0, 1.5]");
}

#[test]
fn inside_the_envelope_is_no_violation() {
    assert_eq!(violation(&limits(), &frame()), None);
    // Without bottom lock the altitude limit cannot trip.
    let f = SensorFrame {
        altitude_m: None,
        ..frame()
    };
    assert_eq!(violation(&limits(), &f), None);
}

#[test]
fn each_limit_trips_with_its_reason() {
    let l = limits();
    let cases = [
        (
            SensorFrame {
                position_ned_m: [10.0, 0.0, 100.5],
                ..frame()
            },
            FailsafeReason::DepthLimit,
        ),
        (
            SensorFrame {
                altitude_m: Some(4.9),
                ..frame()
            },
            FailsafeReason::AltitudeLimit,
        ),
        (
            SensorFrame {
                attitude_rad: [0.0, -0.51, 0.0],
                ..frame()
            },
            FailsafeReason::PitchLimit,
        ),
        (
            SensorFrame {
                position_ned_m: [-10.5, 0.0, 50.0],
                ..frame()
            },
            FailsafeReason::AreaLimit,
        ),
        (
            SensorFrame {
                position_ned_m: [10.0, 50.5, 50.0],
                ..frame()
            },
            FailsafeReason::AreaLimit,
        ),
    ];
    for (f, reason) in cases {
        assert_eq!(violation(&l, &f), Some(reason), "{f:?}");
    }
}

#[test]
fn vertical_speed_is_the_down_component_of_the_body_velocity() {
    // Pitch 0.4 rad nose down (theta < 0) at 2 m/s: w_down = -u sin(theta) = 2 sin(0.4).
    let f = SensorFrame {
        attitude_rad: [0.0, -0.4, 0.7],
        velocity_body_mps: [2.0, 0.0, 0.0],
        ..frame()
    };
    let expected = 2.0 * libm_sin(0.4);
    assert!((vertical_speed_mps(&f) - expected).abs() < 1e-5);
    let mut l = limits();
    l.max_pitch_rad = 1.0;
    l.max_vertical_speed_mps = 0.7;
    assert_eq!(violation(&l, &f), Some(FailsafeReason::VerticalSpeedLimit));
    l.max_vertical_speed_mps = 0.8;
    assert_eq!(violation(&l, &f), None);
}

/// An independent sine (f64 series) for the closed form above.
fn libm_sin(x: f64) -> f32 {
    let mut term = x;
    let mut sum = x;
    for k in 1..10 {
        term *= -x * x / ((2 * k) as f64 * (2 * k + 1) as f64);
        sum += term;
    }
    sum as f32
}
