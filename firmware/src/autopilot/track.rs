//! The loop body: the supervisor's verdict on a frame, then navigation, guidance and the
//! controller, and the actuator command and telemetry of the result.

use super::supervisor::{Resume, Verdict};
use super::{neutral, Autopilot};
use crate::control::controller::{self, NavState, References};
use crate::control::ActuatorLimits;
use crate::guidance::altitude::VerticalMode;
use crate::guidance::{steer, RouteEvent, SteeringInput, Vertical};
use crate::math::{clamp, sqrt, wrap_pi};
use crate::navigation::{usable_water_velocity, Rotation};
use crate::wire;
use protocol::{status, ActuatorCommand, FailsafeReason, SensorFrame};

impl Autopilot {
    /// The loop body: one sensor frame in, one actuator command out. Never panics; the
    /// command is always finite and within the actuator limits.
    // Not inlined into `handle`: its frame stays off the request paths (and theirs off it).
    #[inline(never)]
    pub fn step(&mut self, f: &SensorFrame) -> ActuatorCommand {
        // A step boundary: gains synthesised since the last step take effect now.
        self.swap_ready_gains();
        self.telemetry.seq = f.seq;
        self.telemetry.vertical_mode = protocol::VerticalMode::Depth;
        let verdict = self.supervisor.admit(f);
        match self.supervisor.take_resume() {
            Some(Resume::Warm) => {
                let [_, theta, psi] = f.attitude_rad;
                let max_off = self.cfg.warm_resume_max_angle_rad;
                if !self.control_state.resume_warm(theta, psi, max_off) {
                    self.clear_loop_state();
                }
            }
            Some(Resume::Cold) => self.clear_loop_state(),
            None => {}
        }
        let mode = self.supervisor.mode();
        let cmd = match verdict {
            // Within the grace period: hold the last command (it is finite and in limits).
            Verdict::Hold => ActuatorCommand {
                seq: f.seq,
                status: self.last_cmd.status | status::INPUT_REJECTED,
                ..self.last_cmd
            },
            Verdict::Rejected => neutral(f.seq, mode, status::INPUT_REJECTED),
            Verdict::Idle => {
                self.update_path_telemetry(f);
                neutral(f.seq, mode, 0)
            }
            Verdict::Envelope => neutral(f.seq, mode, 0),
            Verdict::Track { dt_s, slew_dt_s } => self.track(f, dt_s, slew_dt_s, None),
            Verdict::Surface {
                dt_s,
                slew_dt_s,
                rpm,
                pitch_rad,
            } => self.track(f, dt_s, slew_dt_s, Some((rpm, pitch_rad))),
        };
        let cmd = ActuatorCommand {
            status: cmd.status | self.supervisor.failsafe_status(),
            ..cmd
        };
        self.last_cmd = cmd;
        self.telemetry.mode = self.supervisor.mode();
        self.telemetry.failsafe_reason = self.supervisor.reason();
        self.telemetry.rejected_frames = self.supervisor.rejected_total();
        self.telemetry.link = self.link;
        cmd
    }

    fn update_path_telemetry(&mut self, f: &SensorFrame) {
        if let Some(m) = self.route.as_ref() {
            let e = m.reference(&f.position_ned_m, &[0.0; 3], 0.0).errors;
            self.telemetry.path_error_m = [e.along_m, e.cross_m, e.vertical_m];
            let leg = m.mission().active_leg();
            self.telemetry.active_leg = u32::try_from(leg).unwrap_or(u32::MAX);
        }
    }

