//! defmt event log (feature `defmt`): mode changes with failsafe reasons, link counters, and
//! a shutdown summary, as defmt frames on the semihosting stdout. Decode on the host with
//! `defmt-print -e ELF` (docs/hil.md, "The board's defmt log").
//!
//! # Design
//! Every frame carries the board time (`defmt::timestamp!` in main.rs, ms since boot).
//! [`Events::poll`] runs once per main-loop pass and compares the autopilot's mode and
//! failsafe reason with the last ones seen, so no firmware code logs anything itself (the
//! loop stays the same code as on the host). Rate limits keep the semihosting stream (a
//! trap into QEMU per write) off the control path: a mode change is logged at most once per
//! [`MODE_MIN_INTERVAL_MS`], and changes in between are counted and reported with the next
//! logged one; the link counters are logged every [`STATUS_INTERVAL_MS`] of board time, and
//! only if frames arrived since the last report.

use firmware::link::FirmwareLink;
use protocol::{FailsafeReason, LinkCounters, Mode};

/// Shortest board time between two logged mode changes, ms.
pub const MODE_MIN_INTERVAL_MS: u32 = 100;
/// Board time between two link-counter lines, ms.
pub const STATUS_INTERVAL_MS: u32 = 5_000;

/// What the log has reported so far (module docs).
pub struct Events {
    /// Mode and reason in the last logged line.
    logged: (Mode, FailsafeReason),
    /// Mode and reason at the last poll.
    seen: (Mode, FailsafeReason),
    /// Changes seen since the last logged line.
    changes: u32,
    last_mode_log_ms: u32,
    last_status_ms: u32,
    last_frames_ok: u32,
}

impl Events {
    /// Logs the boot and starts watching `link`.
    pub fn new(link: &FirmwareLink, now_ms: u32) -> Self {
        let state = (link.autopilot.mode(), link.autopilot.failsafe_reason());
        defmt::info!(
            "boot: autopilot ready after {=u32} ms, mode {}",
            now_ms,
            state.0
        );
        Self {
            logged: state,
            seen: state,
            changes: 0,
            last_mode_log_ms: now_ms.wrapping_sub(MODE_MIN_INTERVAL_MS),
            last_status_ms: now_ms,
            last_frames_ok: 0,
        }
    }

    /// Logs what changed since the last call, rate-limited (module docs).
    pub fn poll(&mut self, link: &FirmwareLink, now_ms: u32) {
        let now = (link.autopilot.mode(), link.autopilot.failsafe_reason());
        if now != self.seen {
            self.seen = now;
            self.changes = self.changes.saturating_add(1);
        }
        if self.changes > 0 && now_ms.wrapping_sub(self.last_mode_log_ms) >= MODE_MIN_INTERVAL_MS {
            // Changes in between (a flapping mode) are only counted.
            let between = self.changes.saturating_sub(1);
            let (from, (mode, reason)) = (self.logged.0, now);
            if mode == Mode::Failsafe {
                defmt::warn!(
                    "mode {} -> {}, reason {} ({=u32} changes in between)",
                    from,
                    mode,
                    reason,
                    between
                );
            } else {
                defmt::info!(
                    "mode {} -> {} ({=u32} changes in between)",
                    from,
                    mode,
                    between
                );
            }
            self.logged = now;
            self.changes = 0;
            self.last_mode_log_ms = now_ms;
        }
        if now_ms.wrapping_sub(self.last_status_ms) >= STATUS_INTERVAL_MS {
            self.last_status_ms = now_ms;
            let c = link.counters();
            if c.frames_ok != self.last_frames_ok {
                self.last_frames_ok = c.frames_ok;
                counters("link", &c);
            }
        }
    }

    /// Logs the shutdown summary: link counters, encode errors and the stack high-water mark.
    pub fn shutdown(&self, link: &FirmwareLink, encode_errors: u32, peak: Option<usize>) {
        counters("shutdown", &link.counters());
        let rejected = link.autopilot.telemetry().rejected_frames;
        defmt::info!(
            "shutdown: {=u32} sensor frames rejected, {=u32} encode errors, stack peak {=u32} B{}",
            rejected,
            encode_errors,
            peak.map_or(u32::MAX, |p| u32::try_from(p).unwrap_or(u32::MAX)),
            if peak.is_none() {
                " (painted window overflowed)"
            } else {
                ""
            }
        );
    }
}

fn counters(what: &str, c: &LinkCounters) {
    defmt::info!(
        "{=str}: frames ok {=u32}, dropped: crc {=u32}, cobs {=u32}, decode {=u32}, overflow {=u32}",
        what,
        c.frames_ok,
        c.crc_errors,
        c.cobs_errors,
        c.decode_errors,
        c.overflow_errors
    );
}
