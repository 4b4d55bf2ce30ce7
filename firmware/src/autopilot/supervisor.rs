//! The supervisor: the mode machine, sensor-frame validation, staleness, failsafes and the
//! operating envelope. It decides whether the controller runs; it never computes a demand.
//!
//! Modes (docs/design.md, Modes and failsafes): `Idle -> Armed -> Tracking -> Complete`,
//! `Failsafe` from any mode. A stale or invalid-sensor failsafe recovers by itself after
//! `recovery_frames` good frames, warm or cold and within a budget ([`recovery`]); an abort
//! or an envelope violation needs a new Arm.

use crate::config::AutopilotConfig;
use crate::math::clamp;
pub use frame_check::{check_frame, Rejection};
use protocol::{
    Command, FailsafeAction, FailsafeReason, Mode, NackReason, OperationalLimits, SensorFrame,
};

pub use recovery::{Recovery, Resume};

#[path = "frame_check.rs"]
mod frame_check;
#[path = "recovery.rs"]
pub mod recovery;

/// What the loop does with a sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Rejected while tracking, within the grace period: hold the last command.
    Hold,
    /// Rejected outside tracking, or after the grace period: neutral output.
    Rejected,
    /// Accepted, not tracking: neutral output, path errors in telemetry.
    Idle,
    /// Accepted, but the envelope was left: neutral output (now in failsafe).
    Envelope,
    /// Run the tracking step over `dt_s` (clamped), rudders slewing over `slew_dt_s`.
    Track {
        /// Controller step length, s.
        dt_s: f32,
        /// Real time the rudders may move in, s.
        slew_dt_s: f32,
    },
    /// In failsafe on an operational limit with the `Surface` action: run the controlled
    /// ascent (pitch reference `pitch_rad`, propeller at `rpm`, the heading held).
    Surface {
        /// Controller step length, s.
        dt_s: f32,
        /// Real time the rudders may move in, s.
        slew_dt_s: f32,
        /// Propeller speed, rev/min.
        rpm: f32,
        /// Pitch reference, rad (nose up).
        pitch_rad: f32,
    },
}

/// What an accepted command asks of the loop besides the mode change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transition {
    /// Armed: restart the mission at leg 0 and clear the loop state.
    Armed,
    /// Started: clear the loop state; the held output is neutral.
    Started,
    /// Aborted: drive the actuators safe now.
    Aborted,
    /// Nothing more (shutdown, speed override).
    Other,
}

/// The mode machine and the input checks.
#[derive(Debug, Clone)]
pub struct Supervisor {
    cfg: AutopilotConfig,
    mode: Mode,
    reason: FailsafeReason,
    last_seq: Option<u32>,
    last_time_ms: Option<u32>,
    last_board_ms: u32,
    last_frame_board_ms: u32,
    rejected_in_row: u8,
    rejected_total: u32,
    speed_override_mps: f32,
    schema_ok: bool,
    shutdown: bool,
    resume: Option<Resume>,
    recovery: Recovery,
    envelope: OperationalLimits,
    surface_heading_rad: f32,
}

impl Supervisor {
    /// Idle, nothing received.
    pub fn new(cfg: AutopilotConfig) -> Self {
        Self {
            cfg,
            mode: Mode::Idle,
            reason: FailsafeReason::None,
            last_seq: None,
            last_time_ms: None,
            last_board_ms: 0,
            last_frame_board_ms: 0,
            rejected_in_row: 0,
            rejected_total: 0,
            speed_override_mps: 0.0,
            schema_ok: false,
            shutdown: false,
            resume: None,
            recovery: Recovery::new(&cfg),
            envelope: crate::limits::default_limits(&cfg),
            surface_heading_rad: 0.0,
        }
    }

    /// The operational limits in force.
    pub fn limits(&self) -> &OperationalLimits {
        &self.envelope
    }

    /// New operational limits (SPEC.md section 5.4), in any mode but tracking; checked first.
    pub fn set_limits(&mut self, l: &OperationalLimits, rpm_max: f32) -> Result<(), NackReason> {
        if self.mode == Mode::Tracking {
            return Err(NackReason::WrongMode);
        }
        crate::limits::validate_limits(l, rpm_max)?;
        self.envelope = *l;
        Ok(())
    }

    /// Heading the `Surface` action holds: the vehicle's at the violation, rad.
    pub fn surface_heading_rad(&self) -> f32 {
        self.surface_heading_rad
    }

    /// Status bits of every failsafe command: the drop weight when the limits ask for it.
    pub fn failsafe_status(&self) -> u8 {
        if self.mode == Mode::Failsafe && self.envelope.drop_weight {
            protocol::status::DROP_WEIGHT
        } else {
            0
        }
    }

