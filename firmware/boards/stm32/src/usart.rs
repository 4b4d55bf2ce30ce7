//! The host link on the chip's USART as an `embedded_io` byte stream: interrupt-driven receive
//! into a ring buffer, blocking transmit. Shared by both chips; a chip supplies the register
//! access ([`UsartRegs`]) and routes its USART interrupt to [`on_interrupt`].
//!
//! # Design
//! - **Receive.** The USART interrupt (RXNE) moves every received byte into a
//!   [`RX_CAPACITY`]-byte ring under a critical section; the main loop drains it through
//!   [`embedded_io::Read`]. The USART has a one-byte data register, so without the interrupt a
//!   byte would be lost (overrun) whenever the loop is busy longer than one character time
//!   (87 µs at 115 200 baud, 11 µs at 921 600) — an autopilot step or a gain synthesis after a
//!   parameter upload takes far longer. The interrupt only has to run within one character
//!   time, which at 80-168 MHz it does at any of these rates. The ring holds two of the largest
//!   host frames: in lock-step the host sends one request and waits for its answer.
//! - **Errors.** A framing, noise, parity or overrun error drops that byte (the chip's
//!   [`UsartRegs::poll_rx`] clears the flag) and counts it in `RX_ERRORS`; a byte that finds
//!   the ring full is dropped and counted in `RX_DROPPED`. Either damages one frame, which the
//!   protocol's CRC and COBS resync turn into one dropped, counted frame.
//! - **Transmit.** Blocking on the transmit-empty flag: a reply is at most a few hundred
//!   bytes, written once per sensor frame.
//! - **Registers.** The HALs configure the USART (clock, pins, baud rate, enable); the data
//!   register is read and written here as a 32-bit word through the PAC. stm32l4xx-hal's
//!   `Rx::read`/`Tx::write` use byte accesses, which QEMU's STM32L4 USART model refuses with a
//!   bus fault; the word access is what the reference manuals allow on both chips.

use core::cell::RefCell;
use core::convert::Infallible;
use core::marker::PhantomData;
use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::interrupt::Mutex;
use heapless::Deque;

/// Receive ring capacity, bytes: two of the largest host-to-vehicle frames.
pub const RX_CAPACITY: usize = 2 * protocol::MAX_VEHICLE_BOUND_FRAME;

/// The receive ring, filled by the interrupt and drained by the main loop (zero-initialised:
/// `.bss`, not a flash copy).
static RING: Mutex<RefCell<Deque<u8, RX_CAPACITY>>> = Mutex::new(RefCell::new(Deque::new()));
/// Bytes lost to framing, noise, parity or overrun errors since boot (read it with a debugger:
/// the damaged frames also reach the host as the decoder's CRC/COBS counts in telemetry).
static RX_ERRORS: AtomicU32 = AtomicU32::new(0);
/// Bytes dropped because the receive ring was full, since boot (as [`RX_ERRORS`]).
static RX_DROPPED: AtomicU32 = AtomicU32::new(0);

/// One poll of the receiver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RxPoll {
    /// A received byte.
    Byte(u8),
    /// A byte lost to a framing, noise, parity or overrun error; the flag is cleared.
    Error,
    /// Nothing received.
    Empty,
}

/// Register access to the link USART, implemented by each chip module for the USART it uses.
pub trait UsartRegs {
    /// Takes the received byte, if any, clearing any error flag.
    fn poll_rx() -> RxPoll;
    /// True when the transmit data register can take a byte.
    fn tx_empty() -> bool;
    /// Writes one byte to the transmit data register (call only when [`Self::tx_empty`]).
    fn write_byte(b: u8);
    /// True when the last byte has left the shift register.
    fn tx_complete() -> bool;
}

/// The USART interrupt's work: every byte waiting goes into the ring (module docs). The chip
/// module's interrupt handler calls this and nothing else.
pub fn on_interrupt<U: UsartRegs>() {
    cortex_m::interrupt::free(|cs| {
        let mut ring = RING.borrow(cs).borrow_mut();
        loop {
            match U::poll_rx() {
                RxPoll::Byte(b) => {
                    if ring.push_back(b).is_err() {
                        RX_DROPPED.fetch_add(1, Ordering::Relaxed);
                    }
                }
                RxPoll::Error => {
                    RX_ERRORS.fetch_add(1, Ordering::Relaxed);
                }
                RxPoll::Empty => break,
            }
        }
    });
}

/// The link USART as an `embedded_io` stream (module docs). Build it only after the chip has
/// configured the USART, enabled its RXNE interrupt and unmasked it in the NVIC.
pub struct HostLink<U> {
    _usart: PhantomData<U>,
}

impl<U: UsartRegs> HostLink<U> {
    /// The stream over a configured USART. Transmission cannot fail on the register path, so
    /// the stream's error type is `Infallible`.
    pub fn new() -> Self {
        Self {
            _usart: PhantomData,
        }
    }
}

impl<U: UsartRegs> Default for HostLink<U> {
    fn default() -> Self {
        Self::new()
    }
}

impl<U> embedded_io::ErrorType for HostLink<U> {
    type Error = Infallible;
}

impl<U: UsartRegs> embedded_io::ReadReady for HostLink<U> {
    fn read_ready(&mut self) -> Result<bool, Infallible> {
        Ok(cortex_m::interrupt::free(|cs| {
            !RING.borrow(cs).borrow().is_empty()
        }))
    }
}

impl<U: UsartRegs> embedded_io::Read for HostLink<U> {
    /// Waits (sleeping between interrupts) until at least one byte is in the ring, then takes
    /// as many as fit in `buf`.
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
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

impl<U: UsartRegs> embedded_io::Write for HostLink<U> {
    /// Blocks until every byte is in the transmit register; never returns `Ok(0)` for a
    /// non-empty buffer.
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        for &b in buf {
            while !U::tx_empty() {}
            U::write_byte(b);
        }
        Ok(buf.len())
    }

    /// Waits until the last byte has left the shift register.
    fn flush(&mut self) -> Result<(), Infallible> {
        while !U::tx_complete() {}
        Ok(())
    }
}
