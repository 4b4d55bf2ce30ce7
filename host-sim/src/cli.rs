//! Console helpers of the `host-sim` binary (declared in `main.rs`, not part of the library):
//! stdout that tolerates a closed pipe, the one-line-per-cause error report, and the checks
//! of option combinations that clap cannot express.
//!
//! # Design
//! - **Closed stdout.** `host-sim run | head -1` closes the pipe after one line. Rust ignores
//!   SIGPIPE, so `std::println!` would panic on the next line (exit 101). The binary's
//!   `println!` (a macro in `main.rs` that shadows std's) goes through [`print_line`]: the
//!   first failed write to stdout stops all further stdout output, and the run carries on
//!   (it still writes its `--out` files). A broken pipe is silent and the exit status 0, the
//!   way `head` expects; any other write error (a full disk) is reported once on stderr and
//!   the exit status is 1 ([`stdout_failed`]).
//! - **Errors.** `anyhow` prints an error and then every cause, and most of our errors
//!   already include their cause in their message ("cannot read scenario X: No such
//!   file"), so each cause appeared twice. [`error_report`] prints a cause only when its
//!   text is not already part of what was printed.

use host_sim::link::machine::Machine;
use std::fmt;
use std::io::{ErrorKind, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once a write to stdout has failed; nothing more is written to it.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
/// Set when that failure was not a broken pipe.
static STDOUT_FAILED: AtomicBool = AtomicBool::new(false);

/// True if a write to stdout failed for another reason than a closed pipe (module doc).
pub fn stdout_failed() -> bool {
    STDOUT_FAILED.load(Ordering::Relaxed)
}

/// Writes one line to stdout, or nothing once stdout is closed (module doc, "Closed stdout").
pub fn print_line(args: fmt::Arguments<'_>) {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{args}").and_then(|()| out.flush()) {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != ErrorKind::BrokenPipe {
            STDOUT_FAILED.store(true, Ordering::Relaxed);
            eprintln!("host-sim: stdout: {e}; no further output there");
        }
    }
}

/// The error and each cause not already part of the text above it, one line each:
/// `error: TOP` then `  caused by: CAUSE` lines (module doc, "Errors").
pub fn error_report(e: &anyhow::Error) -> String {
    let mut shown = e.to_string();
    let mut report = format!("error: {shown}");
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !shown.contains(&text) {
            report.push_str("\n  caused by: ");
            report.push_str(&text);
            shown.push_str(&text);
        }
    }
    report
}

/// Where the firmware runs, as far as the link-specific options care.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkKind {
    /// `--link in-process`.
    InProcess,
    /// `--link pty` (QEMU).
    Pty,
    /// `--link serial:PATH`.
    Serial,
}

impl LinkKind {
    /// The `--link` spelling, for messages.
    fn spelling(self) -> &'static str {
        match self {
            LinkKind::InProcess => "in-process",
            LinkKind::Pty => "pty",
            LinkKind::Serial => "serial:PATH",
        }
    }
}

/// Refuses `--baud` and `--idle-gap-ms` unless the link is a serial port: on the in-process
/// link and on QEMU's pty neither has any effect, and ignoring them silently would let a
/// user believe a run was paced by a baud rate it never saw.
pub fn check_serial_only_options(
    link: LinkKind,
    baud: Option<u32>,
    idle_gap_ms: Option<f64>,
) -> anyhow::Result<()> {
    if link == LinkKind::Serial {
        return Ok(());
    }
    let given = match (baud, idle_gap_ms) {
        (Some(b), _) => format!("--baud {b}"),
        (None, Some(ms)) => format!("--idle-gap-ms {ms}"),
        (None, None) => return Ok(()),
    };
    anyhow::bail!(
        "{given} applies to --link serial:PATH only; this run uses --link {} (no serial port)",
        link.spelling()
    )
}

/// The machine and board image of a `--link pty` run: `--machine` (default mps2-an386) and
/// `--firmware` (default: the machine's image). Refuses either option with another link (it
/// would have no effect), and a missing image before QEMU is started.
pub fn pty_board(
    link: LinkKind,
    machine: Option<Machine>,
    firmware: Option<PathBuf>,
) -> anyhow::Result<(Machine, PathBuf)> {
    if link != LinkKind::Pty {
        let given = match (&machine, &firmware) {
            (Some(m), _) => format!("--machine {}", m.name()),
            (None, Some(f)) => format!("--firmware {}", f.display()),
            (None, None) => return Ok((Machine::default(), PathBuf::new())),
        };
        anyhow::bail!(
            "{given} applies to --link pty only; this run uses --link {} (no QEMU)",
            link.spelling()
        );
    }
    let machine = machine.unwrap_or_default();
    let firmware = firmware.unwrap_or_else(|| PathBuf::from(machine.default_firmware()));
    check_board_image(&firmware, machine)?;
    Ok((machine, firmware))
}

/// Checks that the board image for `--link pty` exists before QEMU is started, naming the
/// path and how to build it (QEMU's own "file not found" would otherwise surface as a
/// closed link).
pub fn check_board_image(firmware: &std::path::Path, machine: Machine) -> anyhow::Result<()> {
    if firmware.is_file() {
        return Ok(());
    }
    anyhow::bail!(
        "--link pty --machine {} needs the board image {} (--firmware), which does not \
         exist{}: build it with `{}` from the repository root, or pass --firmware PATH",
        machine.name(),
        firmware.display(),
        if firmware.is_relative() {
            " (relative to the current directory)"
        } else {
            ""
        },
        machine.build_command()
    )
}

/// Largest `--runs` accepted by `montecarlo` (the report keeps every run in memory).
pub const MAX_RUNS: u64 = 1_000_000;

/// Checks `montecarlo --runs N` is in `[1, MAX_RUNS]` (zero runs would write an empty report
/// and "succeed").
pub fn check_runs(runs: u64) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=MAX_RUNS).contains(&runs),
        "--runs {runs} is out of range [1, {MAX_RUNS}]"
    );
    Ok(())
}
