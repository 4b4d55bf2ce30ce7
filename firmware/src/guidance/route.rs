//! The path being followed: the mission's straight legs joined by circular-arc fillets
//! ([`super::turn`]), and the reference (errors, course, flight-path angle) LOS steers on.
//!
//! # Design
//! - The fillet at the end of the active leg is built when that leg becomes active, with the
//!   radius the vehicle can fly at the faster of the two legs' speeds
//!   ([`TurnLimits::radius_m`]). A `SetSpeed` override is not taken into account: above the
//!   leg speeds the turn is tighter than planned and the yaw-rate limit clips it.
//! - An arc counts as the start of the next leg: `active_leg` advances at the wheel-over
//!   point, and the errors reported are those to the arc until its exit line, then to the
//!   next leg (on which the vehicle then already is).
//! - The mission's own switching rules (sphere of acceptance, finish plane, near miss) stay
//!   as the fallback: on a corner without an arc, or when a rule of the next leg fires during
//!   the arc (a very short leg). Such a switch is reported as [`RouteEvent::Switched`]: the
//!   path direction jumps there.

use super::leg::PathErrors;
use super::mission::{LegSwitch, Mission, MissionError, PageAccepted};
use super::turn::{turn_radius_m, Turn};
use super::waypoint::WaypointPage;
use crate::math::sqrt;

/// What the vehicle can turn: the reference model's yaw-rate limit and its speed scaling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnLimits {
    /// Yaw-rate limit at and above `reference_speed_mps`, rad/s.
    pub yaw_rate_max_radps: f32,
    /// Speed below which the limit scales with u / this (down to 0.2 of it), m/s.
    pub reference_speed_mps: f32,
}

impl TurnLimits {
    /// Turn radius at `speed_mps` ([`turn_radius_m`] at the scaled limit), m.
    pub fn radius_m(&self, speed_mps: f32) -> f32 {
        let authority = crate::math::clamp(speed_mps / self.reference_speed_mps, 0.0, 1.0);
        turn_radius_m(speed_mps, self.yaw_rate_max_radps * authority.max(0.2))
    }

    /// Lead distance of the reference course at `speed_mps` for a yaw-loop lag `lag_s` at
    /// the pole reference speed: below that speed the poles scale with u, so the lag grows as
    /// 1/u and the distance stays `lag_s * reference_speed_mps`, m. The lag is taken in
    /// [0, `MAX_LAG_S`] (NaN: 0).
    pub fn lead_m(&self, speed_mps: f32, lag_s: f32) -> f32 {
        crate::math::clamp(lag_s, 0.0, MAX_LAG_S) * speed_mps.max(self.reference_speed_mps)
    }
}

/// Largest yaw-loop lag used for the course lead, s (poles slower than about 0.05 rad/s).
pub const MAX_LAG_S: f32 = 60.0;

impl TurnLimits {
    /// The limits of the autopilot configuration `cfg`.
    pub fn from_config(cfg: &crate::config::AutopilotConfig) -> Self {
        Self {
            yaw_rate_max_radps: cfg.yaw_rate_max_radps,
            reference_speed_mps: cfg.pole_reference_speed_mps,
        }
    }
}

/// What one update of the route did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RouteEvent {
    /// Same path piece as before.
    Stay,
    /// Passed a wheel-over point: on the arc, and on the next leg's index.
    TurnStarted,
    /// Left the arc onto the next leg (the path direction is continuous).
    TurnEnded,
    /// Switched legs by a mission rule without an arc (the path direction jumps).
    Switched,
    /// The last leg is finished.
    Complete,
}

/// Errors to the path being followed, and the path's direction there.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathReference {
    /// Path errors and their rates (leg frame, or the arc's, [`super::turn::ArcErrors`]).
    pub errors: PathErrors,
    /// Path azimuth, rad NED.
    pub course_rad: f32,
    /// Its rate (zero on a leg), rad/s.
    pub course_rate_radps: f32,
    /// Path flight-path angle, rad (positive climbing).
    pub elevation_rad: f32,
}

/// A mission and the fillet at the end of its active leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    mission: Mission,
    limits: TurnLimits,
    turn: Option<Turn>,
    turn_speed_mps: f32,
    /// The fillet after `turn` (at the end of the next leg): the course lead may reach it.
    next: Option<Turn>,
    on_arc: bool,
}

impl Route {
    /// The route of a validated mission, at leg 0.
    pub fn new(mission: Mission, limits: TurnLimits) -> Self {
        let mut r = Self {
            mission,
            limits,
            turn: None,
            turn_speed_mps: 0.0,
            next: None,
            on_arc: false,
        };
        r.restart();
        r
    }

    /// The mission (way-points, active leg, geometry).
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// The fillet at the end of the active leg, or the arc being flown.
    pub fn turn(&self) -> Option<&Turn> {
        self.turn.as_ref()
    }

    /// True while on an arc.
    pub fn on_arc(&self) -> bool {
        self.on_arc
    }

