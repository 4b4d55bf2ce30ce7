//! The host link on USART2 as an `embedded_io` byte stream: interrupt-driven receive into a
//! ring buffer, blocking transmit.
//!
//! # Design
//! - **Receive.** The USART2 interrupt (RXNE) moves every received byte into a
//!   [`RX_CAPACITY`]-byte ring under a critical section; the main loop drains it through
//!   [`embedded_io::Read`]. The USART has a one-byte data register, so without the interrupt a
//!   byte would be lost (overrun) whenever the loop is busy longer than one character time
//!   (87 µs at 115 200 baud, 11 µs at 921 600) — an autopilot step or a gain synthesis after a
//!   parameter upload takes far longer. The interrupt only has to run within one character
//!   time, which at 168 MHz it does at any of these rates. The ring holds two of the largest
//!   host frames: in lock-step the host sends one request and waits for its answer.
//! - **Errors.** A framing, noise, parity or overrun error drops that byte (the HAL reads the
//!   data register to clear the flag) and counts it in `RX_ERRORS`; a byte that finds the
//!   ring full is dropped and counted in `RX_DROPPED`. Either damages one frame, which the
//!   protocol's CRC and COBS resync turn into one dropped, counted frame.
//! - **Transmit.** Blocking on the transmit-empty flag: a reply is at most a few hundred
//!   bytes, written once per sensor frame.

use core::cell::RefCell;
use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::interrupt::Mutex;
use heapless::Deque;
use stm32f4xx_hal::interrupt;
use stm32f4xx_hal::nb;
use stm32f4xx_hal::pac::USART2;
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::serial::{Rx, Tx};

/// Receive ring capacity, bytes: two of the largest host-to-vehicle frames.
pub const RX_CAPACITY: usize = 2 * protocol::MAX_VEHICLE_BOUND_FRAME;

/// The receiver, owned by the USART2 interrupt once [`HostLink::new`] hands it over.
static RX: Mutex<RefCell<Option<Rx<USART2>>>> = Mutex::new(RefCell::new(None));
/// The receive ring, filled by the interrupt and drained by the main loop (zero-initialised:
/// `.bss`, not a flash copy).
static RING: Mutex<RefCell<Deque<u8, RX_CAPACITY>>> = Mutex::new(RefCell::new(Deque::new()));
/// Bytes lost to framing, noise, parity or overrun errors since boot (read it with a debugger:
/// the damaged frames also reach the host as the decoder's CRC/COBS counts in telemetry).
static RX_ERRORS: AtomicU32 = AtomicU32::new(0);
/// Bytes dropped because the receive ring was full, since boot (as [`RX_ERRORS`]).
static RX_DROPPED: AtomicU32 = AtomicU32::new(0);

/// USART2 as an `embedded_io` stream (module docs).
pub struct HostLink {
    tx: Tx<USART2>,
}

impl HostLink {
    /// Hands the receiver to the interrupt, enables RXNE and unmasks USART2 in the NVIC.
    pub fn new(tx: Tx<USART2>, mut rx: Rx<USART2>) -> Self {
        rx.listen();
        cortex_m::interrupt::free(|cs| {
            RX.borrow(cs).replace(Some(rx));
        });
        // SAFETY: the USART2 handler below only touches `RX` (under a critical section) and
        // the atomics; unmasking cannot break a critical section in progress here.
        unsafe { cortex_m::peripheral::NVIC::unmask(stm32f4xx_hal::pac::Interrupt::USART2) };
        Self { tx }
    }
}

#[interrupt]
fn USART2() {
    cortex_m::interrupt::free(|cs| {
        let mut rx = RX.borrow(cs).borrow_mut();
        let Some(rx) = rx.as_mut() else {
            return;
        };
        let mut ring = RING.borrow(cs).borrow_mut();
        loop {
            match rx.read() {
                Ok(b) => {
                    if ring.push_back(b).is_err() {
                        RX_DROPPED.fetch_add(1, Ordering::Relaxed);
                    }
                }
                Err(nb::Error::WouldBlock) => break,
                Err(nb::Error::Other(_)) => {
                    RX_ERRORS.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
    });
}

/// The transmitter failed (the HAL reports no transmit errors today; kept for the contract).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TxError;

impl core::fmt::Display for TxError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("USART2 transmit error")
    }
}

impl core::error::Error for TxError {}

impl embedded_io::Error for TxError {
    fn kind(&self) -> embedded_io::ErrorKind {
        embedded_io::ErrorKind::Other
    }
}

impl embedded_io::ErrorType for HostLink {
    type Error = TxError;
}

impl embedded_io::ReadReady for HostLink {
    fn read_ready(&mut self) -> Result<bool, TxError> {
        Ok(cortex_m::interrupt::free(|cs| {
            !RING.borrow(cs).borrow().is_empty()
        }))
    }
}

impl embedded_io::Read for HostLink {
    /// Waits (sleeping between interrupts) until at least one byte is in the ring, then takes
    /// as many as fit in `buf`.
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, TxError> {
        if buf.is_empty() {
            return Ok(0);
        }
        loop {
            let n = cortex_m::interrupt::free(|cs| {
                let mut ring = RING.borrow(cs).borrow_mut();
                let mut n = 0usize;
                for slot in buf.iter_mut() {
                    match ring.pop_front() {
                        Some(b) => {
                            *slot = b;
                            n = n.saturating_add(1);
                        }
                        None => break,
                    }
                }
                n
            });
            if n > 0 {
                return Ok(n);
            }
            // The next interrupt (a byte, or SysTick within 1 ms) wakes the core.
            cortex_m::asm::wfi();
        }
    }
}

impl embedded_io::Write for HostLink {
    /// Blocks until every byte is in the transmit register; never returns `Ok(0)` for a
    /// non-empty buffer.
    fn write(&mut self, buf: &[u8]) -> Result<usize, TxError> {
        for &b in buf {
            nb::block!(self.tx.write(b)).map_err(|_| TxError)?;
        }
        Ok(buf.len())
    }

    /// Waits until the last byte has left the shift register.
    fn flush(&mut self) -> Result<(), TxError> {
        nb::block!(self.tx.flush()).map_err(|_| TxError)
    }
}
