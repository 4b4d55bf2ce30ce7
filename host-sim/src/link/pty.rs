//! The firmware on a QEMU-emulated Cortex-M4F board ([`Machine`]: `mps2-an386` by default,
//! or `b-l475e-iot01a`), reached through a pseudo-terminal.
//!
//! # Design
//! - **Start-up.** [`PtyLink::spawn`] starts QEMU with the board's serial port on a new pty
//!   (`-serial pty`; semihosting on for mps2-an386: the board's log lines and its exit
//!   status), reads QEMU's "char device redirected to /dev/pts/N" line, opens that pty, and
//!   waits until the board is ready before returning, so the first request does not race the
//!   board's boot (gain synthesis): the ready line ([`READY_LINE`]) on mps2-an386, the first
//!   answered heartbeat on b-l475e-iot01a ([`crate::link::machine`]). QEMU sets the pty to raw
//!   mode itself (`qemu_openpty_raw`), so no termios call is needed and std suffices.
//! - **Receive.** [`crate::link::stream::StreamRx`] (shared with the serial-port link): a
//!   reader thread on the pty, bursts ended by [`IDLE_GAP`], and a check every
//!   [`EXIT_POLL`] that QEMU is alive, so a dead QEMU is noticed even if the pty stays quiet.
//!   The emulated UART writes one byte per syscall, which is why the burst logic matters here.
//! - **Failure.** When QEMU dies the pty master closes and the reader sees EIO at once;
//!   `recv` and `send` then return [`LinkError::Closed`] naming QEMU's exit status and the
//!   tail of its console output.
//! - **Stop.** Dropping the link waits up to [`PtyOptions::exit_grace`] (default
//!   [`EXIT_GRACE`]) for QEMU to exit by itself (the mps2-an386 board exits through
//!   semihosting after a Shutdown command), then kills it; a machine without semihosting is
//!   killed at once.
//!
//! A Unix socket (`-serial unix:`) would avoid QEMU's pty reconnect poll (QEMU notices a newly
//! opened pty within up to 1 s; the heartbeat timeout covers it), but the pty is what a real
//! serial port looks like to host-sim, which is the point of this link.

use crate::link::machine::{probe_heartbeat, Machine};
use crate::link::stream::StreamRx;
pub use crate::link::stream::EXIT_POLL;
use crate::link::{Link, LinkError};
use std::ffi::OsString;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

/// Line the board prints on its semihosting console once it listens on UART0 (must match
/// `READY_LINE` in `firmware/boards/mps2-an386/src/main.rs`).
pub const READY_LINE: &str = "mps2-an386: ready";
/// Idle time that ends a burst of received bytes (module docs).
pub const IDLE_GAP: Duration = Duration::from_millis(1);
/// How long dropping the link waits for QEMU to exit by itself before killing it.
pub const EXIT_GRACE: Duration = Duration::from_secs(2);
/// Console output kept for error messages, bytes.
const CONSOLE_KEEP: usize = 4096;

/// How to start QEMU.
#[derive(Debug, Clone)]
pub struct PtyOptions {
    /// QEMU executable; default `qemu-system-arm` (looked up on PATH).
    pub qemu: OsString,
    /// The emulated board; default [`Machine::Mps2An386`].
    pub machine: Machine,
    /// Longest wait for the pty line and the board's ready line; default 10 s.
    pub startup_timeout: Duration,
    /// Further QEMU arguments, e.g. `-icount shift=0,align=off,sleep=off` for the step cost
    /// measurement (`cargo budget`); default none.
    pub extra_args: Vec<OsString>,
    /// How long dropping the link waits for QEMU to exit by itself; default [`EXIT_GRACE`].
    /// Under `-icount` the board's 100 ms shutdown drain is 10^8 instructions of board time,
    /// which takes QEMU longer in wall time.
    pub exit_grace: Duration,
}

impl Default for PtyOptions {
    fn default() -> Self {
        Self {
            qemu: "qemu-system-arm".into(),
            machine: Machine::default(),
            startup_timeout: Duration::from_secs(10),
            extra_args: Vec::new(),
            exit_grace: EXIT_GRACE,
        }
    }
}

/// The board firmware running in a QEMU child process, over a pty.
pub struct PtyLink {
    child: Child,
    port: File,
    rx: StreamRx,
    console: Arc<Mutex<String>>,
    pty_path: PathBuf,
    closed: Option<String>,
    exit_grace: Duration,
    machine: Machine,
    ready_after: Duration,
}

impl std::fmt::Debug for PtyLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PtyLink")
            .field("qemu_pid", &self.child.id())
            .field("pty_path", &self.pty_path)
            .finish_non_exhaustive()
    }
}

