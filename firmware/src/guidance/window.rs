//! The mission window: the way-points the vehicle holds of a mission of any length.
//!
//! # Design
//! A mission is streamed (protocol SPEC.md section 5.3): the vehicle keeps at most
//! [`MISSION_WINDOW_WAYPOINTS`] consecutive way-points, addressed by their index in the whole
//! mission, in a fixed ring. Way-points are appended at the back as pages arrive and dropped at
//! the front as legs are finished, so RAM does not grow with the mission's length.

use super::waypoint::Waypoint;

/// Way-points the vehicle holds at once.
pub const MISSION_WINDOW_WAYPOINTS: usize = 32;

/// A fixed-capacity run of consecutive mission way-points `first .. first + len`.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointWindow {
    ring: [Waypoint; MISSION_WINDOW_WAYPOINTS],
    /// Ring slot of way-point `first`.
    head: usize,
    /// Mission index of the oldest way-point held.
    first: usize,
    /// Way-points held.
    len: usize,
}

const EMPTY: Waypoint = Waypoint {
    vertical: super::waypoint::Vertical::Depth,
    position_ned_m: [0.0; 3],
    speed_mps: 0.0,
};

impl Default for WaypointWindow {
    fn default() -> Self {
        Self::new()
    }
}

impl WaypointWindow {
    /// Way-points the window can hold.
    pub const CAPACITY: usize = MISSION_WINDOW_WAYPOINTS;

    /// An empty window starting at mission index 0.
    pub const fn new() -> Self {
        Self {
            ring: [EMPTY; MISSION_WINDOW_WAYPOINTS],
            head: 0,
            first: 0,
            len: 0,
        }
    }

    /// Mission index of the oldest way-point held.
    pub fn first_index(&self) -> usize {
        self.first
    }

    /// Way-points received so far: the mission index the next appended way-point gets.
    pub fn received(&self) -> usize {
        self.first + self.len
    }

    /// Way-points held now.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if nothing is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Way-points that can still be appended.
    pub fn free(&self) -> usize {
        Self::CAPACITY - self.len
    }

    fn slot(&self, offset: usize) -> usize {
        (self.head + offset) % Self::CAPACITY
    }

    /// The way-point with mission index `index`, if it is held.
    pub fn get(&self, index: usize) -> Option<&Waypoint> {
        let offset = index.checked_sub(self.first)?;
        if offset >= self.len {
            return None;
        }
        self.ring.get(self.slot(offset))
    }

    /// The newest way-point held.
    pub fn last(&self) -> Option<&Waypoint> {
        self.received().checked_sub(1).and_then(|i| self.get(i))
    }

    /// Appends one way-point (index [`Self::received`]); `false` (and nothing changes) when full.
    pub fn push(&mut self, w: Waypoint) -> bool {
        if self.len >= Self::CAPACITY {
            return false;
        }
        let slot = self.slot(self.len);
        match self.ring.get_mut(slot) {
            Some(s) => {
                *s = w;
                self.len += 1;
                true
            }
            None => false,
        }
    }

    /// Drops every way-point with a mission index below `index` (none if `index` is not past
    /// the oldest; at most all of them).
    pub fn drop_before(&mut self, index: usize) {
        let n = index.saturating_sub(self.first).min(self.len);
        self.head = self.slot(n);
        self.first += n;
        self.len -= n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(i: usize) -> Waypoint {
        Waypoint {
            vertical: crate::guidance::Vertical::Depth,
            position_ned_m: [i as f32, 0.0, 0.0],
            speed_mps: 1.0,
        }
    }

    #[test]
    fn holds_a_sliding_run_of_mission_indices() {
        // Against a plain list of what should be held, over many wrap-arounds of the ring.
        let mut w = WaypointWindow::new();
        let mut model: heapless::Vec<usize, 64> = heapless::Vec::new();
        let mut next = 0;
        for round in 0..200 {
            while w.free() > round % 5 {
                assert!(w.push(wp(next)));
                model.push(next).unwrap();
                next += 1;
            }
            let drop_to = model.first().copied().unwrap_or(0) + (round % 7);
            w.drop_before(drop_to);
            model.retain(|&i| i >= drop_to);
            assert_eq!(w.len(), model.len());
            assert_eq!(w.received(), next);
            for i in next.saturating_sub(40)..next + 3 {
                let want = model.contains(&i).then(|| wp(i));
                assert_eq!(w.get(i).copied(), want, "index {i}, round {round}");
            }
            assert_eq!(w.last().copied(), model.last().map(|&i| wp(i)));
        }
        assert!(next > 10 * WaypointWindow::CAPACITY);
    }

    #[test]
    fn full_window_refuses_and_drop_before_is_clamped() {
        let mut w = WaypointWindow::new();
        for i in 0..WaypointWindow::CAPACITY {
            assert!(w.push(wp(i)));
        }
        assert!(!w.push(wp(99)));
        assert_eq!(w.received(), WaypointWindow::CAPACITY);
        w.drop_before(0);
        assert_eq!(w.len(), WaypointWindow::CAPACITY);
        w.drop_before(1000);
        assert!(w.is_empty());
        assert_eq!(w.first_index(), WaypointWindow::CAPACITY);
        assert_eq!(w.get(3), None);
    }
}
