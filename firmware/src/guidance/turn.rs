//! Circular-arc fillets between two legs: the turn geometry and the errors to the arc.
//!
//! Method: Breivik & Fossen 2004 (path following of curved paths with LOS). A corner at
//! way-point `p1` between the legs `p0 -> p1` and `p1 -> p2` is replaced by the horizontal
//! circular arc of radius `R` tangent to both legs. With `chi` the (signed, shorter-way)
//! horizontal course change, the arc starts at the wheel-over point `W = p1 - T t_in` and ends
//! at `X = p1 + T t_out`, with the tangent length `T = R tan(|chi| / 2)`; its centre lies `R`
//! to the turn side of `W`. On the arc the cross-track error is `y = s (R - r)` (`r` the
//! horizontal distance to the centre, `s = +1` for a right turn, so `y > 0` is still to the
//! right of the path), the reference course is the tangent `phi + s pi / 2` (`phi` the
//! azimuth of the radius vector) and its rate, the curvature feed-forward, is
//! `phi_dot = v_t / r` (= `U / R` on the arc).
//!
//! Lead: the yaw loop follows a course ramp with a lag (nominally `1/|p1| + 1/|p2|` for the
//! two closed-loop yaw poles, 4.2 s with the default tuning; on the realistic plant about 1.7
//! times that, `AutopilotConfig::turn_lead_factor`), so a reference course taken at the
//! vehicle's own arc angle leaves it outside the arc for the whole turn (measured on a 90 deg
//! turn at 1.5 m/s: without lead 8.1 m cross-track and 21 deg heading overshoot, with the
//! nominal lag 2.8 m and 8.7 deg, with 1.7 times it 0.005 m and 0.4 deg). The
//! reference course is therefore the tangent `lead_m` ahead along the path (the course ramp
//! starts `lead_m` before W and ends `lead_m` before X); the errors stay those to the path
//! itself. Before W and after X the errors are those to the incoming and outgoing tangent
//! lines.
//!
//! # Design
//! - The fillet must fit: `T` is at most half of each leg's horizontal length, so two fillets
//!   never overlap. A fillet that does not fit at the wanted radius is built with the largest
//!   radius that fits (tighter than the vehicle turns at that speed: the yaw-rate limit of the
//!   reference model then clips the feed-forward and the vehicle overshoots the arc, but it
//!   still arrives on the next leg). Course changes below [`MIN_TURN_RAD`] (straight) and
//!   fillets under [`MIN_RADIUS_M`] (a near U-turn on short legs) get no arc: the leg switch
//!   works as without fillets.
//! - Vertical: the depth reference on the arc is linear in the arc angle from the incoming
//!   leg's depth at `W` to the outgoing leg's depth at `X` (a helix: constant flight-path
//!   angle `gamma_arc`, continuous depth at both ends). The vertical-track error is
//!   `z = cos(gamma_arc) (d - d_ref)`, the eq. (8) error of the helix's local tangent.
//! - Pure geometry: no protocol types, no vehicle state.

use super::leg::PathErrors;
use crate::math::{atan2, clamp, sin_cos, sqrt, wrap_pi};
use core::f32::consts::FRAC_PI_2;

/// Smallest course change that gets an arc, rad.
pub const MIN_TURN_RAD: f32 = 1.0e-3;
/// Smallest arc radius built, m.
pub const MIN_RADIUS_M: f32 = 0.5;
/// Share of the reference model's yaw-rate limit a planned turn may use (the rest is left to
/// the LOS correction on the arc). 0.6 x 0.12 rad/s = 0.072 rad/s at 1.5 m/s, where the
/// HUGIN plant turns at 0.084 rad/s with full rudder.
pub const TURN_RATE_SHARE: f32 = 0.6;

/// Turn radius the vehicle can fly at `speed_mps` with the yaw-rate limit `yaw_rate_max_radps`
/// (the reference model's limit at that speed): `R = U / (TURN_RATE_SHARE * r_max)`, m.
pub fn turn_radius_m(speed_mps: f32, yaw_rate_max_radps: f32) -> f32 {
    let rate = TURN_RATE_SHARE * yaw_rate_max_radps;
    if rate > 0.0 && speed_mps > 0.0 {
        speed_mps / rate
    } else {
        0.0
    }
}

/// Errors to the arc and the reference course and flight-path angle there.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArcErrors {
    /// Errors: along = path length from `W` (the arc length at the vehicle's arc angle on the
    /// arc, the line distance before W and after X), cross = `y`, vertical = `z`, and their
    /// rates.
    pub errors: PathErrors,
    /// Reference course (path tangent azimuth), rad NED.
    pub course_rad: f32,
    /// Its rate (curvature feed-forward), rad/s.
    pub course_rate_radps: f32,
    /// Flight-path angle of the helix, rad (positive climbing).
    pub elevation_rad: f32,
}

