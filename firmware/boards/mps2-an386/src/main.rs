//! The autopilot firmware on QEMU's Arm MPS2+ AN386 board (Cortex-M4F, `qemu-system-arm -M
//! mps2-an386`), flying host-sim's HUGIN over UART0 in lock-step.
//!
//! # Design
//! - **Loop.** A polling main loop: bytes waiting on UART0 go to [`FirmwareLink::on_bytes`],
//!   which runs one autopilot step per sensor frame and writes the replies back to the UART.
//!   The sensor frame is the tick (docs/design.md, Lock-step); the board itself has no loop timer.
//! - **Board time.** SysTick interrupts at 1 kHz from the 25 MHz system clock and counts
//!   milliseconds; every loop pass calls [`FirmwareLink::tick`], so the stale-frame watchdog
//!   fires in board time when frames stop (a stalled link puts the vehicle into failsafe).
//!   Without `-icount` QEMU's virtual clock is the host's monotonic clock, so board time is
//!   wall time.
//! - **Vehicle.** The same HUGIN parameters as host-sim, generated at build time from
//!   `vehicles/hugin-1000.toml` (build.rs), with the default configuration and
//!   tuning: what `host_sim::runner::in_process_link` builds for a 10 Hz scenario.
//! - **Exit.** Semihosting `SYS_EXIT`: success 100 ms of board time after a Shutdown command
//!   (so the command's ack leaves the UART and the host reads it before QEMU closes the pty),
//!   failure on a panic or when the autopilot cannot be built. Log lines go to QEMU's
//!   semihosting console (its stderr), not to the link, and are built without `core::fmt`
//!   ([`log`]), which keeps 11-13 KiB of formatting code out of the image (budget.toml).
//! - **Reception.** The loop gathers UART bytes up to a frame delimiter (or a full
//!   [`RX_CHUNK`]) and hands them to the link in one call, as a DMA or character-match
//!   interrupt would; a sensor frame is then one `on_bytes` call, which is what is timed.
//! - **Stack and step cost.** `main` holds only the [`FirmwareLink`]; it is built in [`boot`]
//!   and the loop runs in [`run`], two frames never live together (inlined into `main`, the
//!   construction's temporaries and the loop's shared one 12.9 KB frame). The stack is painted
//!   at boot and scanned on Shutdown
//!   ([`stack`]); each sensor frame's `on_bytes` call is timed on TIMER0 ([`step_cost`]). On
//!   Shutdown the console gets `stack_peak_bytes=N`, `step_instructions_mean=N
//!   step_instructions_max=N steps=N` and `upload_steps=N upload_step_instructions_max=N`
//!   (tracking steps taken while an upload's gains were pending), which `cargo budget` checks
//!   against budget.toml (the instruction figures hold under QEMU `-icount shift=0` only).
//! - **Parameter uploads.** While no byte is waiting, the loop runs one slice of a pending
//!   gain synthesis ([`FirmwareLink::background`]), so an upload in flight never makes a step
//!   late by more than one slice.
//! - **Authentication.** Requests are verified with the link key embedded at build time
//!   (`AUV_KEY_FILE`, or `--features dev-key`; `cargo board` builds the latter) in a session
//!   drawn at boot; [`auth_cost`] says what the session is on this board and measures the
//!   verification.
//! - **defmt** (feature `defmt`, not in the default image): mode changes, failsafe reasons
//!   and link counters as defmt frames on the semihosting stdout (`events`); the text lines
//!   move to the semihosting stderr, so host-sim's pty link still sees its ready line.
#![no_std]
#![no_main]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod auth_cost;
#[cfg(feature = "defmt")]
mod events;
mod log;
mod stack;
mod step_cost;
mod uart;

// The defmt global logger: frames go to the semihosting stdout.
#[cfg(feature = "defmt")]
use defmt_semihosting as _;

use core::panic::PanicInfo;
use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::debug;
use firmware::link::FirmwareLink;
use firmware::model::{ActuationParams, DampingParams, MassParams, VehicleParams};
use firmware::{AutopilotConfig, DEFAULT_TUNING};
use protocol::framing::DELIMITER;
use protocol::Mode;

use crate::log::Line;
use crate::step_cost::{StepClock, StepStats};
use crate::uart::{CmsdkUart, UART0_BASE};

include!(concat!(env!("OUT_DIR"), "/vehicle.rs"));

