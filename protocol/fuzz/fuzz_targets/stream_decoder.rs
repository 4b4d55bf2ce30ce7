//! Fuzzes both stream decoders with arbitrary bytes in arbitrary chunk sizes.
//!
//! Checks, beyond "never panics": every completed frame yields exactly one result and is
//! counted (accepted, dropped, or both for a recovered run-in frame, see
//! `protocol::decoder`); every accepted message re-encodes into a frame that decodes to the
//! same bytes again (compared as frames, since NaN payloads are not `==` themselves).
#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::{
    encode_host_bound, encode_vehicle_bound, HostDecoder, LinkCounters, VehicleDecoder,
    MAX_HOST_BOUND_FRAME, MAX_VEHICLE_BOUND_FRAME,
};

fn counted(c: &LinkCounters) -> (u64, u64) {
    let errors = c.crc_errors + c.cobs_errors + c.decode_errors + c.overflow_errors;
    (u64::from(c.frames_ok), u64::from(errors))
}

fuzz_target!(|data: &[u8]| {
    // The first byte picks the chunk size, so the chunking is fuzzed too.
    let Some((&chunk, bytes)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(chunk).max(1);
    let mut host = HostDecoder::new();
    let mut vehicle = VehicleDecoder::new();
    let (mut host_results, mut vehicle_results) = (0u64, 0u64);
    let (mut host_ok, mut vehicle_ok) = (0u64, 0u64);
    for c in bytes.chunks(chunk) {
        for m in host.feed(c) {
            host_results += 1;
            if let Ok(msg) = m {
                host_ok += 1;
                let mut a = [0u8; MAX_HOST_BOUND_FRAME];
                let frame = encode_host_bound(&msg, &mut a).expect("a decoded message fits");
                let again: Vec<_> = HostDecoder::new().feed(frame).collect();
                assert_eq!(again.len(), 1);
                let back = again
                    .into_iter()
                    .next()
                    .unwrap()
                    .expect("re-encoded frame decodes");
                let mut b = [0u8; MAX_HOST_BOUND_FRAME];
                assert_eq!(encode_host_bound(&back, &mut b).unwrap(), frame);
            }
        }
        for m in vehicle.feed(c) {
            vehicle_results += 1;
            if let Ok(msg) = m {
                vehicle_ok += 1;
                let mut a = [0u8; MAX_VEHICLE_BOUND_FRAME];
                let frame = encode_vehicle_bound(&msg, &mut a).expect("a decoded message fits");
                let again: Vec<_> = VehicleDecoder::new().feed(frame).collect();
                assert_eq!(again.len(), 1);
                let back = again
                    .into_iter()
                    .next()
                    .unwrap()
                    .expect("re-encoded frame decodes");
                let mut b = [0u8; MAX_VEHICLE_BOUND_FRAME];
                assert_eq!(encode_vehicle_bound(&back, &mut b).unwrap(), frame);
            }
        }
    }
    for ((ok, errors), results, accepted) in [
        (counted(&host.counters()), host_results, host_ok),
        (counted(&vehicle.counters()), vehicle_results, vehicle_ok),
    ] {
        assert_eq!(ok, accepted, "frames_ok counts the accepted messages");
        // Each result is accepted or dropped; a recovered run-in frame is both.
        assert!(ok + errors >= results && ok <= results && errors <= results);
    }
});