/// A circular-arc fillet at one corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// Centre, (north, east) m.
    pub center_ne_m: [f32; 2],
    /// Radius, m.
    pub radius_m: f32,
    /// Signed course change (+ right), rad, |.| < pi.
    pub change_rad: f32,
    /// Tangent length `T`, m.
    pub tangent_m: f32,
    /// Wheel-over point `W`, NED m.
    pub wheel_over_ned_m: [f32; 3],
    /// End of the arc `X`, NED m.
    pub exit_ned_m: [f32; 3],
    dir_in: [f32; 2],
    dir_out: [f32; 2],
    course_in_rad: f32,
    start_angle_rad: f32,
    elevation_rad: f32,
    cos_elevation: f32,
}

fn unit_ne(from: &[f32; 3], to: &[f32; 3]) -> Option<([f32; 2], f32)> {
    let d = [to[0] - from[0], to[1] - from[1]];
    let h = sqrt(d[0] * d[0] + d[1] * d[1]);
    (h.is_finite() && h > 1e-3).then(|| ([d[0] / h, d[1] / h], h))
}

impl Turn {
    /// The fillet of radius `radius_m` (reduced to fit) at `p1`; `None` for no arc (see the
    /// module doc).
    pub fn new(p0: [f32; 3], p1: [f32; 3], p2: [f32; 3], radius_m: f32) -> Option<Self> {
        let (dir_in, h_in) = unit_ne(&p0, &p1)?;
        let (dir_out, h_out) = unit_ne(&p1, &p2)?;
        let course_in = atan2(dir_in[1], dir_in[0]);
        let change = wrap_pi(atan2(dir_out[1], dir_out[0]) - course_in);
        if !(change.abs() >= MIN_TURN_RAD && radius_m.is_finite() && radius_m > 0.0) {
            return None;
        }
        let (sh, ch) = sin_cos(0.5 * change.abs());
        let tan_half = sh / ch;
        let tangent = (radius_m * tan_half).min(0.5 * h_in).min(0.5 * h_out);
        let radius = tangent / tan_half;
        if !(radius.is_finite() && radius >= MIN_RADIUS_M) {
            return None;
        }
        let s = if change > 0.0 { 1.0 } else { -1.0 };
        let at = |p: &[f32; 3], dir: &[f32; 2], dist: f32, depth_slope: f32| {
            [
                p[0] + dist * dir[0],
                p[1] + dist * dir[1],
                p[2] + dist * depth_slope,
            ]
        };
        let wheel_over = at(&p1, &dir_in, -tangent, (p1[2] - p0[2]) / h_in);
        let exit = at(&p1, &dir_out, tangent, (p2[2] - p1[2]) / h_out);
        // Right of the incoming course is (-sin, cos) = (-dir_in.e, dir_in.n).
        let center = [
            wheel_over[0] - s * radius * dir_in[1],
            wheel_over[1] + s * radius * dir_in[0],
        ];
        let start_angle = atan2(wheel_over[1] - center[1], wheel_over[0] - center[0]);
        let arc_m = radius * change.abs();
        let elevation = atan2(wheel_over[2] - exit[2], arc_m);
        Some(Self {
            center_ne_m: center,
            radius_m: radius,
            change_rad: change,
            tangent_m: tangent,
            wheel_over_ned_m: wheel_over,
            exit_ned_m: exit,
            dir_in,
            dir_out,
            course_in_rad: course_in,
            start_angle_rad: start_angle,
            elevation_rad: elevation,
            cos_elevation: sin_cos(elevation).1,
        })
    }

    fn sign(&self) -> f32 {
        if self.change_rad > 0.0 {
            1.0
        } else {
            -1.0
        }
    }

    /// True once the vehicle is less than `lead_m` before the wheel-over line (the normal to
    /// the incoming leg at W).
    pub fn entered(&self, pos_ned_m: &[f32; 3], lead_m: f32) -> bool {
        let w = &self.wheel_over_ned_m;
        (pos_ned_m[0] - w[0]) * self.dir_in[0] + (pos_ned_m[1] - w[1]) * self.dir_in[1] >= -lead_m
    }

    /// True once the vehicle has passed the exit line (normal to the outgoing leg at X,
    /// through the centre: the arc, shorter than pi, lies wholly before it).
    pub fn finished(&self, pos_ned_m: &[f32; 3]) -> bool {
        let x = &self.exit_ned_m;
        (pos_ned_m[0] - x[0]) * self.dir_out[0] + (pos_ned_m[1] - x[1]) * self.dir_out[1] >= 0.0
    }

