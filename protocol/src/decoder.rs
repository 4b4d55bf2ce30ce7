//! Streaming frame decoder: fixed capacity, fed arbitrary byte chunks, never panics.
//!
//! # Design
//!
//! A chunk of received bytes ([`Decoder::feed_into`]; [`Decoder::push_into`] is a chunk of one)
//! is COBS-decoded in one tight loop, up to the first delimiter, into a buffer of `N` bytes, so
//! `N` is the decoded size of the largest frame (payload + CRC), see
//! [`VEHICLE_BOUND_DECODE_CAPACITY`] and [`HOST_BOUND_DECODE_CAPACITY`]. The COBS state (data
//! bytes left in the current run, whether the run implies a zero) is two fields, so a frame
//! may arrive in any number of chunks. At the delimiter the CRC-32C of the decoded payload is
//! one table-driven call over the buffer. (CHANGELOG.md, session 8: the `cobs` crate's
//! per-byte state machine behind one call per byte cost several thousand instructions per
//! sensor frame on the Cortex-M4F.) Every `0x00` ends a frame and resets the decoder, which
//! is the resynchronisation rule: whatever happened inside one frame, the next frame starts
//! clean.
//!
//! At each delimiter the frame is checked in this order, and the first failure is counted in
//! [`LinkCounters`] (saturating): buffer overflow, COBS validity, length >= 4, CRC-32C over the
//! payload, then postcard deserialisation of *exactly* the payload (trailing bytes are an error).
//! Checking the CRC before deserialising keeps the counters honest: `crc_errors` counts line
//! damage, `decode_errors` counts frames that arrived intact but do not fit the schema.
//!
//! **Recovery of a run-in frame.** If the delimiter after frame A is destroyed, A and the frame
//! after it, B, arrive as one frame; it fails the checks above. Its decoded bytes still *begin*
//! with A's payload and A's CRC, so a rejected frame gets a second chance: if a complete message
//! followed by a matching CRC-32C can be read from the start of its decoded bytes (postcard's
//! CRC flavor, which ignores what follows), that message is accepted. The CRC protects the
//! recovered message exactly as it protects a normal one (a random match has probability
//! 2^-32); B is lost and counted. This keeps "one damaged byte costs at most one frame" true for
//! delimiters too. The same rule accepts a frame whose damage lies only in COBS bytes *after*
//! the CRC (its message and CRC bytes are intact).
//!
//! Empty frames (consecutive delimiters) are ignored and not counted, so a sender may emit a
//! lone `0x00` to flush line noise before a frame.

use core::fmt;
use core::marker::PhantomData;

use serde::de::DeserializeOwned;

use crate::error::FrameError;
use crate::framing::{CRC32C, CRC_LEN, DELIMITER};
use crate::messages::{HostBound, LinkCounters, VehicleBound};
use crate::size::{HOST_BOUND_DECODE_CAPACITY, VEHICLE_BOUND_DECODE_CAPACITY};

/// Decoder of host-to-vehicle frames (the vehicle's receiver), sized for every message kind.
pub type VehicleDecoder = Decoder<VehicleBound, VEHICLE_BOUND_DECODE_CAPACITY>;

/// Decoder of vehicle-to-host frames (the host's receiver), sized for every message kind.
pub type HostDecoder = Decoder<HostBound, HOST_BOUND_DECODE_CAPACITY>;

/// Streaming decoder of frames carrying messages of type `T`, with an `N`-byte buffer for the
/// decoded frame (payload + 4 CRC bytes).
pub struct Decoder<T, const N: usize> {
    buf: [u8; N],
    /// Decoded bytes of the current frame held in `buf`.
    len: usize,
    /// The current frame had more than `N` decoded bytes; the excess was discarded.
    overfull: bool,
    /// No byte of a frame seen since the last delimiter (or reset).
    idle: bool,
    /// Data bytes left in the current COBS run.
    run_left: u8,
    /// The current run was opened by code `0xFF`: no zero follows it.
    full_run: bool,
    counters: LinkCounters,
    msg: PhantomData<fn() -> T>,
}

