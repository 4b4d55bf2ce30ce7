//! The autopilot loop: modes, input validation, guidance, control and failsafes.
//!
//! # Design
//! `Autopilot::step` is the fixed-rate loop body: one call per fresh sensor frame, using the
//! frame's timestamp as its clock (docs/design.md, Lock-step). It never fails: faults become mode
//! changes and status flags, and every output is finite and within the actuator limits.
//! Requests (mission, parameters, commands) are handled by [`Autopilot::handle`], which
//! validates and synthesises before anything takes effect; a rejected request leaves the
//! previous mission and gains active. Board time (a timer) reaches the loop through
//! [`Autopilot::board_tick`], which detects that frames stopped.
//!
//! Modes (docs/design.md, Modes and failsafes): `Idle -> Armed -> Tracking -> Complete`, `Failsafe`
//! from any mode. Failsafe output: propeller stopped, rudders neutral. A stale or invalid-sensor
//! failsafe recovers by itself after `recovery_frames` good frames, with a clean controller state;
//! an abort or an envelope violation needs a new Arm.

use crate::config::AutopilotConfig;
use crate::control::{
    allocate, surge_pitch, yaw, ActuatorLimits, Allocation, AngleReference, SpeedReference,
    SurgePitchInput, SurgePitchState, YawInput,
};
use crate::gains::{GainSchedule, SynthesisError, SynthesisTuning, TuningError};
use crate::guidance::{
    los_angles, los_rates, IntegralLos3d, Mission, Route, RouteEvent, TurnLimits,
};
use crate::math::{asin, clamp, sin_cos, wrap_pi};
use crate::model::{ControlModel, ParamError, Vec5, VehicleParams};
pub use crate::navigation::body_to_ned;
use crate::navigation::{usable_water_velocity, CurrentEstimate, Rotation};
use heapless::Vec;
use protocol::{
    status, valid, ActuatorCommand, Command, ControllerTuning, FailsafeReason, Heartbeat,
    HostBound, LinkCounters, Mode, NackReason, SensorFrame, Telemetry, VehicleBound,
};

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

fn synthesize_schedule(
    model: &ControlModel<f64>,
    t: &ControllerTuning,
    cfg: &AutopilotConfig,
) -> Result<GainSchedule, SynthesisError> {
    let st = SynthesisTuning {
        surge_pitch_poles: t.surge_pitch_poles.map(f64::from),
        yaw_poles: t.yaw_poles.map(f64::from),
        thrust_weight: f64::from(cfg.thrust_weight),
        k_sigma_pitch: f64::from(t.k_sigma_pitch),
    };
    let u_ref = f64::from(cfg.pole_reference_speed_mps);
    GainSchedule::synthesize(model, &st, |u| (u / u_ref).min(1.0))
}

/// Controller memory: everything cleared on arm and on recovery.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct LoopState {
    surge: SurgePitchState,
    pitch_ref: AngleReference,
    yaw_ref: AngleReference,
    speed_ref: SpeedReference,
    ilos: IntegralLos3d,
    current: CurrentEstimate,
    last_alloc: Allocation,
    engaged: bool,
    started: bool,
}

/// Input-validation outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rejection {
    NonFinite,
    OutOfRange,
    NotValid,
    OutOfOrder,
}