    /// One controlled step: the mission's path, or with `ascent = Some((rpm, pitch))` the
    /// `Surface` action (pitch reference `pitch`, the violation's heading, propeller at `rpm`).
    fn track(
        &mut self,
        f: &SensorFrame,
        dt: f32,
        slew_dt: f32,
        ascent: Option<(f32, f32)>,
    ) -> ActuatorCommand {
        let Some(route) = self.route.as_mut() else {
            self.supervisor
                .enter_failsafe(FailsafeReason::InvalidSensor);
            return neutral(f.seq, self.supervisor.mode(), 0);
        };
        // Ramp lag of the yaw loop (two real poles), scaled: the fillets' course lead.
        let [p1, p2] = self.tuning.yaw_poles;
        let yaw_lag_s = self.cfg.turn_lead_factor * (-1.0 / p1 - 1.0 / p2);
        let event = if ascent.is_some() {
            RouteEvent::Stay
        } else {
            route.update(&f.position_ned_m, yaw_lag_s)
        };
        if event == RouteEvent::Complete {
            self.supervisor.complete();
            return neutral(f.seq, self.supervisor.mode(), 0);
        }
        // Navigation: guidance sees motion over the ground, the dynamics motion through the
        // water (crate::navigation).
        let [phi, theta, psi] = f.attitude_rad;
        let [_p, q, r] = f.rates_body_radps;
        let rotation = Rotation::new(phi, theta, psi);
        let vel_ned = rotation.body_to_ned(&f.velocity_body_mps);
        let water = usable_water_velocity(f.water_velocity_body_mps);
        let g = &mut self.guidance;
        let velocity_water_mps = g.current.update(&rotation, &f.velocity_body_mps, water, dt);
        // The leg's vertical reference: its depth path, or the DVL altitude.
        let vertical = match route.mission().leg_vertical() {
            Vertical::Altitude(a) if ascent.is_none() => {
                let ground = sqrt(vel_ned[0] * vel_ned[0] + vel_ned[1] * vel_ned[1]);
                let depth = f.position_ned_m[2];
                Some(
                    g.altitude
                        .update(a, depth, vel_ned[2], ground, f.altitude_m, dt),
                )
            }
            _ => {
                g.altitude.reset();
                None
            }
        };
        let steering_in = SteeringInput {
            position_ned_m: f.position_ned_m,
            velocity_ned_mps: vel_ned,
            yaw_lag_s,
            integral_los_gain: self.tuning.integral_los_gain,
            dt_s: dt,
            vertical,
        };
        let s = steer(route, &mut g.ilos, event, &steering_in);
        let mission = route.mission();
        let speed_override = self.supervisor.speed_override_mps();
        let refs = match ascent {
            // The ascent: its pitch, the held heading, and a speed reference at the measured
            // speed (the propeller runs at the action's rpm, below).
            Some((_, pitch)) => References {
                pitch_rad: pitch,
                pitch_rate_radps: 0.0,
                yaw_rad: wrap_pi(self.supervisor.surface_heading_rad()),
                yaw_rate_radps: 0.0,
                speed_mps: velocity_water_mps[0].max(0.0),
            },
            None => References {
                pitch_rad: s.pitch_rad,
                pitch_rate_radps: s.pitch_rate_radps,
                yaw_rad: s.yaw_rad,
                yaw_rate_radps: s.yaw_rate_radps,
                speed_mps: if speed_override > 0.0 {
                    speed_override
                } else {
                    mission.leg_speed_mps()
                },
            },
        };
        let nav = NavState {
            velocity_water_mps,
            rates_radps: [q, r],
            pitch_rad: theta,
            yaw_rad: psi,
        };
        let mut d = controller::step(
            &self.control,
            &mut self.control_state,
            &nav,
            &refs,
            dt,
            slew_dt,
        );
        g.ilos.record_pitch_limit(s.pitch_rad, d.pitch_limit_rad);
        if let Some((rpm, _)) = ascent {
            d.rpm = rpm;
        }
        let mode = vertical.map_or(VerticalMode::Depth, |v| v.mode);
        self.telemetry.vertical_mode = wire::vertical_mode(mode, ascent.is_some());

        let e = s.errors;
        let leg = mission.active_leg();
        self.telemetry.active_leg = u32::try_from(leg).unwrap_or(u32::MAX);
        self.telemetry.path_error_m = [e.along_m, e.cross_m, e.vertical_m];
        self.telemetry.los_rad = [s.los.pitch_rad, s.los.yaw_rad];
        self.telemetry.reference = d.reference;
        self.telemetry.sliding = d.sliding;
        let mut cmd = wire::actuator_command(f.seq, &d, self.supervisor.mode(), mission.starved());
        if ascent.is_some() {
            cmd.status |= status::SURFACING;
        }
        sanitize(cmd, &self.control.limits)
    }
}

/// Last line of defence: any non-finite or out-of-limit value becomes neutral / the limit.
fn sanitize(mut c: ActuatorCommand, l: &ActuatorLimits) -> ActuatorCommand {
    c.rpm = clamp(c.rpm, -l.rpm_max, l.rpm_max);
    c.dive_rudder_rad = clamp(c.dive_rudder_rad, -l.rudder_max_rad, l.rudder_max_rad);
    c.steering_rudder_rad = clamp(c.steering_rudder_rad, -l.rudder_max_rad, l.rudder_max_rad);
    c
}
