//! The autopilot firmware on an STM32F405RG board: host link on USART2, dive-rudder and
//! steering-rudder servos and the thruster ESC on TIM3's 50 Hz servo PWM.
//!
//! # Design
//! - **Chip.** STM32F405RG (Cortex-M4F, 168 MHz, 1 MiB flash, 128 KiB SRAM + 64 KiB CCM):
//!   the chip of QEMU's `netduinoplus2` and of many F4 flight controllers, same core and
//!   peripheral blocks as Pixhawk's STM32F427 (a port is the HAL feature, `memory.x` and
//!   pins).
//! - **Clocks.** [`HSE_HZ`] crystal → PLL → 168 MHz SYSCLK/HCLK, APB1 42 MHz (timers
//!   84 MHz), APB2 84 MHz. The crystal is a board assumption: set [`HSE_HZ`] to yours.
//! - **Loop.** Frame-driven, as on mps2-an386: bytes from the host go to
//!   [`FirmwareLink::on_bytes`], which runs one autopilot step per sensor frame (the sensor
//!   frame is the tick, docs/design.md, Lock-step) and writes the replies to USART2. Every pass
//!   also calls [`FirmwareLink::tick`] with SysTick board milliseconds (the stale-frame watchdog:
//!   frames stopping put the vehicle into failsafe in board time), writes the autopilot's last
//!   command to the PWM outputs, feeds the IWDG and, with no byte waiting, sleeps (`wfi`)
//!   until the next interrupt (a received byte, or SysTick within 1 ms).
//! - **Outputs.** [`firmware::pwm`] maps the command to pulses (its docs give the
//!   calibration) and writes them through `SetDutyCycle`; TIM3 counts at 1 MHz with a
//!   20 000-count period, so the duty is the pulse in µs. The compare registers are
//!   preloaded: a new duty takes effect at the next 20 ms PWM frame, never mid-pulse.
//! - **Safe outputs.** Neutral (1500 µs) from before the autopilot is built (gain synthesis
//!   runs at start-up); neutral after Shutdown; neutral on a panic ([`safe_outputs`] writes
//!   TIM3's compare registers directly, then the core waits for the IWDG to reset it, and
//!   boot sets neutral again). Before the clock and TIM3 are set up (a few ms after reset)
//!   and while the IWDG reset is in progress the pins float: no pulses, which a servo answers
//!   by holding or going limp and a common ESC by stopping (fit pull-downs on the signal lines
//!   so "no signal" is unambiguous).
//! - **Hardware watchdog.** IWDG, [`WATCHDOG_MS`], started once the autopilot is built and
//!   fed every loop pass; it runs from the ~32 kHz LSI, whose spread (17-47 kHz, datasheet)
//!   makes the timeout approximate. Frozen while a debugger halts the core.
#![no_std]
#![no_main]
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

mod serial;

use core::panic::PanicInfo;
use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use embedded_io::{Read, ReadReady};
use firmware::link::FirmwareLink;
use firmware::model::{ActuationParams, DampingParams, MassParams, VehicleParams};
use firmware::pwm::{self, PwmCalibration, ServoOutputs, SERVO_PERIOD_US};
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use stm32f4xx_hal::pac;
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::Config as RccConfig;
use stm32f4xx_hal::serial::Config as SerialConfig;
use stm32f4xx_hal::watchdog::IndependentWatchdog;

use crate::serial::HostLink;

include!(concat!(env!("OUT_DIR"), "/vehicle.rs"));
// LINK_KEY_ID and LINK_KEY: the key of AUV_KEY_FILE (or `dev-key`), from build.rs.
include!(concat!(env!("OUT_DIR"), "/link_key.rs"));

/// External crystal, Hz. Board assumption: 8 MHz (the STM32F4 Discovery's and many F405
/// flight controllers'); set it to your board's crystal.
pub const HSE_HZ: u32 = 8_000_000;
/// System and AHB clock, Hz (the F405's maximum).
pub const SYSCLK_HZ: u32 = 168_000_000;
/// Host link baud rate (USART2, 8N1). host-sim: `--link serial:PATH --baud 115200`.
pub const BAUD: u32 = 115_200;
/// Independent-watchdog timeout, ms: well above one loop pass, which is at most one autopilot
/// step or one gain synthesis after a parameter upload (not yet measured on hardware).
pub const WATCHDOG_MS: u32 = 1000;
/// Output calibration: standard 1000-2000 µs servos and ESC, full travel at the vehicle's
/// deflection and RPM limits ([`firmware::pwm`]).
pub const CALIBRATION: PwmCalibration = PwmCalibration::standard(&HUGIN_1000.actuation);

/// Milliseconds since boot, counted by the SysTick handler (wraps after 49 days).
static BOARD_MS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    BOARD_MS.fetch_add(1, Ordering::Relaxed);
}

fn now_ms() -> u32 {
    BOARD_MS.load(Ordering::Relaxed)
}

