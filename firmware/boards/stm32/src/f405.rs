//! STM32F405RG (stm32f4xx-hal): host link on USART2, dive-rudder and steering-rudder servos
//! and the thruster ESC on TIM3's 50 Hz servo PWM.
//!
//! - **Chip.** STM32F405RG (Cortex-M4F, 168 MHz, 1 MiB flash, 128 KiB SRAM + 64 KiB CCM):
//!   the chip of QEMU's `netduinoplus2` and of many F4 flight controllers, same core and
//!   peripheral blocks as Pixhawk's STM32F427 (a port is the HAL feature, the memory map and
//!   pins).
//! - **Clocks.** [`HSE_HZ`] crystal → PLL → 168 MHz SYSCLK/HCLK, APB1 42 MHz (timers
//!   84 MHz), APB2 84 MHz, and the PLL's 48 MHz output for the RNG (the boot session,
//!   `crate::session`). The crystal is a board assumption: set [`HSE_HZ`] to yours.
//! - **Outputs.** TIM3 counts at 1 MHz with a 20 000-count period, so the duty is the pulse
//!   in µs; PA6, PA7, PB0 (CH1-CH3).
//! - **Link.** USART2, PA2 TX / PA3 RX.

use stm32f4xx_hal::pac::{self, interrupt};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::Config as RccConfig;
use stm32f4xx_hal::serial::Config as SerialConfig;
use stm32f4xx_hal::timer::PwmChannel;
use stm32f4xx_hal::watchdog::IndependentWatchdog;

use crate::app::{Board, Parts, BAUD, CALIBRATION, WATCHDOG_MS};
use crate::session::{self, Draw, RngRead};
use crate::usart::{self, RxPoll, UsartRegs};
use firmware::pwm::{self, SERVO_PERIOD_US};

/// External crystal, Hz. Board assumption: 8 MHz (the STM32F4 Discovery's and many F405
/// flight controllers'); set it to your board's crystal.
pub const HSE_HZ: u32 = 8_000_000;
/// System and AHB clock, Hz (the F405's maximum).
pub const SYSCLK_HZ: u32 = 168_000_000;

/// The F405 board: its watchdog and RNG (everything else is owned by the loop).
pub struct F405 {
    watchdog: IndependentWatchdog,
    rng: pac::RNG,
}

/// USART2's data path (SR, DR).
pub struct Usart2;

impl UsartRegs for Usart2 {
    fn poll_rx() -> RxPoll {
        // SAFETY: the interrupt (under a critical section) is the only reader of the receive
        // side; reading SR then DR is the documented way to clear the error flags.
        let u = unsafe { &*pac::USART2::ptr() };
        let sr = u.sr().read();
        let error = sr.ore().bit_is_set()
            || sr.fe().bit_is_set()
            || sr.nf().bit_is_set()
            || sr.pe().bit_is_set();
        if error {
            let _ = u.dr().read();
            RxPoll::Error
        } else if sr.rxne().bit_is_set() {
            RxPoll::Byte(u.dr().read().dr().bits() as u8)
        } else {
            RxPoll::Empty
        }
    }

    fn tx_empty() -> bool {
        // SAFETY: a read of the status register.
        unsafe { &*pac::USART2::ptr() }
            .sr()
            .read()
            .txe()
            .bit_is_set()
    }

    fn write_byte(b: u8) {
        // SAFETY: the main loop's HostLink is the only writer of the transmit side.
        unsafe { &*pac::USART2::ptr() }
            .dr()
            .write(|w| w.dr().set(u16::from(b)));
    }

    fn tx_complete() -> bool {
        // SAFETY: a read of the status register.
        unsafe { &*pac::USART2::ptr() }
            .sr()
            .read()
            .tc()
            .bit_is_set()
    }
}

#[interrupt]
fn USART2() {
    usart::on_interrupt::<Usart2>();
}

impl Board for F405 {
    type Dive = PwmChannel<pac::TIM3, 0>;
    type Steering = PwmChannel<pac::TIM3, 1>;
    type Thruster = PwmChannel<pac::TIM3, 2>;
    type Usart = Usart2;

    fn init() -> Option<Parts<Self>> {
        let dp = pac::Peripherals::take()?;
        let mut rcc = dp.RCC.freeze(
            RccConfig::hse(HSE_HZ.Hz())
                .sysclk(SYSCLK_HZ.Hz())
                .pclk1((SYSCLK_HZ / 4).Hz())
                .pclk2((SYSCLK_HZ / 2).Hz())
                // The RNG's 48 MHz clock (PLLQ).
                .require_pll48clk(),
        );
        let gpioa = dp.GPIOA.split(&mut rcc);
        let gpiob = dp.GPIOB.split(&mut rcc);

        let (_pwm, (ch1, ch2, ch3, ..)) = dp
            .TIM3
            .pwm_us(u32::from(SERVO_PERIOD_US).micros(), &mut rcc);
        let mut dive = ch1.with(gpioa.pa6);
        let mut steering = ch2.with(gpioa.pa7);
        let mut thruster = ch3.with(gpiob.pb0);
        // Duty 0 until the loop's first write: the line stays low, no pulse.
        dive.enable();
        steering.enable();
        thruster.enable();

        let usart: stm32f4xx_hal::serial::Serial<pac::USART2> = dp
            .USART2
            .serial(
                (gpioa.pa2, gpioa.pa3),
                SerialConfig::default().baudrate(BAUD.bps()),
                &mut rcc,
            )
            .ok()?;
        let (_tx, mut rx) = usart.split();
        rx.listen();
        // SAFETY: the USART2 handler only touches the ring (under a critical section) and
        // the atomics; unmasking cannot break a critical section in progress here.
        unsafe { cortex_m::peripheral::NVIC::unmask(pac::Interrupt::USART2) };

        // Clock on, reset, RNGEN set; the HAL asserts the 48 MHz clock is at least HCLK / 16,
        // which the configuration above guarantees. Read through the registers
        // (`draw_random`): the HAL's own read waits without bound.
        let rng = dp.RNG.constrain(&mut rcc).release();

        let watchdog = IndependentWatchdog::new(dp.IWDG);
        watchdog.stop_on_debug(&dp.DBGMCU, true);
        Some(Parts {
            dive,
            steering,
            thruster,
            hclk_hz: rcc.clocks.hclk().raw(),
            board: F405 { watchdog, rng },
        })
    }

    fn start_watchdog(&mut self) {
        self.watchdog.start(WATCHDOG_MS.millis());
    }

    fn feed_watchdog(&mut self) {
        self.watchdog.feed();
    }

    fn draw_random(&mut self) -> Draw {
        let rng = &self.rng;
        if rng.cr().read().rngen().bit_is_clear() {
            return Draw::Missing;
        }
        session::draw(|| {
            let sr = rng.sr().read();
            if sr.cecs().bit_is_set() || sr.secs().bit_is_set() {
                RngRead::Fault
            } else if sr.drdy().bit_is_set() {
                RngRead::Word(rng.dr().read().rndata().bits())
            } else {
                RngRead::Pending
            }
        })
    }

    fn safe_outputs() {
        // SAFETY: called only on the way to a halt, with interrupts disabled: the owner of
        // TIM3's channels never runs again, and CCRx are plain compare values. Does nothing
        // visible if TIM3 was never set up (its outputs are then not driving the pins).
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
}
