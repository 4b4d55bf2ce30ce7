//! Property test of the link: `FirmwareLink::on_bytes` never panics for any byte stream, and
//! every reply decodes and is within limits.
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

use firmware::link::FirmwareLink;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use protocol::{
    valid, Command, CommandRequest, HostBound, Mode, ParamUpload, Request, SensorFrame,
    VehicleBound, HEARTBEAT,
};

// ---------------------------------------------------------------- property: the link

fn encode(msg: &VehicleBound) -> Vec<u8> {
    let mut buf = [0u8; protocol::MAX_VEHICLE_BOUND_FRAME];
    protocol::encode_vehicle_bound(msg, &mut buf)
        .expect("encode")
        .to_vec()
}

/// One piece of the received byte stream.
#[derive(Debug, Clone)]
enum Piece {
    /// A well-formed sensor frame (plausible or garbage values, any seq/time).
    Sensor(SensorFrame),
    /// A well-formed request.
    Request(VehicleBound),
    /// A well-formed frame with one byte replaced.
    Damaged(VehicleBound, usize, u8),
    /// A frame cut short (its delimiter missing: it runs into the next piece).
    Truncated(VehicleBound, usize),
    /// Line noise.
    Noise(Vec<u8>),
}

fn sensor_strategy() -> impl Strategy<Value = SensorFrame> {
    let values = prop_oneof![
        4 => unit12().prop_map(|u| in_box(&u)),
        1 => proptest::array::uniform12(special_f32()),
    ];
    (
        values,
        0u32..400,
        0u32..400,
        prop_oneof![4 => Just(valid::ALL), 1 => any::<u8>()],
    )
        .prop_map(|(x, seq, t, flags)| frame_of(seq, t * 100, &x, flags))
}

fn request_strategy() -> impl Strategy<Value = VehicleBound> {
    let cmd = prop_oneof![
        Just(Command::Arm),
        Just(Command::Start),
        Just(Command::Abort),
        special_f32().prop_map(Command::SetSpeed),
    ];
    prop_oneof![
        4 => sensor_strategy().prop_map(VehicleBound::Sensor),
        2 => (any::<u32>(), cmd).prop_map(|(seq, command)| {
            common::signed(Request::Command(CommandRequest { seq, command }))
        }),
        1 => Just(common::signed(Request::Mission(test_mission()))),
        1 => Just(VehicleBound::Heartbeat(HEARTBEAT)),
        1 => (any::<u32>(), tuning_strategy())
            .prop_map(|(seq, tuning)| common::signed(Request::Params(ParamUpload { seq, tuning }))),
    ]
}

fn piece_strategy() -> impl Strategy<Value = Piece> {
    prop_oneof![
        5 => sensor_strategy().prop_map(Piece::Sensor),
        3 => request_strategy().prop_map(Piece::Request),
        2 => (request_strategy(), any::<usize>(), any::<u8>())
            .prop_map(|(m, i, b)| Piece::Damaged(m, i, b)),
        1 => (request_strategy(), any::<usize>()).prop_map(|(m, i)| Piece::Truncated(m, i)),
        1 => proptest::collection::vec(any::<u8>(), 0..80).prop_map(Piece::Noise),
    ]
}

fn bytes_of(p: &Piece) -> Vec<u8> {
    match p {
        Piece::Sensor(f) => encode(&VehicleBound::Sensor(*f)),
        Piece::Request(m) => encode(m),
        Piece::Damaged(m, i, b) => {
            let mut v = encode(m);
            let n = v.len();
            if let Some(x) = v.get_mut(i % n) {
                *x = *b;
            }
            v
        }
        Piece::Truncated(m, i) => {
            let mut v = encode(m);
            v.truncate(i % v.len());
            v
        }
        Piece::Noise(v) => v.clone(),
    }
}

