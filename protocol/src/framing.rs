//! Frame encoding: postcard payload, CRC-32C, COBS, `0x00` delimiter.
//!
//! # Design
//!
//! The frame is built in one pass by one postcard flavor, `FrameWriter`: postcard hands it
//! each serialised field as a slice; the writer digests the slice into the CRC (one
//! `Digest::update` per field) and COBS-stuffs it straight into the output buffer in a tight
//! loop (a run's code byte is back-patched when the run ends); `finalize` stuffs the CRC,
//! little-endian, and appends the delimiter. No intermediate buffer is needed, so the vehicle
//! encodes straight into its UART transmit buffer, and every access is checked (`get_mut`), so
//! encoding has no panic path (`cargo nopanic` proves it at link time). The bytes are those of
//! postcard's `Crc` and `Cobs` flavors stacked (golden tests, and a test against that stack
//! here): a run that reaches 254 data bytes is closed with code `0xFF` and a new run opened at
//! once, so data ending exactly there gets a closing `0x01` code (CHANGELOG.md, session 8:
//! postcard's COBS flavor worked a byte at a time through a state machine and three flavor
//! layers).
//!
//! The CRC is CRC-32C (Castagnoli, `crc::CRC_32_ISCSI`: polynomial `0x1EDC6F41`, reflected,
//! init and xor-out `0xFFFFFFFF`, check value `0xE3069283`). It is chosen over the Ethernet
//! CRC-32 for its larger Hamming distance at our frame lengths (HD 6 up to 5243 bits, which
//! covers the largest 535-byte body, against HD 5 above 268 bits for the Ethernet polynomial;
//! Koopman, "32-Bit Cyclic Redundancy Codes for Internet Applications", DSN 2002).

use crc::{Crc, CRC_32_ISCSI};
use postcard::ser_flavors::Flavor;
use serde::Serialize;

use crate::error::FrameError;
use crate::messages::{HostBound, VehicleBound};

/// Length of the CRC appended to every payload, bytes (little-endian CRC-32C).
pub const CRC_LEN: usize = 4;

/// The frame delimiter; COBS guarantees no other byte of a frame is zero.
pub const DELIMITER: u8 = 0x00;

/// The CRC of every frame: CRC-32C (Castagnoli), see the module documentation.
pub static CRC32C: Crc<u32> = Crc::<u32>::new(&CRC_32_ISCSI);

/// Encodes `msg` as one complete frame into `buf` and returns the frame, delimiter included.
///
/// Fails with [`FrameError::EncodeBufferFull`] if `buf` is too short; the size constants in
/// [`crate::size`] give buffers that always suffice.
pub fn encode<'b, T>(msg: &T, buf: &'b mut [u8]) -> Result<&'b [u8], FrameError>
where
    T: Serialize + ?Sized,
{
    let buffer_len = buf.len();
    let map = |e: postcard::Error| match e {
        postcard::Error::SerializeBufferFull => FrameError::EncodeBufferFull { buffer_len },
        _ => FrameError::EncodeSerialize,
    };
    let writer = FrameWriter::new(buf).map_err(map)?;
    let frame = postcard::serialize_with_flavor(msg, writer).map_err(map)?;
    Ok(frame)
}

/// The largest COBS run code: 254 data bytes and no implied zero (module docs).
const FULL_RUN: u8 = 0xFF;

/// CRC-32C and COBS in one postcard flavor over the output buffer (module docs).
struct FrameWriter<'a> {
    buf: &'a mut [u8],
    /// Bytes written, the current run's code placeholder included.
    len: usize,
    /// Where the current run's code byte goes.
    code_at: usize,
    /// The current run's code so far: 1 + its data bytes (< [`FULL_RUN`]).
    code: u8,
    digest: crc::Digest<'static, u32>,
}

impl<'a> FrameWriter<'a> {
    /// Opens the first run (its code placeholder needs one byte).
    fn new(buf: &'a mut [u8]) -> postcard::Result<Self> {
        let mut w = Self {
            buf,
            len: 0,
            code_at: 0,
            code: 1,
            digest: CRC32C.digest(),
        };
        w.raw(0)?;
        Ok(w)
    }

