//! One record of the simulated run per control step.
//!
//! Conventions follow `protocol::messages`: SI units, angles in radians, positions in the local
//! NED frame (z positive down), velocities and rates in the body frame. Each field's unit is in
//! its name.

use protocol::messages::{status, LinkCounters, Mode};

/// The state, commands and controller internals of one control step.
///
/// The runner fills one of these per control period from the plant state, the actuator command
/// and the telemetry of the same step; the report code reads nothing else.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Simulated time of the step, seconds since the start of the run.
    pub t_s: f64,
    /// North position, metres, local NED frame.
    pub north_m: f64,
    /// East position, metres, local NED frame.
    pub east_m: f64,
    /// Down position (depth), metres, local NED frame, positive down.
    pub down_m: f64,
    /// Roll angle phi, radians (zyx Euler, NED to body).
    pub roll_rad: f64,
    /// Pitch angle theta, radians, positive nose up.
    pub pitch_rad: f64,
    /// Yaw angle psi, radians, NED frame (0 = north, positive towards east).
    pub yaw_rad: f64,
    /// Surge speed u over ground, m/s, body frame.
    pub u_mps: f64,
    /// Sway speed v over ground, m/s, body frame.
    pub v_mps: f64,
    /// Heave speed w over ground, m/s, body frame.
    pub w_mps: f64,
    /// Roll rate p, rad/s, body frame.
    pub p_radps: f64,
    /// Pitch rate q, rad/s, body frame.
    pub q_radps: f64,
    /// Yaw rate r, rad/s, body frame.
    pub r_radps: f64,
    /// Propeller speed applied to the plant, revolutions per minute (+ = ahead).
    pub rpm: f64,
    /// Propeller thrust applied to the plant, newtons.
    pub thrust_n: f64,
    /// Dive rudder deflection delta_D applied to the plant, radians (+ = trailing edge down).
    pub delta_d_rad: f64,
    /// Steering rudder deflection delta_S applied to the plant, radians (+ = trailing edge to
    /// port).
    pub delta_s_rad: f64,
    /// Cross-track error y in the active leg's frame, metres (+ = starboard of the path).
    pub cross_track_m: f64,
    /// Vertical-track error z in the active leg's frame, metres (+ = below the path).
    pub vertical_track_m: f64,
    /// Along-track distance from the active leg's start way-point, metres.
    pub along_track_m: f64,
    /// Pitch line-of-sight angle theta_LOS, radians, paper eq. (8).
    pub theta_los_rad: f64,
    /// Yaw line-of-sight angle psi_LOS, radians, NED frame (same as `yaw_rad`), paper eq. (9).
    pub psi_los_rad: f64,
    /// Filtered pitch reference theta_d, radians.
    pub theta_d_rad: f64,
    /// Filtered yaw reference psi_d, radians, NED frame (same as `yaw_rad`).
    pub psi_d_rad: f64,
    /// Filtered surge-speed reference u_d, m/s.
    pub u_d_mps: f64,
    /// Sliding surface sigma1 of the surge/pitch controller, paper eq. (31) (mixed units).
    pub sigma1: f64,
    /// Sliding surface sigma2 of the yaw controller, paper eq. (34) (mixed units).
    pub sigma2: f64,
    /// Autopilot mode after the step, as [`mode_code`]; see [`mode_name`].
    pub mode: u8,
    /// Status flags of the actuator command: the bits of [`protocol::messages::status`]
    /// (bit 0 RPM saturated, bit 1 dive rudder saturated, bit 2 steering rudder saturated,
    /// bit 3 input rejected, bit 4 low fin authority).
    pub status: u8,
    /// Index of the active leg (way-point k to k + 1).
    pub active_leg: u32,
    /// True altitude above the seabed along the vertical, m (NaN without a seabed).
    pub altitude_m: f64,
    /// The DVL altitude sent in this step's sensor frame, m (NaN without bottom lock).
    pub altitude_measured_m: f64,
    /// Depth of the seabed under the vehicle, m, positive down (NaN without a seabed).
    pub seabed_down_m: f64,
    /// The vertical reference the autopilot tracked, as [`vertical_mode_code`].
    pub vertical_mode: u8,
    /// The link's counters after this step (`/link` in `run.mcap`; not in the CSV).
    pub link: LinkStep,
}

