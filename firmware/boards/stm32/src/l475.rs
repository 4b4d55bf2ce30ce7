//! STM32L475VG (stm32l4xx-hal), as on ST's B-L475E-IOT01A Discovery kit and QEMU's
//! `b-l475e-iot01a` machine: host link on USART1 (the kit's ST-LINK virtual COM port, and
//! the USART QEMU connects to its first `-serial`), servos and ESC on TIM2's 50 Hz PWM.
//!
//! - **Chip.** STM32L475VG (Cortex-M4F, 80 MHz, 1 MiB flash, 96 KiB SRAM1 + 32 KiB SRAM2).
//! - **Clocks.** HSI16 → PLL (÷1, ×10, ÷2) → 80 MHz SYSCLK/HCLK, APB1 and APB2 80 MHz (timers
//!   80 MHz). No crystal is assumed: the kit fits none for the HSE. MSI at 48 MHz clocks the
//!   RNG (the boot session, `crate::session`; CLK48SEL = MSI): the PLL's 160 MHz VCO gives no
//!   48 MHz on its Q output, and the L475 has no HSI48.
//! - **Outputs.** TIM2 at 50 Hz from the 80 MHz timer clock (prescaler 25, 64 000 counts per
//!   20 ms frame); PA0, PA1, PA2 (CH1-CH3; Arduino D1, D0, D10 on the kit).
//! - **Link.** USART1, PB6 TX / PB7 RX.

use core::convert::Infallible;

use stm32l4xx_hal::hal::PwmPin;
use stm32l4xx_hal::pac::{self, interrupt};
use stm32l4xx_hal::prelude::*;
use stm32l4xx_hal::pwm::{Pwm, C1, C2, C3};
use stm32l4xx_hal::rcc::{PllConfig, PllDivider, PllSource};
use stm32l4xx_hal::serial::{Config as SerialConfig, Event, Serial};
use stm32l4xx_hal::watchdog::IndependentWatchdog;

use crate::app::{Board, Parts, BAUD, CALIBRATION, WATCHDOG_MS};
use crate::session::{self, Draw, RngRead};
use crate::usart::{self, RxPoll, UsartRegs};
use firmware::pwm;

/// System and AHB clock, Hz (the L475's maximum).
pub const SYSCLK_HZ: u32 = 80_000_000;

/// MSIRANGE for 48 MHz (RM0351, RCC_CR).
const MSI_RANGE_48MHZ: u8 = 0b1011;
/// CLK48SEL for MSI (RM0351, RCC_CCIPR).
const CLK48SEL_MSI: u8 = 0b11;
/// Polls of MSIRDY before the RNG is enabled anyway (a clock that never starts is then the
/// RNG's clock error, `crate::session`).
const MSI_POLLS: u32 = 100_000;

/// The L475 board: its watchdog and RNG (everything else is owned by the loop).
pub struct L475 {
    watchdog: IndependentWatchdog,
    rng: pac::RNG,
}

/// A TIM2 channel of stm32l4xx-hal (embedded-hal 0.2 `PwmPin`) as an embedded-hal 1.0
/// `SetDutyCycle`, which [`firmware::pwm`] drives.
pub struct Channel<P>(P);

impl<P> embedded_hal::pwm::ErrorType for Channel<P> {
    type Error = Infallible;
}

impl<P: PwmPin<Duty = u32>> embedded_hal::pwm::SetDutyCycle for Channel<P> {
    /// ARR: 64 000 at 80 MHz and 50 Hz (module docs). A period that does not fit `u16`
    /// reports `u16::MAX`, which `firmware::pwm::duty` then scales against.
    fn max_duty_cycle(&self) -> u16 {
        u16::try_from(self.0.get_max_duty()).unwrap_or(u16::MAX)
    }

    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Infallible> {
        self.0.set_duty(u32::from(duty));
        Ok(())
    }
}

