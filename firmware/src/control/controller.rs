//! The controller: one step from the navigation state and the guidance references to the
//! actuator demands (reference model, both sliding-mode controllers, allocation, anti-windup).
//!
//! # Design
//! Pure and wire-free: [`Config`] is what synthesis and the vehicle give (model, gain table,
//! limits, loop gains), [`State`] the memory cleared on arm and on a cold recovery, and [`step`] the
//! only function that advances it. Modes, input validation and failsafes are not here (the
//! autopilot's supervisor decides whether a step runs at all).
//!
//! The pitch reference is limited here, not in guidance: to the tuning's limit and to what
//! the fins can hold at this speed with a quarter of their travel in reserve (trim
//! deflection <= 0.75 max). [`Demands::pitch_limit_rad`] reports the limit used, for the
//! integral LOS anti-windup.

use super::allocation::{allocate, ActuatorLimits, Allocation, Saturation};
use super::conditioning::{condition_pitch, reachable, Bounds};
use super::reference::SpeedReferenceConfig;
use super::reference::{AngleReference, AngleReferenceConfig, SpeedReference};
use super::surge_pitch::{self, SurgePitchInput, SurgePitchState};
use super::yaw::{self, YawInput};
use crate::config::AutopilotConfig;
use crate::gains::schedule::{SCHEDULE_MAX_MPS, SCHEDULE_MIN_MPS};
use crate::gains::GainSchedule;
use crate::math::{asin, clamp, sin_cos, wrap_pi};
use crate::model::{ControlModel, Vec5};

/// The loop gains of the tuning that act in the step (the poles act through the gain table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopGains {
    /// Sliding gain of the surge-pitch surface, 1/s.
    pub k_sigma_pitch: f32,
    /// Sliding gain of the yaw surface, 1/s.
    pub k_sigma_yaw: f32,
    /// Natural frequency of the angle references, rad/s.
    pub reference_bandwidth_radps: f32,
    /// Natural frequency of the speed reference, rad/s.
    pub speed_bandwidth_radps: f32,
    /// Largest |pitch reference|, rad.
    pub pitch_reference_limit_rad: f32,
}

/// Rate and acceleration limits of the references, and the fins' authority threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceLimits {
    /// Pitch-rate limit, rad/s.
    pub pitch_rate_max_radps: f32,
    /// Yaw-rate limit at and above `pole_reference_speed_mps`, rad/s.
    pub yaw_rate_max_radps: f32,
    /// Speed below which the yaw-rate limit scales with u / this (down to 0.2), m/s.
    pub pole_reference_speed_mps: f32,
    /// Acceleration limit of the angle references, rad/s^2.
    pub angle_accel_max_radps2: f32,
    /// Acceleration limit of the speed reference, m/s^2.
    pub speed_accel_max_mps2: f32,
    /// Surge speed below which the fins have no authority (rudders neutral), m/s.
    pub min_authority_speed_mps: f32,
}

impl ReferenceLimits {
    /// The limits of an autopilot configuration.
    pub fn from_config(cfg: &AutopilotConfig) -> Self {
        Self {
            pitch_rate_max_radps: cfg.pitch_rate_max_radps,
            yaw_rate_max_radps: cfg.yaw_rate_max_radps,
            pole_reference_speed_mps: cfg.pole_reference_speed_mps,
            angle_accel_max_radps2: cfg.angle_accel_max_radps2,
            speed_accel_max_mps2: cfg.speed_accel_max_mps2,
            min_authority_speed_mps: cfg.min_authority_speed_mps,
        }
    }

    /// Yaw-rate limit at surge speed `u_mps`: `yaw_rate_max_radps` scaled by
    /// `u / pole_reference_speed_mps` in [0.2, 1], rad/s.
    pub fn yaw_rate_limit_radps(&self, u_mps: f32) -> f32 {
        let authority = clamp(u_mps / self.pole_reference_speed_mps, 0.0, 1.0);
        self.yaw_rate_max_radps * authority.max(0.2)
    }
}

/// Everything the step reads and never writes.
#[derive(Debug, Clone)]
pub struct Config {
    /// The f32 control model (eqs. (21)-(25)).
    pub model: ControlModel<f32>,
    /// The gain table over surge speed.
    pub schedule: GainSchedule,
    /// Actuator limits.
    pub limits: ActuatorLimits,
    /// Loop gains.
    pub gains: LoopGains,
    /// Reference limits.
    pub references: ReferenceLimits,
}

