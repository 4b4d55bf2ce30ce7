//! The autopilot: the orchestrator that owns the supervisor, guidance and the controller,
//! and speaks the wire protocol.
//!
//! # Design
//! `Autopilot::step` is the fixed-rate loop body: one call per fresh sensor frame, using the
//! frame's timestamp as its clock (docs/design.md, Lock-step). It never fails: faults become mode
//! changes and status flags, and every output is finite and within the actuator limits.
//! Requests (mission, parameters, commands) are handled by [`Autopilot::handle`], which
//! validates before anything takes effect; a rejected request leaves the previous mission and
//! gains active. A parameter upload while the controller drives the vehicle (Tracking,
//! Failsafe) is synthesised later, one slice per [`Autopilot::synthesis_slice`] call between
//! steps, and swapped in at a step boundary (docs/design.md, Parameter uploads). Board time
//! (a timer) reaches the loop through [`Autopilot::board_tick`], which detects that frames
//! stopped.
//!
//! The parts: [`supervisor`] (modes, frame validation, staleness, failsafes, envelope),
//! `guidance` (route and LOS, [`crate::guidance::steer`]), [`crate::control::controller`]
//! (references to actuator demands) and [`crate::wire`] (every conversion between wire and
//! domain types). Failsafe output: propeller stopped, rudders neutral.
//!
//! Every request is signed: [`auth`] checks its key id, session, tag and counter before
//! [`Autopilot::handle`] acts on it, and a refused request changes nothing but its refusal
//! counter in telemetry. Sensor frames and heartbeats are not signed (protocol SPEC.md
//! section 9). An autopilot gets its key with [`Autopilot::with_link_key`]; without one it
//! refuses every request.

pub mod auth;
pub mod supervisor;
mod track;
mod tuning;

use crate::config::AutopilotConfig;
use crate::control::controller::{self, ReferenceLimits};
use crate::control::ActuatorLimits;
use crate::gains::{SynthesisError, TuningError};
use crate::guidance::{AltitudeGuidance, IntegralLos3d, Mission, Route, TurnLimits};
use crate::model::{ControlModel, ParamError, VehicleParams};
pub use crate::navigation::body_to_ned;
use crate::navigation::CurrentEstimate;
use crate::wire;
use auth::Verifier;
use heapless::Vec;
use protocol::auth::LinkKey;
use protocol::{
    ActuatorCommand, AuthCounters, Command, ControllerTuning, FailsafeReason, HostBound,
    LinkCounters, Mode, NackReason, Request, Telemetry, VehicleBound, VehicleHeartbeat,
};
use supervisor::{Supervisor, Transition};

/// Replies to one request: at most two messages (actuator command + telemetry).
pub type Replies = Vec<HostBound, 2>;

/// The autopilot could not be constructed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AutopilotError {
    /// A vehicle parameter is invalid.
    Vehicle(ParamError),
    /// The tuning is invalid (names the field, value and range).
    Tuning(TuningError),
    /// Gain synthesis failed.
    Synthesis(SynthesisError),
}

/// Tuning range checks, kept here for callers of `firmware::autopilot::validate_tuning`.
pub use crate::gains::tuning::validate_tuning;

pub use tuning::GainsProgress;

/// Guidance memory cleared with the controller's (on arm and on a cold recovery).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct GuidanceState {
    ilos: IntegralLos3d,
    current: CurrentEstimate,
    altitude: AltitudeGuidance,
}

/// The autopilot.
#[derive(Debug, Clone)]
pub struct Autopilot {
    cfg: AutopilotConfig,
    params: VehicleParams,
    tuning: ControllerTuning,
    /// An accepted tuning whose gain table is being synthesised (the second buffer).
    pending: Option<tuning::Pending>,
    supervisor: Supervisor,
    control: controller::Config,
    control_state: controller::State,
    route: Option<Route>,
    guidance: GuidanceState,
    telemetry: Telemetry,
    link: LinkCounters,
    last_cmd: ActuatorCommand,
    auth: Verifier,
}

fn ack_or_nack(seq: u32, r: Result<(), NackReason>) -> HostBound {
    match r {
        Ok(()) => HostBound::Ack(seq),
        Err(reason) => HostBound::Nack { seq, reason },
    }
}

fn neutral(seq: u32, mode: Mode, status: u8) -> ActuatorCommand {
    ActuatorCommand {
        seq,
        rpm: 0.0,
        dive_rudder_rad: 0.0,
        steering_rudder_rad: 0.0,
        mode,
        status,
    }
}