/// USART1's data path (ISR, RDR, TDR, ICR), as 32-bit accesses (crate::usart).
pub struct Usart1;

impl UsartRegs for Usart1 {
    fn poll_rx() -> RxPoll {
        // SAFETY: the interrupt (under a critical section) is the only reader of the receive
        // side; ICR clears the error flags, RDR the byte.
        let u = unsafe { &*pac::USART1::ptr() };
        let isr = u.isr.read();
        let error = isr.ore().bit_is_set()
            || isr.fe().bit_is_set()
            || isr.nf().bit_is_set()
            || isr.pe().bit_is_set();
        if error {
            u.icr.write(|w| {
                w.orecf().set_bit();
                w.fecf().set_bit();
                w.ncf().set_bit();
                w.pecf().set_bit()
            });
            let _ = u.rdr.read();
            RxPoll::Error
        } else if isr.rxne().bit_is_set() {
            RxPoll::Byte(u.rdr.read().rdr().bits() as u8)
        } else {
            RxPoll::Empty
        }
    }

    fn tx_empty() -> bool {
        // SAFETY: a read of the status register.
        unsafe { &*pac::USART1::ptr() }
            .isr
            .read()
            .txe()
            .bit_is_set()
    }

    fn write_byte(b: u8) {
        // SAFETY: the main loop's HostLink is the only writer of the transmit side.
        unsafe { &*pac::USART1::ptr() }
            .tdr
            .write(|w| w.tdr().bits(u16::from(b)));
    }

    fn tx_complete() -> bool {
        // SAFETY: a read of the status register.
        unsafe { &*pac::USART1::ptr() }.isr.read().tc().bit_is_set()
    }
}

#[interrupt]
fn USART1() {
    usart::on_interrupt::<Usart1>();
}

impl Board for L475 {
    type Dive = Channel<Pwm<pac::TIM2, C1>>;
    type Steering = Channel<Pwm<pac::TIM2, C2>>;
    type Thruster = Channel<Pwm<pac::TIM2, C3>>;
    type Usart = Usart1;