/// Controller memory: cleared (`State::default()`) on arm and on a cold recovery; kept on a
/// warm one ([`State::resume_warm`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Surge-pitch controller state (speed-error integral).
    pub surge: SurgePitchState,
    /// Pitch reference.
    pub pitch_ref: AngleReference,
    /// Yaw reference.
    pub yaw_ref: AngleReference,
    /// Speed reference.
    pub speed_ref: SpeedReference,
    /// The last allocation (rudder slew memory).
    pub last_alloc: Allocation,
    /// Whether the fins had authority in the last step.
    pub engaged: bool,
    /// Whether a step ran since the last clear.
    pub started: bool,
}

impl State {
    /// Readies a warm resume after a failsafe (propeller stopped, rudders neutral): keeps the
    /// speed integral and, if the measured attitude is within `max_angle_rad` of them, the
    /// pitch and yaw references; the rudder slew memory becomes the neutral failsafe output
    /// and the speed reference restarts at the measured speed (as after Start). Returns
    /// false, and changes nothing, when the attitude has moved farther (resume cold).
    pub fn resume_warm(&mut self, pitch_rad: f32, yaw_rad: f32, max_angle_rad: f32) -> bool {
        if self.engaged {
            let pitch_off = (pitch_rad - self.pitch_ref.angle).abs();
            let yaw_off = wrap_pi(yaw_rad - self.yaw_ref.angle).abs();
            // Written so that a NaN anywhere means "too far".
            if !(pitch_off <= max_angle_rad && yaw_off <= max_angle_rad) {
                return false;
            }
        }
        self.last_alloc = Allocation::default();
        self.started = false;
        true
    }
}

/// The vehicle's motion as the controller needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavState {
    /// Body velocity through the water (u, v, w), m/s.
    pub velocity_water_mps: [f32; 3],
    /// Pitch and yaw rates (q, r), rad/s.
    pub rates_radps: [f32; 2],
    /// Pitch theta, rad.
    pub pitch_rad: f32,
    /// Yaw psi, rad.
    pub yaw_rad: f32,
}

/// What guidance asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct References {
    /// Pitch command before the pitch limit, rad.
    pub pitch_rad: f32,
    /// Its rate, rad/s.
    pub pitch_rate_radps: f32,
    /// Yaw command, rad in (-pi, pi].
    pub yaw_rad: f32,
    /// Its rate, rad/s.
    pub yaw_rate_radps: f32,
    /// Surge-speed command, m/s.
    pub speed_mps: f32,
}

/// What one step asks of the actuators, and what it saw on the way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Demands {
    /// Propeller RPM.
    pub rpm: f32,
    /// Dive rudder, rad.
    pub dive_rudder_rad: f32,
    /// Steering rudder, rad.
    pub steering_rudder_rad: f32,
    /// Actuator saturation.
    pub saturated: Saturation,
    /// The fins had no authority (below the minimum speed): rudders neutral.
    pub low_authority: bool,
    /// The pitch limit used, rad.
    pub pitch_limit_rad: f32,
    /// Filtered references: pitch, yaw (rad), speed (m/s).
    pub reference: [f32; 3],
    /// Sliding surfaces sigma1, sigma2.
    pub sliding: [f32; 2],
}

