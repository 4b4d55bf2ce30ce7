//! host-sim's serial-port link (`host_sim::link::serial`, `--link serial:PATH --baud N`)
//! against a board on the other end of a pseudo-terminal pair
//! (`integration_tests::pty_board`), so the link's termios set-up, receive thread and failure
//! handling are exercised without hardware.
#![cfg(target_os = "linux")]

use std::sync::atomic::Ordering;
use std::time::Duration;

use host_sim::link::serial::{SerialError, SerialLink, SerialOptions};
use host_sim::link::session::SessionError;
use host_sim::link::LinkError;
use host_sim::runner::{run, run_in_process, RunOptions};
use host_sim::scenario::Scenario;
use integration_tests::pty_board::{board_and_link, pty_pair, CLOSE, STALL};

#[test]
fn case_study_over_a_pty_serial_link_matches_in_process() {
    let s = Scenario::case_study().unwrap();
    let reference = run_in_process(&s, &RunOptions::default(), &mut |_| {}).unwrap();
    let (board, link) = board_and_link(&s);
    let serial = run(&s, link, &RunOptions::default(), &mut |_| {}).unwrap();
    let fw = board.finish();

    // The same firmware code and the same host code on both sides of the same protocol: the
    // run must be identical, not just close.
    assert_eq!(serial.samples.len(), reference.samples.len());
    for (k, (a, b)) in reference.samples.iter().zip(&serial.samples).enumerate() {
        assert!(
            a.rpm.to_bits() == b.rpm.to_bits()
                && a.delta_d_rad.to_bits() == b.delta_d_rad.to_bits()
                && a.delta_s_rad.to_bits() == b.delta_s_rad.to_bits(),
            "step {k}: in-process {a:?} vs serial {b:?}"
        );
    }
    assert_eq!(
        serde_json::to_value(&serial.summary).unwrap(),
        serde_json::to_value(&reference.summary).unwrap()
    );
    // Raw mode: no byte was echoed, translated or swallowed by a line discipline, so both
    // receivers accepted every frame and dropped none.
    let host = serial.host_counters;
    let vehicle = fw.counters();
    let dropped = |c: protocol::LinkCounters| {
        c.crc_errors + c.cobs_errors + c.decode_errors + c.overflow_errors
    };
    assert_eq!(
        (dropped(host), dropped(vehicle)),
        (0, 0),
        "{host:?} {vehicle:?}"
    );
    assert_eq!(host.frames_ok, reference.host_counters.frames_ok);
    assert_eq!(serial.bytes_up_down, reference.bytes_up_down);
    assert!(fw.autopilot.shutdown_requested());
}

#[test]
fn unsupported_baud_is_a_clear_error() {
    let (_master, slave) = pty_pair();
    let e = SerialLink::open(
        &slave,
        &SerialOptions {
            baud: 100_000,
            idle_gap: None,
        },
    )
    .expect_err("100000 baud is no termios rate");
    let msg = e.to_string();
    assert!(
        matches!(e, SerialError::UnsupportedBaud { baud: 100_000 }),
        "{msg}"
    );
    assert!(
        msg.contains("100000") && msg.contains("57600, 115200, 230400"),
        "{msg}"
    );
}

#[test]
fn a_baud_rate_too_low_for_the_loop_rate_is_refused_before_opening() {
    let s = Scenario::case_study().unwrap();
    let e = SerialLink::open_for_rate(
        std::path::Path::new("/nonexistent/tty"),
        &SerialOptions {
            baud: 9600,
            idle_gap: None,
        },
        s.control_rate_hz,
    )
    .expect_err("9600 baud cannot carry the 10 Hz case study");
    assert!(
        matches!(e, SerialError::LinkTooSlow { baud: 9600, .. }),
        "{e}"
    );
}

#[test]
fn far_end_closing_mid_run_is_a_clear_error_before_the_timeout() {
    let s = Scenario::case_study().unwrap();
    let (board, link) = board_and_link(&s);
    let path = link.path().to_path_buf();
    let opts = RunOptions {
        timeout: Duration::from_secs(2),
        key: None,
        ..RunOptions::default()
    };
    let mode = board.mode.clone();
    let result = run(&s, link, &opts, &mut |f| {
        if f >= 0.1 {
            mode.store(CLOSE, Ordering::Relaxed);
        }
    });
    let e = result.expect_err("a run whose far end closed must fail");
    let closed_at = board
        .switched
        .try_recv()
        .expect("the board closed the port");
    let noticed = closed_at.elapsed();
    let msg = format!("{e:#}");
    println!("noticed after {noticed:?}: {msg}");
    assert!(
        matches!(
            e.downcast_ref::<SessionError>(),
            Some(SessionError::Link(LinkError::Closed(_)))
        ),
        "a closed port is a link error, not a timeout: {msg}"
    );
    assert!(msg.contains(&path.display().to_string()), "{msg}");
    assert!(
        msg.contains("disappeared") || msg.contains("far end"),
        "{msg}"
    );
    assert!(
        noticed < opts.timeout,
        "the closure was noticed only after {noticed:?}"
    );
    board.finish();
}

