//! A real board over a serial port (a UART behind a USB adapter, an on-board UART, or a pty):
//! raw 8N1 at a chosen baud rate, no flow control.
//!
//! # Design
//! - **Open.** `O_RDWR | O_NOCTTY | O_NONBLOCK` (the port must not become the controlling
//!   terminal, and the open must not wait for carrier detect), `TIOCEXCL` (a second opener is
//!   refused), then termios: `cfmakeraw` (no echo, no line editing, no CR/LF translation, no
//!   signals), 8 data bits, no parity, one stop bit, `CLOCAL | CREAD`, no `CRTSCTS` and no
//!   `IXON`/`IXOFF` (no hardware or software flow control: `0x11`/`0x13` are payload bytes),
//!   `VMIN = 1, VTIME = 0` (a read returns as soon as one byte is there). The speed is read
//!   back after `tcsetattr`, since a driver may accept the call and keep its old rate.
//!   `O_NONBLOCK` is then cleared and both queues are flushed, so bytes from before the run
//!   are not taken for replies.
//! - **Receive.** [`crate::link::stream::StreamRx`], as the pty link: a reader thread and
//!   bursts ended by an idle gap, here at least [`IDLE_GAP_CHARS`] character times at the
//!   baud rate (a USB adapter delivers a step's reply in several packets). Adapters with a
//!   latency timer (FTDI: 16 ms by default, `/sys/bus/usb-serial/devices/ttyUSB0/latency_timer`)
//!   need `--idle-gap-ms` above it, or the telemetry of a step arrives after its command.
//! - **Failure.** A port that disappears (USB adapter unplugged, the far end of a pty closed)
//!   shows as EIO, ENXIO or end of file on the reader, or as its device node vanishing; the
//!   link then returns [`LinkError::Closed`] naming the port and the cause. A far end that
//!   stops answering is the session's reply timeout (`RunOptions::timeout`): the session has
//!   no resends, since a resent sensor frame is refused by the firmware's sequence check.
//! - **Budget.** [`link_budget`]: the busier direction of a control step must fit the baud
//!   rate at the scenario's loop rate (8N1: [`BITS_PER_BYTE_8N1`] bits per byte), from the
//!   protocol's worst-case frame sizes.

mod budget;

pub use budget::{link_budget, LinkBudget, BITS_PER_BYTE_8N1, STEP_BYTES_DOWN, STEP_BYTES_UP};