    /// Appends one byte as is.
    #[inline(always)]
    fn raw(&mut self, byte: u8) -> postcard::Result<()> {
        let slot = self
            .buf
            .get_mut(self.len)
            .ok_or(postcard::Error::SerializeBufferFull)?;
        *slot = byte;
        // `len < buf.len()` here, so this cannot overflow.
        self.len += 1;
        Ok(())
    }

    /// Writes the current run's code and opens the next run at the write cursor.
    #[inline(always)]
    fn close_run(&mut self, code: u8) -> postcard::Result<()> {
        // `code_at < len` always (the placeholder was written), so the slot exists.
        if let Some(slot) = self.buf.get_mut(self.code_at) {
            *slot = code;
        }
        self.code_at = self.len;
        self.code = 1;
        self.raw(0)
    }

    /// COBS-stuffs `bytes` (no CRC).
    #[inline(always)]
    fn stuff(&mut self, bytes: &[u8]) -> postcard::Result<()> {
        for &b in bytes {
            if b == 0 {
                self.close_run(self.code)?;
            } else {
                self.raw(b)?;
                self.code += 1;
                if self.code == FULL_RUN {
                    self.close_run(FULL_RUN)?;
                }
            }
        }
        Ok(())
    }
}

impl<'a> Flavor for FrameWriter<'a> {
    type Output = &'a [u8];

    #[inline(always)]
    fn try_push(&mut self, byte: u8) -> postcard::Result<()> {
        self.try_extend(&[byte])
    }

    #[inline(always)]
    fn try_extend(&mut self, bytes: &[u8]) -> postcard::Result<()> {
        self.digest.update(bytes);
        self.stuff(bytes)
    }

    fn finalize(mut self) -> postcard::Result<&'a [u8]> {
        let crc = core::mem::replace(&mut self.digest, CRC32C.digest()).finalize();
        self.stuff(&crc.to_le_bytes())?;
        if let Some(slot) = self.buf.get_mut(self.code_at) {
            *slot = self.code;
        }
        self.raw(DELIMITER)?;
        let Self { buf, len, .. } = self;
        let buf: &'a [u8] = buf;
        buf.get(..len).ok_or(postcard::Error::SerializeBufferFull)
    }
}

/// Encodes a host-to-vehicle message; a buffer of
/// [`MAX_VEHICLE_BOUND_FRAME`](crate::size::MAX_VEHICLE_BOUND_FRAME) bytes always suffices.
pub fn encode_vehicle_bound<'b>(
    msg: &VehicleBound,
    buf: &'b mut [u8],
) -> Result<&'b [u8], FrameError> {
    encode(msg, buf)
}

