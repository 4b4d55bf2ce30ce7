//! The loop both STM32 images run; a chip module supplies clocks, pins, the PWM timer, the
//! link USART and the watchdog through [`Board`].
//!
//! # Design
//! - **Loop.** Frame-driven, as on mps2-an386: bytes from the host go to
//!   [`FirmwareLink::on_bytes`], which runs one autopilot step per sensor frame (the sensor
//!   frame is the tick, docs/design.md, Lock-step) and writes the replies to the USART. Every
//!   pass also calls [`FirmwareLink::tick`] with SysTick board milliseconds (the stale-frame
//!   watchdog: frames stopping put the vehicle into failsafe in board time), runs one slice
//!   of a pending gain synthesis ([`FirmwareLink::background`]) when no byte waits, writes the
//!   autopilot's last command to the PWM outputs, feeds the IWDG and, with no byte waiting,
//!   sleeps (`wfi`) until the next interrupt (a received byte, or SysTick within 1 ms).
//! - **Outputs.** [`firmware::pwm`] maps the command to pulses (its docs give the calibration)
//!   and writes them through `SetDutyCycle`. Each chip's timer runs at the 20 ms servo frame
//!   with preloaded compare registers: a new duty takes effect at the next frame, never
//!   mid-pulse.
//! - **Safe outputs.** Neutral (1500 µs) from before the autopilot is built (gain synthesis
//!   runs at start-up); neutral after Shutdown; neutral on a panic ([`Board::safe_outputs`]
//!   writes the timer's compare registers directly, then the core waits for the IWDG to reset
//!   it, and boot sets neutral again). Before the clock and the timer are set up (a few ms
//!   after reset) and while the IWDG reset is in progress the pins float: no pulses, which a
//!   servo answers by holding or going limp and a common ESC by stopping (fit pull-downs on
//!   the signal lines so "no signal" is unambiguous).
//! - **Requests.** Verified with the link key embedded at build time in a session drawn from
//!   the chip's RNG once the autopilot is built ([`crate::session`]: what happens when the RNG
//!   fails, and on the emulated board that has none).
//! - **Hardware watchdog.** IWDG, [`WATCHDOG_MS`], started once the autopilot is built and
//!   fed every loop pass; it runs from the ~32 kHz LSI, whose spread makes the timeout
//!   approximate. Frozen while a debugger halts the core.

use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::exception;
use embedded_hal::pwm::SetDutyCycle;
use embedded_io::{Read, ReadReady};
use firmware::link::FirmwareLink;
use firmware::model::{ActuationParams, DampingParams, MassParams, VehicleParams};
use firmware::pwm::{PwmCalibration, ServoOutputs};
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};

use crate::session::{self, Draw};
use crate::usart::{HostLink, UsartRegs};

include!(concat!(env!("OUT_DIR"), "/vehicle.rs"));

/// Host link baud rate (8N1). host-sim: `--link serial:PATH --baud 115200`.
pub const BAUD: u32 = 115_200;
/// Independent-watchdog timeout, ms: well above one loop pass, which is at most one autopilot
/// step or one gain synthesis after a parameter upload (not yet measured on hardware).
pub const WATCHDOG_MS: u32 = 1000;
/// Output calibration: standard 1000-2000 µs servos and ESC, full travel at the vehicle's
/// deflection and RPM limits ([`firmware::pwm`]).
pub const CALIBRATION: PwmCalibration = PwmCalibration::standard(&HUGIN_1000.actuation);

/// What a chip gives the shared loop.
pub trait Board: Sized {
    /// Dive-rudder servo channel.
    type Dive: SetDutyCycle;
    /// Steering-rudder servo channel.
    type Steering: SetDutyCycle;
    /// Thruster ESC channel.
    type Thruster: SetDutyCycle;
    /// The link USART's data registers.
    type Usart: UsartRegs;

