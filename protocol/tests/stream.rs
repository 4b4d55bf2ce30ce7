//! Decoder behaviour on hand-built streams: resynchronisation, each error class and its
//! counter, recovery of a run-in frame, chunked feeding.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use common::{actuator_example, sensor_example};
use protocol::framing::CRC32C;
use protocol::*;

fn vframe(m: &VehicleBound) -> Vec<u8> {
    let mut buf = [0u8; MAX_VEHICLE_BOUND_FRAME];
    encode_vehicle_bound(m, &mut buf).unwrap().to_vec()
}

fn hframe(m: &HostBound) -> Vec<u8> {
    let mut buf = [0u8; MAX_HOST_BOUND_FRAME];
    encode_host_bound(m, &mut buf).unwrap().to_vec()
}

fn sensor(seq: u32) -> VehicleBound {
    VehicleBound::Sensor(SensorFrame {
        seq,
        ..sensor_example()
    })
}

/// A frame with a correct CRC around arbitrary payload bytes (COBS by the `cobs` crate).
fn frame_around(payload: &[u8]) -> Vec<u8> {
    let mut body = payload.to_vec();
    body.extend_from_slice(&CRC32C.checksum(payload).to_le_bytes());
    let mut out = vec![0u8; cobs::max_encoding_length(body.len())];
    let n = cobs::encode(&body, &mut out);
    out.truncate(n);
    out.push(0);
    out
}

fn decode_all(stream: &[u8]) -> (Vec<Result<VehicleBound, FrameError>>, LinkCounters) {
    let mut d = VehicleDecoder::new();
    let got = d.feed(stream).collect();
    (got, d.counters())
}

#[test]
fn back_to_back_frames_in_one_chunk_and_byte_by_byte() {
    let msgs: Vec<_> = (0..5).map(sensor).collect();
    let stream: Vec<u8> = msgs.iter().flat_map(vframe).collect();
    let (got, c) = decode_all(&stream);
    assert_eq!(got, msgs.iter().cloned().map(Ok).collect::<Vec<_>>());
    assert_eq!(c.frames_ok, 5);

    let mut d = VehicleDecoder::new();
    let got: Vec<_> = stream.iter().filter_map(|&b| d.push(b)).collect();
    assert_eq!(got, msgs.into_iter().map(Ok).collect::<Vec<_>>());
}

#[test]
fn empty_frames_are_ignored_and_not_counted() {
    let f = vframe(&sensor(1));
    let stream = [&[0, 0, 0][..], &f, &[0, 0], &f].concat();
    let (got, c) = decode_all(&stream);
    assert_eq!(got, [Ok(sensor(1)), Ok(sensor(1))]);
    assert_eq!(
        c,
        LinkCounters {
            frames_ok: 2,
            ..LinkCounters::default()
        }
    );
}

#[test]
fn joining_mid_frame_costs_only_the_partial_frame() {
    let f = vframe(&sensor(1));
    let stream = [&f[20..], &f[..]].concat();
    let (got, c) = decode_all(&stream);
    assert_eq!(got.len(), 2);
    assert!(got[0].is_err());
    assert_eq!(got[1], Ok(sensor(1)));
    assert_eq!(c.frames_ok, 1);
}

#[test]
fn crc_error_is_counted_and_the_next_frame_decodes() {
    let mut bad = vframe(&sensor(1));
    // A data byte (of north = 120.5 = 00 00 f1 42), not a COBS code byte.
    let i = bad.iter().position(|&b| b == 0xf1).unwrap();
    bad[i] ^= 0x40;
    let stream = [bad, vframe(&sensor(2))].concat();
    let (got, c) = decode_all(&stream);
    assert!(matches!(got[0], Err(FrameError::DecodeCrc { .. })));
    assert_eq!(got[1], Ok(sensor(2)));
    assert_eq!(
        c,
        LinkCounters {
            frames_ok: 1,
            crc_errors: 1,
            ..LinkCounters::default()
        }
    );
}

