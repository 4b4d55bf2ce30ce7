//! Host-side links to the autopilot: the byte transport under the lock-step runner.
//!
//! A [`Link`] moves raw bytes; framing lives in [`session`]. The in-process link runs the
//! real firmware `FirmwareLink` over a pair of byte pipes that implement
//! `embedded_io::Read + Write`, so every byte crosses the same protocol code as on a board.
//! The other links: [`pty`] (an emulated board under QEMU, on one of the [`machine`]s), [`serial`] (a board on a serial
//! port, Unix only), both reading through [`stream`].

pub mod machine;
pub mod pty;
#[cfg(unix)]
pub mod serial;
pub mod session;
pub mod stream;

use crate::keys::KeyMaterial;
use firmware::link::FirmwareLink;
use std::collections::VecDeque;
use std::convert::Infallible;
use std::time::Duration;

/// A link failure.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The peer is gone (process died, port closed).
    #[error("link closed: {0}")]
    Closed(String),
    /// I/O error on the port.
    #[error("link I/O error: {0}")]
    Io(#[from] std::io::Error),
}

/// A byte transport to the vehicle.
pub trait Link {
    /// Sends bytes to the vehicle.
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError>;
    /// Appends received bytes to `out`, waiting up to `timeout` for the first one; returns the
    /// number appended (0 on timeout).
    fn recv(&mut self, out: &mut Vec<u8>, timeout: Duration) -> Result<usize, LinkError>;
    /// Advances the vehicle's board clock where the host owns it (in-process); real boards
    /// have their own timer, so the default does nothing.
    fn board_time(&mut self, _now_ms: u32) -> Result<(), LinkError> {
        Ok(())
    }
    /// The link key of a vehicle the host built itself (in-process), which the session signs
    /// with when no `--key` was given. A board's key is in its image, so the default is none.
    fn vehicle_key(&self) -> Option<KeyMaterial> {
        None
    }
}

/// One direction of an in-process byte pipe (FIFO).
#[derive(Debug, Default)]
pub struct BytePipe {
    buf: VecDeque<u8>,
}

impl BytePipe {
    /// Bytes waiting.
    pub fn len(&self) -> usize {
        self.buf.len()
    }

    /// True if nothing is waiting.
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }
}

impl embedded_io::ErrorType for BytePipe {
    type Error = Infallible;
}

impl embedded_io::Write for BytePipe {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        self.buf.extend(buf.iter().copied());
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
}

impl embedded_io::Read for BytePipe {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
        let n = buf.len().min(self.buf.len());
        for (slot, b) in buf.iter_mut().zip(self.buf.drain(..n)) {
            *slot = b;
        }
        Ok(n)
    }
}

/// The firmware running in this process, behind two byte pipes.
#[derive(Debug)]
pub struct InProcessLink {
    firmware: FirmwareLink,
    key: KeyMaterial,
    to_vehicle: BytePipe,
    to_host: BytePipe,
}

impl InProcessLink {
    /// Wraps a firmware link whose autopilot verifies with `key`.
    pub fn new(firmware: FirmwareLink, key: KeyMaterial) -> Self {
        Self {
            firmware,
            key,
            to_vehicle: BytePipe::default(),
            to_host: BytePipe::default(),
        }
    }

    /// The firmware (for tests that inspect it).
    pub fn firmware(&self) -> &FirmwareLink {
        &self.firmware
    }

    fn pump(&mut self) {
        let mut chunk = [0u8; 64];
        loop {
            let n = embedded_io::Read::read(&mut self.to_vehicle, &mut chunk).unwrap_or(0);
            if n == 0 {
                break;
            }
            // Writing into a BytePipe cannot fail; encode errors are a sizing bug that the
            // protocol tests rule out, and they only drop that reply.
            let _ = self
                .firmware
                .on_bytes(chunk.get(..n).unwrap_or(&[]), &mut self.to_host);
        }
        // Between two exchanges, as a board's main loop between frames: one slice of a
        // pending gain synthesis (deterministic: one per message sent).
        let _ = self.firmware.background();
    }
}

impl Link for InProcessLink {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        let _ = embedded_io::Write::write_all(&mut self.to_vehicle, bytes);
        self.pump();
        Ok(())
    }

    fn recv(&mut self, out: &mut Vec<u8>, _timeout: Duration) -> Result<usize, LinkError> {
        let n = self.to_host.len();
        out.extend(self.to_host.buf.drain(..));
        Ok(n)
    }

    fn board_time(&mut self, now_ms: u32) -> Result<(), LinkError> {
        let _ = self.firmware.tick(now_ms, &mut self.to_host);
        Ok(())
    }

    fn vehicle_key(&self) -> Option<KeyMaterial> {
        Some(self.key)
    }
}