/// System (and APB) clock of the MPS2+ AN386 as QEMU models it, Hz.
pub const SYSCLK_HZ: u32 = 25_000_000;
/// UART0 baud rate (QEMU does not pace the UART; this only sets a valid BAUDDIV).
pub const BAUD: u32 = 115_200;
/// Board time after a Shutdown command before the exit, ms (module docs).
pub const SHUTDOWN_DRAIN_MS: u32 = 100;
/// Line printed on the semihosting console once the autopilot is built and UART0 listens;
/// host-sim's pty link waits for it before talking.
pub const READY_LINE: &str = "mps2-an386: ready";
/// Receive chunk: a whole sensor frame always fits, so it reaches the link in one call.
pub const RX_CHUNK: usize = protocol::MAX_SENSOR_FRAME;

/// Milliseconds since boot, counted by the SysTick handler (wraps after 49 days).
static BOARD_MS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    BOARD_MS.fetch_add(1, Ordering::Relaxed);
}

fn now_ms() -> u32 {
    BOARD_MS.load(Ordering::Relaxed)
}

#[cfg(feature = "defmt")]
defmt::timestamp!("{=u32:ms}", now_ms());

#[entry]
fn main() -> ! {
    // First, before anything else uses the stack below main's frame (SysTick is not running
    // yet): paint it, so Shutdown can report the high-water mark.
    stack::paint();
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        fail("core peripherals already taken")
    };
    // SAFETY: TIMER0 is used by the step cost measurement only.
    let clock = unsafe { StepClock::start() };
    // Before SysTick runs, so no interrupt lands in the calibration loop.
    let calibration_ticks = step_cost::calibrate(&clock);
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(SYSCLK_HZ / 1000 - 1);
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();

    // SAFETY: UART0 is used by this loop only.
    let mut uart = unsafe { CmsdkUart::new(UART0_BASE, SYSCLK_HZ, BAUD) };
    // Built in its own frame, returned into this one and used in place (`as_mut`, no move):
    // the construction's temporaries are gone before the loop runs (module docs, Stack).
    let mut built = boot();
    let Some(link) = built.as_mut() else {
        // No `{:?}` of the error: its Debug form pulls float formatting into the image
        // (crate::log); build.rs validates the same vehicle on the host, so this is not reached.
        fail("autopilot rejected the vehicle or tuning")
    };
    key(link, &clock);
    Line::new()
        .str(step_cost::CALIBRATION_PREFIX)
        .num(step_cost::CALIBRATION_INSTRUCTIONS)
        .str(" ticks=")
        .num(calibration_ticks)
        .print();
    Line::new()
        .str(READY_LINE)
        .str(" (boot took ")
        .num(now_ms())
        .str(" ms)")
        .print();
    run(link, &mut uart, &clock)
}

/// The autopilot behind its link, or `None` if the vehicle or tuning is rejected. Not
/// inlined, so that `Autopilot::new`'s temporaries (model, gain synthesis) live in this frame
/// only while it runs, not in `main`'s for the whole run.
#[inline(never)]
fn boot() -> Option<FirmwareLink> {
    FirmwareLink::build(HUGIN_1000, AutopilotConfig::default(), DEFAULT_TUNING).ok()
}

/// Keys the autopilot: requests are verified with the key embedded at build time, in this
/// boot's session, whose verification cost is measured first ([`auth_cost::report`]). Not
/// inlined, like [`boot`]: the key, the session and the `Verifier` built from them are
/// temporaries of this frame, not of `main`'s for the whole run.
#[inline(never)]
fn key(link: &mut FirmwareLink, clock: &StepClock) {
    let key = auth_cost::link_key();
    let session = auth_cost::boot_session();
    auth_cost::report(clock, &key, session);
    // In place: the autopilot is kilobytes, and a by-value move would copy it on this frame.
    link.autopilot.set_link_key(key, session);
}