#[test]
fn invalid_cobs_is_counted() {
    // Code byte 0x05 promises 4 data bytes, the delimiter comes after 1.
    let (got, c) = decode_all(&[0x05, 0x11, 0x00]);
    assert_eq!(got, [Err(FrameError::DecodeCobs { decoded_len: 1 })]);
    assert_eq!(
        c,
        LinkCounters {
            cobs_errors: 1,
            ..LinkCounters::default()
        }
    );
}

#[test]
fn frame_shorter_than_crc_is_a_crc_error() {
    let (got, c) = decode_all(&[0x03, 0xaa, 0xbb, 0x00]);
    assert_eq!(got, [Err(FrameError::DecodeTooShort { len: 2 })]);
    assert_eq!(
        c,
        LinkCounters {
            crc_errors: 1,
            ..LinkCounters::default()
        }
    );
}

#[test]
fn intact_frame_with_invalid_payload_is_a_decode_error() {
    // Variant index 9 does not exist.
    let (got, c) = decode_all(&frame_around(&[0x09, 0x01]));
    assert_eq!(got, [Err(FrameError::DecodeDeserialize { payload_len: 2 })]);
    assert_eq!(
        c,
        LinkCounters {
            decode_errors: 1,
            ..LinkCounters::default()
        }
    );
}

#[test]
fn trailing_bytes_after_the_message_are_a_decode_error() {
    // A sender with an extra field at the end: the CRC is good, the layout is not ours.
    let mut payload = Vec::from(&[0u8; MAX_SENSOR_PAYLOAD][..]);
    let n = postcard::to_slice(&sensor(1), &mut payload).unwrap().len();
    payload.truncate(n);
    payload.push(0x2a);
    let (got, c) = decode_all(&frame_around(&payload));
    assert_eq!(
        got,
        [Err(FrameError::DecodeDeserialize { payload_len: n + 1 })]
    );
    assert_eq!(c.decode_errors, 1);
}

#[test]
fn message_of_the_other_direction_is_rejected() {
    // HostBound::Ack has variant index 2, which is VehicleBound::Params: too short for it.
    let (got, c) = decode_all(&hframe(&HostBound::Ack(7)));
    assert!(matches!(
        got[..],
        [Err(FrameError::DecodeDeserialize { .. })]
    ));
    assert_eq!(c.decode_errors, 1);
}

#[test]
fn overfull_frame_is_counted_and_the_next_frame_decodes() {
    let stream = [&[0x42u8; 700][..], &[0], &vframe(&sensor(3))].concat();
    let (got, c) = decode_all(&stream);
    assert_eq!(
        got,
        [
            Err(FrameError::DecodeOverfull {
                capacity: VEHICLE_BOUND_DECODE_CAPACITY
            }),
            Ok(sensor(3))
        ]
    );
    assert_eq!(c.overflow_errors, 1);
    assert_eq!(c.frames_ok, 1);
}

/// A zero written into a frame splits it: both fragments are rejected, the next frame is fine.
#[test]
fn inserted_zero_splits_a_frame_into_two_rejected_fragments() {
    let mut split = vframe(&sensor(1));
    split[30] = 0;
    let stream = [split, vframe(&sensor(2))].concat();
    let (got, c) = decode_all(&stream);
    assert_eq!(got.len(), 3);
    assert!(got[0].is_err() && got[1].is_err());
    assert_eq!(got[2], Ok(sensor(2)));
    assert_eq!(c.frames_ok, 1);
    assert_eq!(c.crc_errors + c.cobs_errors + c.decode_errors, 2);
}

