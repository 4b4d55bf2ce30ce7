//! Worst-case sizes of every message kind, as postcard payload and as a frame on the wire.
//!
//! # Design
//!
//! The sums below follow the field order in [`crate::messages`] and postcard's encoding rules
//! (`SPEC.md` section 3): `u8` is one byte, `u16`/`u32`/`usize` are LEB128 varints (at most
//! `ceil(bits / 7)` bytes), `f32` is 4 bytes, an enum discriminant is a varint of the variant
//! index (one byte for fewer than 128 variants), a `heapless::Vec` is a varint length followed
//! by its elements. `tests/sizes.rs` encodes a constructed worst case of every kind and checks
//! that it is *exactly* the constant here, so a field change that is not reflected here fails.
//!
//! A frame adds the CRC-32C (4 bytes), the COBS overhead (one byte per started 254 bytes) and
//! the `0x00` delimiter, see [`frame_len`].

use crate::auth::TAG_LEN;
use crate::framing::CRC_LEN;
use crate::messages::MAX_PAGE_WAYPOINTS;

const U8: usize = 1;
const U16: usize = 16usize.div_ceil(7);
const U32: usize = 32usize.div_ceil(7);
const F32: usize = 4;
/// Discriminant of every enum on the wire (all have fewer than 128 variants).
const TAG: usize = 1;

/// Bytes a postcard varint needs for `value` (7 bits per byte).
pub const fn varint_len(mut value: usize) -> usize {
    let mut len = 1;
    while value >= 0x80 {
        value >>= 7;
        len += 1;
    }
    len
}

/// Worst-case on-wire length of a frame whose postcard payload is `payload_len` bytes:
/// payload + CRC, COBS-encoded, plus the `0x00` delimiter.
///
/// postcard's COBS encoder writes one code byte to start and one more after every run of 254
/// non-zero bytes (a run that ends the frame exactly is closed by an extra `0x01` code), so the
/// overhead is `floor(n / 254) + 1` for `n` bytes. That is one byte more than
/// `cobs::max_encoding_length` when `n` is a multiple of 254.
pub const fn frame_len(payload_len: usize) -> usize {
    let body = payload_len + CRC_LEN;
    body + body / 254 + 1 + 1
}

const fn max(a: usize, b: usize) -> usize {
    if a > b {
        a
    } else {
        b
    }
}

// The `Option` tag (one byte, `01` for `Some`) before the water-track velocity and before the
// altitude.
const SENSOR_FRAME: usize = U32 + U32 + 12 * F32 + (TAG + 3 * F32) + U8 + (TAG + F32);
// The vertical reference's largest variant: `Altitude(f32)`.
const WAYPOINT: usize = 4 * F32 + (TAG + F32);
const WAYPOINT_PAGE: usize = varint_len(MAX_PAGE_WAYPOINTS) + MAX_PAGE_WAYPOINTS * WAYPOINT;
const MISSION_UPLOAD: usize = U32 + 3 * F32 + U32 + WAYPOINT_PAGE;
const MISSION_PAGE: usize = U32 + U32 + WAYPOINT_PAGE;
const CONTROLLER_TUNING: usize = 12 * F32;
const PARAM_UPLOAD: usize = U32 + CONTROLLER_TUNING;
const COMMAND: usize = TAG + F32; // largest variant: SetSpeed(f32)
const COMMAND_REQUEST: usize = U32 + COMMAND;
const HEARTBEAT: usize = U16 + U32;
// The vehicle's heartbeat adds its key id and session.
const VEHICLE_HEARTBEAT: usize = HEARTBEAT + U8 + U32;
// `Auth`: key id, session, counter, tag.
const AUTH: usize = U8 + U32 + U32 + TAG_LEN;
const ACTUATOR_COMMAND: usize = U32 + 3 * F32 + TAG + U8;
const LINK_COUNTERS: usize = 5 * U32;
// `Option<AuthCounters>`: the tag, then the four counters when `Some`.
const AUTH_COUNTERS: usize = 4 * U32;
const TELEMETRY: usize = U32
    + TAG
    + TAG
    + U32
    + 3 * F32
    + 2 * F32
    + 3 * F32
    + 2 * F32
    + U32
    + LINK_COUNTERS
    + TAG
    + (TAG + AUTH_COUNTERS);