    /// Appends a page of the mission ([`Mission::append`]) and plans the fillets the new
    /// way-points complete (a fillet needs the way-point after its corner).
    pub fn append(
        &mut self,
        page: &WaypointPage,
        max_speed_mps: f32,
    ) -> Result<PageAccepted, MissionError> {
        let r = self.mission.append(page, max_speed_mps)?;
        if self.on_arc {
            // The arc being flown stays; the fillet at the end of the new leg may be new.
            self.next = self.fillet(self.mission.active_leg()).0;
        } else {
            self.plan();
        }
        Ok(r)
    }

    /// Restarts at leg 0.
    pub fn restart(&mut self) {
        self.mission.restart();
        self.on_arc = false;
        self.plan();
    }

    /// The fillet at the corner way-point `k + 1` (legs `k` and `k + 1`) and its speed.
    fn fillet(&self, k: usize) -> (Option<Turn>, f32) {
        let m = &self.mission;
        match (m.waypoint(k), m.waypoint(k + 1), m.waypoint(k + 2)) {
            (Some(a), Some(b), Some(c)) => {
                let speed = b.speed_mps.max(c.speed_mps);
                let radius = self.limits.radius_m(speed);
                let t = Turn::new(a.position_ned_m, b.position_ned_m, c.position_ned_m, radius);
                (t, speed)
            }
            _ => (None, 0.0),
        }
    }

    /// Builds the fillets at the end of the active leg and of the one after it.
    fn plan(&mut self) {
        let k = self.mission.active_leg();
        (self.turn, self.turn_speed_mps) = self.fillet(k);
        self.next = self.fillet(k + 1).0;
    }

    /// Advances along the route at `pos_ned_m`; `yaw_lag_s` is the yaw loop's ramp lag (the
    /// course lead, [`TurnLimits::lead_m`]).
    pub fn update(&mut self, pos_ned_m: &[f32; 3], yaw_lag_s: f32) -> RouteEvent {
        let mut event = RouteEvent::Stay;
        if self.on_arc && self.turn.is_some_and(|t| t.finished(pos_ned_m)) {
            self.on_arc = false;
            self.plan();
            event = RouteEvent::TurnEnded;
        }
        // Back-to-back fillets: the next arc may start in the step the last one ended.
        let lead_m = self.limits.lead_m(self.turn_speed_mps, yaw_lag_s);
        if !self.on_arc
            && self.turn.is_some_and(|t| t.entered(pos_ned_m, lead_m))
            && self.mission.advance() == LegSwitch::Next
        {
            self.on_arc = true;
            return RouteEvent::TurnStarted;
        }
        if event == RouteEvent::TurnEnded {
            return event;
        }
        match self.mission.update(pos_ned_m) {
            LegSwitch::Stay => RouteEvent::Stay,
            LegSwitch::Next => {
                self.on_arc = false;
                self.plan();
                RouteEvent::Switched
            }
            LegSwitch::Complete => RouteEvent::Complete,
        }
    }

    /// Errors of a vehicle at `pos_ned_m` with NED velocity `vel_ned_mps` to the path piece
    /// being followed, and its direction (with the course lead of `yaw_lag_s`).
    pub fn reference(
        &self,
        pos_ned_m: &[f32; 3],
        vel_ned_mps: &[f32; 3],
        yaw_lag_s: f32,
    ) -> PathReference {
        match self.turn {
            Some(t) if self.on_arc => {
                let lead_m = self.limits.lead_m(self.turn_speed_mps, yaw_lag_s);
                let a = t.errors(pos_ned_m, vel_ned_mps, lead_m);
                let mut r = PathReference {
                    errors: a.errors,
                    course_rad: a.course_rad,
                    course_rate_radps: a.course_rate_radps,
                    elevation_rad: a.elevation_rad,
                };
                // A lead point past this arc's end and the straight after it lies on the
                // next arc: its course (and rate) there, so back-to-back turns join smoothly.
                if let Some(n) = self.next {
                    let (x, w) = (&t.exit_ned_m, &n.wheel_over_ned_m);
                    let gap = sqrt((w[0] - x[0]) * (w[0] - x[0]) + (w[1] - x[1]) * (w[1] - x[1]));
                    let beyond = a.errors.along_m + lead_m - t.arc_length_m() - gap;
                    if beyond > 0.0 {
                        let (course, on_next) = n.course_at(beyond);
                        r.course_rad = course;
                        r.course_rate_radps = if on_next {
                            n.course_rate_radps(a.errors.along_rate_mps)
                        } else {
                            0.0
                        };
                    }
                }
                r
            }
            _ => {
                let f = self.mission.frame();
                PathReference {
                    errors: f.errors(pos_ned_m, vel_ned_mps),
                    course_rad: f.azimuth_rad,
                    course_rate_radps: 0.0,
                    elevation_rad: f.elevation_rad,
                }
            }
        }
    }
}

#[cfg(test)]
#[path = "route_tests.rs"]
mod tests;
