//! Wire format between the AUV autopilot and its host. See `SPEC.md`.
#![no_std]
#![forbid(unsafe_code)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)
)]
#![warn(missing_docs)]

pub mod messages;
pub use messages::*;

/// Protocol version carried in the heartbeat.
pub const PROTOCOL_VERSION: u16 = 1;
/// Schema fingerprint (placeholder until framing lands).
pub const SCHEMA_FINGERPRINT: u32 = 0;
