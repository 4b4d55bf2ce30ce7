//! Link-time proof that the autopilot (start-up, every request, the loop) and its wire path
//! cannot panic.
//!
//! # Design
//! The panic handler calls `autopilot_must_not_panic`, which is declared here and defined
//! nowhere. After fat LTO at full optimisation the handler is linked in only if a panic path in
//! the checked functions survived optimisation, and then the link fails with
//! `undefined symbol: autopilot_must_not_panic`. A clean link is the proof.
//!
//! The checked functions are kept alive by passing their addresses through
//! [`core::hint::black_box`] in `main`, so they are compiled for arbitrary arguments: nothing is
//! constant-folded from a call site. No autopilot is constructed.
//!
//! Checked: [`Autopilot::new`] (vehicle and tuning validation, gain synthesis),
//! [`Autopilot::handle`] for any message (sensor frames, signed mission uploads and pages,
//! parameter uploads with their synthesis, commands, heartbeats; the HMAC verification of each),
//! keying an autopilot ([`Autopilot::with_link_key`]), [`Autopilot::step`],
//! [`Autopilot::board_tick`], the whole link ([`FirmwareLink::on_bytes`],
//! [`FirmwareLink::tick`] and [`FirmwareLink::background`], one slice of a pending synthesis), the sensor path on the wire (the decoder for any byte stream,
//! `step`, the encoder, a byte sink), and framing any vehicle-to-host message. Synthesis can be
//! checked because it uses no nalgebra decomposition: `firmware::gains::linalg::solve` is a
//! fixed-size elimination with checked pivots.
//!
//! The check is a proof about the source, so it builds at `opt-level = 3`, where LLVM inlines
//! enough to discharge every bounds check on these paths; a branch that LLVM proved dead there
//! is dead at any optimisation level. At `opt-level = "s"` (the board image) some bounds checks
//! that `opt-level = 3` proves dead stay in the code (postcard's varint encoder). When the link
//! fails, `locate-panics.sh` names each surviving panic and its inlined call stack.
//!
//! This binary is never run. Build it with `cargo nopanic` from the repository root. With
//! `--features deliberate-panic` the link must fail, which shows that the check can fail; with
//! `--features locate-panics` it links whatever panics, for `locate-panics.sh`.
#![no_std]
#![no_main]
#![warn(missing_docs)]

use core::hint::black_box;
use core::panic::PanicInfo;

use cortex_m_rt::entry;
use embedded_io::{ErrorKind, Write};
use firmware::link::{FirmwareLink, LinkError};
use firmware::Autopilot;
use protocol::{
    encode_host_bound, ActuatorCommand, FrameError, HostBound, SensorFrame, VehicleBound,
    VehicleDecoder, MAX_HOST_BOUND_FRAME,
};

#[cfg(not(feature = "locate-panics"))]
extern "C" {
    /// Never defined: a reference to it that survives to the link is a reachable panic.
    fn autopilot_must_not_panic() -> !;
}

#[cfg(not(feature = "locate-panics"))]
#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    // SAFETY: never executed: a binary that references this symbol does not link.
    unsafe { autopilot_must_not_panic() }
}