fn push_console(console: &Mutex<String>, line: &str) {
    if let Ok(mut c) = console.lock() {
        c.push_str(line);
        c.push('\n');
        if c.len() > 2 * CONSOLE_KEEP {
            let cut = c.len() - CONSOLE_KEEP;
            let cut = (cut..c.len()).find(|&i| c.is_char_boundary(i)).unwrap_or(0);
            c.drain(..cut);
        }
    }
}

/// Forwards QEMU's console lines to the shared buffer and, during start-up, to `lines`.
fn console_thread(
    stream: impl Read + Send + 'static,
    console: Arc<Mutex<String>>,
    lines: Sender<String>,
) {
    thread::spawn(move || {
        // Lossy: a defmt image writes binary frames to semihosting stdout, and the pipe must
        // keep draining or QEMU blocks on it.
        let mut reader = BufReader::new(stream);
        let mut raw = Vec::new();
        while let Ok(n @ 1..) = reader.read_until(b'\n', &mut raw) {
            let text = String::from_utf8_lossy(raw.get(..n).unwrap_or(&[]));
            let line = text.trim_end_matches(['\n', '\r']).to_string();
            raw.clear();
            push_console(&console, &line);
            // The receiver is gone after start-up; later lines only go to the buffer.
            let _ = lines.send(line);
        }
    });
}

impl PtyLink {
    /// Starts `qemu-system-arm` on `firmware` (the board ELF) with default options.
    pub fn spawn(firmware: &Path) -> Result<Self, LinkError> {
        Self::spawn_with(firmware, &PtyOptions::default())
    }

    /// Starts QEMU on `firmware` and waits until the board is ready (module docs).
    pub fn spawn_with(firmware: &Path, opts: &PtyOptions) -> Result<Self, LinkError> {
        let machine = opts.machine;
        if !firmware.is_file() {
            return Err(LinkError::Closed(format!(
                "board firmware {} not found (build it with `{}`)",
                firmware.display(),
                machine.build_command()
            )));
        }
        let spawned = Instant::now();
        let mut child = Command::new(&opts.qemu)
            .args(machine.qemu_args())
            .args(&opts.extra_args)
            .args(["-serial", "pty", "-kernel"])
            .arg(firmware)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                LinkError::Closed(format!(
                    "cannot start {} ({e}); install it with `apt-get install qemu-system-arm`",
                    opts.qemu.to_string_lossy()
                ))
            })?;
        let console = Arc::new(Mutex::new(String::new()));
        let (lines_tx, lines) = mpsc::channel();
        if let Some(out) = child.stdout.take() {
            console_thread(out, console.clone(), lines_tx.clone());
        }
        if let Some(err) = child.stderr.take() {
            console_thread(err, console.clone(), lines_tx);
        }

        let deadline = Instant::now() + opts.startup_timeout;
        let mut pty_path = None;
        let mut port = None;
        let mut ready = false;
        while !ready {
            let wait = deadline.saturating_duration_since(Instant::now());
            let line = match lines.recv_timeout(wait.min(EXIT_POLL)) {
                Ok(line) => line,
                Err(RecvTimeoutError::Timeout) if !wait.is_zero() => {
                    if let Some(status) = child.try_wait()? {
                        let e = closed_message(&mut child, Some(status), &console, "start-up");
                        return Err(LinkError::Closed(e));
                    }
                    continue;
                }
                Err(_) => {
                    let status = child.try_wait()?;
                    let what =
                        format!("start-up (no ready line within {:?})", opts.startup_timeout);
                    let e = closed_message(&mut child, status, &console, &what);
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(LinkError::Closed(e));
                }
            };
            if let Some(rest) = line.split("char device redirected to ").nth(1) {
                let path = PathBuf::from(rest.split_whitespace().next().unwrap_or_default());
                // Open the pty before the board can answer anything, so no reply is dropped.
                let file = OpenOptions::new().read(true).write(true).open(&path);
                match file {
                    Ok(f) => port = Some(f),
                    Err(e) => {
                        let _ = child.kill();
                        let _ = child.wait();
                        return Err(LinkError::Closed(format!(
                            "cannot open QEMU's pty {}: {e}",
                            path.display()
                        )));
                    }
                }
                pty_path = Some(path);
            }
            // Without semihosting the pty line is the last QEMU prints; the probe follows.
            ready = if machine.semihosting() {
                line.contains(READY_LINE)
            } else {
                port.is_some()
            };
        }
        let (Some(port), Some(pty_path)) = (port, pty_path) else {
            let _ = child.kill();
            let _ = child.wait();
            return Err(LinkError::Closed(
                "QEMU did not report a pty for the serial port".into(),
            ));
        };

        let mut rx = StreamRx::spawn(port.try_clone()?, "pty", IDLE_GAP);
        let mut port = port;
        let mut ready_after = spawned.elapsed();
        if !machine.semihosting() {
            let mut alive = || match child.try_wait() {
                Ok(None) => None,
                Ok(Some(status)) => Some(format!("exit {status}")),
                Err(e) => Some(format!("cannot query QEMU's status: {e}")),
            };
            match probe_heartbeat(&mut port, &mut rx, deadline, &mut alive) {
                Ok(answered) => ready_after = answered.duration_since(spawned),
                Err(why) => {
                    let status = child.try_wait().ok().flatten();
                    let what = format!(
                        "start-up on {}: {why} within {:?}",
                        machine.name(),
                        opts.startup_timeout
                    );
                    let e = closed_message(&mut child, status, &console, &what);
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(LinkError::Closed(e));
                }
            }
        }
        Ok(Self {
            child,
            port,
            rx,
            console,
            pty_path,
            closed: None,
            exit_grace: if machine.semihosting() {
                opts.exit_grace
            } else {
                Duration::ZERO
            },
            machine,
            ready_after,
        })
    }

    /// The emulated board.
    pub fn machine(&self) -> Machine {
        self.machine
    }

    /// Wall time from starting QEMU until the board was ready: its ready line (mps2-an386) or
    /// its first answered heartbeat (b-l475e-iot01a; module docs of [`crate::link::machine`]).
    /// Includes QEMU's own start-up and its pty connect poll (up to 1 s, module docs).
    pub fn ready_after(&self) -> Duration {
        self.ready_after
    }

    /// QEMU's process id (tests kill it to check that the host notices).
    pub fn qemu_pid(&self) -> u32 {
        self.child.id()
    }

    /// The pty QEMU put UART0 on.
    pub fn pty_path(&self) -> &Path {
        &self.pty_path
    }

    /// QEMU's console output so far (the board's semihosting log and QEMU's messages), last
    /// few kB.
    pub fn console(&self) -> String {
        self.console.lock().map(|c| c.clone()).unwrap_or_default()
    }

    /// A shared handle on the console buffer of [`PtyLink::console`] that outlives the link:
    /// lines QEMU prints as it exits (after the run that consumed the link) still land in it.
    pub fn console_handle(&self) -> Arc<Mutex<String>> {
        self.console.clone()
    }

    /// The error for a closed link, remembered so later calls give the same message.
    fn closed(&mut self, cause: &str) -> LinkError {
        if self.closed.is_none() {
            // The pty closes as QEMU exits; give the exit status a moment to be reaped.
            let deadline = Instant::now() + Duration::from_millis(500);
            let mut status = self.child.try_wait().ok().flatten();
            while status.is_none() && Instant::now() < deadline {
                thread::sleep(Duration::from_millis(10));
                status = self.child.try_wait().ok().flatten();
            }
            self.closed = Some(closed_message(
                &mut self.child,
                status,
                &self.console,
                cause,
            ));
        }
        LinkError::Closed(self.closed.clone().unwrap_or_default())
    }
}