    fn init() -> Option<Parts<Self>> {
        let dp = pac::Peripherals::take()?;
        let mut rcc = dp.RCC.constrain();
        let mut flash = dp.FLASH.constrain();
        let mut pwr = dp.PWR.constrain(&mut rcc.apb1r1);
        let clocks = rcc
            .cfgr
            .pll_source(PllSource::HSI16)
            .sysclk_with_pll(SYSCLK_HZ.Hz(), PllConfig::new(1, 10, PllDivider::Div2))
            .pclk1(SYSCLK_HZ.Hz())
            .pclk2(SYSCLK_HZ.Hz())
            .freeze(&mut flash.acr, &mut pwr);
        let mut gpioa = dp.GPIOA.split(&mut rcc.ahb2);
        let mut gpiob = dp.GPIOB.split(&mut rcc.ahb2);

        let pa0 = gpioa
            .pa0
            .into_alternate(&mut gpioa.moder, &mut gpioa.otyper, &mut gpioa.afrl);
        let pa1 = gpioa
            .pa1
            .into_alternate(&mut gpioa.moder, &mut gpioa.otyper, &mut gpioa.afrl);
        let pa2 = gpioa
            .pa2
            .into_alternate(&mut gpioa.moder, &mut gpioa.otyper, &mut gpioa.afrl);
        let (mut dive, mut steering, mut thruster) = dp.TIM2.pwm(
            (pa0, pa1, pa2),
            firmware::pwm::SERVO_RATE_HZ.Hz(),
            clocks,
            &mut rcc.apb1r1,
        );
        // Duty 0 until the loop's first write: the line stays low, no pulse.
        dive.set_duty(0);
        steering.set_duty(0);
        thruster.set_duty(0);
        dive.enable();
        steering.enable();
        thruster.enable();

        let tx = gpiob
            .pb6
            .into_alternate(&mut gpiob.moder, &mut gpiob.otyper, &mut gpiob.afrl);
        let rx = gpiob
            .pb7
            .into_alternate(&mut gpiob.moder, &mut gpiob.otyper, &mut gpiob.afrl);
        let mut serial = Serial::usart1(
            dp.USART1,
            (tx, rx),
            SerialConfig::default().baudrate(BAUD.bps()),
            clocks,
            &mut rcc.apb2,
        );
        serial.listen(Event::Rxne);
        // SAFETY: the USART1 handler only touches the ring (under a critical section) and
        // the atomics; unmasking cannot break a critical section in progress here.
        unsafe { cortex_m::peripheral::NVIC::unmask(pac::Interrupt::USART1) };

        // The RNG's 48 MHz clock: stm32l4xx-hal sets MSI to 48 MHz only as part of `freeze`,
        // whose HSI16 start then rewrites RCC_CR and undoes it, so it is set here, after
        // `freeze` (which left MSI off: MSIRANGE may be written while it is off).
        // SAFETY: single-threaded boot, no interrupt touches RCC; `rcc` (the HAL's) is not
        // used for CR, CCIPR or AHB2ENR's RNG bit again.
        let rcc_regs = unsafe { &*pac::RCC::ptr() };
        rcc_regs.cr.modify(|_, w| {
            // SAFETY: a valid MSIRANGE value.
            unsafe { w.msirange().bits(MSI_RANGE_48MHZ) };
            w.msirgsel().set_bit().msion().set_bit()
        });
        for _ in 0..MSI_POLLS {
            if rcc_regs.cr.read().msirdy().bit_is_set() {
                break;
            }
        }
        // SAFETY: a valid CLK48SEL value.
        rcc_regs
            .ccipr
            .modify(|_, w| unsafe { w.clk48sel().bits(CLK48SEL_MSI) });
        rcc_regs.ahb2enr.modify(|_, w| w.rngen().set_bit());
        let _ = rcc_regs.ahb2enr.read(); // the clock is on once the write has completed
        let rng = dp.RNG;
        rng.cr.modify(|_, w| w.rngen().set_bit());

        let watchdog = IndependentWatchdog::new(dp.IWDG);
        watchdog.stop_on_debug(&dp.DBGMCU, true);
        Some(Parts {
            dive: Channel(dive),
            steering: Channel(steering),
            thruster: Channel(thruster),
            hclk_hz: clocks.hclk().raw(),
            board: L475 { watchdog, rng },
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
        // QEMU's b-l475e-iot01a: an unimplemented device at the RNG's address (crate::session).
        if rng.cr.read().rngen().bit_is_clear() {
            return Draw::Missing;
        }
        session::draw(|| {
            let sr = rng.sr.read();
            if sr.cecs().bit_is_set() || sr.secs().bit_is_set() {
                RngRead::Fault
            } else if sr.drdy().bit_is_set() {
                RngRead::Word(rng.dr.read().rndata().bits())
            } else {
                RngRead::Pending
            }
        })
    }

    fn safe_outputs() {
        // SAFETY: called only on the way to a halt, with interrupts disabled: the owner of
        // TIM2's channels never runs again, and CCRx are plain compare values. Does nothing
        // visible if TIM2 was never set up (its outputs are then not driving the pins).
        let tim = unsafe { &*pac::TIM2::ptr() };
        let arr = tim.arr.read().bits();
        let max_duty = u16::try_from(arr).unwrap_or(u16::MAX);
        let n = CALIBRATION.neutral();
        let duty = |us| u32::from(pwm::duty(us, CALIBRATION.period_us, max_duty));
        tim.ccr1
            .write(|w| unsafe { w.bits(duty(n.dive_rudder_us)) });
        tim.ccr2
            .write(|w| unsafe { w.bits(duty(n.steering_rudder_us)) });
        tim.ccr3.write(|w| unsafe { w.bits(duty(n.thruster_us)) });
    }
}
