//! Frame encoding: postcard payload, CRC-32C, COBS, `0x00` delimiter.
//!
//! # Design
//!
//! The frame is built in one pass by stacking postcard flavors:
//! `Crc(Cobs(TxSlice(buf)))`. The CRC flavor digests every payload byte and appends the CRC
//! little-endian; the COBS flavor stuffs payload and CRC and appends the delimiter. No
//! intermediate buffer is needed, so the vehicle encodes straight into its UART transmit buffer.
//! `TxSlice` is postcard's `Slice` storage without its panicking index (see its docs), so
//! encoding has no panic path (`cargo nopanic` proves it at link time).
//!
//! The CRC is CRC-32C (Castagnoli, `crc::CRC_32_ISCSI`: polynomial `0x1EDC6F41`, reflected,
//! init and xor-out `0xFFFFFFFF`, check value `0xE3069283`). It is chosen over the Ethernet
//! CRC-32 for its larger Hamming distance at our frame lengths (HD 6 up to 5243 bits, which
//! covers the largest 535-byte body, against HD 5 above 268 bits for the Ethernet polynomial;
//! Koopman, "32-Bit Cyclic Redundancy Codes for Internet Applications", DSN 2002).

use core::ops::{Index, IndexMut};

use crc::{Crc, CRC_32_ISCSI};
use postcard::ser_flavors::{Cobs, Flavor};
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
    let cobs = Cobs::try_new(TxSlice::new(buf)).map_err(map)?;
    let crc = Crc32c {
        inner: cobs,
        digest: CRC32C.digest(),
    };
    let frame = postcard::serialize_with_flavor(msg, crc).map_err(map)?;
    Ok(frame)
}

/// postcard's `CrcModifier` for CRC-32C with `try_extend`: postcard hands a multi-byte field
/// (an `f32`, a varint) over as one slice, and `CrcModifier` digests it a byte at a time, one
/// `Digest::update` call each; here it is one call per field (CHANGELOG.md, session 4: the transmit
/// path's CRC per byte). The bytes out are the same (golden tests).
struct Crc32c<B> {
    inner: B,
    digest: crc::Digest<'static, u32>,
}

impl<B: Flavor> Flavor for Crc32c<B> {
    type Output = B::Output;

    #[inline(always)]
    fn try_push(&mut self, byte: u8) -> postcard::Result<()> {
        self.digest.update(&[byte]);
        self.inner.try_push(byte)
    }

    #[inline(always)]
    fn try_extend(&mut self, bytes: &[u8]) -> postcard::Result<()> {
        self.digest.update(bytes);
        self.inner.try_extend(bytes)
    }

    fn finalize(mut self) -> postcard::Result<B::Output> {
        let crc = self.digest.finalize();
        self.inner.try_extend(&crc.to_le_bytes())?;
        self.inner.finalize()
    }
}

/// The storage under the COBS flavor: postcard's `Slice` flavor with a back-patch that cannot
/// panic.
///
/// postcard's COBS flavor writes each run's code byte back through `IndexMut`. postcard's
/// `Slice` asserts that index, and the optimiser cannot prove the assertion from the COBS
/// encoder's state, so the panic path would survive into the vehicle's transmit path. The index
/// is always below the write cursor; if it ever were not, the byte would go to a scratch cell
/// (and the receiver would drop the frame on its CRC) instead of stopping the loop.
struct TxSlice<'a> {
    buf: &'a mut [u8],
    len: usize,
    scratch: u8,
}

impl<'a> TxSlice<'a> {
    fn new(buf: &'a mut [u8]) -> Self {
        Self {
            buf,
            len: 0,
            scratch: 0,
        }
    }
}

impl<'a> Flavor for TxSlice<'a> {
    type Output = &'a mut [u8];

    #[inline(always)]
    fn try_push(&mut self, byte: u8) -> postcard::Result<()> {
        let slot = self
            .buf
            .get_mut(self.len)
            .ok_or(postcard::Error::SerializeBufferFull)?;
        *slot = byte;
        // `len < buf.len()` here, so this cannot overflow.
        self.len += 1;
        Ok(())
    }

    fn finalize(self) -> postcard::Result<&'a mut [u8]> {
        let Self { buf, len, .. } = self;
        buf.get_mut(..len)
            .ok_or(postcard::Error::SerializeBufferFull)
    }
}

impl Index<usize> for TxSlice<'_> {
    type Output = u8;

    fn index(&self, idx: usize) -> &u8 {
        self.buf.get(idx).unwrap_or(&self.scratch)
    }
}

impl IndexMut<usize> for TxSlice<'_> {
    fn index_mut(&mut self, idx: usize) -> &mut u8 {
        match self.buf.get_mut(idx) {
            Some(b) => b,
            None => &mut self.scratch,
        }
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
