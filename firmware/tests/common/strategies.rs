//! Proptest strategies and the plausible state box shared by the property tests
//! (robustness_step_proptest.rs, robustness_link_proptest.rs).
use proptest::prelude::*;
use protocol::{ControllerTuning, SensorFrame};

/// Any f32, with NaN, the infinities, zeros and extremes over-represented.
pub fn special_f32() -> impl Strategy<Value = f32> {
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

/// Twelve values in [-1, 1].
pub fn unit12() -> impl Strategy<Value = [f32; 12]> {
    proptest::array::uniform12(-1.0f32..=1.0)
}

/// Tunings near the default, valid or not.
pub fn tuning_strategy() -> impl Strategy<Value = ControllerTuning> {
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

/// Plausible state box around the test mission's first leg, per field (lo, hi):
/// position NED, attitude, body velocity, body rates.
pub const BOX: [(f32, f32); 12] = [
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

/// Accepted range of each field (validation) times 1.1, so edges fall on both sides.
pub const EDGE: [f32; 12] = [
    1.1e6, 1.1e6, 1.1e6, 3.5, 1.73, 13.9, 11.0, 11.0, 11.0, 5.5, 5.5, 5.5,
];

/// The state in [`BOX`] of twelve unit values (-1: the low end, 1: the high end).
pub fn in_box(unit: &[f32; 12]) -> [f32; 12] {
    std::array::from_fn(|i| {
        let (lo, hi) = BOX[i];
        lo + (unit[i] + 1.0) * 0.5 * (hi - lo)
    })
}

/// The sensor frame of state `x`.
pub fn frame_of(seq: u32, time_ms: u32, x: &[f32; 12], flags: u8) -> SensorFrame {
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
