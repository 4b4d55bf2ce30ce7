//! Console lines on the semihosting console, built without `core::fmt`.
//!
//! # Design
//! `hprintln!` with arguments, a `{:?}` of an error holding `f32`s, and formatting the
//! `PanicInfo` pull `core::fmt` (its `Formatter`, integer, float and string-escaping code)
//! into the image: 11.2 KiB of text at opt-level "s", 12.7 KiB at "z" on this board. The board
//! only ever logs fixed strings and `u32`s, so [`Line`] gathers those into a fixed buffer
//! (truncating, never failing) and writes it with one semihosting call.

use cortex_m_semihosting::hio;

/// Longest line; longer ones are truncated.
const LINE_MAX: usize = 160;

/// One console line being built (module docs).
pub struct Line {
    buf: [u8; LINE_MAX],
    len: usize,
}

impl Line {
    /// An empty line.
    pub fn new() -> Self {
        Self {
            buf: [0; LINE_MAX],
            len: 0,
        }
    }

    fn byte(&mut self, b: u8) {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    /// Appends `s`.
    pub fn str(mut self, s: &str) -> Self {
        for &b in s.as_bytes() {
            self.byte(b);
        }
        self
    }

    /// Appends `n` in decimal.
    pub fn num(mut self, mut n: u32) -> Self {
        let mut digits = [0u8; 10];
        let mut i = digits.len();
        // At most 10 digits for a u32, so `i` stays in range.
        while i > 0 {
            i -= 1;
            if let Some(d) = digits.get_mut(i) {
                *d = b'0' + (n % 10) as u8;
            }
            n /= 10;
            if n == 0 {
                break;
            }
        }
        for &b in digits.get(i..).unwrap_or(&[]) {
            self.byte(b);
        }
        self
    }

    /// Writes the line and a newline to the semihosting console (best effort): its stdout,
    /// or with the `defmt` feature its stderr, since stdout then carries defmt frames.
    pub fn print(mut self) {
        self.byte(b'\n');
        #[cfg(not(feature = "defmt"))]
        let out = hio::hstdout();
        #[cfg(feature = "defmt")]
        let out = hio::hstderr();
        if let Ok(mut out) = out {
            let _ = out.write_all(self.buf.get(..self.len).unwrap_or(&[]));
        }
    }
}
