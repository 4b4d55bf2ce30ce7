//! The host's side of a streamed mission (protocol SPEC.md section 5.3): the first page goes
//! with the mission upload, the rest as pages whenever the vehicle's window has room.
//!
//! # Design
//! The host never asks the vehicle how full its window is: while leg k is active the vehicle
//! holds way-points `max(k - 1, 0) ..` of those received, and every telemetry message carries k,
//! so the room is `MISSION_WINDOW_WAYPOINTS - (sent - max(k - 1, 0))`. A page is sent only when
//! it fits whole (a full page, or the rest of the mission); a page whose ack is lost is sent
//! again, which the vehicle acks without change.

use protocol::{
    MissionPage, MissionUpload, Waypoint, MAX_PAGE_WAYPOINTS, MISSION_WINDOW_WAYPOINTS,
};

/// Guidance geometry of a mission upload, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Horizontal look-ahead Delta_y, m.
    pub lookahead_horizontal_m: f32,
    /// Vertical look-ahead Delta_z, m.
    pub lookahead_vertical_m: f32,
    /// Sphere-of-acceptance radius, m.
    pub acceptance_radius_m: f32,
}

/// What has been sent of a mission, and what goes next.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionStream {
    waypoints: Vec<Waypoint>,
    geometry: Geometry,
    sent: usize,
}

impl MissionStream {
    /// A stream of `waypoints` (the whole mission) with `geometry`; nothing sent yet.
    pub fn new(waypoints: Vec<Waypoint>, geometry: Geometry) -> Self {
        Self {
            waypoints,
            geometry,
            sent: 0,
        }
    }

    /// Way-points in the whole mission.
    pub fn total(&self) -> usize {
        self.waypoints.len()
    }

    /// Way-points acked by the vehicle so far.
    pub fn sent(&self) -> usize {
        self.sent
    }

    /// True once every way-point has been acked.
    pub fn complete(&self) -> bool {
        self.sent == self.waypoints.len()
    }

    /// The mission upload (geometry, total and the first page) with request number `seq`.
    /// `None` if the mission's length does not fit the wire's `u32`.
    pub fn upload(&self, seq: u32) -> Option<MissionUpload> {
        let n = self.waypoints.len().min(MAX_PAGE_WAYPOINTS);
        Some(MissionUpload {
            seq,
            lookahead_horizontal_m: self.geometry.lookahead_horizontal_m,
            lookahead_vertical_m: self.geometry.lookahead_vertical_m,
            acceptance_radius_m: self.geometry.acceptance_radius_m,
            total_waypoints: u32::try_from(self.waypoints.len()).ok()?,
            waypoints: self.waypoints.get(..n)?.iter().copied().collect(),
        })
    }

    /// Records that the upload was acked.
    pub fn upload_acked(&mut self) {
        self.sent = self.waypoints.len().min(MAX_PAGE_WAYPOINTS);
    }

    /// Free places in the vehicle's window while leg `active_leg` is active.
    pub fn room(&self, active_leg: usize) -> usize {
        let held = self.sent - active_leg.saturating_sub(1).min(self.sent);
        MISSION_WINDOW_WAYPOINTS.saturating_sub(held)
    }

    /// The next page with request number `seq`, if one is due and fits the window while leg
    /// `active_leg` is active.
    pub fn next_page(&self, active_leg: usize, seq: u32) -> Option<MissionPage> {
        let n = (self.waypoints.len() - self.sent).min(MAX_PAGE_WAYPOINTS);
        if n == 0 || self.room(active_leg) < n {
            return None;
        }
        Some(MissionPage {
            seq,
            first_index: u32::try_from(self.sent).ok()?,
            waypoints: self
                .waypoints
                .get(self.sent..self.sent + n)?
                .iter()
                .copied()
                .collect(),
        })
    }

    /// Records that `page` was acked.
    pub fn page_acked(&mut self, page: &MissionPage) {
        let end = page.first_index as usize + page.waypoints.len();
        self.sent = self.sent.max(end.min(self.waypoints.len()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream(n: usize) -> MissionStream {
        let w = (0..n)
            .map(|i| Waypoint {
                vertical: protocol::VerticalReference::Depth,
                position_ned_m: [i as f32, 0.0, 0.0],
                speed_mps: 1.0,
            })
            .collect();
        MissionStream::new(
            w,
            Geometry {
                lookahead_horizontal_m: 20.0,
                lookahead_vertical_m: 20.0,
                acceptance_radius_m: 10.0,
            },
        )
    }

    #[test]
    fn short_missions_go_in_one_upload() {
        let mut s = stream(5);
        let up = s.upload(1).unwrap();
        assert_eq!((up.total_waypoints, up.waypoints.len()), (5, 5));
        s.upload_acked();
        assert!(s.complete());
        assert_eq!(s.next_page(0, 2), None);
    }

    #[test]
    fn pages_follow_the_window_room_and_cover_every_way_point_once() {
        let mut s = stream(100);
        assert_eq!(s.upload(1).unwrap().waypoints.len(), 16);
        s.upload_acked();
        // At leg 0 the window holds 16 of 32: one full page fits, then none.
        let p = s.next_page(0, 2).unwrap();
        assert_eq!((p.first_index, p.waypoints.len()), (16, 16));
        s.page_acked(&p);
        assert_eq!(s.room(0), 0);
        assert_eq!(s.next_page(0, 3), None);
        // A resent ack changes nothing.
        s.page_acked(&p);
        assert_eq!(s.sent(), 32);
        // Leg 16 keeps way-points 15..: 32 - 17 = 15 places, not enough for a full page.
        assert_eq!(s.room(16), 15);
        assert_eq!(s.next_page(16, 4), None);
        let p = s.next_page(17, 4).unwrap();
        assert_eq!((p.first_index, p.waypoints.len()), (32, 16));
        s.page_acked(&p);
        let mut covered: Vec<usize> = (0..s.sent()).collect();
        let mut leg = 17;
        while !s.complete() {
            leg += 1;
            if let Some(p) = s.next_page(leg, 5) {
                assert_eq!(p.first_index as usize, s.sent(), "contiguous");
                covered.extend(s.sent()..s.sent() + p.waypoints.len());
                s.page_acked(&p);
            }
            assert!(s.room(leg) <= MISSION_WINDOW_WAYPOINTS);
        }
        assert_eq!(covered, (0..100).collect::<Vec<_>>());
        // The last page was the rest (100 - 96 = 4), sent as soon as 4 places were free.
    }
}