impl<T: DeserializeOwned, const N: usize> Decoder<T, N> {
    /// An empty decoder with zero counters.
    pub const fn new() -> Self {
        Self {
            buf: [0; N],
            len: 0,
            overfull: false,
            idle: true,
            run_left: 0,
            full_run: false,
            counters: LinkCounters {
                frames_ok: 0,
                crc_errors: 0,
                cobs_errors: 0,
                decode_errors: 0,
                overflow_errors: 0,
            },
            msg: PhantomData,
        }
    }

    /// Feeds one received byte. Returns `Some` when the byte was a delimiter that ended a
    /// non-empty frame: the message, or why the frame was dropped (already counted). A message
    /// recovered from a run-in frame (module docs) is returned as `Ok`; the rejected frame it
    /// came from is counted as an error as well. [`Self::push_into`] lends the message instead.
    pub fn push(&mut self, byte: u8) -> Option<Result<T, FrameError>> {
        let mut slot = None;
        match self.push_into(byte, &mut slot)? {
            Ok(_) => slot.map(Ok),
            Err(error) => Some(Err(error)),
        }
    }

    /// [`Self::push`] for large message types: a decoded message is written to `slot`
    /// (replacing what it held) and lent out, not returned by value. Returns `None` between
    /// frames, `Some(Err(_))` for a dropped frame (`slot` untouched in both cases) and
    /// `Some(Ok(message))` with the message in `slot`.
    ///
    /// Why: [`VehicleBound`] is sized by its largest variant (a mission upload, over 500
    /// bytes), and every `Result`/`Option` layer a returned message passes through is a copy of
    /// that whole size, also for a 70-byte sensor frame (CHANGELOG.md, session 4: ~3,000
    /// instructions per frame on the Cortex-M4F). The firmware keeps one slot and handles the
    /// message in place.
    pub fn push_into<'s>(
        &mut self,
        byte: u8,
        slot: &'s mut Option<T>,
    ) -> Option<Result<&'s T, FrameError>> {
        self.feed_into(&[byte], slot).1
    }

    /// [`Self::push_into`] for a chunk: decodes `bytes` up to and including the first
    /// delimiter (or all of them) and returns how many were consumed (at least one unless
    /// `bytes` is empty) and, if a frame ended, what [`Self::push_into`] returns for its
    /// delimiter. Call it again with the rest of the chunk.
    pub fn feed_into<'s>(
        &mut self,
        bytes: &[u8],
        slot: &'s mut Option<T>,
    ) -> (usize, Option<Result<&'s T, FrameError>>) {
        let mut consumed = 0usize;
        for &byte in bytes {
            // At most `bytes.len()`, so this cannot overflow.
            consumed += 1;
            if byte == DELIMITER {
                return (consumed, self.end_frame(slot));
            }
            self.unstuff(byte);
        }
        (consumed, None)
    }

    /// One non-zero COBS byte: a code byte opens a run (after a run not opened by `0xFF`, the
    /// zero it stands for is stored first), a data byte is stored.
    #[inline(always)]
    fn unstuff(&mut self, byte: u8) {
        if self.run_left > 0 {
            self.run_left -= 1;
            self.store(byte);
            return;
        }
        if self.idle {
            self.idle = false;
        } else if !self.full_run {
            self.store(0);
        }
        // `byte` is not zero here.
        self.run_left = byte.wrapping_sub(1);
        self.full_run = byte == 0xFF;
    }

    /// A delimiter: checks the frame (module docs) and resets the decoder.
    // Not inlined: deserialising a signed request (`VehicleBound` > `SignedRequest` >
    // `Request` > the upload) leaves request-sized temporaries, which would otherwise sit in
    // the caller's frame while the decoded request is handled (mps2-an386, `cargo budget`: the
    // loop's frame 3232 -> 1400 B, the stack peak 12732 -> 12404 B).
    #[inline(never)]
    fn end_frame<'s>(&mut self, slot: &'s mut Option<T>) -> Option<Result<&'s T, FrameError>> {
        let was_idle = core::mem::replace(&mut self.idle, true);
        // A frame ends well where a run ends.
        let complete = core::mem::take(&mut self.run_left) == 0;
        self.full_run = false;
        let len = core::mem::take(&mut self.len);
        let overfull = core::mem::take(&mut self.overfull);
        if was_idle {
            return None; // empty frame
        }
        let body = self.buf.get(..len).unwrap_or(&[]);
        let checked = if overfull {
            Err(FrameError::DecodeOverfull { capacity: N })
        } else if complete {
            decode_body(body, slot)
        } else {
            Err(FrameError::DecodeCobs { decoded_len: len })
        };
        if let Err(error) = checked {
            count_error(&mut self.counters, error);
            if !recover_run_in(body, slot) {
                return Some(Err(error));
            }
        }
        self.counters.frames_ok = self.counters.frames_ok.saturating_add(1);
        // `slot` was just filled; `None` is unreachable and would read as "no frame".
        slot.as_ref().map(Ok)
    }

    /// Feeds a chunk of received bytes (any length, any alignment to frames). The returned
    /// iterator yields one item per completed frame; bytes it has not reached yet are not
    /// consumed, so drain it (a `for` loop does).
    pub fn feed<'d, 'c>(&'d mut self, chunk: &'c [u8]) -> Frames<'d, 'c, T, N> {
        Frames {
            decoder: self,
            rest: chunk,
        }
    }

    /// Link counters since construction.
    pub fn counters(&self) -> LinkCounters {
        self.counters
    }

    /// True while bytes of an unfinished frame are buffered (no delimiter seen yet).
    pub fn is_mid_frame(&self) -> bool {
        !self.idle
    }

    /// Drops the unfinished frame, if any (e.g. after a link reset). Counters are kept.
    pub fn reset(&mut self) {
        self.len = 0;
        self.overfull = false;
        self.idle = true;
        self.run_left = 0;
        self.full_run = false;
    }

    #[inline(always)]
    fn store(&mut self, data: u8) {
        match self.buf.get_mut(self.len) {
            Some(slot) => {
                *slot = data;
                self.len += 1;
            }
            None => self.overfull = true,
        }
    }
}