impl Autopilot {
    /// Builds the autopilot: validates the vehicle and the tuning and synthesises the gains.
    pub fn new(
        params: VehicleParams,
        cfg: AutopilotConfig,
        tuning: ControllerTuning,
    ) -> Result<Self, AutopilotError> {
        params.validate().map_err(AutopilotError::Vehicle)?;
        let model = ControlModel::<f32>::new(&params)
            .map_err(|_| AutopilotError::Vehicle(ParamError::MassNotPositiveDefinite))?;
        let domain = wire::tuning(&tuning);
        validate_tuning(&domain, cfg.loop_period_s).map_err(AutopilotError::Tuning)?;
        let schedule = tuning::builder(&domain, &cfg)
            .finish(&model)
            .map_err(AutopilotError::Synthesis)?;
        let control = controller::Config {
            model,
            schedule,
            limits: ActuatorLimits::of_vehicle(&params.actuation),
            gains: domain.loop_gains(),
            references: ReferenceLimits::from_config(&cfg),
        };
        Ok(Self {
            cfg,
            params,
            tuning,
            pending: None,
            supervisor: Supervisor::new(cfg),
            control,
            control_state: controller::State::default(),
            route: None,
            guidance: GuidanceState::default(),
            telemetry: Telemetry {
                seq: 0,
                mode: Mode::Idle,
                failsafe_reason: FailsafeReason::None,
                active_leg: 0,
                path_error_m: [0.0; 3],
                los_rad: [0.0; 2],
                reference: [0.0; 3],
                sliding: [0.0; 2],
                rejected_frames: 0,
                link: LinkCounters::default(),
                vertical_mode: protocol::VerticalMode::Depth,
                auth: None,
            },
            link: LinkCounters::default(),
            last_cmd: neutral(0, Mode::Idle, 0),
            auth: Verifier::locked(),
        })
    }

    /// The autopilot verifying requests with `key` in `session`: this boot's nonce, which the
    /// board draws at boot (protocol SPEC.md section 9.3) and the heartbeat announces.
    pub fn with_link_key(mut self, key: LinkKey, session: u32) -> Self {
        self.set_link_key(key, session);
        self
    }

    /// [`Self::with_link_key`] in place (a board keys the autopilot where it lives, without
    /// moving it). Starts a new session: no counter of an earlier one is accepted.
    pub fn set_link_key(&mut self, key: LinkKey, session: u32) {
        self.auth = Verifier::new(key, session);
    }

    /// Requests refused by authentication since boot, by cause.
    pub fn auth_counters(&self) -> AuthCounters {
        self.auth.counters()
    }

    /// Current mode.
    pub fn mode(&self) -> Mode {
        self.supervisor.mode()
    }

    /// Current failsafe reason.
    pub fn failsafe_reason(&self) -> FailsafeReason {
        self.supervisor.reason()
    }

    /// The vehicle parameters the control model was built from.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// The recovery bookkeeping of the stale/invalid-sensor failsafes since Start
    /// ([`supervisor::recovery`]).
    pub fn recovery(&self) -> &supervisor::Recovery {
        self.supervisor.recovery()
    }

    /// The tuning last accepted: in force, or with its gains still being synthesised
    /// ([`Autopilot::gains_pending`]; the previous tuning's gains act until the swap).
    pub fn tuning(&self) -> &ControllerTuning {
        self.pending.as_ref().map_or(&self.tuning, |p| &p.wire)
    }

    /// True once a Shutdown command was received.
    pub fn shutdown_requested(&self) -> bool {
        self.supervisor.shutdown_requested()
    }

    /// Telemetry of the last step.
    pub fn telemetry(&self) -> &Telemetry {
        &self.telemetry
    }

    /// The actuator command last emitted (a step's answer, or the neutral command of a
    /// failsafe or a mode change): what the actuators should be driving now.
    pub fn last_command(&self) -> &ActuatorCommand {
        &self.last_cmd
    }

    /// Updates the receiver's link counters reported in telemetry.
    pub fn set_link_counters(&mut self, c: LinkCounters) {
        self.link = c;
    }

    /// The heartbeat this vehicle sends: its schema, key id and session.
    pub fn heartbeat(&self) -> VehicleHeartbeat {
        VehicleHeartbeat {
            schema: protocol::HEARTBEAT,
            key_id: self.auth.key_id(),
            session: self.auth.session(),
        }
    }

    /// Board-time watchdog, called from a timer with the board's monotonic clock in ms:
    /// while tracking, no frame for `stale_timeout_ms` of board time means failsafe. Returns
    /// the failsafe output to drive the actuators with when it fires.
    pub fn board_tick(&mut self, now_ms: u32) -> Option<ActuatorCommand> {
        if !self.supervisor.board_tick(now_ms) {
            return None;
        }
        let cmd = neutral(
            self.last_cmd.seq,
            Mode::Failsafe,
            self.supervisor.failsafe_status(),
        );
        self.last_cmd = cmd;
        self.telemetry.mode = Mode::Failsafe;
        self.telemetry.failsafe_reason = self.supervisor.reason();
        Some(cmd)
    }

