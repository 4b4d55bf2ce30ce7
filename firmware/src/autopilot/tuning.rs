//! Parameter uploads: validated at once, synthesised off the step path, swapped in at a step
//! boundary.
//!
//! # Design
//! An upload is range-checked ([`validate_tuning`]) and given the synthesis checks that need no
//! model ([`check_tuning`]: poles finite, negative, distinct; thrust weight; `k_sigma_pitch`)
//! before the ack or nack, as before. Then:
//! - While the controller drives the vehicle (Tracking, Failsafe, which may recover or run the
//!   `Surface` ascent), the gain table is synthesised into a second buffer ([`Pending`]), one
//!   node (one f32 synthesis at one scheduling speed) per [`Autopilot::synthesis_slice`] call.
//!   A board calls it from its main loop between frames; a step never runs synthesis. The
//!   first step after the last slice swaps the new gains, loop gains and tuning in at its
//!   start, so one step never mixes two tunings. Until then the previous gains act, and
//!   telemetry (references, sliding surfaces) is that of the gains in force; nothing on the
//!   wire says the swap is pending ([`Autopilot::gains_pending`] does, on the vehicle).
//! - In Idle, Armed and Complete the outputs are neutral and no step is due by a deadline:
//!   the table is synthesised at once in the handler, so a synthesis failure is nacked as
//!   before and a run never starts on old gains. Arm also finishes a pending table.
//! - A later upload replaces a pending one. A slice that fails (a tuning that passed the checks
//!   but whose synthesis fails at some speed, e.g. a non-Hurwitz sliding-mode loop) drops the
//!   pending tuning: the previous gains stay in force, [`Autopilot::tuning`] reports them
//!   again, and [`GainsProgress::Failed`] names the cause; the ack already went out.

use super::Autopilot;
use crate::config::AutopilotConfig;
use crate::control::LoopGains;
use crate::gains::{check_tuning, validate_tuning, ScheduleBuilder, SynthesisError, Tuning};
use crate::wire;
use protocol::{ControllerTuning, Mode, NackReason};

/// An accepted tuning whose gain table is being built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Pending {
    builder: ScheduleBuilder,
    gains: LoopGains,
    /// The upload, as [`Autopilot::tuning`] reports it.
    pub(super) wire: ControllerTuning,
}

/// What [`Autopilot::synthesis_slice`] found or did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainsProgress {
    /// No tuning is pending: the gains in force are the last accepted.
    InForce,
    /// One more node was synthesised; more remain.
    Working,
    /// The table is complete: it swaps in at the start of the next step.
    Ready,
    /// Synthesis failed: the pending tuning was dropped, the previous gains stay in force.
    Failed(SynthesisError),
}

/// The slice-wise synthesis of `t` with the configuration's thrust weight and pole scaling.
pub(super) fn builder(t: &Tuning, cfg: &AutopilotConfig) -> ScheduleBuilder {
    ScheduleBuilder::new(t.synthesis(cfg.thrust_weight), cfg.pole_reference_speed_mps)
}

impl Autopilot {
    /// True while an accepted tuning's gains are being synthesised (the previous gains act).
    pub fn gains_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// One bounded slice of a pending synthesis (one scheduling node; module docs). Call it
    /// between steps (a board's main loop, when no frame is waiting); a no-op returning
    /// [`GainsProgress::InForce`] when nothing is pending.
    pub fn synthesis_slice(&mut self) -> GainsProgress {
        let Some(p) = self.pending.as_mut() else {
            return GainsProgress::InForce;
        };
        match p.builder.slice(&self.control.model) {
            Ok(true) => GainsProgress::Ready,
            Ok(false) => GainsProgress::Working,
            Err(e) => {
                self.pending = None;
                GainsProgress::Failed(e)
            }
        }
    }

    /// At a step boundary: swaps a complete pending table in.
    pub(super) fn swap_ready_gains(&mut self) {
        let Some(p) = self.pending.as_ref() else {
            return;
        };
        let Some(table) = p.builder.table() else {
            return;
        };
        self.control.schedule = table;
        self.control.gains = p.gains;
        self.tuning = p.wire;
        self.pending = None;
    }

    /// Runs the remaining slices of a pending table at once and swaps it in (a failure keeps
    /// the previous gains).
    pub(super) fn finish_pending_gains(&mut self) {
        if let Some(p) = self.pending.take() {
            if let Ok(table) = p.builder.finish(&self.control.model) {
                self.control.schedule = table;
                self.control.gains = p.gains;
                self.tuning = p.wire;
            }
        }
    }

    /// A parameter upload (module docs). Not inlined into the request handler: its
    /// temporaries (the builder, a finished table) would otherwise sit in the board loop's
    /// frame under every other request's (the mps2-an386 stack peak).
    #[inline(never)]
    pub(super) fn load_tuning(&mut self, t: &ControllerTuning) -> Result<(), NackReason> {
        let domain = wire::tuning(t);
        validate_tuning(&domain, self.cfg.loop_period_s)?;
        let b = builder(&domain, &self.cfg);
        check_tuning(&domain.synthesis::<f32>(self.cfg.thrust_weight))?;
        let p = Pending {
            builder: b,
            gains: domain.loop_gains(),
            wire: *t,
        };
        if matches!(self.supervisor.mode(), Mode::Tracking | Mode::Failsafe) {
            self.pending = Some(p);
        } else {
            self.pending = None;
            self.control.schedule = p.builder.finish(&self.control.model)?;
            self.control.gains = p.gains;
            self.tuning = p.wire;
        }
        Ok(())
    }
}