/// A destroyed delimiter runs two frames together: the first is recovered (its CRC checks),
/// the second is lost and counted, the third is unaffected.
#[test]
fn destroyed_delimiter_costs_one_frame() {
    for replacement in [0x01, 0x02, 0x7f, 0xfe, 0xff] {
        let f1 = vframe(&sensor(1));
        let mut stream = [f1.clone(), vframe(&sensor(2)), vframe(&sensor(3))].concat();
        stream[f1.len() - 1] = replacement;
        let (got, c) = decode_all(&stream);
        assert_eq!(
            got,
            [Ok(sensor(1)), Ok(sensor(3))],
            "replacement {replacement:#04x}"
        );
        assert_eq!(c.frames_ok, 2);
        assert_eq!(
            c.crc_errors + c.cobs_errors + c.decode_errors + c.overflow_errors,
            1
        );
    }
}

/// Two full-size missions run together overflow the buffer; the first is still recovered.
#[test]
fn destroyed_delimiter_between_large_frames_still_costs_one_frame() {
    let wp = Waypoint {
        position_ned_m: [1.0, 2.0, 3.0],
        speed_mps: 1.5,
        vertical: VerticalReference::Depth,
    };
    let mission = |seq| {
        common::example_signed(
            Request::Mission(MissionUpload {
                seq,
                lookahead_horizontal_m: 30.0,
                lookahead_vertical_m: 10.0,
                acceptance_radius_m: 5.0,
                total_waypoints: 1000,
                waypoints: heapless::Vec::from_slice(&[wp; MAX_PAGE_WAYPOINTS]).unwrap(),
            }),
            seq,
        )
    };
    let f1 = vframe(&mission(1));
    let mut stream = [f1.clone(), vframe(&mission(2))].concat();
    stream[f1.len() - 1] = 0x33;
    let (got, c) = decode_all(&stream);
    assert_eq!(got, [Ok(mission(1))]);
    assert_eq!(c.overflow_errors, 1);
}

#[test]
fn host_decoder_decodes_host_bound_frames() {
    let msgs = [
        HostBound::Actuator(actuator_example()),
        HostBound::Ack(9),
        HostBound::Nack {
            seq: 10,
            reason: NackReason::NoMission,
        },
        HostBound::Heartbeat(common::example_vehicle_heartbeat()),
    ];
    let stream: Vec<u8> = msgs.iter().flat_map(hframe).collect();
    let mut d = HostDecoder::new();
    let got: Vec<_> = d.feed(&stream).collect();
    assert_eq!(got, msgs.map(Ok));
}

#[test]
fn unfinished_iteration_leaves_the_rest_of_the_chunk() {
    let f = vframe(&sensor(1));
    let stream = [f.clone(), f.clone()].concat();
    let mut d = VehicleDecoder::new();
    let mut frames = d.feed(&stream);
    assert_eq!(frames.next(), Some(Ok(sensor(1))));
    assert_eq!(frames.remaining(), &f[..]);
    let rest = frames.remaining();
    assert_eq!(d.feed(rest).collect::<Vec<_>>(), [Ok(sensor(1))]);
}

#[test]
fn errors_display_what_and_which_value() {
    let cases = [
        (FrameError::EncodeBufferFull { buffer_len: 17 }, "17"),
        (FrameError::EncodeSerialize, "serializer"),
        (FrameError::DecodeCobs { decoded_len: 5 }, "5"),
        (FrameError::DecodeTooShort { len: 3 }, "3-byte"),
        (
            FrameError::DecodeCrc {
                received: 0x1234_5678,
                computed: 0x9abc_def0,
            },
            "0x12345678",
        ),
        (FrameError::DecodeDeserialize { payload_len: 42 }, "42"),
        (FrameError::DecodeOverfull { capacity: 535 }, "535"),
    ];
    for (error, needle) in cases {
        let text = error.to_string();
        assert!(text.contains(needle), "{text:?} lacks {needle:?}");
        let phase = if format!("{error:?}").starts_with("Encode") {
            "encode"
        } else {
            "decode"
        };
        assert!(text.starts_with(phase), "{text:?}");
    }
}