    /// Handles one vehicle-bound message and returns the replies.
    pub fn handle(&mut self, msg: &VehicleBound) -> Replies {
        let mut out = Replies::new();
        let reply = match msg {
            VehicleBound::Sensor(f) => {
                let cmd = self.step(f);
                // Capacity 2 and at most 2 pushes: these cannot fail.
                let _ = out.push(HostBound::Actuator(cmd));
                HostBound::Telemetry(self.telemetry)
            }
            VehicleBound::Request(signed) => {
                let seq = signed.request.seq();
                match self.auth.check(signed) {
                    Ok(()) => self.request(&signed.request, &mut out),
                    Err(reason) => {
                        self.telemetry.auth = Some(self.auth.counters());
                        HostBound::Nack { seq, reason }
                    }
                }
            }
            VehicleBound::Heartbeat(h) => {
                self.supervisor
                    .set_schema_ok(protocol::schema_compatible(h));
                HostBound::Heartbeat(self.heartbeat())
            }
        };
        let _ = out.push(reply);
        out
    }

    /// Acts on an authenticated request; its ack or nack (an abort also pushes the failsafe
    /// command to `out`).
    fn request(&mut self, request: &Request, out: &mut Replies) -> HostBound {
        match request {
            Request::Mission(m) => ack_or_nack(m.seq, self.load_mission(m)),
            Request::MissionPage(p) => ack_or_nack(p.seq, self.load_page(p)),
            Request::Params(p) => ack_or_nack(p.seq, self.load_tuning(&p.tuning)),
            Request::Limits(l) => {
                let rpm_max = self.control.limits.rpm_max;
                ack_or_nack(l.seq, self.supervisor.set_limits(&l.limits, rpm_max))
            }
            Request::Command(c) => {
                let r = self.command(c.command);
                if r == Ok(Transition::Aborted) {
                    // Drive the actuators safe now, not at the next sensor frame (which may
                    // never come: an abort is often sent because frames stopped).
                    let cmd = neutral(
                        self.last_cmd.seq,
                        Mode::Failsafe,
                        self.supervisor.failsafe_status(),
                    );
                    self.last_cmd = cmd;
                    // Capacity 2, one push before the ack: cannot fail.
                    let _ = out.push(HostBound::Actuator(cmd));
                }
                ack_or_nack(c.seq, r.map(|_| ()))
            }
        }
    }

    // Not inlined into `handle` (nor are the page, command and tuning handlers, nor the step):
    // each handler's temporaries stay in its own frame, and no two of them stack up in the
    // caller's (mps2-an386, `cargo budget`: the loop's frame 4048 -> 2456 B with the tuning
    // handler outlined, the stack peak 14124 -> 12164 B with `ControlModel::new` outlined too).
    #[inline(never)]
    fn load_mission(&mut self, m: &protocol::MissionUpload) -> Result<(), NackReason> {
        self.supervisor.mission_allowed()?;
        let mission = Mission::new(&wire::mission_start(m), self.cfg.max_speed_mps)?;
        self.route = Some(Route::new(mission, TurnLimits::from_config(&self.cfg)));
        self.supervisor.mission_loaded();
        Ok(())
    }

    /// Appends the next way-points of the loaded mission, in any mode (SPEC.md section 5.3).
    #[inline(never)]
    fn load_page(&mut self, p: &protocol::MissionPage) -> Result<(), NackReason> {
        let Some(route) = self.route.as_mut() else {
            return Err(NackReason::PageOutOfOrder);
        };
        route.append(&wire::waypoint_page(p), self.cfg.max_speed_mps)?;
        Ok(())
    }

    #[inline(never)]
    fn command(&mut self, c: Command) -> Result<Transition, NackReason> {
        let mission = self.route.as_ref().map(|r| r.mission().can_restart());
        let t = self.supervisor.command(c, mission)?;
        match t {
            Transition::Armed => {
                // A run starts on the gains last accepted.
                self.finish_pending_gains();
                if let Some(route) = self.route.as_mut() {
                    route.restart();
                }
                self.clear_loop_state();
            }
            Transition::Started => {
                self.clear_loop_state();
                // The output a rejected first frame holds: neutral, like the cleared rudder
                // memory (not the command of a run before an abort and re-arm).
                self.last_cmd = neutral(self.last_cmd.seq, Mode::Tracking, 0);
            }
            Transition::Aborted | Transition::Other => {}
        }
        Ok(t)
    }

    fn clear_loop_state(&mut self) {
        self.control_state = controller::State::default();
        self.guidance = GuidanceState::default();
    }
}
