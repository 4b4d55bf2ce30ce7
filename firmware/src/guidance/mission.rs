//! The mission: validated way-points, the active leg and leg switching.
//!
//! A mission of any length is streamed through a [`WaypointWindow`]: the upload carries the
//! first way-points, [`Mission::append`] adds pages, and finished legs free their way-points
//! (protocol SPEC.md section 5.3). When the last received leg is finished while way-points are
//! still due, the mission is *starved*: it stays on that leg (its line continues beyond the
//! end way-point) until the next page arrives.
//!
//! A leg k -> k+1 is finished when any of these holds (first one wins):
//! 1. the vehicle is inside the sphere of acceptance of way-point k+1;
//! 2. it has passed the finish plane (along-track distance >= leg length);
//! 3. the distance to way-point k+1 has grown for `GROWING_STEPS` consecutive steps while the
//!    vehicle is within `GROWING_RANGE_FACTOR` acceptance radii of it (a near miss: without
//!    this rule a vehicle that misses the sphere would circle back to it).

use super::leg::LegFrame;
use super::mission_check::check_waypoints;
use super::waypoint::{MissionStart, Waypoint, WaypointPage};
use super::window::WaypointWindow;

/// Guidance geometry of a mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionGeometry {
    /// Horizontal look-ahead Delta_y, m (> 0).
    pub lookahead_horizontal_m: f32,
    /// Vertical look-ahead Delta_z, m (> 0).
    pub lookahead_vertical_m: f32,
    /// Sphere-of-acceptance radius, m (> 0).
    pub acceptance_radius_m: f32,
}

pub use super::mission_check::{MissionError, MissionField, MIN_WAYPOINTS};

/// Result of a switching check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegSwitch {
    /// Stay on the current leg.
    Stay,
    /// Moved on to the next leg.
    Next,
    /// The last leg is finished.
    Complete,
}

/// What [`Mission::append`] did with an accepted page.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PageAccepted {
    /// The way-points were appended.
    Appended,
    /// The page repeats way-points already received (a resend after a lost ack): no change.
    Duplicate,
}

/// A validated mission and its progress.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    waypoints: WaypointWindow,
    total: usize,
    /// Guidance geometry.
    pub geometry: MissionGeometry,
    leg: usize,
    frame: LegFrame,
    last_distance_m: f32,
    growing_steps: u8,
    starved: bool,
}

const GROWING_STEPS: u8 = 5;
const GROWING_RANGE_FACTOR: f32 = 3.0;

fn distance(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    crate::math::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
}

impl Mission {
    /// Validates the start of a mission (`mission_check`); `max_speed_mps` is the vehicle's
    /// top speed.
    pub fn new(m: &MissionStart, max_speed_mps: f32) -> Result<Self, MissionError> {
        let geometry = MissionGeometry {
            lookahead_horizontal_m: m.lookahead_horizontal_m,
            lookahead_vertical_m: m.lookahead_vertical_m,
            acceptance_radius_m: m.acceptance_radius_m,
        };
        let frame = super::mission_check::check_upload(m, max_speed_mps)?;
        let total = usize::try_from(m.total_waypoints).unwrap_or(usize::MAX);
        let mut waypoints = WaypointWindow::new();
        for w in m.waypoints.iter() {
            // A first page (<= 16) always fits the empty window (32).
            let _ = waypoints.push(*w);
        }
        Ok(Self {
            waypoints,
            total,
            geometry,
            leg: 0,
            frame,
            last_distance_m: f32::INFINITY,
            growing_steps: 0,
            starved: false,
        })
    }

    /// Validates a page and appends it (SPEC.md section 5.3). A refused page changes nothing.
    pub fn append(
        &mut self,
        p: &WaypointPage,
        max_speed_mps: f32,
    ) -> Result<PageAccepted, MissionError> {
        let received = self.waypoints.received();
        let out_of_order = MissionError::PageOutOfOrder {
            first_index: p.first_index,
            expected: received,
        };
        let first = usize::try_from(p.first_index).map_err(|_| out_of_order)?;
        let n = p.waypoints.len();
        if first != received {
            // A resend of way-points already received (its ack was lost) is acked again.
            let repeats = first.checked_add(n) == Some(received)
                && n > 0
                && p.waypoints
                    .iter()
                    .enumerate()
                    .all(|(k, w)| self.waypoints.get(first + k) == Some(w));
            return if repeats {
                Ok(PageAccepted::Duplicate)
            } else {
                Err(out_of_order)
            };
        }
        if n == 0 {
            return Err(MissionError::WaypointCount { count: 0, min: 1 });
        }
        if received + n > self.total {
            return Err(MissionError::MoreThanAnnounced {
                count: received + n,
                total: self.total,
            });
        }
        if n > self.waypoints.free() {
            return Err(MissionError::WindowFull {
                needed: n,
                free: self.waypoints.free(),
            });
        }
        check_waypoints(self.waypoints.last(), first, &p.waypoints, max_speed_mps)?;
        for w in p.waypoints.iter() {
            // Room was checked above.
            let _ = self.waypoints.push(*w);
        }
        Ok(PageAccepted::Appended)
    }