/// "QEMU (pid N) exited with STATUS (WHAT); console output: ...".
fn closed_message(
    child: &mut Child,
    status: Option<ExitStatus>,
    console: &Mutex<String>,
    what: &str,
) -> String {
    let status = match status {
        Some(s) => format!("exited with {s}"),
        None => "is still running".to_string(),
    };
    let tail = console.lock().map(|c| c.clone()).unwrap_or_default();
    let tail = tail.trim();
    format!(
        "QEMU (pid {}) {status} ({what}); console output: {}",
        child.id(),
        if tail.is_empty() { "(none)" } else { tail }
    )
}

impl Link for PtyLink {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        if let Some(why) = &self.closed {
            return Err(LinkError::Closed(why.clone()));
        }
        if let Some(status) = self.child.try_wait()? {
            let e = closed_message(&mut self.child, Some(status), &self.console, "send");
            self.closed = Some(e.clone());
            return Err(LinkError::Closed(e));
        }
        match self.port.write_all(bytes) {
            Ok(()) => Ok(()),
            Err(e) => Err(self.closed(&format!("pty write failed: {e}"))),
        }
    }

    fn recv(&mut self, out: &mut Vec<u8>, timeout: Duration) -> Result<usize, LinkError> {
        if let Some(why) = &self.closed {
            return Err(LinkError::Closed(why.clone()));
        }
        let child = &mut self.child;
        let mut alive = || match child.try_wait() {
            Ok(None) => None,
            Ok(Some(status)) => Some(format!("waiting for a reply, exit {status}")),
            Err(e) => Some(format!("cannot query QEMU's status: {e}")),
        };
        match self.rx.recv(out, timeout, &mut alive) {
            Ok(n) => Ok(n),
            Err(why) => Err(self.closed(&why)),
        }
    }
}

impl Drop for PtyLink {
    fn drop(&mut self) {
        let deadline = Instant::now() + self.exit_grace;
        while Instant::now() < deadline {
            match self.child.try_wait() {
                Ok(Some(_)) | Err(_) => return,
                Ok(None) => thread::sleep(Duration::from_millis(10)),
            }
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
