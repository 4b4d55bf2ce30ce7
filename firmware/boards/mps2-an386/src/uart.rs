//! Blocking `embedded_io` driver for the Arm CMSDK APB UART (UART0 of the MPS2+ AN386).
//!
//! # Design
//! Registers (Arm CoreLink CMSDK technical reference, "APB UART"): DATA at +0x00, STATE at
//! +0x04 (bit 0 TX buffer full, bit 1 RX buffer full), CTRL at +0x08 (bit 0 TX enable, bit 1
//! RX enable), BAUDDIV at +0x10. The UART has a one-byte buffer each way and no FIFO, so the
//! main loop polls [`embedded_io::ReadReady`] and never blocks in `read` while the watchdog
//! must run.
//!
//! QEMU quirks (hw/char/cmsdk-apb-uart.c): BAUDDIV below 16 is an invalid configuration that
//! QEMU logs and treats as "no baud rate"; and enabling RX does not tell QEMU's character
//! backend that the UART can take input again, so a byte that arrived before RX was enabled
//! stalls the link until the backend's one-second poll. One read of DATA after enabling RX
//! does (QEMU calls `qemu_chr_fe_accept_input` on every DATA read).

use core::convert::Infallible;
use core::ptr::{read_volatile, write_volatile};

/// Base address of UART0 on the MPS2+ AN385/AN386 (QEMU `mps2-an386`).
pub const UART0_BASE: usize = 0x4000_4000;

const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
const BAUDDIV: usize = 0x10;

const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;

/// Smallest BAUDDIV the CMSDK UART (and QEMU) accepts.
pub const MIN_BAUDDIV: u32 = 16;

/// One CMSDK APB UART, owned.
#[derive(Debug)]
pub struct CmsdkUart {
    base: usize,
}

impl CmsdkUart {
    /// Enables TX and RX at `clock_hz / baud` (clamped to at least [`MIN_BAUDDIV`]).
    ///
    /// # Safety
    /// `base` must be the address of a CMSDK APB UART that nothing else accesses.
    pub unsafe fn new(base: usize, clock_hz: u32, baud: u32) -> Self {
        let uart = Self { base };
        let div = clock_hz.checked_div(baud).unwrap_or(0).max(MIN_BAUDDIV);
        uart.write_reg(BAUDDIV, div);
        uart.write_reg(CTRL, CTRL_TX_EN | CTRL_RX_EN);
        // The dummy read that makes QEMU's backend deliver input again (module docs).
        let _ = uart.read_reg(DATA);
        uart
    }

    fn read_reg(&self, offset: usize) -> u32 {
        // SAFETY: `new`'s contract: `base` is a CMSDK UART; every offset used is a register of
        // it, 4-byte aligned.
        unsafe { read_volatile((self.base + offset) as *const u32) }
    }

    fn write_reg(&self, offset: usize, value: u32) {
        // SAFETY: as in `read_reg`.
        unsafe { write_volatile((self.base + offset) as *mut u32, value) }
    }

    fn rx_full(&self) -> bool {
        self.read_reg(STATE) & STATE_RX_FULL != 0
    }

    /// Takes the received byte, if one is waiting.
    pub fn try_read_byte(&mut self) -> Option<u8> {
        if self.rx_full() {
            Some(self.read_reg(DATA).to_le_bytes()[0])
        } else {
            None
        }
    }

    /// Sends one byte, waiting for room in the transmit buffer.
    pub fn write_byte(&mut self, b: u8) {
        while self.read_reg(STATE) & STATE_TX_FULL != 0 {
            core::hint::spin_loop();
        }
        self.write_reg(DATA, u32::from(b));
    }
}

impl embedded_io::ErrorType for CmsdkUart {
    type Error = Infallible;
}

impl embedded_io::Read for CmsdkUart {
    /// Blocks until at least one byte arrived, then takes what is waiting (at most one byte
    /// per call on this one-byte-buffer UART unless the next arrives meanwhile).
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
        if buf.is_empty() {
            return Ok(0);
        }
        let mut n = 0usize;
        for slot in buf.iter_mut() {
            let b = loop {
                if let Some(b) = self.try_read_byte() {
                    break Some(b);
                }
                if n > 0 {
                    break None;
                }
                core::hint::spin_loop();
            };
            match b {
                Some(b) => {
                    *slot = b;
                    n = n.saturating_add(1);
                }
                None => break,
            }
        }
        Ok(n)
    }
}

impl embedded_io::ReadReady for CmsdkUart {
    fn read_ready(&mut self) -> Result<bool, Infallible> {
        Ok(self.rx_full())
    }
}

impl embedded_io::Write for CmsdkUart {
    /// Blocks until every byte is in the transmit buffer; never returns `Ok(0)` for a
    /// non-empty buffer (which `write_all` would turn into a panic).
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        for &b in buf {
            self.write_byte(b);
        }
        Ok(buf.len())
    }

    /// Waits until the last byte left the transmit buffer.
    fn flush(&mut self) -> Result<(), Infallible> {
        while self.read_reg(STATE) & STATE_TX_FULL != 0 {
            core::hint::spin_loop();
        }
        Ok(())
    }
}
