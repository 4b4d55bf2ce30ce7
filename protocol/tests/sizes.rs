//! Every message kind's worst case fits, and attains, its documented maximum; the size
//! formulas and numbers quoted in SPEC.md section 7 hold.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use common::{actuator_example, sensor_example, worst_cases, Msg};
use protocol::*;

/// Float bit patterns for the worst cases: all bytes non-zero (maximal COBS runs) and a few
/// with zero bytes.
const FLOAT_PATTERNS: [u32; 8] = [
    0x7f7f_7f7f, // finite, every byte non-zero
    0xffff_ffff, // NaN
    0x0101_0101,
    0xfefe_fefe,
    0x3f80_0000, // 1.0
    0x0000_0000,
    0x8000_0000, // -0.0
    0x7f80_0000, // +inf
];

#[test]
fn worst_cases_fit_and_attain_the_per_kind_maximum() {
    let kinds = worst_cases(0).len();
    for kind in 0..kinds {
        let mut longest = 0;
        for bits in FLOAT_PATTERNS {
            let msg = &worst_cases(bits)[kind];
            let len = msg.frame().len();
            assert!(
                len <= msg.max_frame(),
                "{msg:?}: {len} > {}",
                msg.max_frame()
            );
            assert!(len <= msg.max_direction_frame());
            longest = longest.max(len);
        }
        let msg = &worst_cases(0)[kind];
        assert_eq!(longest, msg.max_frame(), "bound not attained: {msg:?}");
    }
}

#[test]
fn worst_case_payloads_equal_the_payload_constants() {
    let expected = [
        MAX_SENSOR_PAYLOAD,
        MAX_MISSION_PAYLOAD,
        MAX_MISSION_PAGE_PAYLOAD,
        MAX_PARAMS_PAYLOAD,
        MAX_COMMAND_PAYLOAD,
        MAX_HEARTBEAT_PAYLOAD,
        MAX_LIMITS_PAYLOAD,
        MAX_ACTUATOR_PAYLOAD,
        MAX_TELEMETRY_PAYLOAD,
        MAX_ACK_PAYLOAD,
        MAX_NACK_PAYLOAD,
        MAX_VEHICLE_HEARTBEAT_PAYLOAD,
    ];
    let msgs = worst_cases(0x7f7f_7f7f);
    assert_eq!(msgs.len(), expected.len());
    for (msg, max) in msgs.iter().zip(expected) {
        assert_eq!(msg.payload().len(), max, "{msg:?}");
        assert_eq!(frame_len(max), msg.max_frame());
    }
}

#[test]
fn direction_maxima_are_the_largest_kind() {
    let msgs = worst_cases(0x7f7f_7f7f);
    let max_of = |want_v: bool| {
        msgs.iter()
            .filter(|m| matches!(m, Msg::V(_)) == want_v)
            .map(|m| m.max_frame())
            .max()
            .unwrap()
    };
    assert_eq!(max_of(true), MAX_VEHICLE_BOUND_FRAME);
    assert_eq!(max_of(false), MAX_HOST_BOUND_FRAME);
    assert_eq!(
        frame_len(MAX_VEHICLE_BOUND_PAYLOAD),
        MAX_VEHICLE_BOUND_FRAME
    );
    assert_eq!(frame_len(MAX_HOST_BOUND_PAYLOAD), MAX_HOST_BOUND_FRAME);
}