// Largest area: `Box` (4 floats); largest action: `Surface` (2 floats); the drop-weight bool.
const OPERATIONAL_LIMITS: usize = 4 * F32 + (TAG + 4 * F32) + (TAG + 2 * F32) + U8;
const LIMITS_UPLOAD: usize = U32 + OPERATIONAL_LIMITS;

/// Most bytes authentication adds to a request: the `Request` variant index and the `Auth`
/// block (key id, session and counter at their longest varints, the 8-byte tag). Typically
/// 16: a 5-byte session, a 1-byte counter.
pub const MAX_AUTH_OVERHEAD: usize = TAG + AUTH;

/// A signed request's payload: `VehicleBound::Request`'s index, then the request (its own
/// variant index and `body` bytes), then `Auth`.
const fn signed(body: usize) -> usize {
    TAG + TAG + body + AUTH
}

/// Largest postcard payload of `VehicleBound::Sensor`, bytes.
pub const MAX_SENSOR_PAYLOAD: usize = TAG + SENSOR_FRAME;
/// Largest postcard payload of `VehicleBound::Mission` (a full page of way-points), bytes.
pub const MAX_MISSION_PAYLOAD: usize = signed(MISSION_UPLOAD);
/// Largest postcard payload of `VehicleBound::MissionPage` (a full page), bytes.
pub const MAX_MISSION_PAGE_PAYLOAD: usize = signed(MISSION_PAGE);
/// Largest postcard payload of `VehicleBound::Params`, bytes.
pub const MAX_PARAMS_PAYLOAD: usize = signed(PARAM_UPLOAD);
/// Largest postcard payload of `VehicleBound::Limits`, bytes.
pub const MAX_LIMITS_PAYLOAD: usize = signed(LIMITS_UPLOAD);
/// Largest postcard payload of `VehicleBound::Command`, bytes.
pub const MAX_COMMAND_PAYLOAD: usize = signed(COMMAND_REQUEST);
/// Largest postcard payload of the host's heartbeat (`VehicleBound::Heartbeat`), bytes.
pub const MAX_HEARTBEAT_PAYLOAD: usize = TAG + HEARTBEAT;
/// Largest postcard payload of the vehicle's heartbeat (`HostBound::Heartbeat`), bytes.
pub const MAX_VEHICLE_HEARTBEAT_PAYLOAD: usize = TAG + VEHICLE_HEARTBEAT;
/// Largest postcard payload of `HostBound::Actuator`, bytes.
pub const MAX_ACTUATOR_PAYLOAD: usize = TAG + ACTUATOR_COMMAND;
/// Largest postcard payload of `HostBound::Telemetry`, bytes.
pub const MAX_TELEMETRY_PAYLOAD: usize = TAG + TELEMETRY;
/// Largest postcard payload of `HostBound::Ack`, bytes.
pub const MAX_ACK_PAYLOAD: usize = TAG + U32;
/// Largest postcard payload of `HostBound::Nack`, bytes.
pub const MAX_NACK_PAYLOAD: usize = TAG + U32 + TAG;