#[entry]
fn main() -> ! {
    let (Some(dp), Some(mut cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        halt()
    };
    let mut rcc = dp.RCC.freeze(
        RccConfig::hse(HSE_HZ.Hz())
            .sysclk(SYSCLK_HZ.Hz())
            .pclk1((SYSCLK_HZ / 4).Hz())
            .pclk2((SYSCLK_HZ / 2).Hz())
            // The 48 MHz clock of the hardware random generator (the boot session below).
            .require_pll48clk(),
    );
    // The boot session (protocol SPEC.md section 9.3): 32 bits of the hardware RNG. A seed or
    // clock error of the generator is no session at all: the board stops.
    let session = {
        use stm32f4xx_hal::hal_02::blocking::rng::Read as _;
        use stm32f4xx_hal::rng::RngExt as _;
        let mut rng = dp.RNG.constrain(&mut rcc);
        let mut b = [0u8; 4];
        if rng.read(&mut b).is_err() {
            halt()
        }
        protocol::auth::session_from_random(u32::from_le_bytes(b))
    };
    let gpioa = dp.GPIOA.split(&mut rcc);
    let gpiob = dp.GPIOB.split(&mut rcc);

    // Outputs first: neutral before anything slow (gain synthesis) runs.
    let (_pwm, (ch1, ch2, ch3, ..)) = dp
        .TIM3
        .pwm_us(u32::from(SERVO_PERIOD_US).micros(), &mut rcc);
    let mut dive = ch1.with(gpioa.pa6);
    let mut steering = ch2.with(gpioa.pa7);
    let mut thruster = ch3.with(gpiob.pb0);
    // Duty 0 until the first write below: the line stays low, no pulse.
    dive.enable();
    steering.enable();
    thruster.enable();
    let mut outputs = match ServoOutputs::new(dive, steering, thruster, CALIBRATION) {
        // TIM3's channels cannot fail (Infallible).
        Ok((outputs, _)) => outputs,
        Err(_) => halt(),
    };

    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(rcc.clocks.hclk().raw() / 1000 - 1);
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();

    let Ok(usart) = dp.USART2.serial(
        (gpioa.pa2, gpioa.pa3),
        SerialConfig::default().baudrate(BAUD.bps()),
        &mut rcc,
    ) else {
        halt()
    };
    let (tx, rx) = usart.split();
    let mut port = HostLink::new(tx, rx);

    let autopilot = match Autopilot::new(HUGIN_1000, AutopilotConfig::default(), DEFAULT_TUNING) {
        Ok(a) => a,
        // build.rs validates the same vehicle on the host, so this is not reached.
        Err(_) => halt(),
    };
    let mut link = FirmwareLink::new(autopilot);
    link.autopilot.set_link_key(
        protocol::auth::LinkKey::new(LINK_KEY_ID, &LINK_KEY),
        session,
    );

    let mut watchdog = IndependentWatchdog::new(dp.IWDG);
    watchdog.stop_on_debug(&dp.DBGMCU, true);
    watchdog.start(WATCHDOG_MS.millis());

    let mut rx = [0u8; 64];
    loop {
        // Link errors (a byte the UART could not send, a reply that did not fit its frame) drop
        // one reply; the host's sequence matching and the stale-frame watchdog cover both.
        if let Ok(true) = port.read_ready() {
            if let Ok(n) = port.read(&mut rx) {
                let _ = link.on_bytes(rx.get(..n).unwrap_or(&[]), &mut port);
            }
        }
        let _ = link.tick(now_ms(), &mut port);
        // TIM3's channels are Infallible: nothing to handle.
        let _ = if link.autopilot.shutdown_requested() {
            outputs.set_neutral()
        } else {
            outputs.apply(link.autopilot.last_command()).map(|_| ())
        };
        watchdog.feed();
        // Sleep only with nothing left to read: a byte arriving after this check is taken by
        // the interrupt before `wfi`, which then waits for the next one (or SysTick, <= 1 ms).
        if !matches!(port.read_ready(), Ok(true)) {
            cortex_m::asm::wfi();
        }
    }
}

/// Writes the neutral pulse straight into TIM3's compare registers, for paths that no longer
/// own the [`ServoOutputs`] (panic). Does nothing visible if TIM3 was never set up (its
/// outputs are then not driving the pins).
fn safe_outputs() {
    // SAFETY: called only on the way to a halt, with interrupts disabled: the owner of TIM3's
    // channels never runs again, and CCRx are plain compare values.
    let tim = unsafe { &*pac::TIM3::ptr() };
    let max_duty = tim.arr().read().arr().bits().saturating_add(1);
    let n = CALIBRATION.neutral();
    for (ccr, us) in [
        (tim.ccr1(), n.dive_rudder_us),
        (tim.ccr2(), n.steering_rudder_us),
        (tim.ccr3(), n.thruster_us),
    ] {
        let duty = pwm::duty(us, CALIBRATION.period_us, max_duty);
        ccr.write(|w| w.ccr().set(duty));
    }
}

/// Sets safe outputs and stops: without a running IWDG the core sleeps for good; with one, it
/// resets the chip within [`WATCHDOG_MS`].
fn halt() -> ! {
    cortex_m::interrupt::disable();
    safe_outputs();
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    // No message: there is no console on this board, and formatting `PanicInfo` pulls core::fmt
    // into the image. A debugger shows where.
    halt()
}