    /// The `Surface` action's (rpm, pitch) while it applies: failsafe on an operational
    /// limit, the action configured, the vehicle deeper than
    /// [`crate::limits::SURFACED_DEPTH_M`].
    fn surfacing(&self, f: &SensorFrame) -> Option<(f32, f32)> {
        let on_limit = matches!(
            self.reason,
            FailsafeReason::DepthLimit
                | FailsafeReason::PitchLimit
                | FailsafeReason::AltitudeLimit
                | FailsafeReason::VerticalSpeedLimit
                | FailsafeReason::AreaLimit
        );
        match self.envelope.action {
            FailsafeAction::Surface { rpm, pitch_rad }
                if self.mode == Mode::Failsafe
                    && on_limit
                    && f.position_ned_m[2] > crate::limits::SURFACED_DEPTH_M =>
            {
                Some((rpm, pitch_rad))
            }
            _ => None,
        }
    }

    /// Current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Current failsafe reason.
    pub fn reason(&self) -> FailsafeReason {
        self.reason
    }

    /// Frames rejected since start.
    pub fn rejected_total(&self) -> u32 {
        self.rejected_total
    }

    /// True once a Shutdown command was received.
    pub fn shutdown_requested(&self) -> bool {
        self.shutdown
    }

    /// The `SetSpeed` override, m/s (0: none).
    pub fn speed_override_mps(&self) -> f32 {
        self.speed_override_mps
    }

    /// Records whether the host's heartbeat is schema-compatible.
    pub fn set_schema_ok(&mut self, ok: bool) {
        self.schema_ok = ok;
    }

    /// Once, on the frame that ended a recoverable failsafe: how tracking resumes.
    pub fn take_resume(&mut self) -> Option<Resume> {
        self.resume.take()
    }

    /// The recovery bookkeeping (bank, count, whether the failsafe in force is final).
    pub fn recovery(&self) -> &Recovery {
        &self.recovery
    }

    /// Enters failsafe for `reason` (the first reason stays).
    pub fn enter_failsafe(&mut self, reason: FailsafeReason) {
        if self.mode != Mode::Failsafe {
            self.mode = Mode::Failsafe;
            self.reason = reason;
            self.recovery.entered(self.last_time_ms);
        }
    }

    /// The mission is finished.
    pub fn complete(&mut self) {
        self.mode = Mode::Complete;
    }

    /// Board-time watchdog: true when this tick entered the stale-sensor failsafe.
    pub fn board_tick(&mut self, now_ms: u32) -> bool {
        self.last_board_ms = now_ms;
        let since = now_ms.wrapping_sub(self.last_frame_board_ms);
        if self.mode == Mode::Tracking && since > self.cfg.stale_timeout_ms {
            self.enter_failsafe(FailsafeReason::StaleSensor);
            return true;
        }
        false
    }

    /// Whether a new mission may be loaded now.
    pub fn mission_allowed(&self) -> Result<(), NackReason> {
        if self.mode == Mode::Tracking {
            return Err(NackReason::WrongMode);
        }
        Ok(())
    }

    /// A new mission was loaded: it always needs a new Arm. It disarms, and it ends a
    /// (recoverable) failsafe so that recovery cannot start tracking a mission nobody armed.
    pub fn mission_loaded(&mut self) {
        if matches!(self.mode, Mode::Armed | Mode::Failsafe | Mode::Complete) {
            self.mode = Mode::Idle;
            self.reason = FailsafeReason::None;
        }
    }

    /// Applies a command. `mission` is `None` without a mission, else whether it can start
    /// again from leg 0.
    pub fn command(&mut self, c: Command, mission: Option<bool>) -> Result<Transition, NackReason> {
        match c {
            Command::Arm => {
                if self.mode == Mode::Tracking {
                    return Err(NackReason::WrongMode);
                }
                if !self.schema_ok {
                    return Err(NackReason::SchemaMismatch);
                }
                // A streamed mission whose first way-points were dropped cannot start again.
                if mission != Some(true) {
                    return Err(NackReason::NoMission);
                }
                self.mode = Mode::Armed;
                self.reason = FailsafeReason::None;
                Ok(Transition::Armed)
            }
            Command::Start => {
                if self.mode != Mode::Armed {
                    return Err(NackReason::WrongMode);
                }
                self.mode = Mode::Tracking;
                // Both staleness clocks start now: a pause before Start is no stale sensor, and
                // a restarted host's seq and time (starting again) are accepted.
                self.last_frame_board_ms = self.last_board_ms;
                self.last_seq = None;
                self.last_time_ms = None;
                self.rejected_in_row = 0;
                self.recovery.start();
                self.resume = None;
                Ok(Transition::Started)
            }
            Command::Abort => {
                self.mode = Mode::Failsafe;
                self.reason = FailsafeReason::Abort;
                Ok(Transition::Aborted)
            }
            Command::Shutdown => {
                self.shutdown = true;
                self.mode = Mode::Idle;
                Ok(Transition::Other)
            }
            Command::SetSpeed(v) => {
                if !v.is_finite() {
                    return Err(NackReason::NonFinite);
                }
                if !(0.0..=self.cfg.max_speed_mps).contains(&v) {
                    return Err(NackReason::BadSpeed);
                }
                self.speed_override_mps = v;
                Ok(Transition::Other)
            }
        }
    }