/// The link's counters after one control step, all cumulative since the start of the run
/// (handshake and uploads included), so a step's change is the difference to the one before.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkStep {
    /// Bytes the host has sent to the vehicle.
    pub bytes_up: u64,
    /// Bytes the host has received from the vehicle.
    pub bytes_down: u64,
    /// The host receiver's frame counters (vehicle-to-host direction).
    pub host: LinkCounters,
    /// The vehicle receiver's frame counters (host-to-vehicle direction), as reported in its
    /// latest telemetry (zero before the first).
    pub vehicle: LinkCounters,
    /// Whether this step's telemetry arrived.
    pub telemetry_received: bool,
    /// Whether this step's actuator reply was lost, so the plant held the previous command.
    pub reply_lost: bool,
    /// Host-to-vehicle frames lost to injected faults (`[faults]` drops and outages).
    pub injected_lost_up: u64,
    /// Vehicle-to-host frames lost to injected faults.
    pub injected_lost_down: u64,
    /// Host-to-vehicle frame copies delivered with injected corruption.
    pub injected_corrupted_up: u64,
    /// Vehicle-to-host frame copies delivered with injected corruption.
    pub injected_corrupted_down: u64,
}

impl Sample {
    /// Whether every bit of `flag` (a [`protocol::messages::status`] constant) is set.
    pub fn has_status(&self, flag: u8) -> bool {
        self.status & flag == flag
    }

    /// Whether the RPM command was at its limit in this step.
    pub fn rpm_saturated(&self) -> bool {
        self.has_status(status::RPM_SATURATED)
    }

    /// Whether the dive rudder command was at its limit in this step.
    pub fn dive_rudder_saturated(&self) -> bool {
        self.has_status(status::DIVE_RUDDER_SATURATED)
    }

    /// Whether the steering rudder command was at its limit in this step.
    pub fn steering_rudder_saturated(&self) -> bool {
        self.has_status(status::STEERING_RUDDER_SATURATED)
    }

    /// Whether the autopilot rejected this step's sensor frame.
    pub fn input_rejected(&self) -> bool {
        self.has_status(status::INPUT_REJECTED)
    }

    /// Whether the autopilot flagged too little fin authority for attitude control.
    pub fn low_authority(&self) -> bool {
        self.has_status(status::LOW_AUTHORITY)
    }

    /// Name of this sample's mode, see [`mode_name`].
    pub fn mode_name(&self) -> &'static str {
        mode_name(self.mode)
    }
}

/// The code stored in [`Sample::mode`] for an autopilot mode (declaration order of
/// [`Mode`], starting at 0).
pub fn mode_code(mode: Mode) -> u8 {
    match mode {
        Mode::Idle => 0,
        Mode::Armed => 1,
        Mode::Tracking => 2,
        Mode::Complete => 3,
        Mode::Failsafe => 4,
    }
}

/// The code stored in [`Sample::vertical_mode`] (declaration order of
/// [`protocol::VerticalMode`]; [`VERTICAL_MODE_UNKNOWN`] when the step's telemetry was lost).
pub fn vertical_mode_code(mode: Option<protocol::VerticalMode>) -> u8 {
    use protocol::VerticalMode as V;
    match mode {
        Some(V::Depth) => 0,
        Some(V::Altitude) => 1,
        Some(V::BottomLockLost) => 2,
        Some(V::Surfacing) => 3,
        None => VERTICAL_MODE_UNKNOWN,
    }
}

/// [`Sample::vertical_mode`] of a step without telemetry.
pub const VERTICAL_MODE_UNKNOWN: u8 = 255;

/// Lower-case name of a [`Sample::mode`] code; `"unknown"` for a code no mode has.
pub fn mode_name(code: u8) -> &'static str {
    match code {
        0 => "idle",
        1 => "armed",
        2 => "tracking",
        3 => "complete",
        4 => "failsafe",
        _ => "unknown",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mode_codes_name_their_modes() {
        let modes = [
            (Mode::Idle, "idle"),
            (Mode::Armed, "armed"),
            (Mode::Tracking, "tracking"),
            (Mode::Complete, "complete"),
            (Mode::Failsafe, "failsafe"),
        ];
        for (mode, name) in modes {
            assert_eq!(mode_name(mode_code(mode)), name);
            // The code is the declaration index, as a plain `as u8` cast would give.
            assert_eq!(mode_code(mode), mode as u8);
        }
        assert_eq!(mode_name(5), "unknown");
        assert_eq!(mode_name(u8::MAX), "unknown");
    }

    #[test]
    fn status_bits_follow_the_protocol() {
        let mut s = Sample {
            status: 0b0000_0001,
            ..Sample::default()
        };
        assert!(s.rpm_saturated() && !s.dive_rudder_saturated());
        s.status = 0b0000_0010;
        assert!(s.dive_rudder_saturated() && !s.rpm_saturated());
        s.status = 0b0000_0100;
        assert!(s.steering_rudder_saturated() && !s.input_rejected());
        s.status = 0b0000_1000;
        assert!(s.input_rejected() && !s.low_authority());
        s.status = 0b0001_0000;
        assert!(s.low_authority() && !s.steering_rudder_saturated());
    }
}