#[test]
fn stalled_far_end_is_reported_within_the_timeout() {
    let s = Scenario::case_study().unwrap();
    let (board, link) = board_and_link(&s);
    let opts = RunOptions {
        timeout: Duration::from_millis(500),
        key: None,
        ..RunOptions::default()
    };
    let mode = board.mode.clone();
    let result = run(&s, link, &opts, &mut |f| {
        if f >= 0.1 {
            mode.store(STALL, Ordering::Relaxed);
        }
    });
    let e = result.expect_err("a run whose board stopped answering must fail");
    let stalled_at = board.switched.try_recv().expect("the board stalled");
    let noticed = stalled_at.elapsed();
    println!("noticed after {noticed:?}: {e:#}");
    match e.downcast_ref::<SessionError>() {
        Some(SessionError::Timeout { what, timeout, .. }) => {
            assert_eq!((*what, *timeout), ("actuator command", opts.timeout));
        }
        other => panic!("expected a reply timeout, got {other:?}: {e:#}"),
    }
    // Reported once the reply timeout ran out (the session's deadline starts just before the
    // board saw the frame), not much later.
    assert!(
        noticed < opts.timeout + Duration::from_secs(1),
        "the stall was reported only after {noticed:?}"
    );
    board.finish();
}

/// The settings of the port as the kernel holds them, read through a second descriptor of
/// the same pty slave (root may open it despite `TIOCEXCL`; anyone may read the flag).
fn port_settings(path: &std::path::Path) -> Option<(libc::termios, libc::c_int)> {
    use std::os::fd::AsRawFd;
    use std::os::unix::fs::OpenOptionsExt;
    let f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .custom_flags(libc::O_NOCTTY | libc::O_NONBLOCK)
        .open(path)
        .ok()?;
    // SAFETY: tcgetattr fills the plain C struct; TIOCGEXCL writes one int.
    unsafe {
        let mut tio: libc::termios = std::mem::zeroed();
        assert_eq!(libc::tcgetattr(f.as_raw_fd(), &mut tio), 0, "tcgetattr");
        let mut excl: libc::c_int = -1;
        assert_eq!(
            libc::ioctl(f.as_raw_fd(), libc::TIOCGEXCL, &mut excl),
            0,
            "TIOCGEXCL"
        );
        Some((tio, excl))
    }
}

#[test]
fn the_port_is_held_exclusively_raw_8n1_at_the_baud_read_back() {
    let (_master, slave) = pty_pair();
    let link = SerialLink::open(
        &slave,
        &SerialOptions {
            baud: 38_400,
            idle_gap: None,
        },
    )
    .expect("open the pty slave");
    assert_eq!(link.baud(), 38_400);
    match port_settings(&slave) {
        // Not root: TIOCEXCL refused the second open, which is the point.
        None => {}
        Some((tio, excl)) => {
            assert_eq!(excl, 1, "TIOCEXCL is set");
            // SAFETY: reads fields of a filled struct.
            let (ispeed, ospeed) = unsafe { (libc::cfgetispeed(&tio), libc::cfgetospeed(&tio)) };
            assert_eq!((ispeed, ospeed), (libc::B38400, libc::B38400));
            assert_eq!(tio.c_cflag & libc::CSIZE, libc::CS8);
            assert_eq!(
                tio.c_cflag & (libc::PARENB | libc::CSTOPB | libc::CRTSCTS),
                0
            );
            assert_ne!(tio.c_cflag & (libc::CLOCAL | libc::CREAD), 0);
            assert_eq!(tio.c_lflag & (libc::ICANON | libc::ECHO | libc::ISIG), 0);
            assert_eq!(tio.c_iflag & (libc::IXON | libc::IXOFF | libc::ICRNL), 0);
            assert_eq!(tio.c_oflag & libc::OPOST, 0);
            assert_eq!((tio.c_cc[libc::VMIN], tio.c_cc[libc::VTIME]), (1, 0));
        }
    }
}

#[test]
fn a_second_open_of_a_held_port_is_refused_unless_root() {
    let (_master, slave) = pty_pair();
    let _first = SerialLink::open(&slave, &SerialOptions::default()).expect("first open");
    // SAFETY: geteuid has no preconditions.
    let root = unsafe { libc::geteuid() } == 0;
    match SerialLink::open(&slave, &SerialOptions::default()) {
        Err(SerialError::Open { source, hint, .. }) => {
            assert_eq!(source.raw_os_error(), Some(libc::EBUSY), "{source}");
            assert!(hint.contains("exclusively"), "{hint}");
        }
        Err(e) => panic!("expected EBUSY, got {e}"),
        // Root bypasses TIOCEXCL (the read-back test checks the flag instead).
        Ok(_) => assert!(root, "a second open succeeded"),
    }
}
