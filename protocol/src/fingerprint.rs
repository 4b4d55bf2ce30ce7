//! Schema fingerprint: a compile-time hash of everything both ends must agree on.
//!
//! # Design
//!
//! The message types derive [`postcard_schema::Schema`], a `const` description of their
//! layout generated from the type definitions themselves, so the fingerprint cannot drift from
//! the code. [`postcard_schema::key::Key::for_path`] hashes that description (FNV-1a 64 over
//! field names, variant names and their order, and the data-model type of every field; type
//! names are not hashed) for each direction. The fingerprint is FNV-1a 32 over
//!
//! 1. the 8-byte schema key of [`VehicleBound`],
//! 2. the 8-byte schema key of [`HostBound`],
//! 3. [`MAX_PAGE_WAYPOINTS`] as a little-endian `u32` (a capacity the schema does not record),
//! 4. [`MISSION_WINDOW_WAYPOINTS`] as a little-endian `u32` (the vehicle's window, which the
//!    host's paging relies on),
//! 5. [`FRAMING`], naming the frame format.
//!
//! What the fingerprint cannot see (units, meaning of flag bits, value ranges) is versioned by
//! [`crate::PROTOCOL_VERSION`]. `tests/fingerprint.rs` pins the value, so any schema change is
//! a visible, deliberate edit.

use postcard_schema::key::Key;
use postcard_schema::Schema;

use crate::messages::{HostBound, VehicleBound, MAX_PAGE_WAYPOINTS, MISSION_WINDOW_WAYPOINTS};

/// The frame format and the tag's construction ([`crate::auth`]), hashed into the fingerprint.
pub const FRAMING: &str =
    "postcard 1 | crc-32c le | cobs | 0x00 | auth-1: hmac-sha-256, 64-bit tag, session, counter";

const FNV32_BASIS: u32 = 0x811c_9dc5;
const FNV32_PRIME: u32 = 0x0100_0193;

/// FNV-1a 32 of `bytes`, continuing from `state` (the offset basis `0x811c9dc5` to start).
pub const fn fnv1a32(mut state: u32, bytes: &[u8]) -> u32 {
    let mut rest = bytes;
    while let [byte, tail @ ..] = rest {
        state ^= *byte as u32;
        state = state.wrapping_mul(FNV32_PRIME);
        rest = tail;
    }
    state
}

/// FNV-1a 32 of a string from the standard basis.
pub const fn fnv1a32_str(s: &str) -> u32 {
    fnv1a32(FNV32_BASIS, s.as_bytes())
}

// The capacities are hashed as u32 so 32- and 64-bit builds agree.
const _: () = assert!(MAX_PAGE_WAYPOINTS <= u32::MAX as usize);
const _: () = assert!(MISSION_WINDOW_WAYPOINTS <= u32::MAX as usize);
const PAGE_U32: u32 = MAX_PAGE_WAYPOINTS as u32;
const WINDOW_U32: u32 = MISSION_WINDOW_WAYPOINTS as u32;

/// Fingerprint of a wire schema given by its two directional message types, the way-point
/// capacity of one page, the vehicle's mission window and the framing name (the crate's own
/// value is [`crate::SCHEMA_FINGERPRINT`]).
pub const fn fingerprint<V: Schema + ?Sized, H: Schema + ?Sized>(
    page_waypoints: u32,
    window_waypoints: u32,
    framing: &str,
) -> u32 {
    let vehicle = Key::for_path::<V>("vehicle-bound").to_bytes();
    let host = Key::for_path::<H>("host-bound").to_bytes();
    let mut state = fnv1a32(FNV32_BASIS, &vehicle);
    state = fnv1a32(state, &host);
    state = fnv1a32(state, &page_waypoints.to_le_bytes());
    state = fnv1a32(state, &window_waypoints.to_le_bytes());
    fnv1a32(state, framing.as_bytes())
}

/// The fingerprint of this crate's schema.
pub const fn schema_fingerprint() -> u32 {
    fingerprint::<VehicleBound, HostBound>(PAGE_U32, WINDOW_U32, FRAMING)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a32_reference_vectors() {
        // Published FNV-1a 32 test vectors (Noll).
        assert_eq!(fnv1a32_str(""), 0x811c_9dc5);
        assert_eq!(fnv1a32_str("a"), 0xe40c_292c);
        assert_eq!(fnv1a32_str("foobar"), 0xbf9c_f968);
    }
}
