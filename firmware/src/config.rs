//! Compiled-in autopilot configuration (not uploadable) and the default tuning.
//!
//! Every field documents unit, range and default, and why the default was chosen where the
//! paper is silent.

use protocol::ControllerTuning;

/// Loop and safety configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutopilotConfig {
    /// Nominal loop period, s; default 0.1 (10 Hz). The fastest closed-loop pole is about
    /// 1 rad/s and the rudders slew 1 deg per 0.1 s, so 10 Hz is >= 30x the bandwidth while
    /// keeping the serial link at ~1 kB/s. Range [0.01, 0.5].
    pub loop_period_s: f32,
    /// Frame-time gap after which sensor data counts as stale, ms; default 500 (5 frames).
    pub stale_timeout_ms: u32,
    /// Consecutive rejected frames tolerated (output held) before failsafe; default 3.
    pub invalid_grace_frames: u8,
    /// Consecutive good frames after a stale/invalid failsafe before tracking resumes;
    /// default 10 (1 s).
    pub recovery_frames: u8,
    /// Longest stale/invalid failsafe (frame time from the last good frame before it to the
    /// frame that ends it) after which tracking resumes warm, with the controller and
    /// guidance memory kept, ms; default 10 000. Longer, and it resumes cold (cleared, as
    /// on Start). With the propeller stopped the HUGIN approximation coasts from 1.16 to
    /// 0.97 m/s in 10 s (measured on the realistic plant), so within 10 s the speed integral
    /// and the current estimate still describe the vehicle.
    pub warm_resume_max_ms: u32,
    /// Largest |attitude - held reference| (pitch, and wrapped yaw) at which a warm resume
    /// keeps the held pitch and yaw references, rad; default 0.26 (15 deg). Farther, the
    /// vehicle has moved too far from the held state and the resume is cold.
    pub warm_resume_max_angle_rad: f32,
    /// Recoveries from a stale/invalid failsafe the bank holds (full at Start); a failsafe
    /// entered with none banked is final (needs Arm and Start); default 5. Range [1, 255].
    pub recovery_budget: u8,
    /// Tracking time (frame time) that earns back one recovery, ms; default 5 000. A link
    /// that keeps the vehicle tracking for less than this between failsafes ends in one
    /// failsafe after at most `recovery_budget + T / recovery_credit_ms` recoveries in T ms.
    /// 0: no limit.
    pub recovery_credit_ms: u32,
    /// Operating envelope: maximum depth, m; default 1000 (HUGIN 1000 rating).
    pub max_depth_m: f32,
    /// Operating envelope: maximum |pitch|, rad; default 1.2 (69 deg).
    pub max_pitch_rad: f32,
    /// Below this surge speed the fins have too little authority for attitude control:
    /// rudders neutral, references follow the measured attitude; m/s, default 0.3 (the fins
    /// give 2 % of their 4-kn force there; engaging at 0.5 m/s cost 2 s of cross-track
    /// convergence in the case study).
    pub min_authority_speed_mps: f32,
    /// Thrust weight of the eq. (33) pseudo-inverse in [0, 1]; default 0 (pitch surface on the
    /// dive rudder only), 1 = paper.
    pub thrust_weight: f32,
    /// Highest accepted leg speed, m/s; default 3.0 (HUGIN 1000 top speed about 6 kn).
    pub max_speed_mps: f32,
    /// Speed at and above which the requested poles apply unscaled; below it they scale with
    /// u / this (fin force ~ u^2, so the achievable bandwidth ~ u); m/s, default 1.5.
    pub pole_reference_speed_mps: f32,
    /// Pitch-rate limit of the pitch reference, rad/s; default 0.1.
    pub pitch_rate_max_radps: f32,
    /// Yaw-rate limit of the yaw reference at the pole reference speed (scales with u),
    /// rad/s; default 0.12.
    pub yaw_rate_max_radps: f32,
    /// Acceleration limit of the angle references, rad/s^2; default 0.05.
    pub angle_accel_max_radps2: f32,
    /// Acceleration limit of the speed reference, m/s^2; default 0.14 (full thrust, 177 N,
    /// accelerates the 1217 kg surge mass at 0.145 m/s^2 from rest).
    pub speed_accel_max_mps2: f32,
    /// Course lead of the turn fillets (`guidance::turn`) in multiples of the yaw loop's
    /// nominal ramp lag `1/|p1| + 1/|p2|` (4.2 s with the default yaw poles); range [0, 4],
    /// default 1.7. Chosen on the realistic HUGIN plant (scenario mission-turns, 90 deg turns
    /// at 1.5 m/s): 1.5 leaves 0.6 m cross-track overshoot and 32 s to |y| < 0.5 m, 1.9
    /// cuts inside and takes 35 s, 1.7 gives 0.005 m and 27 s. The lag beyond the nominal
    /// poles comes from the initial wrong-way rudder (sway coupling), the reference model's
    /// acceleration limit and the plant's departure from the control model.
    pub turn_lead_factor: f32,
}

impl AutopilotConfig {
    /// Yaw-rate limit of the yaw reference at surge speed `u_mps`: `yaw_rate_max_radps`
    /// scaled by `u / pole_reference_speed_mps` in [0.2, 1], rad/s.
    pub fn yaw_rate_limit_radps(&self, u_mps: f32) -> f32 {
        let authority = crate::math::clamp(u_mps / self.pole_reference_speed_mps, 0.0, 1.0);
        self.yaw_rate_max_radps * authority.max(0.2)
    }
}

impl Default for AutopilotConfig {
    fn default() -> Self {
        Self {
            loop_period_s: 0.1,
            stale_timeout_ms: 500,
            invalid_grace_frames: 3,
            recovery_frames: 10,
            warm_resume_max_ms: 10_000,
            warm_resume_max_angle_rad: 0.26,
            recovery_budget: 5,
            recovery_credit_ms: 5_000,
            max_depth_m: 1000.0,
            max_pitch_rad: 1.2,
            min_authority_speed_mps: 0.3,
            thrust_weight: 0.0,
            max_speed_mps: 3.0,
            pole_reference_speed_mps: 1.5,
            pitch_rate_max_radps: 0.1,
            yaw_rate_max_radps: 0.12,
            angle_accel_max_radps2: 0.05,
            speed_accel_max_mps2: 0.14,
            turn_lead_factor: 1.7,
        }
    }
}

/// Default tuning for the HUGIN-1000 approximation, chosen on the realistic case study
/// (docs/deviations.md, item 10).
pub const DEFAULT_TUNING: ControllerTuning = ControllerTuning {
    surge_pitch_poles: [-0.3, -0.35, -0.6, -0.7],
    yaw_poles: [-0.4, -0.6],
    k_sigma_pitch: 0.5,
    k_sigma_yaw: 0.3,
    reference_bandwidth_radps: 0.3,
    speed_bandwidth_radps: 0.5,
    pitch_reference_limit_rad: 0.7,
    integral_los_gain: 0.0,
};
