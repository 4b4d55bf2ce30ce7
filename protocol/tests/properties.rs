//! Property tests of framing and decoding (proptest).
//!
//! Case counts are fixed here (not taken from the environment): the corruption properties run
//! 40 000 + 50 000 + 2 x 15 000 = 120 000 cases of damaged frames per test run.
//!
//! Messages are compared by their payload bytes, so NaN floats (any bit pattern is generated)
//! compare equal when they are bitwise equal.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use common::{any_host_bound, any_msg, any_vehicle_bound, hpayload, vpayload, Msg};
use proptest::prelude::*;
use proptest::sample::Index;
use protocol::framing::CRC32C;
use protocol::*;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

/// Feeds `stream` in chunks of the given sizes (cycled), collecting every result.
fn feed_chunked<T: serde::de::DeserializeOwned, const N: usize>(
    decoder: &mut Decoder<T, N>,
    stream: &[u8],
    sizes: &[usize],
) -> Vec<Result<T, FrameError>> {
    let mut out = Vec::new();
    let mut rest = stream;
    for &size in sizes.iter().cycle() {
        if rest.is_empty() {
            break;
        }
        let (chunk, tail) = rest.split_at(size.min(rest.len()));
        out.extend(decoder.feed(chunk));
        rest = tail;
    }
    out
}

/// Replaces the byte at `index` by `value`, or by a byte different from it if equal.
fn corrupt(bytes: &mut [u8], index: usize, value: u8) {
    let old = bytes[index];
    bytes[index] = if value == old { !old } else { value };
}

/// A byte replacement biased towards the damaging cases: a zero (splits a frame) or any value.
fn any_replacement() -> impl Strategy<Value = u8> {
    prop_oneof![1 => Just(0u8), 3 => any::<u8>()]
}

/// Is `got` (payloads) a subsequence of `sent` (payloads)?
fn is_subsequence(got: &[Vec<u8>], sent: &[Vec<u8>]) -> bool {
    let mut it = sent.iter();
    got.iter().all(|g| it.any(|s| s == g))
}

/// Checks the counter invariants of one decoder run.
fn check_counters(c: LinkCounters, oks: usize, errs: usize) -> Result<(), TestCaseError> {
    let errors = c.crc_errors + c.cobs_errors + c.decode_errors + c.overflow_errors;
    prop_assert_eq!(c.frames_ok as usize, oks);
    // Every error result is counted; a recovered run-in frame counts an error and returns Ok.
    prop_assert!(errors as usize >= errs);
    prop_assert!(errors as usize <= errs + oks);
    Ok(())
}