/// With `locate-panics` the binary links whatever panics; the surviving panic paths are then
/// the calls into `core::panicking` and `rust_begin_unwind` in the disassembly.
#[cfg(feature = "locate-panics")]
#[panic_handler]
#[inline(never)]
fn panic(_info: &PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

/// Capacity of [`FrameSink`] in bytes: two host-bound frames, the most one request produces.
pub const SINK_CAPACITY: usize = 2 * MAX_HOST_BOUND_FRAME;

/// A fixed-capacity byte sink standing in for a UART transmit buffer.
///
/// Like a blocking UART, `write` takes at least one byte of a non-empty buffer or fails; it
/// never returns `Ok(0)` for a non-empty buffer, which `embedded_io::Write::write_all` turns
/// into a panic. A board's UART writer must keep that contract too.
#[derive(Debug)]
pub struct FrameSink {
    buf: [u8; SINK_CAPACITY],
    len: usize,
}

impl embedded_io::ErrorType for FrameSink {
    type Error = ErrorKind;
}

impl Write for FrameSink {
    fn write(&mut self, bytes: &[u8]) -> Result<usize, ErrorKind> {
        if bytes.is_empty() {
            return Ok(0);
        }
        let free = self.buf.get_mut(self.len..).unwrap_or_default();
        let n = free.len().min(bytes.len());
        if n == 0 {
            return Err(ErrorKind::OutOfMemory);
        }
        for (d, s) in free.iter_mut().zip(bytes) {
            *d = *s;
        }
        self.len = self.len.saturating_add(n);
        Ok(n)
    }

    fn flush(&mut self) -> Result<(), ErrorKind> {
        Ok(())
    }
}

/// Checked: the fixed-rate loop body.
#[no_mangle]
pub fn check_step(ap: &mut Autopilot, frame: &SensorFrame) -> ActuatorCommand {
    ap.step(frame)
}

/// Checked: the board-time watchdog.
#[no_mangle]
pub fn check_board_tick(ap: &mut Autopilot, now_ms: u32) -> Option<ActuatorCommand> {
    ap.board_tick(now_ms)
}

/// Checked: the link's watchdog tick, which frames the failsafe command.
#[no_mangle]
pub fn check_link_tick(
    link: &mut FirmwareLink,
    now_ms: u32,
    out: &mut FrameSink,
) -> Result<bool, LinkError<ErrorKind>> {
    link.tick(now_ms, out)
}

/// Checked: the sensor path on the wire, decode, step and encode, without the request handler.
///
/// Returns the number of replies written to `out`.
#[no_mangle]
pub fn check_sensor_path(
    decoder: &mut VehicleDecoder,
    ap: &mut Autopilot,
    bytes: &[u8],
    tx: &mut [u8; MAX_HOST_BOUND_FRAME],
    out: &mut FrameSink,
) -> Result<usize, LinkError<ErrorKind>> {
    let mut sent = 0usize;
    let mut slot = None;
    let mut rest = bytes;
    // `feed_into`, as `FirmwareLink::on_bytes` decodes.
    while !rest.is_empty() {
        let (consumed, decoded) = decoder.feed_into(rest, &mut slot);
        rest = rest.get(consumed..).unwrap_or(&[]);
        if consumed == 0 {
            break;
        }
        if let Some(Ok(VehicleBound::Sensor(frame))) = decoded {
            let cmd = ap.step(frame);
            for reply in [
                HostBound::Actuator(cmd),
                HostBound::Telemetry(*ap.telemetry()),
            ] {
                let bytes = encode_host_bound(&reply, tx).map_err(LinkError::Encode)?;
                out.write_all(bytes).map_err(LinkError::Write)?;
                sent = sent.saturating_add(1);
            }
        }
    }
    Ok(sent)
}

/// Checked: framing any vehicle-to-host message (acks, nacks, heartbeats included).
#[no_mangle]
pub fn check_encode<'b>(msg: &HostBound, tx: &'b mut [u8]) -> Result<&'b [u8], FrameError> {
    encode_host_bound(msg, tx)
}

/// Checked: the whole request handler, every message kind (parameter uploads included).
#[no_mangle]
pub fn check_handle(ap: &mut Autopilot, msg: &VehicleBound) -> firmware::Replies {
    ap.handle(msg)
}

/// Checked: the whole link, bytes in, replies framed out.
#[no_mangle]
pub fn check_on_bytes(
    link: &mut FirmwareLink,
    bytes: &[u8],
    out: &mut FrameSink,
) -> Result<usize, LinkError<ErrorKind>> {
    link.on_bytes(bytes, out)
}

/// Checked: one slice of a pending gain synthesis (run between steps by a board's loop).
#[no_mangle]
pub fn check_synthesis_slice(link: &mut FirmwareLink) -> firmware::autopilot::GainsProgress {
    link.background()
}

/// Checked: start-up, with gain synthesis.
#[no_mangle]
pub fn check_new(
    params: firmware::model::VehicleParams,
    cfg: firmware::AutopilotConfig,
    tuning: protocol::ControllerTuning,
) -> Result<Autopilot, firmware::AutopilotError> {
    Autopilot::new(params, cfg, tuning)
}

/// Checked: keying the autopilot at boot (the HMAC key schedule) and one request's
/// verification on its own (also reached through [`check_handle`] for a keyed autopilot).
#[no_mangle]
pub fn check_link_key(
    ap: Autopilot,
    id: u8,
    key: &[u8; protocol::auth::KEY_LEN],
    session: u32,
    signed: &protocol::SignedRequest,
) -> (Autopilot, bool) {
    let key = protocol::auth::LinkKey::new(id, key);
    let ok = key.verify(&signed.request, &signed.auth);
    (ap.with_link_key(key, session), ok)
}

/// Checked with `deliberate-panic` only: indexes an array with a value from the input, so the
/// bounds-check panic survives and the link must fail.
#[cfg(feature = "deliberate-panic")]
#[no_mangle]
pub fn check_deliberate_panic(frame: &SensorFrame) -> f32 {
    frame.position_ned_m[frame.seq as usize]
}

#[entry]
fn main() -> ! {
    black_box(check_step as fn(_, _) -> _);
    black_box(check_board_tick as fn(_, _) -> _);
    black_box(check_link_tick as fn(_, _, _) -> _);
    black_box(check_sensor_path as fn(_, _, _, _, _) -> _);
    black_box(check_encode as fn(_, _) -> _);
    black_box(check_handle as fn(_, _) -> _);
    black_box(check_on_bytes as fn(_, _, _) -> _);
    black_box(check_new as fn(_, _, _) -> _);
    black_box(check_synthesis_slice as fn(_) -> _);
    black_box(check_link_key as fn(_, _, _, _, _) -> _);
    #[cfg(feature = "deliberate-panic")]
    black_box(check_deliberate_panic as fn(_) -> _);
    loop {
        core::hint::spin_loop();
    }
}