/// The numbers in SPEC.md section 7. A change here is a change of the spec.
#[test]
fn maxima_quoted_in_spec() {
    let table = [
        (MAX_SENSOR_FRAME, 84),
        (MAX_MISSION_FRAME, 387),
        (MAX_MISSION_PAGE_FRAME, 375),
        (MAX_PARAMS_FRAME, 80),
        (MAX_COMMAND_FRAME, 37),
        (MAX_LIMITS_FRAME, 75),
        (MAX_HEARTBEAT_FRAME, 15),
        (MAX_VEHICLE_HEARTBEAT_FRAME, 21),
        (MAX_ACTUATOR_FRAME, 26),
        (MAX_TELEMETRY_FRAME, 111),
        (MAX_ACK_FRAME, 12),
        (MAX_NACK_FRAME, 13),
        (MAX_VEHICLE_BOUND_FRAME, 387),
        (MAX_HOST_BOUND_FRAME, 111),
        (VEHICLE_BOUND_DECODE_CAPACITY, 384),
        (HOST_BOUND_DECODE_CAPACITY, 109),
        (MAX_AUTH_OVERHEAD, 20),
    ];
    for (i, (constant, spec)) in table.into_iter().enumerate() {
        assert_eq!(constant, spec, "row {i}");
    }
}

/// A value whose varint encoding takes exactly `len` bytes (1..=5).
fn with_varint_len(len: u32) -> u32 {
    if len == 1 {
        0
    } else {
        1 << (7 * (len - 1))
    }
}

/// SPEC.md: sensor frame = 58 + v(seq) + v(time_ms) bytes, plus 12 with the water-track
/// velocity, plus 4 with the altitude.
#[test]
fn sensor_frame_size_formula() {
    let cases = [
        (Some([1.5, -0.1, 0.02]), Some(12.5), 74),
        (Some([1.5, -0.1, 0.02]), None, 70),
        (None, Some(12.5), 62),
        (None, None, 58),
    ];
    for (water, altitude, base) in cases {
        for a in 1..=5 {
            for b in 1..=5 {
                let mut s = sensor_example();
                s.water_velocity_body_mps = water;
                s.altitude_m = altitude;
                s.seq = with_varint_len(a);
                s.time_ms = with_varint_len(b);
                assert_eq!(varint_len(s.seq as usize), a as usize);
                assert_eq!(varint_len(s.time_ms as usize), b as usize);
                let len = Msg::V(VehicleBound::Sensor(s)).frame().len();
                assert_eq!(
                    len,
                    base + (a + b) as usize,
                    "{water:?}, {altitude:?}, v(seq) = {a}, v(time_ms) = {b}"
                );
            }
        }
    }
}

/// SPEC.md: actuator command = 21 + v(seq) bytes, so <= 24 iff seq < 2^21.
#[test]
fn actuator_frame_size_formula() {
    for a in 1..=5 {
        let mut c = actuator_example();
        c.seq = with_varint_len(a);
        let len = Msg::H(HostBound::Actuator(c)).frame().len();
        assert_eq!(len, 21 + a as usize, "v(seq) = {a}");
    }
    let mut c = actuator_example();
    c.seq = (1 << 21) - 1;
    assert_eq!(Msg::H(HostBound::Actuator(c)).frame().len(), 24);
    c.seq = 1 << 21;
    assert_eq!(Msg::H(HostBound::Actuator(c)).frame().len(), 25);
}

#[test]
fn decoders_hold_every_worst_case_and_buffers_of_the_maximum_suffice() {
    for bits in FLOAT_PATTERNS {
        for msg in worst_cases(bits) {
            let frame = msg.frame();
            match msg {
                Msg::V(m) => {
                    let mut buf = [0u8; MAX_VEHICLE_BOUND_FRAME];
                    assert_eq!(encode_vehicle_bound(&m, &mut buf).unwrap(), &frame[..]);
                    let got: Vec<_> = VehicleDecoder::new().feed(&frame).collect();
                    assert_eq!(got.len(), 1);
                    assert_eq!(
                        common::vpayload(got[0].as_ref().unwrap()),
                        common::vpayload(&m)
                    );
                }
                Msg::H(m) => {
                    let mut buf = [0u8; MAX_HOST_BOUND_FRAME];
                    assert_eq!(encode_host_bound(&m, &mut buf).unwrap(), &frame[..]);
                    let got: Vec<_> = HostDecoder::new().feed(&frame).collect();
                    assert_eq!(got.len(), 1);
                    assert_eq!(
                        common::hpayload(got[0].as_ref().unwrap()),
                        common::hpayload(&m)
                    );
                }
            }
        }
    }
}