proptest! {
    #![proptest_config(config(4_000))]

    /// Any message encodes within its kind's and direction's maximum, as exactly one zero at
    /// the end, and decodes back to the same bytes; the frame is, byte for byte, the COBS
    /// encoding of the postcard payload and its little-endian CRC-32C, built here in separate
    /// steps with the `cobs` and `crc` crates (the encoder does it in one pass of flavors).
    #[test]
    fn roundtrip_any_message(msg in any_msg()) {
        let frame = msg.frame();
        let mut body = msg.payload();
        let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISCSI).checksum(&body);
        body.extend_from_slice(&crc.to_le_bytes());
        let mut stuffed = vec![0u8; cobs::max_encoding_length(body.len())];
        let n = cobs::encode(&body, &mut stuffed);
        stuffed.truncate(n);
        // The one documented difference (protocol::size::frame_len): a body that ends in a
        // whole run of 254 non-zero bytes gets a closing `0x01` code from our encoder, none
        // from the `cobs` crate.
        let tail = body.iter().rev().take_while(|&&b| b != 0).count();
        if tail > 0 && tail % 254 == 0 {
            stuffed.push(1);
        }
        stuffed.push(0);
        prop_assert_eq!(&frame, &stuffed);
        prop_assert!(frame.len() <= msg.max_frame());
        prop_assert!(frame.len() <= msg.max_direction_frame());
        prop_assert_eq!(frame.iter().position(|&b| b == 0), Some(frame.len() - 1));
        match &msg {
            Msg::V(m) => {
                let got: Vec<_> = VehicleDecoder::new().feed(&frame).collect();
                prop_assert_eq!(got.len(), 1);
                prop_assert_eq!(vpayload(got[0].as_ref().unwrap()), vpayload(m));
            }
            Msg::H(m) => {
                let got: Vec<_> = HostDecoder::new().feed(&frame).collect();
                prop_assert_eq!(got.len(), 1);
                prop_assert_eq!(hpayload(got[0].as_ref().unwrap()), hpayload(m));
            }
        }
    }

    /// Arbitrary bytes, spliced with real (whole or truncated) frames, never panic either
    /// decoder, fed in arbitrary chunks; counters match the results.
    #[test]
    fn arbitrary_bytes_never_panic_the_decoder(
        segments in proptest::collection::vec(
            prop_oneof![
                proptest::collection::vec(
                    prop_oneof![2 => Just(0u8), 1 => Just(0xffu8), 8 => any::<u8>()], 0..80),
                any_msg().prop_map(|m| m.frame()),
                (any_msg(), any::<Index>()).prop_map(|(m, i)| {
                    let f = m.frame();
                    f[..i.index(f.len())].to_vec()
                }),
            ],
            0..12,
        ),
        sizes in proptest::collection::vec(1usize..100, 1..10),
    ) {
        let stream: Vec<u8> = segments.concat();
        let mut v = VehicleDecoder::new();
        let got = feed_chunked(&mut v, &stream, &sizes);
        let oks = got.iter().filter(|r| r.is_ok()).count();
        check_counters(v.counters(), oks, got.len() - oks)?;
        let mut h = HostDecoder::new();
        let got = feed_chunked(&mut h, &stream, &sizes);
        let oks = got.iter().filter(|r| r.is_ok()).count();
        check_counters(h.counters(), oks, got.len() - oks)?;
        // The smallest vehicle-bound frame (a unit command, 1-byte seq) decodes to 7 bytes.
        let mut tiny = Decoder::<VehicleBound, 6>::new();
        let got = feed_chunked(&mut tiny, &stream, &sizes);
        prop_assert!(got.iter().all(|r| r.is_err()));
    }

    /// Payload bytes the schema may not accept, behind a correct CRC, exercise the
    /// deserializer: never a panic, either a message or a counted decode error.
    #[test]
    fn arbitrary_payload_with_valid_crc_never_panics(
        payload in proptest::collection::vec(any::<u8>(), 0..560),
    ) {
        let mut body = payload.clone();
        body.extend_from_slice(&CRC32C.checksum(&payload).to_le_bytes());
        let mut frame = vec![0u8; cobs::max_encoding_length(body.len())];
        let n = cobs::encode(&body, &mut frame);
        frame.truncate(n);
        frame.push(0);
        let mut d = VehicleDecoder::new();
        let got: Vec<_> = d.feed(&frame).collect();
        prop_assert_eq!(got.len(), 1);
        match &got[0] {
            Ok(_) => prop_assert_eq!(d.counters().frames_ok, 1),
            Err(FrameError::DecodeDeserialize { payload_len }) => {
                prop_assert_eq!(*payload_len, payload.len());
                prop_assert_eq!(d.counters().decode_errors, 1);
            }
            Err(FrameError::DecodeOverfull { .. }) => {
                prop_assert!(body.len() > VEHICLE_BOUND_DECODE_CAPACITY);
            }
            Err(e) => prop_assert!(false, "unexpected {:?}", e),
        }
    }
}