/// One controller step of `dt` s; `slew_dt` is the real time the rudders may move in.
pub fn step(
    c: &Config,
    st: &mut State,
    nav: &NavState,
    refs: &References,
    dt: f32,
    slew_dt: f32,
) -> Demands {
    let [u, v, w] = nav.velocity_water_mps;
    let [q, r] = nav.rates_radps;
    let (theta, psi) = (nav.pitch_rad, nav.yaw_rad);
    let (sin_theta, cos_theta) = sin_cos(theta);
    let t = &c.gains;
    let lims = &c.references;

    // Pitch-reference limit (module doc).
    let u_s = clamp(u, SCHEDULE_MIN_MPS, SCHEDULE_MAX_MPS);
    let (w_per_sin, delta_per_sin) = c.model.pitch_trim(u_s.max(st.speed_ref.speed));
    let sin_fin = if delta_per_sin.abs() > 1e-6 {
        0.75 * c.limits.rudder_max_rad / delta_per_sin.abs()
    } else {
        1.0
    };
    let lim_fin = asin(clamp(sin_fin, 0.0, 1.0));
    let lim = t.pitch_reference_limit_rad.min(lim_fin);
    let theta_cmd_rate = if refs.pitch_rad.abs() > lim {
        0.0
    } else {
        refs.pitch_rate_radps
    };
    let theta_cmd = clamp(refs.pitch_rad, -lim, lim);

    // Reference model.
    if !st.started {
        // First tracking step after Start or recovery: the speed reference starts at the
        // measured speed (not 0, which would stop the propeller after a short outage).
        st.speed_ref.reset(u.max(0.0));
        st.started = true;
    }
    let speed_cfg = SpeedReferenceConfig {
        omega_radps: t.speed_bandwidth_radps,
        accel_max_mps2: lims.speed_accel_max_mps2,
    };
    st.speed_ref.step(refs.speed_mps, &speed_cfg, dt);
    let cos_t = cos_theta.max(0.1);
    let engaged = u >= lims.min_authority_speed_mps;
    if engaged && !st.engaged {
        // Fins just got authority: start the references from the measured attitude.
        st.pitch_ref.reset(theta, q);
        st.yaw_ref.reset(psi, r / cos_t);
    }
    st.engaged = engaged;
    if engaged {
        let pitch_cfg = AngleReferenceConfig {
            omega_radps: t.reference_bandwidth_radps,
            rate_max_radps: lims.pitch_rate_max_radps,
            accel_max_radps2: lims.angle_accel_max_radps2,
            wrap: false,
        };
        let yaw_cfg = AngleReferenceConfig {
            rate_max_radps: lims.yaw_rate_limit_radps(u),
            wrap: true,
            ..pitch_cfg
        };
        st.pitch_ref.step(theta_cmd, theta_cmd_rate, &pitch_cfg, dt);
        st.yaw_ref
            .step(refs.yaw_rad, refs.yaw_rate_radps, &yaw_cfg, dt);
    } else {
        st.pitch_ref.reset(theta, q);
        st.yaw_ref.reset(psi, r / cos_t);
    }

    // Model terms at the scheduling speed.
    let nu = Vec5::<f32>::new(u, v, w, q, r);
    let (a1, b1) = c.model.surge_pitch_block(u_s);
    let (a2, _) = c.model.yaw_block(u_s);
    let (f1, f2) = ControlModel::split(&c.model.nonlinear_term_sc(&nu, sin_theta, cos_theta, u_s));
    let gains = c.schedule.at(u_s);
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
    let mut sp = surge_pitch::step(&gains, t.k_sigma_pitch, &st.surge, &sp_in);
    if engaged {
        // Conditioning (control::conditioning): never ask the dive rudder for more than it
        // can reach this step; the pitch reference carries the difference.
        let bounds = Bounds {
            reach: reachable(
                st.last_alloc.dive_rudder_rad,
                c.limits.rudder_max_rad,
                c.limits.rudder_rate_radps,
                slew_dt,
            ),
            limit: lim,
            max_rad: c.limits.rudder_max_rad,
            max_shift: 0.1 * lims.pitch_rate_max_radps * dt,
            w_slope: w_per_sin,
        };
        let conditioned = condition_pitch(&gains, t.k_sigma_pitch, &st.surge, &sp_in, &sp, &bounds);
        if let Some(k) = conditioned {
            st.pitch_ref.angle = k.theta_d;
            sp = k.output;
        }
    }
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
        &c.limits,
        &st.last_alloc,
        false,
        slew_dt,
    );
    // Anti-windup: freeze the speed integral while thrust is saturated the way the error
    // pushes, and while the fins have no authority (start-up from rest).
    let speed_err = u - st.speed_ref.speed;
    let sat_hi = alloc.rpm >= c.limits.rpm_max - 1e-3 && speed_err < 0.0;
    let sat_lo = alloc.rpm <= 1e-3 && speed_err > 0.0;
    st.surge
        .integrate(speed_err, dt, sat_hi || sat_lo || !engaged);
    st.last_alloc = alloc;

    Demands {
        rpm: alloc.rpm,
        dive_rudder_rad: alloc.dive_rudder_rad,
        steering_rudder_rad: alloc.steering_rudder_rad,
        saturated: alloc.saturated,
        low_authority: !engaged,
        pitch_limit_rad: lim,
        reference: [st.pitch_ref.angle, st.yaw_ref.angle, st.speed_ref.speed],
        sliding: [sp.sigma, yw.sigma],
    }
}

#[cfg(test)]
#[path = "controller_tests.rs"]
mod tests;