/// Encodes a vehicle-to-host message; a buffer of
/// [`MAX_HOST_BOUND_FRAME`](crate::size::MAX_HOST_BOUND_FRAME) bytes always suffices.
pub fn encode_host_bound<'b>(msg: &HostBound, buf: &'b mut [u8]) -> Result<&'b [u8], FrameError> {
    encode(msg, buf)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::size::frame_len;

    #[test]
    fn crc_is_crc32c_check_value() {
        // The catalogue check value of CRC-32C over the ASCII digits 1..9.
        assert_eq!(CRC32C.checksum(b"123456789"), 0xE306_9283);
    }

    #[test]
    fn frame_is_cobs_of_payload_and_le_crc() {
        let msg = HostBound::Ack(0x1234_5678);
        let mut buf = [0u8; 64];
        let frame = encode(&msg, &mut buf).unwrap().to_vec();
        let payload = {
            let mut p = [0u8; 64];
            postcard::to_slice(&msg, &mut p).unwrap().to_vec()
        };
        assert_eq!(*frame.last().unwrap(), DELIMITER);
        assert!(!frame[..frame.len() - 1].contains(&0));
        let mut body = frame[..frame.len() - 1].to_vec();
        let n = cobs::decode_in_place(&mut body).unwrap();
        let body = &body[..n];
        let (p, crc) = body.split_at(body.len() - CRC_LEN);
        assert_eq!(p, &payload[..]);
        assert_eq!(crc, CRC32C.checksum(&payload).to_le_bytes());
    }

    /// The bytes postcard's own flavors give, `Crc(Cobs(Slice))` (the encoder before
    /// [`FrameWriter`]).
    fn postcard_frame<T: Serialize + ?Sized>(msg: &T, buf: &mut [u8]) -> std::vec::Vec<u8> {
        use postcard::ser_flavors::{crc::CrcModifier, Cobs, Slice};
        let cobs = Cobs::try_new(Slice::new(buf)).unwrap();
        let crc = CrcModifier::new(cobs, CRC32C.digest());
        postcard::serialize_with_flavor(msg, crc).unwrap().to_vec()
    }

    /// Byte strings with zeros at every spacing, runs across the 254-byte boundary, and
    /// leading and trailing zeros: the same bytes as postcard's stacked flavors.
    #[test]
    fn frames_equal_postcards_stacked_flavors() {
        let mut seed = 7u32;
        let mut lens: std::vec::Vec<usize> = (0..40).collect();
        lens.extend([
            250, 251, 252, 253, 254, 255, 256, 500, 505, 508, 509, 510, 600,
        ]);
        for (k, &len) in lens.iter().enumerate() {
            for density in [0u32, 1, 8, 64, 255] {
                let data: std::vec::Vec<u8> = (0..len)
                    .map(|i| {
                        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                        let b = (seed >> 24) as u8;
                        if (i == 0 && k % 2 == 0) || (seed >> 8) % 256 < density {
                            0
                        } else {
                            b | 1
                        }
                    })
                    .collect();
                let (mut a, mut b) = ([0u8; 700], [0u8; 700]);
                let want = postcard_frame(&data[..], &mut a);
                let got = encode(&data[..], &mut b).unwrap();
                assert_eq!(got, &want[..], "len {len}, density {density}");
            }
        }
        let msg = HostBound::Ack(0x00ff_0000);
        let (mut a, mut b) = ([0u8; 64], [0u8; 64]);
        assert_eq!(
            encode(&msg, &mut b).unwrap(),
            &postcard_frame(&msg, &mut a)[..]
        );
    }

    #[test]
    fn every_short_buffer_fails_cleanly() {
        let msg = HostBound::Ack(u32::MAX);
        let mut big = [0u8; 64];
        let need = encode(&msg, &mut big).unwrap().len();
        for len in 0..need {
            let mut buf = [0u8; 64];
            assert_eq!(
                encode(&msg, &mut buf[..len]),
                Err(FrameError::EncodeBufferFull { buffer_len: len })
            );
        }
        let mut buf = [0u8; 64];
        assert_eq!(encode(&msg, &mut buf[..need]).unwrap().len(), need);
    }

    /// `frame_len` is attained by all-non-zero bodies, including the 254-byte run boundary
    /// where postcard's encoder closes the run with an extra `0x01` code.
    #[test]
    fn frame_len_is_tight_at_cobs_run_boundaries() {
        // A byte slice serialises as a varint length (2 non-zero bytes here) and its bytes.
        for payload_len in [249, 250, 251, 504, 505] {
            let data_len = payload_len - 2;
            let mut payload = [0u8; 600];
            let fill = (1..=255u8)
                .find(|&b| {
                    let data = [b; 600];
                    let p = postcard::to_slice(&data[..data_len], &mut payload).unwrap();
                    assert_eq!(p.len(), payload_len);
                    !p.contains(&0) && !CRC32C.checksum(p).to_le_bytes().contains(&0)
                })
                .unwrap();
            let data = [fill; 600];
            let mut buf = [0u8; 600];
            let frame = encode(&data[..data_len], &mut buf).unwrap();
            assert_eq!(frame.len(), frame_len(payload_len), "payload {payload_len}");
        }
    }
}