/// The polling loop (module docs); ends the emulation after a Shutdown command. Not inlined,
/// like [`boot`]: its frame and `boot`'s are never live together.
#[inline(never)]
fn run(link: &mut FirmwareLink, uart: &mut CmsdkUart, clock: &StepClock) -> ! {
    #[cfg(feature = "defmt")]
    let mut events = events::Events::new(link, now_ms());

    let mut rx = [0u8; RX_CHUNK];
    let mut rx_len = 0usize;
    // Sensor steps that ended in Tracking (the full control path), and the others; tracking
    // steps that began with an upload's gains pending (swap included) are kept apart, for
    // `cargo budget`'s upload figure.
    let mut tracking = StepStats::default();
    let mut other = StepStats::default();
    let mut upload = StepStats::default();
    let mut encode_errors = 0u32;
    let mut shutdown_at: Option<u32> = None;
    loop {
        let now = now_ms();
        let byte = uart.try_read_byte();
        if byte.is_none() {
            // Between frames: one slice of a pending gain synthesis (no step is delayed by
            // more than one slice; docs/design.md, Parameter uploads).
            let _ = link.background();
        }
        if let Some(b) = byte {
            if let Some(slot) = rx.get_mut(rx_len) {
                *slot = b;
                rx_len += 1;
            }
            if b == DELIMITER || rx_len >= RX_CHUNK {
                let steps = link.steps();
                let pending = link.autopilot.gains_pending();
                let t0 = clock.now();
                // The UART's error type is Infallible: only a frame-encoding error (a protocol
                // sizing bug that drops one reply) can come back, and it is counted.
                let sent = link.on_bytes(rx.get(..rx_len).unwrap_or(&[]), uart);
                let ticks = clock.since(t0);
                rx_len = 0;
                if sent.is_err() {
                    encode_errors = encode_errors.saturating_add(1);
                }
                if link.steps() != steps {
                    if link.autopilot.mode() == Mode::Tracking {
                        if pending {
                            upload.record(ticks);
                        } else {
                            tracking.record(ticks);
                        }
                    } else {
                        other.record(ticks);
                    }
                }
            }
        }
        if link.tick(now, uart).is_err() {
            encode_errors = encode_errors.saturating_add(1);
        }
        #[cfg(feature = "defmt")]
        events.poll(link, now);
        if link.autopilot.shutdown_requested() {
            let at = *shutdown_at.get_or_insert(now);
            if now.wrapping_sub(at) >= SHUTDOWN_DRAIN_MS {
                // Scanned before the log lines below use any stack, so the figure is the
                // run's: boot, parameter upload (gain synthesis), mission, every step.
                let peak = stack::peak_bytes();
                #[cfg(feature = "defmt")]
                events.shutdown(link, encode_errors, peak);
                let c = link.counters();
                Line::new()
                    .str("mps2-an386: shutdown at ")
                    .num(now)
                    .str(" ms; frames ok ")
                    .num(c.frames_ok)
                    .str(", crc ")
                    .num(c.crc_errors)
                    .str(", cobs ")
                    .num(c.cobs_errors)
                    .str(", decode ")
                    .num(c.decode_errors)
                    .str(", overflow ")
                    .num(c.overflow_errors)
                    .str("; encode errors ")
                    .num(encode_errors)
                    .print();
                let line = Line::new().str(stack::PEAK_PREFIX);
                match peak {
                    Some(n) => line.num(u32::try_from(n).unwrap_or(u32::MAX)).print(),
                    None => line
                        .num(stack::PAINT_BYTES as u32)
                        .str(" (the painted window overflowed: at least this much)")
                        .print(),
                }
                Line::new()
                    .str(step_cost::MEAN_PREFIX)
                    .num(tracking.mean_instructions())
                    .str(" step_instructions_max=")
                    .num(tracking.max_instructions())
                    .str(" steps=")
                    .num(tracking.steps)
                    .print();
                Line::new()
                    .str("other_steps=")
                    .num(other.steps)
                    .str(" other_step_instructions_mean=")
                    .num(other.mean_instructions())
                    .str(" other_step_instructions_max=")
                    .num(other.max_instructions())
                    .print();
                Line::new()
                    .str(step_cost::UPLOAD_PREFIX)
                    .num(upload.steps)
                    .str(" upload_step_instructions_max=")
                    .num(upload.max_instructions())
                    .print();
                debug::exit(debug::EXIT_SUCCESS);
            }
        }
    }
}

/// Logs `why` and ends the emulation with a failure status.
fn fail(why: &str) -> ! {
    Line::new().str("mps2-an386: ").str(why).print();
    debug::exit(debug::EXIT_FAILURE);
    // Only reached on hardware without a debugger attached.
    loop {
        cortex_m::asm::bkpt();
    }
}

#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    // No message: formatting `PanicInfo` pulls core::fmt into the image (crate::log). The
    // exit status says it failed; a debugger shows where.
    Line::new().str("mps2-an386: panic").print();
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}
