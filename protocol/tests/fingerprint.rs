//! The schema fingerprint is pinned, and it is a function of the layout alone: an exact mirror
//! of a message gives the same value, every kind of layout change gives a different one.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
#![allow(dead_code)] // the mirror types exist for their schema only

use postcard_schema::Schema;
use protocol::fingerprint::{fingerprint, schema_fingerprint, FRAMING};
use protocol::*;

/// Pinned value. If this fails, the wire schema changed: update SPEC.md (section 8 and the
/// heartbeat examples), this constant, and tell every peer; bump `PROTOCOL_VERSION` too if
/// the meaning of existing fields changed.
const PINNED_FINGERPRINT: u32 = 0x58ae_804c;

#[test]
fn fingerprint_is_pinned() {
    assert_eq!(
        SCHEMA_FINGERPRINT, PINNED_FINGERPRINT,
        "schema fingerprint is now {SCHEMA_FINGERPRINT:#010x}"
    );
    assert_eq!(schema_fingerprint(), SCHEMA_FINGERPRINT);
    assert_eq!(HEARTBEAT.schema_fingerprint, SCHEMA_FINGERPRINT);
    assert_eq!(HEARTBEAT.protocol_version, PROTOCOL_VERSION);
}

// An exact mirror of `SensorFrame` (same field names, order and types; different type name).
#[derive(Schema)]
struct SensorMirror {
    seq: u32,
    time_ms: u32,
    position_ned_m: [f32; 3],
    attitude_rad: [f32; 3],
    velocity_body_mps: [f32; 3],
    water_velocity_body_mps: Option<[f32; 3]>,
    rates_body_radps: [f32; 3],
    valid: u8,
    altitude_m: Option<f32>,
}

#[derive(Schema)]
struct SensorSwapped {
    time_ms: u32,
    seq: u32,
    position_ned_m: [f32; 3],
    attitude_rad: [f32; 3],
    velocity_body_mps: [f32; 3],
    water_velocity_body_mps: Option<[f32; 3]>,
    rates_body_radps: [f32; 3],
    valid: u8,
    altitude_m: Option<f32>,
}

#[derive(Schema)]
struct SensorExtraField {
    seq: u32,
    time_ms: u32,
    position_ned_m: [f32; 3],
    attitude_rad: [f32; 3],
    velocity_body_mps: [f32; 3],
    water_velocity_body_mps: Option<[f32; 3]>,
    rates_body_radps: [f32; 3],
    valid: u8,
    altitude_m: Option<f32>,
    depth_m: f32,
}

#[derive(Schema)]
struct SensorNarrowSeq {
    seq: u16,
    time_ms: u32,
    position_ned_m: [f32; 3],
    attitude_rad: [f32; 3],
    velocity_body_mps: [f32; 3],
    water_velocity_body_mps: Option<[f32; 3]>,
    rates_body_radps: [f32; 3],
    valid: u8,
    altitude_m: Option<f32>,
}

#[derive(Schema)]
struct SensorShortArray {
    seq: u32,
    time_ms: u32,
    position_ned_m: [f32; 2],
    attitude_rad: [f32; 3],
    velocity_body_mps: [f32; 3],
    water_velocity_body_mps: Option<[f32; 3]>,
    rates_body_radps: [f32; 3],
    valid: u8,
    altitude_m: Option<f32>,
}

#[derive(Schema)]
struct SensorRenamed {
    seq: u32,
    time_ms: u32,
    position_ned_m: [f32; 3],
    attitude_rad: [f32; 3],
    velocity_body_mps: [f32; 3],
    water_velocity_body_mps: Option<[f32; 3]>,
    rates_body_radps: [f32; 3],
    flags: u8,
    altitude_m: Option<f32>,
}

// Mirror of `Mode` and a variant-reordered mutant.
#[derive(Schema)]
enum ModeMirror {
    Idle,
    Armed,
    Tracking,
    Complete,
    Failsafe,
}

#[derive(Schema)]
enum ModeReordered {
    Idle,
    Tracking,
    Armed,
    Complete,
    Failsafe,
}

const fn fp<V: Schema>() -> u32 {
    fingerprint::<V, Heartbeat>(
        MAX_PAGE_WAYPOINTS as u32,
        MISSION_WINDOW_WAYPOINTS as u32,
        FRAMING,
    )
}

#[test]
fn fingerprint_depends_on_layout_not_on_type_identity() {
    assert_eq!(fp::<SensorMirror>(), fp::<SensorFrame>());
    assert_eq!(fp::<ModeMirror>(), fp::<Mode>());
}

#[test]
fn every_kind_of_layout_change_changes_the_fingerprint() {
    let base = fp::<SensorFrame>();
    let mutants = [
        ("fields reordered", fp::<SensorSwapped>()),
        ("field added", fp::<SensorExtraField>()),
        ("field type narrowed", fp::<SensorNarrowSeq>()),
        ("array shortened", fp::<SensorShortArray>()),
        ("field renamed", fp::<SensorRenamed>()),
    ];
    for (what, value) in mutants {
        assert_ne!(value, base, "{what}");
    }
    assert_ne!(fp::<ModeReordered>(), fp::<Mode>(), "variants reordered");
}

#[test]
fn capacities_framing_and_direction_are_part_of_the_fingerprint() {
    let n = MAX_PAGE_WAYPOINTS as u32;
    let w = MISSION_WINDOW_WAYPOINTS as u32;
    let base = fingerprint::<VehicleBound, HostBound>(n, w, FRAMING);
    assert_eq!(base, SCHEMA_FINGERPRINT);
    assert_ne!(
        fingerprint::<VehicleBound, HostBound>(n - 1, w, FRAMING),
        base
    );
    assert_ne!(
        fingerprint::<VehicleBound, HostBound>(n, w - 1, FRAMING),
        base
    );
    // Page and window are hashed in order: swapping them is another schema.
    assert_ne!(fingerprint::<VehicleBound, HostBound>(w, n, FRAMING), base);
    assert_ne!(
        fingerprint::<VehicleBound, HostBound>(n, w, "other framing"),
        base
    );
    assert_ne!(fingerprint::<HostBound, VehicleBound>(n, w, FRAMING), base);
}

#[test]
fn heartbeat_compatibility() {
    assert!(schema_compatible(&HEARTBEAT));
    let mut other = HEARTBEAT;
    other.schema_fingerprint = fp::<SensorSwapped>();
    assert!(!schema_compatible(&other));
    let mut other = HEARTBEAT;
    other.protocol_version = PROTOCOL_VERSION.wrapping_add(1);
    assert!(!schema_compatible(&other));
}