/// Largest on-wire sensor frame (`VehicleBound::Sensor`), bytes including the delimiter.
pub const MAX_SENSOR_FRAME: usize = frame_len(MAX_SENSOR_PAYLOAD);
/// Largest on-wire mission upload, bytes including the delimiter.
pub const MAX_MISSION_FRAME: usize = frame_len(MAX_MISSION_PAYLOAD);
/// Largest on-wire mission page, bytes including the delimiter.
pub const MAX_MISSION_PAGE_FRAME: usize = frame_len(MAX_MISSION_PAGE_PAYLOAD);
/// Largest on-wire parameter upload, bytes including the delimiter.
pub const MAX_PARAMS_FRAME: usize = frame_len(MAX_PARAMS_PAYLOAD);
/// Largest on-wire operational-limits upload, bytes including the delimiter.
pub const MAX_LIMITS_FRAME: usize = frame_len(MAX_LIMITS_PAYLOAD);
/// Largest on-wire command request, bytes including the delimiter.
pub const MAX_COMMAND_FRAME: usize = frame_len(MAX_COMMAND_PAYLOAD);
/// Largest on-wire host heartbeat, bytes including the delimiter.
pub const MAX_HEARTBEAT_FRAME: usize = frame_len(MAX_HEARTBEAT_PAYLOAD);
/// Largest on-wire vehicle heartbeat, bytes including the delimiter.
pub const MAX_VEHICLE_HEARTBEAT_FRAME: usize = frame_len(MAX_VEHICLE_HEARTBEAT_PAYLOAD);
/// Largest on-wire actuator command, bytes including the delimiter.
pub const MAX_ACTUATOR_FRAME: usize = frame_len(MAX_ACTUATOR_PAYLOAD);
/// Largest on-wire telemetry message, bytes including the delimiter.
pub const MAX_TELEMETRY_FRAME: usize = frame_len(MAX_TELEMETRY_PAYLOAD);
/// Largest on-wire ack, bytes including the delimiter.
pub const MAX_ACK_FRAME: usize = frame_len(MAX_ACK_PAYLOAD);
/// Largest on-wire nack, bytes including the delimiter.
pub const MAX_NACK_FRAME: usize = frame_len(MAX_NACK_PAYLOAD);

/// Largest postcard payload of any [`VehicleBound`](crate::VehicleBound) message, bytes.
pub const MAX_VEHICLE_BOUND_PAYLOAD: usize = max(
    max(
        MAX_SENSOR_PAYLOAD,
        max(MAX_MISSION_PAYLOAD, MAX_MISSION_PAGE_PAYLOAD),
    ),
    max(
        max(MAX_PARAMS_PAYLOAD, MAX_COMMAND_PAYLOAD),
        max(MAX_HEARTBEAT_PAYLOAD, MAX_LIMITS_PAYLOAD),
    ),
);
/// Largest postcard payload of any [`HostBound`](crate::HostBound) message, bytes.
pub const MAX_HOST_BOUND_PAYLOAD: usize = max(
    max(MAX_ACTUATOR_PAYLOAD, MAX_TELEMETRY_PAYLOAD),
    max(
        max(MAX_ACK_PAYLOAD, MAX_NACK_PAYLOAD),
        MAX_VEHICLE_HEARTBEAT_PAYLOAD,
    ),
);

/// Largest on-wire vehicle-bound frame: size of a transmit buffer on the host.
pub const MAX_VEHICLE_BOUND_FRAME: usize = frame_len(MAX_VEHICLE_BOUND_PAYLOAD);
/// Largest on-wire host-bound frame: size of a transmit buffer on the vehicle.
pub const MAX_HOST_BOUND_FRAME: usize = frame_len(MAX_HOST_BOUND_PAYLOAD);

/// Decoder capacity (payload + CRC) that holds every vehicle-bound message.
pub const VEHICLE_BOUND_DECODE_CAPACITY: usize = MAX_VEHICLE_BOUND_PAYLOAD + CRC_LEN;
/// Decoder capacity (payload + CRC) that holds every host-bound message.
pub const HOST_BOUND_DECODE_CAPACITY: usize = MAX_HOST_BOUND_PAYLOAD + CRC_LEN;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varint_len_matches_leb128_boundaries() {
        assert_eq!(varint_len(0), 1);
        assert_eq!(varint_len(0x7f), 1);
        assert_eq!(varint_len(0x80), 2);
        assert_eq!(varint_len(0x3fff), 2);
        assert_eq!(varint_len(0x4000), 3);
        assert_eq!(varint_len(u32::MAX as usize), U32);
        assert_eq!(varint_len(u16::MAX as usize), U16);
    }

    #[test]
    fn frame_len_adds_crc_cobs_and_delimiter() {
        // 4 CRC bytes, 1 COBS byte per started 254 bytes, 1 delimiter.
        assert_eq!(frame_len(0), 4 + 1 + 1);
        assert_eq!(frame_len(249), 249 + 4 + 1 + 1);
        // A 254-byte body: the run that ends exactly at the end costs an extra code byte.
        assert_eq!(frame_len(250), 250 + 4 + 2 + 1);
        assert_eq!(frame_len(251), 251 + 4 + 2 + 1);
    }
}