    /// Horizontal arc length, m.
    pub fn arc_length_m(&self) -> f32 {
        self.radius_m * self.change_rad.abs()
    }

    /// Path course at arc length `s_m` from W (the incoming course before W, the outgoing one
    /// after X), and whether that point is on the arc.
    pub fn course_at(&self, s_m: f32) -> (f32, bool) {
        let ahead = s_m / self.radius_m;
        if ahead <= 0.0 {
            (self.course_in_rad, false)
        } else if ahead >= self.change_rad.abs() {
            (wrap_pi(self.course_in_rad + self.change_rad), false)
        } else {
            let phi = self.start_angle_rad + self.sign() * ahead;
            (wrap_pi(phi + self.sign() * FRAC_PI_2), true)
        }
    }

    /// Course rate of a point moving along the arc at `speed_mps` (the signed curvature
    /// times the speed), rad/s.
    pub fn course_rate_radps(&self, speed_mps: f32) -> f32 {
        self.sign() * speed_mps / self.radius_m
    }

    /// Errors of a vehicle at `pos_ned_m` with NED velocity `vel_ned_mps` to the fillet
    /// (the tangent lines before W and after X), and the reference course `lead_m` ahead.
    pub fn errors(&self, pos_ned_m: &[f32; 3], vel_ned_mps: &[f32; 3], lead_m: f32) -> ArcErrors {
        let s = self.sign();
        let c = &self.center_ne_m;
        let rel = [pos_ned_m[0] - c[0], pos_ned_m[1] - c[1]];
        // At the centre itself the direction is undefined; any finite answer will do.
        let r = sqrt(rel[0] * rel[0] + rel[1] * rel[1]).max(1e-3);
        let v = vel_ned_mps;
        let radial_rate = (rel[0] * v[0] + rel[1] * v[1]) / r;
        let tangential = (rel[0] * v[1] - rel[1] * v[0]) / r;
        let phi = atan2(rel[1], rel[0]);
        let phi_rate = tangential / r;
        // Arc angle flown from W (signed toward the turn), and the depth profile on it.
        let flown = s * wrap_pi(phi - self.start_angle_rad);
        let total = self.change_rad.abs();
        let frac = clamp(flown / total, 0.0, 1.0);
        let dw = self.wheel_over_ned_m[2];
        let depth_per_rad = (self.exit_ned_m[2] - dw) / total;
        let depth_ref = dw + frac * total * depth_per_rad;
        let inside = flown > 0.0 && flown < total;
        let depth_ref_rate = if inside {
            depth_per_rad * s * phi_rate
        } else {
            0.0
        };
        // Errors to the tangent line before W and after X, to the circle on the arc
        // (continuous at both ends: the radius there is the lines' normal). Along: the path
        // length from W (negative before it).
        let line = |p: &[f32; 3], dir: &[f32; 2], s0: f32| {
            let rel = [pos_ned_m[0] - p[0], pos_ned_m[1] - p[1]];
            let y = -rel[0] * dir[1] + rel[1] * dir[0];
            let along = s0 + rel[0] * dir[0] + rel[1] * dir[1];
            let rates = (
                -v[0] * dir[1] + v[1] * dir[0],
                v[0] * dir[0] + v[1] * dir[1],
            );
            (y, along, rates)
        };
        let (cross, along, (cross_rate, along_rate)) = if flown < 0.0 {
            line(&self.wheel_over_ned_m, &self.dir_in, 0.0)
        } else if flown > total {
            line(&self.exit_ned_m, &self.dir_out, self.arc_length_m())
        } else {
            let arc_rates = (-s * radial_rate, self.radius_m * s * phi_rate);
            (s * (self.radius_m - r), self.radius_m * flown, arc_rates)
        };
        // Reference course: the path tangent `lead_m` ahead, held at the end courses.
        let (course, on_arc) = self.course_at(along + lead_m.max(0.0));
        let course_rate = if on_arc {
            self.course_rate_radps(along_rate)
        } else {
            0.0
        };
        let ce = self.cos_elevation;
        ArcErrors {
            errors: PathErrors {
                along_m: along,
                cross_m: cross,
                vertical_m: ce * (pos_ned_m[2] - depth_ref),
                cross_rate_mps: cross_rate,
                vertical_rate_mps: ce * (v[2] - depth_ref_rate),
                along_rate_mps: along_rate,
            },
            course_rad: course,
            course_rate_radps: course_rate,
            elevation_rad: self.elevation_rad,
        }
    }
}

#[cfg(test)]
#[path = "turn_tests.rs"]
mod tests;
