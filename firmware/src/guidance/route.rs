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
use crate::math::sqrt;
use protocol::MissionPage;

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
        page: &MissionPage,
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
mod tests {
    use super::*;
    use protocol::{MissionUpload, Waypoint};

    fn route(points: &[[f32; 3]], accept_m: f32) -> Route {
        let mut w = heapless::Vec::new();
        for p in points {
            w.push(Waypoint {
                position_ned_m: *p,
                speed_mps: 1.5,
            })
            .unwrap();
        }
        let up = MissionUpload {
            seq: 1,
            lookahead_horizontal_m: 20.0,
            lookahead_vertical_m: 20.0,
            acceptance_radius_m: accept_m,
            total_waypoints: w.len() as u32,
            waypoints: w,
        };
        let limits = TurnLimits {
            yaw_rate_max_radps: 0.12,
            reference_speed_mps: 1.5,
        };
        Route::new(Mission::from_upload(&up, 3.0).unwrap(), limits)
    }

    #[test]
    fn flies_leg_arc_leg_in_order_with_continuous_errors() {
        let mut r = route(
            &[
                [0.0; 3],
                [300.0, 0.0, 0.0],
                [300.0, 300.0, 0.0],
                [0.0, 300.0, 0.0],
            ],
            10.0,
        );
        let t = *r.turn().unwrap();
        // 1.5 m/s at TURN_RATE_SHARE x 0.12 rad/s; T = R for 90 deg.
        let share = crate::guidance::turn::TURN_RATE_SHARE;
        assert!((t.radius_m - 1.5 / (share * 0.12)).abs() < 1e-3);
        assert!((t.tangent_m - t.radius_m).abs() < 1e-3);
        // Fly the ideal path point by point: leg 0, the arc, leg 1.
        let mut events: heapless::Vec<(RouteEvent, usize), 8> = heapless::Vec::new();
        let mut pts: heapless::Vec<[f32; 3], 512> = heapless::Vec::new();
        let w = t.wheel_over_ned_m[0];
        for k in 0..w as usize {
            pts.push([k as f32, 0.0, 0.0]).unwrap();
        }
        let c = t.center_ne_m;
        for k in 0..=100 {
            let a = core::f32::consts::FRAC_PI_2 * (k as f32 / 100.0 - 1.0);
            let q = [
                c[0] + t.radius_m * a.cos(),
                c[1] + t.radius_m * a.sin(),
                0.0,
            ];
            pts.push(q).unwrap();
        }
        for k in 0..50 {
            pts.push([300.0, t.exit_ned_m[1] + 0.5 + k as f32, 0.0])
                .unwrap();
        }
        for p in &pts {
            let ev = r.update(p, 0.0);
            if ev != RouteEvent::Stay {
                events.push((ev, r.mission().active_leg())).unwrap();
            }
            let e = r.reference(p, &[0.0; 3], 0.0).errors;
            assert!(
                e.cross_m.abs() < 1e-2 && e.vertical_m.abs() < 1e-3,
                "{p:?} {e:?}"
            );
        }
        assert_eq!(
            events.as_slice(),
            [(RouteEvent::TurnStarted, 1), (RouteEvent::TurnEnded, 1)]
        );
        // The next fillet (east to south at (300, 300): 90 deg right) is planned.
        assert!(r.turn().unwrap().change_rad > 0.0);
    }

    #[test]
    fn radius_and_lead_follow_the_speed_scaling_of_the_yaw_loop() {
        let l = TurnLimits::from_config(&crate::config::AutopilotConfig::default());
        // Above the reference speed the rate limit is constant: R ~ U.
        assert!((l.radius_m(3.0) / l.radius_m(1.5) - 2.0).abs() < 1e-5);
        // Below it the limit scales with U (down to 0.2 of it): R constant.
        assert!((l.radius_m(0.75) - l.radius_m(1.5)).abs() < 1e-4);
        assert!(l.radius_m(0.1) < l.radius_m(0.3));
        // Lead: the lag times the speed, at least the reference speed; bounded.
        assert!((l.lead_m(2.0, 4.0) - 8.0).abs() < 1e-6);
        assert!((l.lead_m(0.5, 4.0) - 6.0).abs() < 1e-6);
        assert_eq!(l.lead_m(1.5, f32::NAN), 0.0);
        assert!((l.lead_m(1.5, f32::INFINITY) - MAX_LAG_S * 1.5).abs() < 1e-3);
    }