proptest! {
    #![proptest_config(config(2_000))]

    /// Feeding a stream in random chunks (or byte by byte) yields exactly what feeding it
    /// whole yields, which is the messages sent.
    #[test]
    fn chunked_feeding_equals_whole_feeding(
        msgs in proptest::collection::vec(any_vehicle_bound(), 0..8),
        sizes in proptest::collection::vec(1usize..70, 1..20),
    ) {
        let stream: Vec<u8> = msgs.iter().flat_map(|m| Msg::V(m.clone()).frame()).collect();
        let sent: Vec<_> = msgs.iter().map(vpayload).collect();

        let mut whole = VehicleDecoder::new();
        let got_whole: Vec<_> = whole.feed(&stream).map(|r| vpayload(&r.unwrap())).collect();
        let mut chunked = VehicleDecoder::new();
        let got_chunked: Vec<_> = feed_chunked(&mut chunked, &stream, &sizes)
            .into_iter().map(|r| vpayload(&r.unwrap())).collect();
        let mut bytewise = VehicleDecoder::new();
        let got_bytewise: Vec<_> = feed_chunked(&mut bytewise, &stream, &[1])
            .into_iter().map(|r| vpayload(&r.unwrap())).collect();

        prop_assert_eq!(&got_whole, &sent);
        prop_assert_eq!(&got_chunked, &sent);
        prop_assert_eq!(&got_bytewise, &sent);
        prop_assert_eq!(whole.counters(), chunked.counters());
        prop_assert_eq!(whole.counters(), bytewise.counters());
    }
}

proptest! {
    #![proptest_config(config(40_000))]

    /// Damage to the payload or CRC of a frame (1 to 6 bytes, COBS re-applied so the framing
    /// is valid) is never accepted; a single damaged byte is always a CRC error (CRC-32C
    /// detects every error burst up to 32 bits).
    #[test]
    fn damaged_payload_or_crc_is_never_accepted(
        msg in any_vehicle_bound(),
        damage in proptest::collection::vec((any::<Index>(), 1u8..=255), 1..=6),
    ) {
        let mut body = vpayload(&msg);
        body.extend_from_slice(&CRC32C.checksum(&body.clone()).to_le_bytes());
        let original = body.clone();
        for (i, mask) in &damage {
            body[i.index(original.len())] ^= mask;
        }
        prop_assume!(body != original);
        let changed = body.iter().zip(&original).filter(|(a, b)| a != b).count();
        let mut frame = vec![0u8; cobs::max_encoding_length(body.len())];
        let n = cobs::encode(&body, &mut frame);
        frame.truncate(n);
        frame.push(0);
        let mut d = VehicleDecoder::new();
        let got: Vec<_> = d.feed(&frame).collect();
        prop_assert_eq!(got.len(), 1);
        prop_assert!(got[0].is_err(), "damaged frame accepted: {:?}", got[0]);
        if changed == 1 {
            let is_crc = matches!(got[0], Err(FrameError::DecodeCrc { .. }));
            prop_assert!(is_crc, "{:?}", got[0]);
        }
        prop_assert_eq!(d.counters().frames_ok, 0);
    }

}

proptest! {
    #![proptest_config(config(50_000))]

    /// Damage anywhere in a frame on the wire (1 to 4 bytes, delimiter and COBS bytes
    /// included) never yields a wrong message. It yields the sent message only when the
    /// damage spared every payload and CRC byte (see the decoder's run-in recovery).
    #[test]
    fn damaged_wire_frame_never_yields_a_wrong_message(
        msg in any_msg(),
        damage in proptest::collection::vec((any::<Index>(), any_replacement()), 1..=4),
    ) {
        let original = msg.frame();
        let mut frame = original.clone();
        for (i, value) in &damage {
            let at = i.index(frame.len());
            corrupt(&mut frame, at, *value);
        }
        prop_assume!(frame != original);
        // A trailing delimiter ends whatever the damage left unterminated.
        frame.push(0);
        match &msg {
            Msg::V(m) => {
                let mut d = VehicleDecoder::new();
                for got in d.feed(&frame).flatten() {
                    prop_assert_eq!(vpayload(&got), vpayload(m));
                    prop_assert!(intact_body(&original, &frame));
                }
            }
            Msg::H(m) => {
                let mut d = HostDecoder::new();
                for got in d.feed(&frame).flatten() {
                    prop_assert_eq!(hpayload(&got), hpayload(m));
                    prop_assert!(intact_body(&original, &frame));
                }
            }
        }
    }
}