/// The autopilot.
#[derive(Debug, Clone)]
pub struct Autopilot {
    cfg: AutopilotConfig,
    params: VehicleParams,
    model: ControlModel<f32>,
    model64: ControlModel<f64>,
    limits: ActuatorLimits,
    tuning: ControllerTuning,
    schedule: GainSchedule,
    route: Option<Route>,
    mode: Mode,
    reason: FailsafeReason,
    state: LoopState,
    last_seq: Option<u32>,
    last_time_ms: Option<u32>,
    last_board_ms: u32,
    last_frame_board_ms: u32,
    rejected_in_row: u8,
    good_in_row: u8,
    rejected_total: u32,
    speed_override_mps: f32,
    schema_ok: bool,
    shutdown: bool,
    telemetry: Telemetry,
    link: LinkCounters,
    last_cmd: ActuatorCommand,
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
        let model64 = ControlModel::<f64>::new(&params)
            .map_err(|_| AutopilotError::Vehicle(ParamError::MassNotPositiveDefinite))?;
        validate_tuning(&tuning, cfg.loop_period_s).map_err(AutopilotError::Tuning)?;
        let schedule =
            synthesize_schedule(&model64, &tuning, &cfg).map_err(AutopilotError::Synthesis)?;
        let a = &params.actuation;
        let limits = ActuatorLimits {
            thrust_per_rpm2: a.thrust_per_rpm2,
            rpm_max: a.rpm_max,
            rudder_max_rad: a.rudder_max_rad,
            rudder_rate_radps: a.rudder_rate_max_radps,
        };
        Ok(Self {
            cfg,
            params,
            model,
            model64,
            limits,
            tuning,
            schedule,
            route: None,
            mode: Mode::Idle,
            reason: FailsafeReason::None,
            state: LoopState::default(),
            last_seq: None,
            last_time_ms: None,
            last_board_ms: 0,
            last_frame_board_ms: 0,
            rejected_in_row: 0,
            good_in_row: 0,
            rejected_total: 0,
            speed_override_mps: 0.0,
            schema_ok: false,
            shutdown: false,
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
            },
            link: LinkCounters::default(),
            last_cmd: neutral(0, Mode::Idle, 0),
        })
    }

    /// Current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Current failsafe reason.
    pub fn failsafe_reason(&self) -> FailsafeReason {
        self.reason
    }

    /// The vehicle parameters the control model was built from.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// Active tuning.
    pub fn tuning(&self) -> &ControllerTuning {
        &self.tuning
    }

    /// True once a Shutdown command was received.
    pub fn shutdown_requested(&self) -> bool {
        self.shutdown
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

    /// The heartbeat this vehicle sends.
    pub fn heartbeat(&self) -> Heartbeat {
        Heartbeat {
            protocol_version: protocol::PROTOCOL_VERSION,
            schema_fingerprint: protocol::SCHEMA_FINGERPRINT,
        }
    }

    fn enter_failsafe(&mut self, reason: FailsafeReason) {
        if self.mode != Mode::Failsafe {
            self.mode = Mode::Failsafe;
            self.reason = reason;
            self.good_in_row = 0;
        }
    }

    /// Board-time watchdog, called from a timer with the board's monotonic clock in ms:
    /// while tracking, no frame for `stale_timeout_ms` of board time means failsafe. Returns
    /// the failsafe output to drive the actuators with when it fires.
    pub fn board_tick(&mut self, now_ms: u32) -> Option<ActuatorCommand> {
        self.last_board_ms = now_ms;
        let since = now_ms.wrapping_sub(self.last_frame_board_ms);
        if self.mode == Mode::Tracking && since > self.cfg.stale_timeout_ms {
            self.enter_failsafe(FailsafeReason::StaleSensor);
            let cmd = neutral(self.last_cmd.seq, Mode::Failsafe, 0);
            self.last_cmd = cmd;
            self.telemetry.mode = Mode::Failsafe;
            self.telemetry.failsafe_reason = self.reason;
            return Some(cmd);
        }
        None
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
            VehicleBound::Mission(m) => ack_or_nack(m.seq, self.load_mission(m)),
            VehicleBound::MissionPage(p) => ack_or_nack(p.seq, self.load_page(p)),
            VehicleBound::Params(p) => ack_or_nack(p.seq, self.load_tuning(&p.tuning)),
            VehicleBound::Command(c) => {
                let r = self.command(c.command);
                if r.is_ok() && matches!(c.command, Command::Abort) {
                    // Drive the actuators safe now, not at the next sensor frame (which may
                    // never come: an abort is often sent because frames stopped).
                    let cmd = neutral(self.last_cmd.seq, Mode::Failsafe, 0);
                    self.last_cmd = cmd;
                    let _ = out.push(HostBound::Actuator(cmd));
                }
                ack_or_nack(c.seq, r)
            }
            VehicleBound::Heartbeat(h) => {
                self.schema_ok = protocol::schema_compatible(h);
                HostBound::Heartbeat(self.heartbeat())
            }
        };
        let _ = out.push(reply);
        out
    }

    fn load_mission(&mut self, m: &protocol::MissionUpload) -> Result<(), NackReason> {
        if self.mode == Mode::Tracking {
            return Err(NackReason::WrongMode);
        }
        let mission = Mission::from_upload(m, self.cfg.max_speed_mps)?;
        self.route = Some(Route::new(mission, TurnLimits::from_config(&self.cfg)));
        // A new mission always needs a new Arm: it disarms, and it ends a (recoverable)
        // failsafe so that recovery cannot start tracking a mission nobody armed.
        if matches!(self.mode, Mode::Armed | Mode::Failsafe | Mode::Complete) {
            self.mode = Mode::Idle;
            self.reason = FailsafeReason::None;
        }
        Ok(())
    }

    /// Appends the next way-points of the loaded mission, in any mode (SPEC.md section 5.3).
    fn load_page(&mut self, p: &protocol::MissionPage) -> Result<(), NackReason> {
        let Some(route) = self.route.as_mut() else {
            return Err(NackReason::PageOutOfOrder);
        };
        route.append(p, self.cfg.max_speed_mps)?;
        Ok(())
    }

    fn load_tuning(&mut self, t: &ControllerTuning) -> Result<(), NackReason> {
        validate_tuning(t, self.cfg.loop_period_s).map_err(NackReason::from)?;
        let schedule = synthesize_schedule(&self.model64, t, &self.cfg).map_err(|e| match e {
            SynthesisError::UnstablePole(_) | SynthesisError::RepeatedPole(_) => {
                NackReason::UnstablePoles
            }
            _ => NackReason::SynthesisFailed,
        })?;
        self.schedule = schedule;
        self.tuning = *t;
        Ok(())
    }

    fn command(&mut self, c: Command) -> Result<(), NackReason> {
        match c {
            Command::Arm => {
                if self.mode == Mode::Tracking {
                    return Err(NackReason::WrongMode);
                }
                if !self.schema_ok {
                    return Err(NackReason::SchemaMismatch);
                }
                let Some(m) = self.route.as_mut() else {
                    return Err(NackReason::NoMission);
                };
                // A streamed mission whose first way-points were dropped cannot start again.
                if !m.mission().can_restart() {
                    return Err(NackReason::NoMission);
                }
                m.restart();
                self.state = LoopState::default();
                self.mode = Mode::Armed;
                self.reason = FailsafeReason::None;
                Ok(())
            }
            Command::Start => {
                if self.mode != Mode::Armed {
                    return Err(NackReason::WrongMode);
                }
                self.state = LoopState::default();
                // The output a rejected first frame holds: neutral, like the cleared rudder
                // memory (not the command of a run before an abort and re-arm).
                self.last_cmd = neutral(self.last_cmd.seq, Mode::Tracking, 0);
                self.mode = Mode::Tracking;
                // Both staleness clocks start now: a pause before Start is no stale sensor, and
                // a restarted host's seq and time (starting again) are accepted.
                self.last_frame_board_ms = self.last_board_ms;
                self.last_seq = None;
                self.last_time_ms = None;
                self.rejected_in_row = 0;
                Ok(())
            }
            Command::Abort => {
                self.mode = Mode::Failsafe;
                self.reason = FailsafeReason::Abort;
                Ok(())
            }
            Command::Shutdown => {
                self.shutdown = true;
                self.mode = Mode::Idle;
                Ok(())
            }
            Command::SetSpeed(v) => {
                if !v.is_finite() {
                    return Err(NackReason::NonFinite);
                }
                if !(0.0..=self.cfg.max_speed_mps).contains(&v) {
                    return Err(NackReason::BadSpeed);
                }
                self.speed_override_mps = v;
                Ok(())
            }
        }
    }

    fn validate(&self, f: &SensorFrame) -> Result<(), Rejection> {
        let groups = [
            &f.position_ned_m,
            &f.attitude_rad,
            &f.velocity_body_mps,
            &f.rates_body_radps,
        ];
        if !groups.iter().all(|g| g.iter().all(|x| x.is_finite())) {
            return Err(Rejection::NonFinite);
        }
        if f.valid & valid::ALL != valid::ALL {
            return Err(Rejection::NotValid);
        }
        let half_pi = core::f32::consts::FRAC_PI_2;
        let in_range = f.position_ned_m.iter().all(|x| x.abs() < 1.0e6)
            && f.attitude_rad[0].abs() <= core::f32::consts::PI
            && f.attitude_rad[1].abs() < half_pi
            && f.attitude_rad[2].abs() <= 4.0 * core::f32::consts::PI
            && f.velocity_body_mps.iter().all(|x| x.abs() <= 10.0)
            && f.rates_body_radps.iter().all(|x| x.abs() <= 5.0);
        if !in_range {
            return Err(Rejection::OutOfRange);
        }
        let seq_ok = self.last_seq.is_none_or(|s| f.seq > s);
        let time_ok = self.last_time_ms.is_none_or(|t| f.time_ms > t);
        if !(seq_ok && time_ok) {
            return Err(Rejection::OutOfOrder);
        }
        Ok(())
    }

    /// The loop body: one sensor frame in, one actuator command out. Never panics; the
    /// command is always finite and within the actuator limits.
    pub fn step(&mut self, f: &SensorFrame) -> ActuatorCommand {
        self.telemetry.seq = f.seq;
        let cmd = match self.validate(f) {
            Err(rej) => self.rejected(f.seq, rej),
            Ok(()) => self.accepted(f),
        };
        self.last_cmd = cmd;
        self.telemetry.mode = self.mode;
        self.telemetry.failsafe_reason = self.reason;
        self.telemetry.rejected_frames = self.rejected_total;
        self.telemetry.link = self.link;
        cmd
    }

    /// A frame failed validation. The cause (`_why`) is not yet reported separately: telemetry
    /// carries one counter of rejected frames.
    fn rejected(&mut self, seq: u32, _why: Rejection) -> ActuatorCommand {
        self.rejected_total = self.rejected_total.saturating_add(1);
        self.rejected_in_row = self.rejected_in_row.saturating_add(1);
        self.good_in_row = 0;
        if self.mode == Mode::Tracking && self.rejected_in_row > self.cfg.invalid_grace_frames {
            self.enter_failsafe(FailsafeReason::InvalidSensor);
        }
        if self.mode == Mode::Tracking {
            // Within the grace period: hold the last command (it is finite and in limits).
            ActuatorCommand {
                seq,
                status: self.last_cmd.status | status::INPUT_REJECTED,
                ..self.last_cmd
            }
        } else {
            neutral(seq, self.mode, status::INPUT_REJECTED)
        }
    }

    fn accepted(&mut self, f: &SensorFrame) -> ActuatorCommand {
        let nominal_ms = self.cfg.loop_period_s * 1000.0;
        let gap_ms = self.last_time_ms.map_or(nominal_ms, |t| {
            // time_ms > t was checked; the difference fits f32 exactly below 2^24 ms.
            let d = f.time_ms.wrapping_sub(t);
            d.min(1 << 24) as f32
        });
        self.last_seq = Some(f.seq);
        self.last_time_ms = Some(f.time_ms);
        self.last_frame_board_ms = self.last_board_ms;
        self.rejected_in_row = 0;
        self.good_in_row = self.good_in_row.saturating_add(1);
        if self.mode == Mode::Tracking && gap_ms > self.cfg.stale_timeout_ms as f32 {
            self.enter_failsafe(FailsafeReason::StaleSensor);
        }
        let recoverable = matches!(
            self.reason,
            FailsafeReason::StaleSensor | FailsafeReason::InvalidSensor
        );
        if self.mode == Mode::Failsafe
            && recoverable
            && self.good_in_row >= self.cfg.recovery_frames
        {
            self.mode = Mode::Tracking;
            self.reason = FailsafeReason::None;
            self.state = LoopState::default();
        }
        if self.mode != Mode::Tracking {
            self.update_path_telemetry(f);
            return neutral(f.seq, self.mode, 0);
        }
        let depth = f.position_ned_m[2];
        if depth > self.cfg.max_depth_m {
            self.enter_failsafe(FailsafeReason::DepthLimit);
            return neutral(f.seq, self.mode, 0);
        }
        if f.attitude_rad[1].abs() > self.cfg.max_pitch_rad {
            self.enter_failsafe(FailsafeReason::PitchLimit);
            return neutral(f.seq, self.mode, 0);
        }
        let dt = clamp(
            gap_ms / 1000.0,
            0.2 * self.cfg.loop_period_s,
            2.0 * self.cfg.loop_period_s,
        );
        // The rudders may move at most what the actuator can in the real time since the last
        // command, and never more than one loop period's worth: after a held (rejected) frame
        // the gap is two periods, but the actuator was told to hold during the first one.
        let slew_dt = (gap_ms / 1000.0).min(self.cfg.loop_period_s);
        self.track(f, dt, slew_dt)
    }

    fn update_path_telemetry(&mut self, f: &SensorFrame) {
        if let Some(m) = self.route.as_ref() {
            let e = m.reference(&f.position_ned_m, &[0.0; 3], 0.0).errors;
            self.telemetry.path_error_m = [e.along_m, e.cross_m, e.vertical_m];
            let leg = m.mission().active_leg();
            self.telemetry.active_leg = u32::try_from(leg).unwrap_or(u32::MAX);
        }
    }

    fn track(&mut self, f: &SensorFrame, dt: f32, slew_dt: f32) -> ActuatorCommand {
        let Some(route) = self.route.as_mut() else {
            self.enter_failsafe(FailsafeReason::InvalidSensor);
            return neutral(f.seq, self.mode, 0);
        };
        // Ramp lag of the yaw loop (two real poles), scaled: the fillets' course lead.
        let [p1, p2] = self.tuning.yaw_poles;
        let yaw_lag_s = self.cfg.turn_lead_factor * (-1.0 / p1 - 1.0 / p2);
        let event = route.update(&f.position_ned_m, yaw_lag_s);
        if event == RouteEvent::Complete {
            self.mode = Mode::Complete;
            return neutral(f.seq, self.mode, 0);
        }
        let [phi, theta, psi] = f.attitude_rad;
        let (sin_theta, cos_theta) = sin_cos(theta);
        let [_p, q, r] = f.rates_body_radps;
        // Guidance sees motion over the ground, the dynamics motion through the water
        // (crate::navigation).
        let rotation = Rotation::new(phi, theta, psi);
        let vel_ned = rotation.body_to_ned(&f.velocity_body_mps);
        let water = usable_water_velocity(f.water_velocity_body_mps);
        let [u, v, w] = self
            .state
            .current
            .update(&rotation, &f.velocity_body_mps, water, dt);
        let path = route.reference(&f.position_ned_m, &vel_ned, yaw_lag_s);
        let mission = route.mission();
        let geo = mission.geometry;
        let leg_speed = mission.leg_speed_mps();
        let leg_index = mission.active_leg();
        let starved = mission.starved();
        let e = path.errors;

        // Guidance, eqs. (8)-(13), on the path piece being followed (a leg, or a fillet with
        // its course-rate feed-forward), with integral LOS on y and z and the pitch limit.
        let t = self.tuning;
        let st = &mut self.state;
        st.ilos.on_route_event(event);
        let lookahead = [geo.lookahead_horizontal_m, geo.lookahead_vertical_m];
        let (y_eff, z_eff) =
            st.ilos
                .update(e.cross_m, e.vertical_m, lookahead, t.integral_los_gain, dt);
        let los = los_angles(y_eff, z_eff, lookahead[0], lookahead[1]);
        let (mut theta_los_dot, psi_los_dot) = los_rates(
            y_eff,
            z_eff,
            e.cross_rate_mps,
            e.vertical_rate_mps,
            lookahead[0],
            lookahead[1],
        );
        // Pitch-reference limit: the tuning's limit, and no more than the fins can hold at this
        // speed with a quarter of their travel in reserve (trim deflection <= 0.75 max).
        let u_s = clamp(
            u,
            crate::gains::schedule::SCHEDULE_MIN_MPS,
            crate::gains::schedule::SCHEDULE_MAX_MPS,
        );
        let (w_per_sin, delta_per_sin) = self.model.pitch_trim(u_s.max(st.speed_ref.speed));
        let sin_fin = if delta_per_sin.abs() > 1e-6 {
            0.75 * self.limits.rudder_max_rad / delta_per_sin.abs()
        } else {
            1.0
        };
        let lim_fin = asin(clamp(sin_fin, 0.0, 1.0));
        let lim = t.pitch_reference_limit_rad.min(lim_fin);
        let theta_cmd_raw = path.elevation_rad + los.pitch_rad;
        st.ilos.record_pitch_limit(theta_cmd_raw, lim);
        if theta_cmd_raw.abs() > lim {
            theta_los_dot = 0.0;
        }
        let theta_cmd = clamp(theta_cmd_raw, -lim, lim);
        let psi_cmd = wrap_pi(path.course_rad + los.yaw_rad);
        let psi_cmd_rate = psi_los_dot + path.course_rate_radps;

        // Reference model.
        let u_cmd = if self.speed_override_mps > 0.0 {
            self.speed_override_mps
        } else {
            leg_speed
        };
        if !st.started {
            // First tracking step after Start or recovery: the speed reference starts at the
            // measured speed (not 0, which would stop the propeller after a short outage).
            st.speed_ref.reset(u.max(0.0));
            st.started = true;
        }
        let cfg = &self.cfg;
        st.speed_ref
            .step(u_cmd, t.speed_bandwidth_radps, cfg.speed_accel_max_mps2, dt);
        let cos_t = cos_theta.max(0.1);
        let engaged = u >= cfg.min_authority_speed_mps;
        if engaged && !st.engaged {
            // Fins just got authority: start the references from the measured attitude.
            st.pitch_ref.reset(theta, q);
            st.yaw_ref.reset(psi, r / cos_t);
        }
        st.engaged = engaged;
        let yaw_rate_max = cfg.yaw_rate_limit_radps(u);
        if engaged {
            st.pitch_ref.step(
                theta_cmd,
                theta_los_dot,
                t.reference_bandwidth_radps,
                cfg.pitch_rate_max_radps,
                cfg.angle_accel_max_radps2,
                false,
                dt,
            );
            st.yaw_ref.step(
                psi_cmd,
                psi_cmd_rate,
                t.reference_bandwidth_radps,
                yaw_rate_max,
                cfg.angle_accel_max_radps2,
                true,
                dt,
            );
        } else {
            st.pitch_ref.reset(theta, q);
            st.yaw_ref.reset(psi, r / cos_t);
        }

        // Model terms at the scheduling speed.
        let nu = Vec5::<f32>::new(u, v, w, q, r);
        let (a1, b1) = self.model.surge_pitch_block(u_s);
        let (a2, _) = self.model.yaw_block(u_s);
        let (f1, f2) =
            ControlModel::split(&self.model.nonlinear_term_sc(&nu, sin_theta, cos_theta, u_s));
        let gains = self.schedule.at(u_s);
        let (sin_ref, cos_ref) = sin_cos(st.pitch_ref.angle);

        let sp_in = SurgePitchInput {
            u,
            w,
            q,
            theta,
            u_d: st.speed_ref.speed,
            u_d_dot: st.speed_ref.accel,
            theta_d: st.pitch_ref.angle,
            q_d: st.pitch_ref.rate,
            q_d_dot: st.pitch_ref.accel,
            w_d: w_per_sin * sin_ref,
            w_d_dot: w_per_sin * cos_ref * st.pitch_ref.rate,
            a1,
            f1,
            b1_thrust: b1.column(0).into_owned(),
            b_u_thrust: b1.m11,
        };
        let sp = surge_pitch::step(&gains, t.k_sigma_pitch, &st.surge, &sp_in);
        let psi_d_dot = st.yaw_ref.rate;
        let yaw_in = YawInput {
            v,
            r,
            psi,
            theta,
            psi_d: st.yaw_ref.angle,
            psi_d_dot,
            r_d: cos_t * psi_d_dot,
            r_d_dot: cos_t * st.yaw_ref.accel - sin_theta * q * psi_d_dot,
            a2,
            f2,
        };
        let yw = yaw::step(&gains, t.k_sigma_yaw, &yaw_in);

        let (tau_dd, tau_ds) = if engaged {
            (sp.tau[1], yw.tau)
        } else {
            (0.0, 0.0)
        };
        let alloc = allocate(
            [sp.tau[0], tau_dd, tau_ds],
            &self.limits,
            &st.last_alloc,
            false,
            slew_dt,
        );
        // Anti-windup: freeze the speed integral while thrust is saturated the way the error
        // pushes, and while the fins have no authority (start-up from rest).
        let speed_err = u - st.speed_ref.speed;
        let sat_hi = alloc.rpm >= self.limits.rpm_max - 1e-3 && speed_err < 0.0;
        let sat_lo = alloc.rpm <= 1e-3 && speed_err > 0.0;
        st.surge
            .integrate(speed_err, dt, sat_hi || sat_lo || !engaged);
        st.last_alloc = alloc;

        let mut flags = alloc.status;
        if !engaged {
            flags |= status::LOW_AUTHORITY;
        }
        if starved {
            flags |= status::MISSION_STARVED;
        }
        self.telemetry.active_leg = u32::try_from(leg_index).unwrap_or(u32::MAX);
        self.telemetry.path_error_m = [e.along_m, e.cross_m, e.vertical_m];
        self.telemetry.los_rad = [los.pitch_rad, los.yaw_rad];
        self.telemetry.reference = [st.pitch_ref.angle, st.yaw_ref.angle, st.speed_ref.speed];
        self.telemetry.sliding = [sp.sigma, yw.sigma];
        let cmd = ActuatorCommand {
            seq: f.seq,
            rpm: alloc.rpm,
            dive_rudder_rad: alloc.dive_rudder_rad,
            steering_rudder_rad: alloc.steering_rudder_rad,
            mode: self.mode,
            status: flags,
        };
        sanitize(cmd, &self.limits)
    }
}

/// Last line of defence: any non-finite or out-of-limit value becomes neutral / the limit.
fn sanitize(mut c: ActuatorCommand, l: &ActuatorLimits) -> ActuatorCommand {
    c.rpm = clamp(c.rpm, -l.rpm_max, l.rpm_max);
    c.dive_rudder_rad = clamp(c.dive_rudder_rad, -l.rudder_max_rad, l.rudder_max_rad);
    c.steering_rudder_rad = clamp(c.steering_rudder_rad, -l.rudder_max_rad, l.rudder_max_rad);
    c
}