/// Feeds the stream in the given chunk sizes and checks every reply.
fn check_link(
    pieces: &[Piece],
    chunks: &[usize],
    seen: &Cell<(usize, usize, usize)>,
) -> Result<(), TestCaseError> {
    let l = limits();
    let mut link = FirmwareLink::new(autopilot());
    // Setup arrives intact, so the stream that follows meets a tracking autopilot.
    let mut stream: Vec<u8> = [
        VehicleBound::Heartbeat(HEARTBEAT),
        common::signed(Request::Mission(test_mission())),
        common::signed(Request::Command(CommandRequest {
            seq: 1,
            command: Command::Arm,
        })),
        common::signed(Request::Command(CommandRequest {
            seq: 2,
            command: Command::Start,
        })),
    ]
    .iter()
    .flat_map(encode)
    .collect();
    // Sensor frames mostly follow one clock (so the autopilot tracks), a tenth keep their
    // random seq and time.
    let mut k = 0u32;
    for p in pieces {
        let p = match p {
            Piece::Sensor(f) if f.seq % 10 != 0 => {
                k += 1;
                Piece::Sensor(SensorFrame {
                    seq: 1000 + k,
                    time_ms: 100_000 + 100 * k,
                    ..*f
                })
            }
            other => other.clone(),
        };
        stream.extend(bytes_of(&p));
    }
    stream.push(0); // flush a trailing partial frame
    let mut out = Vec::new();
    let mut handled = 0usize;
    let mut rest = stream.as_slice();
    let mut sizes = chunks.iter().cycle();
    while !rest.is_empty() {
        let n = (*sizes.next().unwrap_or(&1)).clamp(1, rest.len());
        let (chunk, tail) = rest.split_at(n);
        rest = tail;
        handled += link
            .on_bytes(chunk, &mut Sink(&mut out))
            .expect("sink never fails");
        // Between chunks, as a board's loop while no byte waits: a synthesis slice.
        let _ = link.background();
    }
    prop_assert!(handled >= 4, "the setup was handled");

    // Every byte written decodes: no CRC, COBS, decode or overflow error, nothing left over.
    let mut dec = protocol::HostDecoder::new();
    let mut replies = Vec::new();
    for r in dec.feed(&out) {
        match r {
            Ok(m) => replies.push(m),
            Err(e) => return Err(TestCaseError::fail(format!("undecodable reply: {e:?}"))),
        }
    }
    prop_assert!(!dec.is_mid_frame(), "output ends on a frame boundary");
    let mut actuators = 0usize;
    let mut tracking = 0usize;
    for r in &replies {
        if let HostBound::Actuator(c) = r {
            actuators += 1;
            let o = outputs(c);
            prop_assert!(o.iter().all(|v| v.is_finite()), "{c:?}");
            prop_assert!(c.rpm.abs() <= l.rpm_max, "{c:?}");
            prop_assert!(c.dive_rudder_rad.abs() <= l.rudder_max, "{c:?}");
            prop_assert!(c.steering_rudder_rad.abs() <= l.rudder_max, "{c:?}");
            if c.mode == Mode::Tracking {
                tracking += 1;
                prop_assert!(c.rpm >= 0.0, "{c:?}");
            } else {
                prop_assert!(is_neutral(c), "{c:?}");
            }
        }
    }
    // Each handled request gives exactly one non-actuator reply; sensor frames add one
    // actuator command in front of their telemetry.
    prop_assert_eq!(replies.len() - actuators, handled);
    let ctr = link.counters();
    prop_assert_eq!(ctr.frames_ok as usize, handled);
    let (h, a, t) = seen.get();
    seen.set((h + handled, a + actuators, t + tracking));
    Ok(())
}

const LINK_CASES: u32 = 256;

#[test]
fn link_never_panics_and_every_reply_decodes_within_limits() {
    let seen = Cell::new((0usize, 0usize, 0usize));
    let mut runner = TestRunner::new(Config {
        cases: LINK_CASES,
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = (
        proptest::collection::vec(piece_strategy(), 20..80),
        proptest::collection::vec(1usize..300, 1..16),
    );
    if let Err(e) = runner.run(&strategy, |(pieces, chunks)| {
        check_link(&pieces, &chunks, &seen)
    }) {
        panic!("{e}");
    }
    let (handled, actuators, tracking) = seen.get();
    println!("handled {handled}, actuator replies {actuators}, tracking {tracking}");
    let min = LINK_CASES as usize;
    assert!(
        handled >= 20 * min && actuators >= 10 * min && tracking >= 5 * min,
        "{seen:?}"
    );
}