/// True if COBS-decoding the damaged wire bytes as a stream (the `cobs` crate's
/// `CobsDecoder`, up to the end of the first non-empty frame, keeping what was decoded before
/// a COBS error) still starts with the sent payload and CRC: the only way a damaged frame may
/// yield its message.
fn intact_body(original: &[u8], damaged: &[u8]) -> bool {
    let decode = |wire: &[u8]| {
        let mut dest = vec![0u8; 2 * wire.len()];
        let mut decoder = cobs::CobsDecoder::new(&mut dest);
        let mut n = 0;
        for &b in wire {
            match decoder.feed(b) {
                Ok(None) => {}
                Ok(Some(len)) => {
                    n = len;
                    break;
                }
                Err(cobs::DecodeError::InvalidFrame { decoded_bytes }) => {
                    n = decoded_bytes;
                    break;
                }
                Err(_) => break,
            }
        }
        dest.truncate(n);
        dest
    };
    let sent = decode(original);
    decode(damaged).starts_with(&sent)
}

/// Corrupts exactly one byte of a stream of frames: every frame but at most one arrives, none
/// is wrong, none is duplicated, order is kept.
fn one_byte_costs_at_most_one_frame<T, const N: usize>(
    frames: Vec<Vec<u8>>,
    payloads: Vec<Vec<u8>>,
    payload_of: impl Fn(&T) -> Vec<u8>,
    at: Index,
    delimiter_bias: bool,
    value: u8,
) -> Result<(), TestCaseError>
where
    T: serde::de::DeserializeOwned,
{
    let mut stream: Vec<u8> = frames.concat();
    let index = if delimiter_bias {
        // Aim at a delimiter: the end of a random frame.
        let ends: Vec<usize> = frames
            .iter()
            .scan(0, |end, f| {
                *end += f.len();
                Some(*end - 1)
            })
            .collect();
        ends[at.index(ends.len())]
    } else {
        at.index(stream.len())
    };
    corrupt(&mut stream, index, value);
    let mut d = Decoder::<T, N>::new();
    let got: Vec<Vec<u8>> = d
        .feed(&stream)
        .filter_map(Result::ok)
        .map(|m| payload_of(&m))
        .collect();
    prop_assert!(
        got.len() + 1 >= payloads.len(),
        "{} of {} frames",
        got.len(),
        payloads.len()
    );
    prop_assert!(
        is_subsequence(&got, &payloads),
        "a wrong, repeated or reordered message"
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(15_000))]

    #[test]
    fn one_corrupted_byte_costs_at_most_one_vehicle_bound_frame(
        msgs in proptest::collection::vec(any_vehicle_bound(), 2..=8),
        at in any::<Index>(),
        delimiter_bias in proptest::bool::weighted(0.25),
        value in any_replacement(),
    ) {
        let frames = msgs.iter().map(|m| Msg::V(m.clone()).frame()).collect();
        let payloads = msgs.iter().map(vpayload).collect();
        one_byte_costs_at_most_one_frame::<VehicleBound, VEHICLE_BOUND_DECODE_CAPACITY>(
            frames, payloads, vpayload, at, delimiter_bias, value)?;
    }

    #[test]
    fn one_corrupted_byte_costs_at_most_one_host_bound_frame(
        msgs in proptest::collection::vec(any_host_bound(), 2..=8),
        at in any::<Index>(),
        delimiter_bias in proptest::bool::weighted(0.25),
        value in any_replacement(),
    ) {
        let frames = msgs.iter().map(|m| Msg::H(m.clone()).frame()).collect();
        let payloads = msgs.iter().map(hpayload).collect();
        one_byte_costs_at_most_one_frame::<HostBound, HOST_BOUND_DECODE_CAPACITY>(
            frames, payloads, hpayload, at, delimiter_bias, value)?;
    }
}
