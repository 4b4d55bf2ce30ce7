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
use super::window::WaypointWindow;
use protocol::{MissionPage, MissionUpload, Waypoint};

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
    /// Validates an upload (`mission_check`); `max_speed_mps` is the vehicle's top speed.
    pub fn from_upload(m: &MissionUpload, max_speed_mps: f32) -> Result<Self, MissionError> {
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
        p: &MissionPage,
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
mod tests {
    use super::*;

    fn upload(points: &[[f32; 3]]) -> MissionUpload {
        let mut w = heapless::Vec::new();
        for p in points {
            w.push(Waypoint {
                position_ned_m: *p,
                speed_mps: 1.5,
            })
            .unwrap();
        }
        MissionUpload {
            seq: 1,
            lookahead_horizontal_m: 20.0,
            lookahead_vertical_m: 20.0,
            acceptance_radius_m: 5.0,
            total_waypoints: points.len() as u32,
            waypoints: w,
        }
    }

    fn page(first_index: u32, points: &[[f32; 3]]) -> MissionPage {
        let mut w = heapless::Vec::new();
        for p in points {
            w.push(Waypoint {
                position_ned_m: *p,
                speed_mps: 1.5,
            })
            .unwrap();
        }
        MissionPage {
            seq: 2,
            first_index,
            waypoints: w,
        }
    }

    /// Way-point k of a long zig-zag mission north: (100 k, 20 (k mod 2), 0).
    fn zigzag(k: usize) -> [f32; 3] {
        [100.0 * k as f32, 20.0 * (k % 2) as f32, 0.0]
    }

    #[test]
    fn streamed_mission_flies_every_leg_in_order_on_a_bounded_window() {
        // 1,000 way-points through the 32-way-point window, pages of up to 16 sent whenever
        // there is room; the vehicle "flies" by sitting on each leg's end way-point.
        let total = 1000usize;
        let first: heapless::Vec<[f32; 3], 16> = (0..16).map(zigzag).collect();
        let mut up = upload(&first);
        up.total_waypoints = total as u32;
        let mut m = Mission::from_upload(&up, 3.0).unwrap();
        let mut sent = 16;
        let mut legs = heapless::Vec::<usize, 1024>::new();
        legs.push(m.active_leg()).unwrap();
        loop {
            let held = sent - m.active_leg().saturating_sub(1);
            let room = WaypointWindow::CAPACITY - held;
            let n = room.min(16).min(total - sent);
            if n > 0 {
                let pts: heapless::Vec<[f32; 3], 16> = (sent..sent + n).map(zigzag).collect();
                assert_eq!(
                    m.append(&page(sent as u32, &pts), 3.0),
                    Ok(PageAccepted::Appended)
                );
                sent += n;
            }
            assert!(m.received_waypoints() - m.waypoints.first_index() <= 32);
            let target = zigzag(m.active_leg() + 1);
            match m.update(&target) {
                LegSwitch::Next => legs.push(m.active_leg()).unwrap(),
                LegSwitch::Complete => break,
                LegSwitch::Stay => panic!("starved or stuck at leg {}", m.active_leg()),
            }
        }
        assert_eq!(sent, total);
        assert_eq!(legs.len(), total - 1);
        assert!(legs.iter().enumerate().all(|(i, &l)| i == l));
    }

    #[test]
    fn pages_out_of_order_full_window_or_bad_are_refused_and_change_nothing() {
        let mut up = upload(&[zigzag(0), zigzag(1)]);
        up.total_waypoints = 40;
        let mut m = Mission::from_upload(&up, 3.0).unwrap();
        let before = m.clone();
        assert_eq!(
            m.append(&page(3, &[zigzag(3)]), 3.0),
            Err(MissionError::PageOutOfOrder {
                first_index: 3,
                expected: 2
            })
        );
        assert_eq!(
            m.append(&page(2, &[]), 3.0),
            Err(MissionError::WaypointCount { count: 0, min: 1 })
        );
        // Zero-length leg across the page boundary.
        assert_eq!(
            m.append(&page(2, &[zigzag(1)]), 3.0),
            Err(MissionError::ZeroLengthLeg {
                index: 2,
                position_ned_m: zigzag(1)
            })
        );
        let mut nan = page(2, &[zigzag(2)]);
        nan.waypoints[0].position_ned_m[1] = f32::NAN;
        assert!(matches!(
            m.append(&nan, 3.0),
            Err(MissionError::NonFinite {
                field: MissionField::Position { index: 2, axis: 1 },
                ..
            })
        ));
        let mut fast = page(2, &[zigzag(2)]);
        fast.waypoints[0].speed_mps = 4.0;
        assert_eq!(
            m.append(&fast, 3.0),
            Err(MissionError::BadSpeed {
                index: 2,
                value_mps: 4.0,
                max_mps: 3.0
            })
        );
        assert_eq!(m, before);
        // Fill the window (30 more), then one more does not fit.
        let pts: heapless::Vec<[f32; 3], 16> = (2..18).map(zigzag).collect();
        assert_eq!(m.append(&page(2, &pts), 3.0), Ok(PageAccepted::Appended));
        let pts: heapless::Vec<[f32; 3], 16> = (18..32).map(zigzag).collect();
        assert_eq!(m.append(&page(18, &pts), 3.0), Ok(PageAccepted::Appended));
        let full = m.clone();
        assert_eq!(
            m.append(&page(32, &[zigzag(32)]), 3.0),
            Err(MissionError::WindowFull { needed: 1, free: 0 })
        );
        // The last page again (its ack was lost): acked, nothing changes.
        assert_eq!(m.append(&page(18, &pts), 3.0), Ok(PageAccepted::Duplicate));
        assert_eq!(m, full);
        // More than announced.
        let mut m = Mission::from_upload(&up, 3.0).unwrap();
        let pts: heapless::Vec<[f32; 3], 16> = (2..16).map(zigzag).collect();
        up.total_waypoints = 15;
        let mut short = Mission::from_upload(&up, 3.0).unwrap();
        assert_eq!(
            short.append(&page(2, &pts), 3.0),
            Err(MissionError::MoreThanAnnounced {
                count: 16,
                total: 15
            })
        );
        assert_eq!(m.append(&page(2, &pts), 3.0), Ok(PageAccepted::Appended));
    }

    #[test]
    fn a_starved_mission_holds_its_leg_until_the_page_arrives() {
        let mut up = upload(&[zigzag(0), zigzag(1), zigzag(2)]);
        up.total_waypoints = 4;
        let mut m = Mission::from_upload(&up, 3.0).unwrap();
        assert_eq!(m.update(&zigzag(1)), LegSwitch::Next);
        assert_eq!(m.active_leg(), 1);
        // Way-point 2 reached, way-point 3 not there yet: stay, starved, not complete.
        assert_eq!(m.update(&zigzag(2)), LegSwitch::Stay);
        assert!(m.starved());
        assert_eq!(m.active_leg(), 1);
        assert_eq!(
            m.append(&page(3, &[zigzag(3)]), 3.0),
            Ok(PageAccepted::Appended)
        );
        assert_eq!(m.update(&zigzag(2)), LegSwitch::Next);
        assert!(!m.starved());
        assert_eq!(m.active_leg(), 2);
        assert!(!m.can_restart());
        assert_eq!(m.update(&zigzag(3)), LegSwitch::Complete);
    }

    #[test]
    fn rejects_bad_missions() {
        let ok = upload(&[[0.0; 3], [100.0, 0.0, 0.0]]);
        assert!(Mission::from_upload(&ok, 3.0).is_ok());
        let mut zero = upload(&[[0.0; 3], [0.0; 3]]);
        assert_eq!(
            Mission::from_upload(&zero, 3.0),
            Err(MissionError::ZeroLengthLeg {
                index: 1,
                position_ned_m: [0.0; 3]
            })
        );
        zero.waypoints[1].position_ned_m[0] = f32::NAN;
        assert!(matches!(
            Mission::from_upload(&zero, 3.0),
            Err(MissionError::NonFinite {
                field: MissionField::Position { index: 1, axis: 0 },
                value,
            }) if value.is_nan()
        ));
        let one = upload(&[[0.0; 3]]);
        assert_eq!(
            Mission::from_upload(&one, 3.0),
            Err(MissionError::WaypointCount { count: 1, min: 2 })
        );
        let mut bad = ok.clone();
        bad.lookahead_horizontal_m = 0.0;
        assert_eq!(
            Mission::from_upload(&bad, 3.0),
            Err(MissionError::BadGeometry {
                field: MissionField::LookaheadHorizontal,
                value: 0.0
            })
        );
        let mut fast = ok;
        fast.waypoints[1].speed_mps = 9.0;
        assert_eq!(
            Mission::from_upload(&fast, 3.0),
            Err(MissionError::BadSpeed {
                index: 1,
                value_mps: 9.0,
                max_mps: 3.0
            })
        );
    }

    #[test]
    fn switches_on_sphere_plane_and_growing_distance() {
        let up = upload(&[
            [0.0; 3],
            [100.0, 0.0, 0.0],
            [100.0, 100.0, 0.0],
            [0.0, 100.0, 0.0],
        ]);
        let mut m = Mission::from_upload(&up, 3.0).unwrap();
        assert_eq!(m.update(&[50.0, 20.0, 0.0]), LegSwitch::Stay);
        // Sphere of acceptance.
        assert_eq!(m.update(&[97.0, 1.0, 0.0]), LegSwitch::Next);
        assert_eq!(m.active_leg(), 1);
        // Finish plane: far off to the side but past the end of leg 1 (east 101 m).
        assert_eq!(m.update(&[60.0, 101.0, 0.0]), LegSwitch::Next);
        assert_eq!(m.active_leg(), 2);
        // Near miss of way-point 3 at (0, 100): pass 8 m beside it, distance grows.
        let mut out = LegSwitch::Stay;
        for k in 0..40 {
            let n = 12.0 - k as f32 * 0.5;
            out = m.update(&[n.max(0.5), 108.0 + k as f32 * 0.3, 0.0]);
            if out != LegSwitch::Stay {
                break;
            }
        }
        assert_eq!(out, LegSwitch::Complete);
    }
}