    #[test]
    fn without_an_arc_the_mission_rules_switch() {
        // Collinear legs: no fillet; the sphere of acceptance switches as without turns.
        let mut r = route(&[[0.0; 3], [100.0, 0.0, 0.0], [200.0, 0.0, 0.0]], 5.0);
        assert!(r.turn().is_none());
        assert_eq!(r.update(&[50.0, 0.0, 0.0], 4.0), RouteEvent::Stay);
        assert_eq!(r.update(&[96.0, 0.0, 0.0], 4.0), RouteEvent::Switched);
        assert_eq!(r.update(&[200.0, 0.0, 0.0], 4.0), RouteEvent::Complete);
    }

    #[test]
    fn back_to_back_fillets_keep_the_lead_course_continuous() {
        // Lawnmower ends 50 m apart at 2.058 m/s: R = 28.6 m does not fit, both arcs shrink to
        // 25 m and meet with no straight between; the lead (14 m) spans the joint.
        let pts = [
            [0.0, 0.0, 0.0],
            [300.0, 0.0, 0.0],
            [300.0, 50.0, 0.0],
            [0.0, 50.0, 0.0],
        ];
        let mut w = heapless::Vec::new();
        for p in &pts {
            w.push(Waypoint {
                position_ned_m: *p,
                speed_mps: 2.058,
            })
            .unwrap();
        }
        let up = MissionUpload {
            seq: 1,
            lookahead_horizontal_m: 20.0,
            lookahead_vertical_m: 20.0,
            acceptance_radius_m: 5.0,
            total_waypoints: w.len() as u32,
            waypoints: w,
        };
        let limits = TurnLimits {
            yaw_rate_max_radps: 0.12,
            reference_speed_mps: 1.5,
        };
        let mut r = Route::new(Mission::from_upload(&up, 3.0).unwrap(), limits);
        let t1 = *r.turn().unwrap();
        let t2 = Turn::new(pts[1], pts[2], pts[3], limits.radius_m(2.058)).unwrap();
        assert!((t1.radius_m - 25.0).abs() < 1e-3 && (t2.radius_m - 25.0).abs() < 1e-3);
        // The ideal path: north to W1, arc 1, arc 2, south; 0.25 m steps.
        let mut path: heapless::Vec<[f32; 3], 2048> = heapless::Vec::new();
        let mut n = 0.0f32;
        while n < t1.wheel_over_ned_m[0] {
            path.push([n, 0.0, 0.0]).unwrap();
            n += 0.25;
        }
        for t in [&t1, &t2] {
            let c = t.center_ne_m;
            let w = t.wheel_over_ned_m;
            let a0 = (w[1] - c[1]).atan2(w[0] - c[0]);
            let steps = (t.arc_length_m() / 0.25) as usize;
            for k in 0..steps {
                let a = a0 + t.change_rad * k as f32 / steps as f32;
                path.push([c[0] + 25.0 * a.cos(), c[1] + 25.0 * a.sin(), 0.0])
                    .unwrap();
            }
        }
        for k in 0..200 {
            path.push([t2.exit_ned_m[0] - k as f32 * 0.25, 50.0, 0.0])
                .unwrap();
        }
        let lag_s = 7.1;
        let mut events: heapless::Vec<(RouteEvent, usize), 8> = heapless::Vec::new();
        let mut last: Option<f32> = None;
        for p in &path {
            let ev = r.update(p, lag_s);
            if ev != RouteEvent::Stay {
                events.push((ev, r.mission().active_leg())).unwrap();
            }
            let refr = r.reference(p, &[0.0; 3], lag_s);
            assert!(refr.errors.cross_m.abs() < 0.05, "{p:?} {refr:?}");
            if let Some(c) = last {
                // 0.25 m along a 25 m arc turns the tangent by 0.01 rad.
                let d = crate::math::wrap_pi(refr.course_rad - c).abs();
                assert!(d < 0.012, "course jump {d} rad at {p:?} after {events:?}");
            }
            last = Some(refr.course_rad);
        }
        // The second arc starts in the step the first one ends (reported as its start).
        use RouteEvent::{TurnEnded, TurnStarted};
        assert_eq!(
            events.as_slice(),
            [(TurnStarted, 1), (TurnStarted, 2), (TurnEnded, 2)]
        );
    }
}
