//! The tag of SPEC.md section 9.1 recomputed independently: HMAC-SHA-256 straight from the
//! `hmac` crate over the bytes the section names, cut out of the encoded frames, against the
//! tags the examples carry; and the implementer's check quoted in section 9.6.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use common::{examples, Msg, EXAMPLE_KEY, EXAMPLE_KEY_ID, EXAMPLE_SESSION};
use hmac::{Hmac, Mac};
use protocol::auth::{MAC_CONTEXT, TAG_LEN};
use protocol::VehicleBound;
use sha2::Sha256;

const SPEC: &str = include_str!("../SPEC.md");

fn hmac8(input: &[u8]) -> [u8; TAG_LEN] {
    let mut mac = <Hmac<Sha256> as Mac>::new_from_slice(&EXAMPLE_KEY).unwrap();
    mac.update(input);
    mac.finalize().into_bytes()[..TAG_LEN].try_into().unwrap()
}

/// The MAC input of section 9.1 built from a request example's payload bytes: the request is
/// payload[1 .. len - 15] (`Auth` is the last 15 bytes: key id, 5-byte session, 1-byte
/// counter, tag).
fn input_from_payload(payload: &[u8], counter: u32) -> Vec<u8> {
    let request = &payload[1..payload.len() - 15];
    let mut input = MAC_CONTEXT.to_vec();
    input.push(EXAMPLE_KEY_ID);
    input.extend_from_slice(&EXAMPLE_SESSION.to_le_bytes());
    input.extend_from_slice(&counter.to_le_bytes());
    input.extend_from_slice(request);
    input
}

#[test]
fn every_example_tag_is_the_hmac_of_its_frame_bytes() {
    let mut checked = 0;
    for (name, msg) in examples() {
        let Msg::V(VehicleBound::Request(s)) = &msg else {
            continue;
        };
        let payload = msg.payload();
        assert_eq!(
            payload[payload.len() - TAG_LEN..],
            s.auth.tag,
            "{name}: tag is last"
        );
        let input = input_from_payload(&payload, s.auth.counter);
        assert_eq!(hmac8(&input), s.auth.tag, "{name}");
        checked += 1;
    }
    assert_eq!(checked, 6, "every request example");
}

#[test]
fn the_implementers_check_in_the_spec_holds() {
    let input: Vec<u8> = [
        MAC_CONTEXT,
        &[
            0x01, 0x0d, 0xf0, 0xad, 0x8b, 0x03, 0x00, 0x00, 0x00, 0x02, 0x09, 0x00,
        ],
    ]
    .concat();
    let tag = hmac8(&input);
    let hex: Vec<String> = tag.iter().map(|b| format!("{b:02x}")).collect();
    let quoted = format!(
        "is\n`{}` over `\"auv-auth-1\" 01 0d f0 ad 8b 03 00 00 00 02 09 00`",
        hex.join(" ")
    );
    assert!(
        SPEC.contains(&quoted),
        "SPEC.md section 9.6 should read: {quoted}"
    );
}