use crate::link::stream::StreamRx;
use crate::link::{Link, LinkError};
use nix::errno::Errno;
use nix::fcntl::{fcntl, FcntlArg, OFlag};
use nix::poll::{poll, PollFd, PollFlags};
use nix::sys::stat::Mode;
use nix::sys::termios::{
    cfgetispeed, cfgetospeed, cfmakeraw, cfsetspeed, tcflush, tcgetattr, tcsetattr, BaudRate,
    ControlFlags, FlushArg, InputFlags, LocalFlags, SetArg, SpecialCharacterIndices,
};
use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{AsFd, AsRawFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Character times of silence that end a received burst (module docs).
pub const IDLE_GAP_CHARS: u32 = 32;
/// Shortest burst idle gap, whatever the baud rate.
pub const MIN_IDLE_GAP: Duration = crate::link::pty::IDLE_GAP;
/// Default baud rate (`--baud`).
pub const DEFAULT_BAUD: u32 = 115_200;

/// The rates termios can set here, baud, with their termios codes.
const RATES: &[(u32, BaudRate)] = &[
    (1200, BaudRate::B1200),
    (2400, BaudRate::B2400),
    (4800, BaudRate::B4800),
    (9600, BaudRate::B9600),
    (19_200, BaudRate::B19200),
    (38_400, BaudRate::B38400),
    (57_600, BaudRate::B57600),
    (115_200, BaudRate::B115200),
    (230_400, BaudRate::B230400),
    #[cfg(target_os = "linux")]
    (460_800, BaudRate::B460800),
    #[cfg(target_os = "linux")]
    (500_000, BaudRate::B500000),
    #[cfg(target_os = "linux")]
    (576_000, BaudRate::B576000),
    #[cfg(target_os = "linux")]
    (921_600, BaudRate::B921600),
    #[cfg(target_os = "linux")]
    (1_000_000, BaudRate::B1000000),
    #[cfg(target_os = "linux")]
    (1_500_000, BaudRate::B1500000),
    #[cfg(target_os = "linux")]
    (2_000_000, BaudRate::B2000000),
    #[cfg(target_os = "linux")]
    (3_000_000, BaudRate::B3000000),
    #[cfg(target_os = "linux")]
    (4_000_000, BaudRate::B4000000),
];

/// The baud rates [`SerialLink::open`] accepts, ascending.
pub fn supported_bauds() -> impl Iterator<Item = u32> {
    RATES.iter().map(|&(b, _)| b)
}

fn supported_list() -> String {
    supported_bauds()
        .map(|b| b.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Why a serial port could not be opened or used for a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SerialError {
    /// `open` failed.
    #[error("cannot open serial port {}: {source}{hint}", path.display())]
    Open {
        /// The port.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
        /// What to do about it, if known.
        hint: &'static str,
    },
    /// The path is not a terminal device.
    #[error("{} is not a serial port (not a terminal device)", path.display())]
    NotATerminal {
        /// The path.
        path: PathBuf,
    },
    /// The baud rate is not one termios can set.
    #[error(
        "baud rate {baud} is not supported; supported rates: {}",
        supported_list()
    )]
    UnsupportedBaud {
        /// The rate asked for.
        baud: u32,
    },
    /// The driver accepted the settings but does not run at the rate asked for.
    #[error("serial port {} did not take {baud} baud (it reports {actual}); supported rates: {}", path.display(), supported_list())]
    BaudNotApplied {
        /// The port.
        path: PathBuf,
        /// The rate asked for.
        baud: u32,
        /// The rate read back, or "an unknown code".
        actual: String,
    },
    /// A termios or ioctl call failed.
    #[error("serial port {}: {call} failed: {source}", path.display())]
    Termios {
        /// The port.
        path: PathBuf,
        /// The call.
        call: &'static str,
        /// The OS error.
        source: std::io::Error,
    },
    /// The loop rate needs more than the baud rate carries.
    #[error(
        "{baud} baud cannot carry a {rate_hz} Hz loop: the busier direction needs {needed_baud} \
         baud ({STEP_BYTES_DOWN} B/step down, {STEP_BYTES_UP} B/step up at 8N1); use --baud \
         {suggested} or a lower control_rate_hz"
    )]
    LinkTooSlow {
        /// The rate asked for.
        baud: u32,
        /// The scenario's loop rate, Hz.
        rate_hz: f64,
        /// Smallest baud rate that carries the busier direction.
        needed_baud: u64,
        /// Smallest supported rate that also fits a lock-step round trip in one period.
        suggested: String,
    },
}

/// How to open a serial port.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SerialOptions {
    /// Baud rate, one of [`supported_bauds`]; default [`DEFAULT_BAUD`].
    pub baud: u32,
    /// Silence that ends a received burst; `None`: [`IDLE_GAP_CHARS`] character times at the
    /// baud rate, at least [`MIN_IDLE_GAP`].
    pub idle_gap: Option<Duration>,
}

impl Default for SerialOptions {
    fn default() -> Self {
        Self {
            baud: DEFAULT_BAUD,
            idle_gap: None,
        }
    }
}

impl SerialOptions {
    /// The idle gap in use (see [`SerialOptions::idle_gap`]).
    pub fn effective_idle_gap(&self) -> Duration {
        self.idle_gap.unwrap_or_else(|| {
            let bits = f64::from(IDLE_GAP_CHARS * BITS_PER_BYTE_8N1);
            Duration::from_secs_f64(bits / f64::from(self.baud.max(1))).max(MIN_IDLE_GAP)
        })
    }
}

/// A board on a serial port (module docs).
#[derive(Debug)]
pub struct SerialLink {
    port: File,
    rx: StreamRx,
    path: PathBuf,
    baud: u32,
    closed: Option<String>,
    /// Tells the reader thread to let go of its descriptor when the link is dropped.
    stop: Arc<AtomicBool>,
}

impl Drop for SerialLink {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// How often the reader thread checks whether the link was dropped, ms.
const STOP_POLL_MS: u8 = 50;

/// The reader thread's end of the port: a blocking read that gives up (end of file) within
/// [`STOP_POLL_MS`] of the link being dropped, so the port is really closed then (a pty's
/// other end sees the hang-up; `TIOCEXCL` is released for the next opener).
struct StoppableReader {
    port: File,
    stop: Arc<AtomicBool>,
}

impl Read for StoppableReader {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        loop {
            if self.stop.load(Ordering::Relaxed) {
                return Ok(0);
            }
            let mut fds = [PollFd::new(self.port.as_fd(), PollFlags::POLLIN)];
            match poll(&mut fds, STOP_POLL_MS) {
                Err(Errno::EINTR) | Ok(0) => {}
                Err(e) => return Err(e.into()),
                // Readable, or hung up / in error: the read says which (bytes, EOF or EIO).
                Ok(_) => return self.port.read(buf),
            }
        }
    }
}

