//! The one error type of the wire format.

use core::fmt;

/// Why a frame could not be encoded or was dropped by the decoder.
///
/// Names carry the phase (`Encode*` / `Decode*`). Every `Decode*` error is counted in the
/// decoder's [`LinkCounters`](crate::LinkCounters); the doc of each variant names the counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum FrameError {
    /// The output buffer is too small for the encoded frame.
    EncodeBufferFull {
        /// Length of the buffer that was offered, bytes.
        buffer_len: usize,
    },
    /// The serializer rejected the value (not reachable with this crate's message types).
    EncodeSerialize,
    /// The bytes before the delimiter are not valid COBS (counter: `cobs_errors`).
    DecodeCobs {
        /// Bytes decoded before the encoding turned out to be invalid.
        decoded_len: usize,
    },
    /// The frame holds fewer bytes than the 4-byte CRC (counter: `crc_errors`).
    DecodeTooShort {
        /// Decoded length of the frame, bytes (0 to 3).
        len: usize,
    },
    /// The CRC-32C over the payload does not match the CRC in the frame (counter: `crc_errors`).
    DecodeCrc {
        /// CRC carried by the frame.
        received: u32,
        /// CRC computed over the received payload.
        computed: u32,
    },
    /// The CRC is good but the payload is not exactly one message of the expected type, e.g.
    /// a schema mismatch or a message of the other direction (counter: `decode_errors`).
    DecodeDeserialize {
        /// Payload length, bytes (without the CRC).
        payload_len: usize,
    },
    /// The frame is longer than the decoder's buffer (counter: `overflow_errors`).
    DecodeOverfull {
        /// Capacity of the decoder's buffer, bytes.
        capacity: usize,
    },
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::EncodeBufferFull { buffer_len } => {
                write!(f, "encode: frame does not fit the {buffer_len}-byte buffer")
            }
            Self::EncodeSerialize => write!(f, "encode: the serializer rejected the value"),
            Self::DecodeCobs { decoded_len } => {
                write!(f, "decode: invalid COBS encoding after {decoded_len} decoded bytes")
            }
            Self::DecodeTooShort { len } => {
                write!(f, "decode: {len}-byte frame is shorter than its 4-byte CRC")
            }
            Self::DecodeCrc { received, computed } => write!(
                f,
                "decode: CRC mismatch (frame carries {received:#010x}, payload gives {computed:#010x})"
            ),
            Self::DecodeDeserialize { payload_len } => write!(
                f,
                "decode: CRC good but the {payload_len}-byte payload is not one valid message"
            ),
            Self::DecodeOverfull { capacity } => {
                write!(f, "decode: frame longer than the {capacity}-byte buffer")
            }
        }
    }
}

impl core::error::Error for FrameError {}
