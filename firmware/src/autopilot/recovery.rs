//! The rule that ends a stale- or invalid-sensor failsafe (docs/design.md, Riding through a
//! bad link): after `recovery_frames` good frames tracking resumes, warm (the controller and
//! guidance memory kept) when the failsafe lasted at most `warm_resume_max_ms`, cold (cleared)
//! otherwise; each recovery is paid for from a bank of tracking time, and a failsafe entered
//! with less than one recovery in the bank is final (a new Arm and Start are needed).
//!
//! The bank holds at most `recovery_budget` recoveries and starts full at Start; every
//! `recovery_credit_ms` of tracking (frame time) earns one back. So in any stretch of T ms the
//! vehicle recovers at most `recovery_budget + T / recovery_credit_ms` times, and a link that
//! stays up for less than `recovery_credit_ms` between failsafes on average ends in one
//! failsafe instead of flapping between tracking and failsafe.

use crate::config::AutopilotConfig;

/// How tracking resumes after a recoverable failsafe.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resume {
    /// Short failsafe: keep the controller and guidance memory (the autopilot still checks
    /// the measured attitude against the held references).
    Warm,
    /// Long failsafe, or its start unknown: clear the loop state, as on Start.
    Cold,
}

/// Recovery bookkeeping of one run (Start to Start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recovery {
    warm_max_ms: u32,
    credit_ms: u32,
    capacity_ms: u32,
    recovery_frames: u8,
    /// Tracking time banked, ms, in [0, capacity_ms].
    bank_ms: u32,
    /// Frame time of the last good frame before the failsafe, if any.
    entered_ms: Option<u32>,
    /// The failsafe was entered with less than one recovery banked: it does not recover.
    final_failsafe: bool,
    /// Good frames in a row.
    good_in_row: u8,
    /// Recoveries since Start.
    recoveries: u32,
}

impl Recovery {
    /// The rule of `cfg`, with a full bank.
    pub fn new(cfg: &AutopilotConfig) -> Self {
        let capacity_ms = cfg
            .recovery_credit_ms
            .saturating_mul(u32::from(cfg.recovery_budget));
        Self {
            warm_max_ms: cfg.warm_resume_max_ms,
            credit_ms: cfg.recovery_credit_ms,
            capacity_ms,
            recovery_frames: cfg.recovery_frames,
            bank_ms: capacity_ms,
            entered_ms: None,
            final_failsafe: false,
            good_in_row: 0,
            recoveries: 0,
        }
    }

    /// Start: the bank is full again and no failsafe is pending.
    pub fn start(&mut self) {
        self.bank_ms = self.capacity_ms;
        self.entered_ms = None;
        self.final_failsafe = false;
        self.good_in_row = 0;
        self.recoveries = 0;
    }

    /// `ms` of tracking passed (the frame-time gap of an accepted frame while tracking).
    pub fn tracked(&mut self, ms: u32) {
        self.bank_ms = self.bank_ms.saturating_add(ms).min(self.capacity_ms);
    }

    /// A failsafe was entered; `last_good_ms` is the frame time of the last good frame before
    /// it (`None`: no frame since Start). Decides whether this failsafe can recover at all.
    pub fn entered(&mut self, last_good_ms: Option<u32>) {
        self.entered_ms = last_good_ms;
        self.final_failsafe = self.bank_ms < self.credit_ms;
        self.good_in_row = 0;
    }

    /// A frame was rejected: the run of good frames starts again.
    pub fn rejected(&mut self) {
        self.good_in_row = 0;
    }

    /// A good frame at frame time `now_ms` during a recoverable failsafe: `Some` when tracking
    /// resumes with it (and how), `None` while the failsafe lasts.
    pub fn good_frame(&mut self, now_ms: u32) -> Option<Resume> {
        self.good_in_row = self.good_in_row.saturating_add(1);
        if self.final_failsafe || self.good_in_row < self.recovery_frames {
            return None;
        }
        self.bank_ms = self.bank_ms.saturating_sub(self.credit_ms);
        self.recoveries = self.recoveries.saturating_add(1);
        let warm = self
            .entered_ms
            .is_some_and(|t| now_ms.wrapping_sub(t) <= self.warm_max_ms);
        Some(if warm { Resume::Warm } else { Resume::Cold })
    }

    /// True while the failsafe in force is final (the bank was empty when it was entered).
    pub fn is_final(&self) -> bool {
        self.final_failsafe
    }

    /// Recoveries since Start.
    pub fn recoveries(&self) -> u32 {
        self.recoveries
    }

    /// Recoveries the bank holds now (whole ones).
    pub fn banked(&self) -> u32 {
        self.bank_ms.checked_div(self.credit_ms).unwrap_or(0)
    }
}

#[cfg(test)]
#[path = "recovery_tests.rs"]
mod tests;