impl<T: DeserializeOwned, const N: usize> Default for Decoder<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T, const N: usize> fmt::Debug for Decoder<T, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Decoder")
            .field("capacity", &N)
            .field("buffered", &self.len)
            .field("overfull", &self.overfull)
            .field("counters", &self.counters)
            .finish()
    }
}

/// Iterator over the frames completed by one chunk, see [`Decoder::feed`].
#[must_use = "frames are decoded lazily: iterate to consume the chunk"]
pub struct Frames<'d, 'c, T, const N: usize> {
    decoder: &'d mut Decoder<T, N>,
    rest: &'c [u8],
}

impl<'c, T, const N: usize> Frames<'_, 'c, T, N> {
    /// The part of the chunk not yet fed to the decoder.
    pub fn remaining(&self) -> &'c [u8] {
        self.rest
    }
}

impl<T: DeserializeOwned, const N: usize> Iterator for Frames<'_, '_, T, N> {
    type Item = Result<T, FrameError>;

    fn next(&mut self) -> Option<Self::Item> {
        let mut slot = None;
        while !self.rest.is_empty() {
            let (n, item) = self.decoder.feed_into(self.rest, &mut slot);
            let item = item.map(|r| r.map(|_| ()));
            self.rest = self.rest.get(n..).unwrap_or(&[]);
            match item {
                Some(Ok(())) => return slot.take().map(Ok),
                Some(Err(error)) => return Some(Err(error)),
                None => {}
            }
        }
        None
    }
}

/// Checks one COBS-decoded frame: payload, then its CRC, exactly; the message goes to `slot`.
fn decode_body<T: DeserializeOwned>(body: &[u8], slot: &mut Option<T>) -> Result<(), FrameError> {
    let Some((payload, crc)) = body.split_last_chunk::<CRC_LEN>() else {
        return Err(FrameError::DecodeTooShort { len: body.len() });
    };
    let received = u32::from_le_bytes(*crc);
    let computed = CRC32C.checksum(payload);
    if received != computed {
        return Err(FrameError::DecodeCrc { received, computed });
    }
    match postcard::take_from_bytes::<T>(payload) {
        Ok((msg, [])) => {
            *slot = Some(msg);
            Ok(())
        }
        _ => Err(FrameError::DecodeDeserialize {
            payload_len: payload.len(),
        }),
    }
}

/// A message and its matching CRC at the start of a rejected frame, see the module docs; true
/// if one was found and put in `slot`.
fn recover_run_in<T: DeserializeOwned>(body: &[u8], slot: &mut Option<T>) -> bool {
    match postcard::de_flavors::crc::take_from_bytes_u32::<T>(body, CRC32C.digest()) {
        Ok((msg, _rest)) => {
            *slot = Some(msg);
            true
        }
        Err(_) => false,
    }
}

