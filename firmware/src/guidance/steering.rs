//! The guidance law of one step, eqs. (8)-(13): errors to the path piece being followed (a
//! leg, or a fillet with its course-rate feed-forward), integral LOS on y and z, and the LOS
//! pitch and yaw commands with their rates.
//!
//! The pitch command is returned before any limit: the controller limits it (fin authority)
//! and reports the limit back through [`IntegralLos3d::record_pitch_limit`].

use super::altitude::VerticalTarget;
use super::integral::IntegralLos3d;
use super::leg::PathErrors;
use super::los::{los_angles, los_rates, LosAngles};
use super::route::{Route, RouteEvent};
use crate::math::wrap_pi;

/// What one guidance step reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteeringInput {
    /// Position, NED m.
    pub position_ned_m: [f32; 3],
    /// Velocity over the ground, NED m/s.
    pub velocity_ned_mps: [f32; 3],
    /// The yaw loop's ramp lag, s (the fillets' course lead).
    pub yaw_lag_s: f32,
    /// Integral LOS gain (0: plain LOS).
    pub integral_los_gain: f32,
    /// Step length, s.
    pub dt_s: f32,
    /// The vertical reference instead of the path's (an altitude leg,
    /// [`super::altitude::AltitudeGuidance`]); `None`: the path's vertical-track error.
    pub vertical: Option<VerticalTarget>,
}

/// The commands and what they were computed from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steering {
    /// Pitch command (path elevation + LOS pitch, unlimited), rad.
    pub pitch_rad: f32,
    /// Its rate (LOS pitch rate), rad/s.
    pub pitch_rate_radps: f32,
    /// Yaw command (path course + LOS yaw), rad in (-pi, pi].
    pub yaw_rad: f32,
    /// Its rate (LOS yaw rate + the path's course rate), rad/s.
    pub yaw_rate_radps: f32,
    /// Errors to the path piece.
    pub errors: PathErrors,
    /// The LOS angles.
    pub los: LosAngles,
}

/// One guidance step on `route` after its update returned `event`.
pub fn steer(
    route: &Route,
    ilos: &mut IntegralLos3d,
    event: RouteEvent,
    i: &SteeringInput,
) -> Steering {
    let path = route.reference(&i.position_ned_m, &i.velocity_ned_mps, i.yaw_lag_s);
    let geo = route.mission().geometry;
    let mut e = path.errors;
    let mut elevation_rad = path.elevation_rad;
    if let Some(v) = i.vertical {
        e.vertical_m = v.error_m;
        e.vertical_rate_mps = v.error_rate_mps;
        elevation_rad = v.elevation_rad;
    }
    ilos.on_route_event(event);
    let lookahead = [geo.lookahead_horizontal_m, geo.lookahead_vertical_m];
    let (y_eff, z_eff) = ilos.update(
        e.cross_m,
        e.vertical_m,
        lookahead,
        i.integral_los_gain,
        i.dt_s,
    );
    let los = los_angles(y_eff, z_eff, lookahead[0], lookahead[1]);
    let (theta_los_dot, psi_los_dot) = los_rates(
        y_eff,
        z_eff,
        e.cross_rate_mps,
        e.vertical_rate_mps,
        lookahead[0],
        lookahead[1],
    );
    Steering {
        pitch_rad: elevation_rad + los.pitch_rad,
        pitch_rate_radps: theta_los_dot,
        yaw_rad: wrap_pi(path.course_rad + los.yaw_rad),
        yaw_rate_radps: psi_los_dot + path.course_rate_radps,
        errors: e,
        los,
    }
}
