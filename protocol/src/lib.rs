//! Wire format between the AUV autopilot and its host. See `SPEC.md` for the byte layout.
//!
//! A frame is `COBS(postcard(message) ++ CRC-32C-le(postcard(message))) ++ 0x00`.
//!
//! - [`messages`]: the directional message types ([`VehicleBound`], [`HostBound`]).
//! - [`framing`]: encoding one message into one frame.
//! - [`decoder`]: the fixed-capacity streaming [`Decoder`] with resynchronisation and counters.
//! - [`size`]: worst-case payload and frame sizes per message kind and direction.
//! - [`fingerprint`]: the schema fingerprint carried in the [`Heartbeat`].
//! - [`auth`]: the authentication tag of every request, the host's signer, key files.
#![no_std]
// Stricter than the workspace's `deny` (root Cargo.toml `[workspace.lints]`, which also
// holds the panic lints): no `allow` can bring unsafe code in.
#![forbid(unsafe_code)]

#[cfg(test)]
extern crate std;

pub mod auth;
pub mod decoder;
pub mod error;
pub mod fingerprint;
pub mod framing;
pub mod messages;
pub mod size;

pub use decoder::{Decoder, Frames, HostDecoder, VehicleDecoder};
pub use error::FrameError;
pub use framing::{encode, encode_host_bound, encode_vehicle_bound};
pub use messages::*;
pub use size::*;

/// Protocol version carried in the heartbeat. Bump it for changes the fingerprint cannot see:
/// units, frames, meaning of flag bits or enum variants, value ranges.
pub const PROTOCOL_VERSION: u16 = 3;

/// Schema fingerprint carried in the heartbeat: a compile-time hash of the message layout, see
/// [`fingerprint`]. It changes by itself whenever a wire type changes.
pub const SCHEMA_FINGERPRINT: u32 = fingerprint::schema_fingerprint();

/// This build's heartbeat.
pub const HEARTBEAT: Heartbeat = Heartbeat {
    protocol_version: PROTOCOL_VERSION,
    schema_fingerprint: SCHEMA_FINGERPRINT,
};

/// True if the peer's heartbeat names the same protocol version and schema as this build.
/// The vehicle refuses to arm until it has received a compatible heartbeat.
pub fn schema_compatible(peer: &Heartbeat) -> bool {
    *peer == HEARTBEAT
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn own_heartbeat_is_compatible() {
        assert!(schema_compatible(&HEARTBEAT));
    }

    #[test]
    fn version_or_fingerprint_mismatch_is_incompatible() {
        let other_version = Heartbeat {
            protocol_version: PROTOCOL_VERSION + 1,
            ..HEARTBEAT
        };
        let other_schema = Heartbeat {
            schema_fingerprint: SCHEMA_FINGERPRINT ^ 1,
            ..HEARTBEAT
        };
        assert!(!schema_compatible(&other_version));
        assert!(!schema_compatible(&other_schema));
    }
}