fn count_error(counters: &mut LinkCounters, error: FrameError) {
    let counter = match error {
        FrameError::DecodeCrc { .. } | FrameError::DecodeTooShort { .. } => {
            &mut counters.crc_errors
        }
        FrameError::DecodeCobs { .. } => &mut counters.cobs_errors,
        FrameError::DecodeOverfull { .. } => &mut counters.overflow_errors,
        FrameError::DecodeDeserialize { .. }
        | FrameError::EncodeBufferFull { .. }
        | FrameError::EncodeSerialize => &mut counters.decode_errors,
    };
    *counter = counter.saturating_add(1);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::framing::encode;
    use std::vec::Vec;

    fn frame(msg: &HostBound) -> Vec<u8> {
        let mut buf = [0u8; 256];
        encode(msg, &mut buf).unwrap().to_vec()
    }

    #[test]
    fn counters_saturate() {
        let mut d = HostDecoder::new();
        d.counters = LinkCounters {
            frames_ok: u32::MAX,
            crc_errors: u32::MAX,
            cobs_errors: u32::MAX,
            decode_errors: u32::MAX,
            overflow_errors: u32::MAX,
        };
        let good = frame(&HostBound::Ack(7));
        let mut bad_crc = good.clone();
        bad_crc[1] ^= 0x01;
        let stream = [&good[..], &bad_crc, &[0x05, 0x01, 0x00], &[0xff; 300], &[0]].concat();
        let n = d.feed(&stream).count();
        assert_eq!(n, 4);
        assert_eq!(d.counters.frames_ok, u32::MAX);
        assert_eq!(d.counters.crc_errors, u32::MAX);
        assert_eq!(d.counters.cobs_errors, u32::MAX);
        assert_eq!(d.counters.overflow_errors, u32::MAX);
    }

    #[test]
    fn push_into_lends_what_push_returns_and_keeps_the_slot_on_errors() {
        let (a, b) = (frame(&HostBound::Ack(1)), frame(&HostBound::Ack(2)));
        let mut bad = a.clone();
        bad[1] ^= 0x01;
        // Good, damaged, empty, run-in (A's delimiter lost: A recovered, B lost), good.
        let run_in = [&a[..a.len() - 1], &b[..]].concat();
        let stream = [&a[..], &bad, &[0], &run_in, &b].concat();
        let (mut by_value, mut in_place) = (HostDecoder::new(), HostDecoder::new());
        let mut slot = Some(HostBound::Ack(99));
        let mut got = Vec::new();
        for &byte in &stream {
            let want = by_value.push(byte);
            let before = slot.clone();
            let lent = in_place.push_into(byte, &mut slot).map(|r| r.cloned());
            assert_eq!(lent, want);
            match &lent {
                Some(Ok(msg)) => assert_eq!(slot.as_ref(), Some(msg)),
                _ => assert_eq!(slot, before),
            }
            got.extend(lent);
        }
        let acks: Vec<_> = got.iter().map(|r| r.as_ref().ok().cloned()).collect();
        let (one, two) = (Some(HostBound::Ack(1)), Some(HostBound::Ack(2)));
        assert_eq!(acks, [one.clone(), None, one, two]);
        assert_eq!(in_place.counters(), by_value.counters());
    }

    /// The decoder before `feed_into`, as the reference: the `cobs` crate's streaming state
    /// machine fed one byte per call, the same checks at the delimiter.
    struct Reference<const N: usize> {
        buf: [u8; N],
        len: usize,
        overfull: bool,
        cobs: cobs::DecoderState,
        counters: LinkCounters,
    }

    impl<const N: usize> Reference<N> {
        fn new() -> Self {
            Self {
                buf: [0; N],
                len: 0,
                overfull: false,
                cobs: cobs::DecoderState::Idle,
                counters: LinkCounters::default(),
            }
        }

        fn push(&mut self, byte: u8) -> Option<Result<HostBound, FrameError>> {
            use cobs::DecodeResult;
            if byte != DELIMITER {
                if let Ok(DecodeResult::DataContinue(data)) = self.cobs.feed(byte) {
                    match self.buf.get_mut(self.len) {
                        Some(s) => {
                            *s = data;
                            self.len += 1;
                        }
                        None => self.overfull = true,
                    }
                }
                return None;
            }
            let cobs = self.cobs.feed(DELIMITER);
            let len = std::mem::take(&mut self.len);
            let overfull = std::mem::take(&mut self.overfull);
            let body = &self.buf[..len];
            let mut slot = None;
            let checked = match cobs {
                Ok(DecodeResult::NoData) => return None,
                _ if overfull => Err(FrameError::DecodeOverfull { capacity: N }),
                Ok(DecodeResult::DataComplete) => decode_body(body, &mut slot),
                _ => Err(FrameError::DecodeCobs { decoded_len: len }),
            };
            if let Err(error) = checked {
                count_error(&mut self.counters, error);
                if !recover_run_in(body, &mut slot) {
                    return Some(Err(error));
                }
            }
            self.counters.frames_ok = self.counters.frames_ok.saturating_add(1);
            slot.map(Ok)
        }
    }

    /// Pseudo-random streams of good, damaged (flipped, dropped or inserted bytes, lost
    /// delimiters), `0xFF`-heavy and junk frames, fed in chunks of every size from 1 to 97:
    /// every outcome and the counters equal the reference's, at two capacities.
    fn equals_reference<const N: usize>(cases: u32) {
        let mut seed = 11u32;
        let mut next = move || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            seed >> 8
        };
        for case in 0..cases {
            let mut stream = Vec::new();
            for _ in 0..next() % 6 {
                let mut f = match next() % 4 {
                    0 => frame(&HostBound::Ack(next())),
                    1 => {
                        let n = (next() % 600) as usize;
                        (0..n)
                            .map(|_| {
                                if next() % 3 == 0 {
                                    0xFF
                                } else {
                                    1 + (next() % 255) as u8
                                }
                            })
                            .collect()
                    }
                    2 => (0..next() % 40).map(|_| (next() % 4) as u8).collect(),
                    _ => {
                        let mut f = frame(&HostBound::Nack {
                            seq: next(),
                            reason: crate::messages::NackReason::NonFinite,
                        });
                        f.pop();
                        f
                    }
                };
                match next() % 5 {
                    0 if !f.is_empty() => {
                        let i = (next() as usize) % f.len();
                        f[i] ^= 1u8 << (next() % 8);
                    }
                    1 if !f.is_empty() => {
                        let i = (next() as usize) % f.len();
                        f.remove(i);
                    }
                    2 => f.insert(0, (next() % 256) as u8),
                    _ => {}
                }
                if next() % 4 == 0 {
                    f.push(0);
                }
                stream.extend(f);
            }
            stream.push(0);
            let mut reference = Reference::<N>::new();
            let want: Vec<_> = stream.iter().filter_map(|&b| reference.push(b)).collect();
            let mut d = Decoder::<HostBound, N>::new();
            let chunk = 1 + (case % 97) as usize;
            let mut got = Vec::new();
            for part in stream.chunks(chunk) {
                got.extend(d.feed(part));
            }
            assert_eq!(got, want, "case {case}: {stream:?}");
            assert_eq!(d.counters(), reference.counters, "case {case}");
            assert!(!d.is_mid_frame());
        }
    }

    #[test]
    fn chunked_decoding_equals_the_per_byte_reference() {
        equals_reference::<HOST_BOUND_DECODE_CAPACITY>(4000);
        equals_reference::<12>(4000);
    }

    #[test]
    fn zero_capacity_decoder_only_overflows() {
        let mut d = Decoder::<HostBound, 0>::new();
        let got: Vec<_> = d.feed(&frame(&HostBound::Ack(1))).collect();
        assert_eq!(got, [Err(FrameError::DecodeOverfull { capacity: 0 })]);
    }

    #[test]
    fn mid_frame_and_reset() {
        let mut d = HostDecoder::new();
        let f = frame(&HostBound::Ack(3));
        assert!(d.feed(&f[..3]).next().is_none());
        assert!(d.is_mid_frame());
        d.reset();
        assert!(!d.is_mid_frame());
        // The tail of the dropped frame is one bad frame; the next frame is clean.
        let got: Vec<_> = d.feed(&[&f[3..], &f[..]].concat()).collect();
        assert_eq!(got.len(), 2);
        assert!(got[0].is_err());
        assert_eq!(got[1], Ok(HostBound::Ack(3)));
    }
}