    fn validate(&self, f: &SensorFrame) -> Result<(), Rejection> {
        check_frame(f, self.last_seq, self.last_time_ms)
    }

    /// Checks a sensor frame and advances the mode machine with it.
    pub fn admit(&mut self, f: &SensorFrame) -> Verdict {
        match self.validate(f) {
            Err(why) => self.rejected(why),
            Ok(()) => self.accepted(f),
        }
    }

    /// A frame failed validation. The cause (`_why`) is not yet reported separately.
    fn rejected(&mut self, _why: Rejection) -> Verdict {
        self.rejected_total = self.rejected_total.saturating_add(1);
        self.rejected_in_row = self.rejected_in_row.saturating_add(1);
        self.recovery.rejected();
        if self.mode == Mode::Tracking && self.rejected_in_row > self.cfg.invalid_grace_frames {
            self.enter_failsafe(FailsafeReason::InvalidSensor);
        }
        if self.mode == Mode::Tracking {
            Verdict::Hold
        } else {
            Verdict::Rejected
        }
    }

    fn accepted(&mut self, f: &SensorFrame) -> Verdict {
        let nominal_ms = self.cfg.loop_period_s * 1000.0;
        // time_ms > t was checked; the difference fits f32 exactly below 2^24 ms.
        let gap = self
            .last_time_ms
            .map(|t| f.time_ms.wrapping_sub(t).min(1 << 24));
        let gap_ms = gap.map_or(nominal_ms, |d| d as f32);
        let tracking = self.mode == Mode::Tracking;
        let stale = tracking && gap_ms > self.cfg.stale_timeout_ms as f32;
        if stale {
            // Entered at the last good frame before the gap; this frame does not count
            // toward the recovery.
            self.enter_failsafe(FailsafeReason::StaleSensor);
        } else if tracking {
            self.recovery.tracked(gap.unwrap_or(0));
        }
        self.last_seq = Some(f.seq);
        self.last_time_ms = Some(f.time_ms);
        self.last_frame_board_ms = self.last_board_ms;
        self.rejected_in_row = 0;
        let recoverable = matches!(
            self.reason,
            FailsafeReason::StaleSensor | FailsafeReason::InvalidSensor
        );
        if self.mode == Mode::Failsafe && recoverable && !stale {
            if let Some(resume) = self.recovery.good_frame(f.time_ms) {
                self.mode = Mode::Tracking;
                self.reason = FailsafeReason::None;
                self.resume = Some(resume);
            }
        }
        let period = self.cfg.loop_period_s;
        // The rudders may move at most what the actuator can in the real time since the last
        // command, and never more than one loop period's worth: after a held (rejected) frame
        // the gap is two periods, but the actuator was told to hold during the first one.
        let dt_s = clamp(gap_ms / 1000.0, 0.2 * period, 2.0 * period);
        let slew_dt_s = (gap_ms / 1000.0).min(period);
        if let Some((rpm, pitch_rad)) = self.surfacing(f) {
            return Verdict::Surface {
                dt_s,
                slew_dt_s,
                rpm,
                pitch_rad,
            };
        }
        if self.mode != Mode::Tracking {
            return Verdict::Idle;
        }
        if let Some(reason) = crate::limits::violation(&self.envelope, f) {
            self.enter_failsafe(reason);
            // The ascent holds the heading of the moment of the violation.
            self.surface_heading_rad = f.attitude_rad[2];
            return match self.surfacing(f) {
                Some((rpm, pitch_rad)) => Verdict::Surface {
                    dt_s,
                    slew_dt_s,
                    rpm,
                    pitch_rad,
                },
                None => Verdict::Envelope,
            };
        }
        Verdict::Track { dt_s, slew_dt_s }
    }
}
