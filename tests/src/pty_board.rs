//! A board on the far end of a pseudo-terminal pair, for the serial-link tests: the test
//! opens the pty master, runs the firmware's `FirmwareLink` on a thread over it (as a board's
//! UART loop does), and hands host-sim the slave path, so the link's termios set-up, receive
//! thread and failure handling are exercised without hardware.

use host_sim::keys::KeyMaterial;
use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{FromRawFd, OwnedFd};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use firmware::link::FirmwareLink;
use host_sim::link::serial::{SerialLink, SerialOptions};
use host_sim::runner::firmware_link;
use host_sim::scenario::Scenario;

/// The fake board's behaviour, switched by the test mid-run.
pub const ANSWER: u8 = 0;
/// Stop reading and answering, keep the port open (a hung board).
pub const STALL: u8 = 1;
/// Close the port (the board or its adapter went away).
pub const CLOSE: u8 = 2;

/// A new pty pair: the master (the board's end) and the slave's path (host-sim's end). The
/// slave is not opened here, so when host-sim closes it the master sees the hang-up.
pub fn pty_pair() -> (File, PathBuf) {
    // SAFETY: plain libc calls on a descriptor owned below; ptsname_r writes at most
    // `buf.len()` bytes including the NUL.
    unsafe {
        let fd = libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY | libc::O_CLOEXEC);
        assert!(fd >= 0, "posix_openpt: {}", std::io::Error::last_os_error());
        let master = OwnedFd::from_raw_fd(fd);
        assert_eq!(libc::grantpt(fd), 0, "grantpt");
        assert_eq!(libc::unlockpt(fd), 0, "unlockpt");
        let mut buf = [0 as libc::c_char; 128];
        assert_eq!(
            libc::ptsname_r(fd, buf.as_mut_ptr(), buf.len()),
            0,
            "ptsname_r"
        );
        let path = std::ffi::CStr::from_ptr(buf.as_ptr())
            .to_string_lossy()
            .into_owned();
        (File::from(master), PathBuf::from(path))
    }
}

/// The board: the firmware on a thread over the pty master.
pub struct PtyBoard {
    /// What the board does now: [`ANSWER`], [`STALL`] or [`CLOSE`].
    pub mode: Arc<AtomicU8>,
    /// When the board stopped answering or closed the port.
    pub switched: Receiver<Instant>,
    /// The firmware, once the host has closed its end (or the board stopped).
    done: Receiver<FirmwareLink>,
    /// Lets a stalled board go.
    release: Sender<()>,
}

impl PtyBoard {
    /// Starts the board on `master`. Call after host-sim has opened the slave: a pty master
    /// reads EIO while no slave is open.
    pub fn start(mut master: File, mut fw: FirmwareLink) -> Self {
        let mode = Arc::new(AtomicU8::new(ANSWER));
        let (switched_tx, switched) = mpsc::channel();
        let (done_tx, done) = mpsc::channel();
        let (release, release_rx) = mpsc::channel::<()>();
        let m = mode.clone();
        thread::spawn(move || {
            let boot = Instant::now();
            let mut buf = [0u8; 256];
            let mut replies = Vec::new();
            loop {
                // EIO or end of file: host-sim closed its end.
                let n = match master.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => n,
                };
                match m.load(Ordering::Relaxed) {
                    STALL => {
                        let _ = switched_tx.send(Instant::now());
                        let _ = release_rx.recv();
                        break;
                    }
                    CLOSE => {
                        let _ = switched_tx.send(Instant::now());
                        drop(master);
                        let _ = done_tx.send(fw);
                        return;
                    }
                    _ => {}
                }
                let now_ms = u32::try_from(boot.elapsed().as_millis()).unwrap_or(u32::MAX);
                replies.clear();
                fw.tick(now_ms, &mut replies).unwrap();
                fw.on_bytes(&buf[..n], &mut replies).unwrap();
                let _ = fw.background();
                // One write per step's replies, as a UART DMA transfer would send them.
                if !replies.is_empty() && master.write_all(&replies).is_err() {
                    break;
                }
            }
            let _ = done_tx.send(fw);
        });
        Self {
            mode,
            switched,
            done,
            release,
        }
    }

    /// The firmware after the run, waited for a bounded time.
    pub fn finish(self) -> FirmwareLink {
        let _ = self.release.send(());
        self.done
            .recv_timeout(Duration::from_secs(10))
            .expect("the board thread ends once host-sim closes its end of the pty")
    }
}

/// Raw 8N1 at 115,200 baud, the default idle gap.
pub fn opts_115200() -> SerialOptions {
    SerialOptions {
        baud: 115_200,
        idle_gap: None,
    }
}

/// Host-sim's serial link on the slave, and the board started on the master. The board
/// verifies with the development key, as a `cargo board` image does (host-sim signs with it
/// when the board announces it).
pub fn board_and_link(s: &Scenario) -> (PtyBoard, SerialLink) {
    board_and_link_with_key(s, &KeyMaterial::development())
}

/// [`board_and_link`] with the board verifying with `key` (host-sim needs `--key`).
pub fn board_and_link_with_key(s: &Scenario, key: &KeyMaterial) -> (PtyBoard, SerialLink) {
    let (master, slave) = pty_pair();
    let (link, budget) = SerialLink::open_for_rate(&slave, &opts_115200(), s.control_rate_hz)
        .unwrap_or_else(|e| panic!("opening {}: {e}", slave.display()));
    assert!(budget.busier_share < 1.0, "{budget:?}");
    let session = host_sim::keys::random_session().unwrap();
    let board = PtyBoard::start(master, firmware_link(s, key, session).unwrap());
    (board, link)
}