    /// Way-points in the whole mission.
    pub fn total_waypoints(&self) -> usize {
        self.total
    }

    /// Way-points received so far (uploads and pages).
    pub fn received_waypoints(&self) -> usize {
        self.waypoints.received()
    }

    /// The way-point with mission index `index`, if the window holds it.
    pub fn waypoint(&self, index: usize) -> Option<&Waypoint> {
        self.waypoints.get(index)
    }

    /// True while the active leg is finished but the next way-points have not arrived.
    pub fn starved(&self) -> bool {
        self.starved
    }

    /// True if the mission can be started again from leg 0 (its first way-point is held).
    pub fn can_restart(&self) -> bool {
        self.waypoints.first_index() == 0
    }

    /// Index of the active leg (way-point `leg` to `leg + 1`).
    pub fn active_leg(&self) -> usize {
        self.leg
    }

    /// Frame of the active leg.
    pub fn frame(&self) -> &LegFrame {
        &self.frame
    }

    /// Desired speed on the active leg, m/s.
    pub fn leg_speed_mps(&self) -> f32 {
        self.waypoints
            .get(self.leg + 1)
            .map_or(0.0, |w| w.speed_mps)
    }

    /// Vertical reference of the active leg (that of its end way-point).
    pub fn leg_vertical(&self) -> super::waypoint::Vertical {
        self.waypoints
            .get(self.leg + 1)
            .map_or(super::waypoint::Vertical::Depth, |w| w.vertical)
    }

    /// Moves on to the next leg now (a turn started): `Complete` on the last leg, `Stay` (and
    /// starved) when the next leg's end way-point has not arrived yet.
    pub fn advance(&mut self) -> LegSwitch {
        if self.leg + 2 >= self.total {
            return LegSwitch::Complete;
        }
        if self.waypoints.get(self.leg + 2).is_none() {
            // Finished, but the next way-point has not arrived: hold this leg's line.
            self.starved = true;
            return LegSwitch::Stay;
        }
        self.set_leg(self.leg + 1);
        LegSwitch::Next
    }

    /// Restarts at leg 0 (when [`Self::can_restart`]; otherwise the leg stays).
    pub fn restart(&mut self) {
        self.set_leg(0);
    }

    fn set_leg(&mut self, leg: usize) {
        if let (Some(a), Some(b)) = (self.waypoints.get(leg), self.waypoints.get(leg + 1)) {
            if let Some(f) = LegFrame::new(a.position_ned_m, b.position_ned_m) {
                self.frame = f;
                self.leg = leg;
                // Keep the previous way-point (the turn onto this leg), free the rest.
                self.waypoints.drop_before(leg.saturating_sub(1));
            }
        }
        self.last_distance_m = f32::INFINITY;
        self.growing_steps = 0;
        self.starved = false;
    }

    /// Checks the switching rules at position `pos_ned_m` and advances the leg if one fires.
    pub fn update(&mut self, pos_ned_m: &[f32; 3]) -> LegSwitch {
        let Some(target) = self.waypoints.get(self.leg + 1) else {
            return LegSwitch::Complete;
        };
        let r = self.geometry.acceptance_radius_m;
        let d = distance(pos_ned_m, &target.position_ned_m);
        let s = &self.frame.start_ned_m;
        let along = self.frame.to_leg(&[
            pos_ned_m[0] - s[0],
            pos_ned_m[1] - s[1],
            pos_ned_m[2] - s[2],
        ])[0];
        if d > self.last_distance_m && d < GROWING_RANGE_FACTOR * r {
            self.growing_steps = self.growing_steps.saturating_add(1);
        } else {
            self.growing_steps = 0;
        }
        self.last_distance_m = d;
        let done = d < r || along >= self.frame.length_m || self.growing_steps >= GROWING_STEPS;
        if !done {
            return LegSwitch::Stay;
        }
        self.advance()
    }
}

#[cfg(test)]
#[path = "mission_tests.rs"]
mod tests;