    /// Sets up the clock tree, the PWM timer (channels enabled at duty 0: no pulses yet) and
    /// the link USART at [`BAUD`] with its receive interrupt unmasked. `None` if the device
    /// peripherals were already taken or the USART refused the configuration.
    fn init() -> Option<Parts<Self>>;
    /// Starts the IWDG at [`WATCHDOG_MS`].
    fn start_watchdog(&mut self);
    /// Reloads the IWDG.
    fn feed_watchdog(&mut self);
    /// Draws from the RNG (enabled and clocked by [`Board::init`]) through
    /// [`session::draw`], or [`Draw::Missing`] if the RNG's enable bit does not read back.
    fn draw_random(&mut self) -> Draw;
    /// Writes the neutral pulse straight into the timer's compare registers, for paths that no
    /// longer own the outputs (panic).
    fn safe_outputs();
}

/// What [`Board::init`] hands over.
pub struct Parts<B: Board> {
    /// Dive-rudder channel.
    pub dive: B::Dive,
    /// Steering-rudder channel.
    pub steering: B::Steering,
    /// Thruster channel.
    pub thruster: B::Thruster,
    /// Core clock (SysTick's source), Hz.
    pub hclk_hz: u32,
    /// The chip's remaining state (the watchdog).
    pub board: B,
}

/// Milliseconds since boot, counted by the SysTick handler (wraps after 49 days).
static BOARD_MS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    BOARD_MS.fetch_add(1, Ordering::Relaxed);
}

fn now_ms() -> u32 {
    BOARD_MS.load(Ordering::Relaxed)
}

/// Boots the board and runs the autopilot loop (module docs); never returns.
pub fn run<B: Board>() -> ! {
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        halt::<B>()
    };
    let Some(parts) = B::init() else { halt::<B>() };
    let mut board = parts.board;
    let hclk_hz = parts.hclk_hz;
    // Outputs first: neutral before anything slow (gain synthesis) runs.
    let mut outputs =
        match ServoOutputs::new(parts.dive, parts.steering, parts.thruster, CALIBRATION) {
            // A channel write error leaves that output without pulses; the loop rewrites
            // every pass.
            Ok((outputs, _)) => outputs,
            Err(_) => halt::<B>(),
        };

    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload((hclk_hz / 1000).saturating_sub(1));
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();

    let mut port = HostLink::<B::Usart>::new();
    let autopilot = match Autopilot::new(HUGIN_1000, AutopilotConfig::default(), DEFAULT_TUNING) {
        Ok(a) => a,
        // build.rs validates the same vehicle on the host, so this is not reached.
        Err(_) => halt::<B>(),
    };
    let mut link = FirmwareLink::new(autopilot);
    // After the gain synthesis, so that the emulated board's fallback session includes its
    // time. Without a session the autopilot keeps no key: it refuses every request, is never
    // armed, and the outputs stay neutral (crate::session).
    if let Some((key, session)) = session::boot_key(board.draw_random(), now_ms, hclk_hz) {
        // In place: the autopilot is kilobytes, and a by-value move would copy it on this frame.
        link.autopilot.set_link_key(key, session);
    }
    board.start_watchdog();

    let mut rx = [0u8; 64];
    loop {
        // A reply that did not fit its frame drops that reply; the host's sequence matching
        // and the stale-frame watchdog cover it (the USART itself cannot fail).
        let Ok(ready) = port.read_ready();
        if ready {
            let Ok(n) = port.read(&mut rx);
            let _ = link.on_bytes(rx.get(..n).unwrap_or(&[]), &mut port);
        } else {
            // Between frames: one slice of a pending gain synthesis (no step is delayed by
            // more than one slice; docs/design.md, Parameter uploads).
            let _ = link.background();
        }
        let _ = link.tick(now_ms(), &mut port);
        // A failed channel write leaves that channel at its last duty until the next pass.
        let _ = if link.autopilot.shutdown_requested() {
            outputs.set_neutral()
        } else {
            outputs.apply(link.autopilot.last_command()).map(|_| ())
        };
        board.feed_watchdog();
        // Sleep only with nothing left to read: a byte arriving after this check is taken by
        // the interrupt before `wfi`, which then waits for the next one (or SysTick, <= 1 ms).
        let Ok(ready) = port.read_ready();
        if !ready {
            cortex_m::asm::wfi();
        }
    }
}

/// Sets safe outputs and stops: without a running IWDG the core sleeps for good; with one, it
/// resets the chip within [`WATCHDOG_MS`].
pub fn halt<B: Board>() -> ! {
    cortex_m::interrupt::disable();
    B::safe_outputs();
    loop {
        cortex_m::asm::wfi();
    }
}