fn termios_error<'a>(path: &'a Path, call: &'static str) -> impl Fn(Errno) -> SerialError + 'a {
    move |e| SerialError::Termios {
        path: path.to_path_buf(),
        call,
        source: e.into(),
    }
}

// `TIOCEXCL`: no further opens of the terminal (except by root) until it is closed.
nix::ioctl_none_bad!(tiocexcl, nix::libc::TIOCEXCL);

/// Opens `path` and sets it to raw 8N1 at `speed` without flow control (module docs).
fn open_raw(path: &Path, baud: u32, speed: BaudRate) -> Result<File, SerialError> {
    let open_err = |e: Errno| {
        let hint = match e {
            Errno::EACCES => " (add the user to the `dialout` group, or check the permissions)",
            Errno::ENOENT => " (is the board plugged in? see `ls /dev/ttyUSB* /dev/ttyACM*`)",
            Errno::EBUSY => " (another program has it open exclusively)",
            Errno::ENXIO | Errno::ENODEV => " (the device node exists but the device is gone)",
            _ => "",
        };
        SerialError::Open {
            path: path.to_path_buf(),
            source: e.into(),
            hint,
        }
    };
    let flags = OFlag::O_RDWR | OFlag::O_NOCTTY | OFlag::O_NONBLOCK | OFlag::O_CLOEXEC;
    let fd: OwnedFd = nix::fcntl::open(path, flags, Mode::empty()).map_err(open_err)?;
    if !nix::unistd::isatty(&fd).unwrap_or(false) {
        return Err(SerialError::NotATerminal {
            path: path.to_path_buf(),
        });
    }
    // SAFETY: `fd` is an open terminal descriptor; TIOCEXCL takes no argument.
    unsafe { tiocexcl(fd.as_raw_fd()) }.map_err(termios_error(path, "ioctl(TIOCEXCL)"))?;
    let mut tio = tcgetattr(&fd).map_err(termios_error(path, "tcgetattr"))?;
    cfmakeraw(&mut tio);
    tio.control_flags &= !(ControlFlags::CSIZE
        | ControlFlags::PARENB
        | ControlFlags::CSTOPB
        | ControlFlags::CRTSCTS);
    tio.control_flags |= ControlFlags::CS8 | ControlFlags::CLOCAL | ControlFlags::CREAD;
    tio.input_flags &= !(InputFlags::IXON | InputFlags::IXOFF | InputFlags::IXANY);
    tio.control_chars[SpecialCharacterIndices::VMIN as usize] = 1;
    tio.control_chars[SpecialCharacterIndices::VTIME as usize] = 0;
    cfsetspeed(&mut tio, speed).map_err(|_| SerialError::UnsupportedBaud { baud })?;
    tcsetattr(&fd, SetArg::TCSANOW, &tio).map_err(termios_error(path, "tcsetattr"))?;
    let back = tcgetattr(&fd).map_err(termios_error(path, "tcgetattr"))?;
    let (ispeed, ospeed) = (cfgetispeed(&back), cfgetospeed(&back));
    if ispeed != speed || ospeed != speed {
        let actual = RATES.iter().find(|&&(_, s)| s == ospeed).map_or_else(
            || "an unknown rate code".to_string(),
            |(b, _)| format!("{b}"),
        );
        return Err(SerialError::BaudNotApplied {
            path: path.to_path_buf(),
            baud,
            actual,
        });
    }
    let c = back.control_flags;
    let raw_settings = !back
        .local_flags
        .intersects(LocalFlags::ICANON | LocalFlags::ECHO)
        && c & ControlFlags::CSIZE == ControlFlags::CS8
        && !c.intersects(ControlFlags::PARENB | ControlFlags::CSTOPB | ControlFlags::CRTSCTS);
    if !raw_settings {
        return Err(SerialError::Termios {
            path: path.to_path_buf(),
            call: "tcsetattr (raw 8N1 read back differently)",
            source: std::io::Error::other("settings not applied"),
        });
    }
    let fl = fcntl(&fd, FcntlArg::F_GETFL).map_err(termios_error(path, "fcntl(F_GETFL)"))?;
    let blocking = OFlag::from_bits_truncate(fl) & !OFlag::O_NONBLOCK;
    fcntl(&fd, FcntlArg::F_SETFL(blocking))
        .map_err(termios_error(path, "fcntl(clear O_NONBLOCK)"))?;
    tcflush(&fd, FlushArg::TCIOFLUSH).map_err(termios_error(path, "tcflush"))?;
    Ok(File::from(fd))
}

