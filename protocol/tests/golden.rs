//! Golden bytes: the worked examples in SPEC.md are the encoder's exact output.
//!
//! SPEC.md holds one fenced block per example and layer, opened by "```hex frame=<name>" or
//! "```hex payload=<name>". The tests parse those blocks, so the spec cannot drift from the
//! code. On a mismatch the failure message prints the block to paste.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod common;

use std::collections::BTreeMap;

use common::{examples, Msg};
use protocol::{HostDecoder, VehicleDecoder};

const SPEC: &str = include_str!("../SPEC.md");

/// Hex blocks of SPEC.md of one layer ("frame" or "payload"), by example name.
fn spec_blocks(layer: &str) -> BTreeMap<String, Vec<u8>> {
    let open = format!("```hex {layer}=");
    let mut blocks = BTreeMap::new();
    let mut lines = SPEC.lines();
    while let Some(line) = lines.next() {
        let Some(name) = line.trim().strip_prefix(&open) else {
            continue;
        };
        let mut bytes = Vec::new();
        for line in lines.by_ref() {
            if line.trim() == "```" {
                break;
            }
            for token in line.split_whitespace() {
                bytes.push(
                    u8::from_str_radix(token, 16)
                        .unwrap_or_else(|_| panic!("block {name}: bad hex byte {token:?}")),
                );
            }
        }
        assert!(
            blocks.insert(name.to_string(), bytes).is_none(),
            "duplicate block {layer}={name}"
        );
    }
    blocks
}

fn hex_block(layer: &str, name: &str, bytes: &[u8]) -> String {
    let mut s = format!("```hex {layer}={name}\n");
    for line in bytes.chunks(16) {
        let hex: Vec<String> = line.iter().map(|b| format!("{b:02x}")).collect();
        s.push_str(&hex.join(" "));
        s.push('\n');
    }
    s.push_str("```");
    s
}

fn check_layer(layer: &str, bytes_of: impl Fn(&Msg) -> Vec<u8>) {
    let spec = spec_blocks(layer);
    let mut failures = Vec::new();
    for (name, msg) in examples() {
        let actual = bytes_of(&msg);
        if spec.get(name) != Some(&actual) {
            failures.push(format!(
                "{layer}={name} ({} bytes) differs from SPEC.md; expected block:\n{}",
                actual.len(),
                hex_block(layer, name, &actual)
            ));
        }
    }
    let names: Vec<&str> = examples().iter().map(|(n, _)| *n).collect();
    for name in spec.keys() {
        if !names.contains(&name.as_str()) {
            failures.push(format!(
                "SPEC.md block {layer}={name} has no example in tests"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn spec_frames_equal_encoder_output() {
    check_layer("frame", Msg::frame);
}

#[test]
fn spec_payloads_equal_postcard_output() {
    check_layer("payload", Msg::payload);
}

#[test]
fn spec_frames_decode_to_the_examples() {
    let frames = spec_blocks("frame");
    for (name, msg) in examples() {
        let frame = &frames[name];
        match msg {
            Msg::V(m) => {
                let got: Vec<_> = VehicleDecoder::new().feed(frame).collect();
                assert_eq!(got, [Ok(m)], "{name}");
            }
            Msg::H(m) => {
                let got: Vec<_> = HostDecoder::new().feed(frame).collect();
                assert_eq!(got, [Ok(m)], "{name}");
            }
        }
    }
}

#[test]
fn spec_examples_fit_their_documented_maxima() {
    for (name, msg) in examples() {
        let len = msg.frame().len();
        assert!(
            len <= msg.max_frame(),
            "{name}: {len} > {}",
            msg.max_frame()
        );
    }
}

/// The typical sizes quoted in SPEC.md section 7 are those of the worked examples.
#[test]
fn typical_sizes_quoted_in_spec() {
    let len = |wanted: &str| {
        examples()
            .into_iter()
            .find(|(n, _)| *n == wanted)
            .map(|(_, m)| m.frame().len())
            .unwrap()
    };
    assert_eq!(len("sensor"), 79);
    assert_eq!(len("actuator"), 23);
    assert_eq!(len("mission"), 89);
    assert_eq!(len("mission-page"), 47);
    assert_eq!(len("limits"), 67);
}
