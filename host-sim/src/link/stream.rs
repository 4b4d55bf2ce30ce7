//! The receive side shared by the byte-stream links (QEMU's pty, a serial port): a reader
//! thread and idle-gap burst collection.
//!
//! # Design
//! - **Reader thread.** Blocking reads on the port, forwarded as chunks over a channel, so
//!   [`StreamRx::recv`] can wait with a timeout without non-blocking I/O or `poll`.
//! - **Bursts.** After the first bytes, `recv` keeps collecting until the line has been idle
//!   for the link's idle gap (UART idle-line detection): the actuator command and the
//!   telemetry of a step then arrive in one call, as the in-process link delivers them.
//! - **Closure.** End of file or a read error other than `EINTR` ends the thread with a
//!   cause; `recv` reports it (after delivering bytes that arrived before it) and keeps
//!   reporting the same cause on later calls.
//! - **Liveness.** While it waits, `recv` calls the link's `alive` check every
//!   [`EXIT_POLL`], so a dead peer process is noticed even if the port stays quiet.

use std::io::Read;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, TryRecvError};
use std::thread;
use std::time::{Duration, Instant};

/// How often a waiting `recv` runs the link's liveness check.
pub const EXIT_POLL: Duration = Duration::from_millis(50);

enum RxEvent {
    Bytes(Vec<u8>),
    Closed(String),
}

/// Received bytes from a reader thread, collected in bursts (module docs).
#[derive(Debug)]
pub struct StreamRx {
    rx: Receiver<RxEvent>,
    idle_gap: Duration,
    closed: Option<String>,
}

impl StreamRx {
    /// Starts a reader thread on `port`; `label` names the port in closure causes (e.g.
    /// "pty", "serial port /dev/ttyUSB0"); a burst ends after `idle_gap` without bytes.
    pub fn spawn(mut port: impl Read + Send + 'static, label: &str, idle_gap: Duration) -> Self {
        let (tx, rx) = mpsc::channel();
        let label = label.to_string();
        thread::spawn(move || {
            let mut buf = [0u8; 4096];
            loop {
                match port.read(&mut buf) {
                    Ok(0) => {
                        let why = format!("{label}: end of file (the far end hung up)");
                        let _ = tx.send(RxEvent::Closed(why));
                        break;
                    }
                    Ok(n) => {
                        let chunk = buf.get(..n).unwrap_or(&[]).to_vec();
                        if tx.send(RxEvent::Bytes(chunk)).is_err() {
                            break;
                        }
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => {
                        // EIO on a pty whose other end closed or a tty that hung up; ENXIO
                        // on a device that went away.
                        let why = format!("{label}: read failed: {e}");
                        let _ = tx.send(RxEvent::Closed(why));
                        break;
                    }
                }
            }
        });
        Self {
            rx,
            idle_gap,
            closed: None,
        }
    }

    /// The idle time that ends a burst.
    pub fn idle_gap(&self) -> Duration {
        self.idle_gap
    }

    /// The closure cause, if the reader has stopped and `recv` has reported it.
    pub fn closed(&self) -> Option<&str> {
        self.closed.as_deref()
    }

    fn close(&mut self, why: String) -> String {
        self.closed.get_or_insert(why).clone()
    }

    /// Appends one burst of received bytes to `out`, waiting up to `timeout` for its first
    /// bytes; returns the number appended (0 on timeout). `alive` is called every
    /// [`EXIT_POLL`] while waiting and returns a cause if the peer is known to be gone.
    /// `Err(cause)` when the port is closed.
    pub fn recv(
        &mut self,
        out: &mut Vec<u8>,
        timeout: Duration,
        alive: &mut dyn FnMut() -> Option<String>,
    ) -> Result<usize, String> {
        if let Some(why) = &self.closed {
            return Err(why.clone());
        }
        let deadline = Instant::now() + timeout;
        let mut n = 0usize;
        // Wait for the first bytes (or the deadline), checking that the peer is alive.
        loop {
            let wait = deadline.saturating_duration_since(Instant::now());
            let event = if wait.is_zero() {
                match self.rx.try_recv() {
                    Ok(ev) => Some(ev),
                    Err(TryRecvError::Empty) => None,
                    Err(TryRecvError::Disconnected) => {
                        return Err(self.close("reader thread stopped".into()))
                    }
                }
            } else {
                match self.rx.recv_timeout(wait.min(EXIT_POLL)) {
                    Ok(ev) => Some(ev),
                    Err(RecvTimeoutError::Timeout) => {
                        if let Some(why) = alive() {
                            return Err(self.close(why));
                        }
                        continue;
                    }
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(self.close("reader thread stopped".into()))
                    }
                }
            };
            match event {
                Some(RxEvent::Bytes(b)) => {
                    n += b.len();
                    out.extend_from_slice(&b);
                    break;
                }
                Some(RxEvent::Closed(why)) => return Err(self.close(why)),
                None => return Ok(0),
            }
        }
        // Collect the rest of the burst (module docs).
        loop {
            match self.rx.recv_timeout(self.idle_gap) {
                Ok(RxEvent::Bytes(b)) => {
                    n += b.len();
                    out.extend_from_slice(&b);
                }
                // Deliver what arrived; the closure is reported on the next call.
                Ok(RxEvent::Closed(why)) => {
                    self.close(why);
                    break;
                }
                Err(_) => break,
            }
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    #[test]
    fn delivers_the_bytes_then_the_end_of_file_cause() {
        let mut rx = StreamRx::spawn(Cursor::new(vec![1u8, 2, 3]), "test port", EXIT_POLL);
        let mut out = Vec::new();
        let mut total = 0;
        // The reader may deliver the bytes and the end of file in one burst or two.
        let err = loop {
            match rx.recv(&mut out, Duration::from_secs(5), &mut || None) {
                Ok(n) => total += n,
                Err(e) => break e,
            }
        };
        assert_eq!((total, out.as_slice()), (3, &[1u8, 2, 3][..]));
        assert!(
            err.contains("test port") && err.contains("end of file"),
            "{err}"
        );
        // The same cause again, without waiting.
        let again = rx.recv(&mut out, Duration::from_secs(5), &mut || None);
        assert_eq!(again, Err(err));
    }

    #[test]
    fn a_dead_peer_ends_the_wait() {
        // A reader that never returns: the pipe's write end stays open in this test.
        let (reader, _writer) = std::io::pipe().expect("pipe");
        let mut rx = StreamRx::spawn(reader, "pipe", Duration::from_millis(1));
        let mut out = Vec::new();
        let r = rx.recv(&mut out, Duration::from_secs(60), &mut || {
            Some("peer exited".into())
        });
        assert_eq!(r, Err("peer exited".to_string()));
        assert!(out.is_empty());
    }
}