impl SerialLink {
    /// Opens `path` as raw 8N1 at `opts.baud` without flow control (module docs).
    pub fn open(path: &Path, opts: &SerialOptions) -> Result<Self, SerialError> {
        let speed = RATES
            .iter()
            .find(|&&(b, _)| b == opts.baud)
            .map(|&(_, s)| s)
            .ok_or(SerialError::UnsupportedBaud { baud: opts.baud })?;
        let port = open_raw(path, opts.baud, speed)?;
        let reader = port.try_clone().map_err(|source| SerialError::Termios {
            path: path.to_path_buf(),
            call: "dup",
            source,
        })?;
        let label = format!("serial port {}", path.display());
        let stop = Arc::new(AtomicBool::new(false));
        let reader = StoppableReader {
            port: reader,
            stop: stop.clone(),
        };
        Ok(Self {
            rx: StreamRx::spawn(reader, &label, opts.effective_idle_gap()),
            port,
            path: path.to_path_buf(),
            baud: opts.baud,
            closed: None,
            stop,
        })
    }

    /// Checks the baud rate, then that it carries a loop at `rate_hz` ([`link_budget`]), then
    /// opens the port: what `host-sim run --link serial:PATH` does before a run.
    pub fn open_for_rate(
        path: &Path,
        opts: &SerialOptions,
        rate_hz: f64,
    ) -> Result<(Self, LinkBudget), SerialError> {
        if !supported_bauds().any(|b| b == opts.baud) {
            return Err(SerialError::UnsupportedBaud { baud: opts.baud });
        }
        let budget = link_budget(opts.baud, rate_hz)?;
        Ok((Self::open(path, opts)?, budget))
    }

    /// The port's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The baud rate in use.
    pub fn baud(&self) -> u32 {
        self.baud
    }

    fn closed(&mut self, cause: &str) -> LinkError {
        let why = self.closed.get_or_insert_with(|| {
            format!("{cause}: the port disappeared (unplugged?) or its far end closed")
        });
        LinkError::Closed(why.clone())
    }
}

impl Link for SerialLink {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        if let Some(why) = &self.closed {
            return Err(LinkError::Closed(why.clone()));
        }
        match self.port.write_all(bytes) {
            Ok(()) => Ok(()),
            Err(e) => {
                let cause = format!("serial port {}: write failed: {e}", self.path.display());
                Err(self.closed(&cause))
            }
        }
    }

    fn recv(&mut self, out: &mut Vec<u8>, timeout: Duration) -> Result<usize, LinkError> {
        if let Some(why) = &self.closed {
            return Err(LinkError::Closed(why.clone()));
        }
        let path = &self.path;
        // A vanished device node (a USB adapter unplugged, a pty whose master closed).
        let mut alive =
            || (!path.exists()).then(|| format!("serial port {} no longer exists", path.display()));
        match self.rx.recv(out, timeout, &mut alive) {
            Ok(n) => Ok(n),
            Err(why) => Err(self.closed(&why)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idle_gap_scales_with_the_baud_rate() {
        let at = |baud| SerialOptions {
            baud,
            idle_gap: None,
        };
        assert_eq!(at(4_000_000).effective_idle_gap(), MIN_IDLE_GAP);
        let slow = at(9600).effective_idle_gap().as_secs_f64();
        assert!((slow - 320.0 / 9600.0).abs() < 1e-9, "{slow}");
    }

    #[test]
    fn an_unsupported_rate_lists_the_supported_ones() {
        let e = SerialLink::open(
            Path::new("/dev/null"),
            &SerialOptions {
                baud: 12_345,
                idle_gap: None,
            },
        )
        .expect_err("12345 baud");
        let msg = e.to_string();
        assert!(
            matches!(e, SerialError::UnsupportedBaud { baud: 12_345 }),
            "{msg}"
        );
        assert!(
            msg.contains("9600, 19200") && msg.contains("115200"),
            "{msg}"
        );
    }

    #[test]
    fn a_file_that_is_not_a_terminal_is_refused() {
        let e = SerialLink::open(Path::new("/dev/null"), &SerialOptions::default())
            .expect_err("/dev/null is no tty");
        assert!(matches!(e, SerialError::NotATerminal { .. }), "{e}");
    }
}
