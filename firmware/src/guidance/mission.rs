//! The mission: validated way-points, the active leg and leg switching.
//!
//! A leg k -> k+1 is finished when any of these holds (first one wins):
//! 1. the vehicle is inside the sphere of acceptance of way-point k+1;
//! 2. it has passed the finish plane (along-track distance >= leg length);
//! 3. the distance to way-point k+1 has grown for `GROWING_STEPS` consecutive steps while the
//!    vehicle is within `GROWING_RANGE_FACTOR` acceptance radii of it (a near miss: without
//!    this rule a vehicle that misses the sphere would circle back to it).

use super::leg::LegFrame;
use heapless::Vec;
use protocol::{MissionUpload, Waypoint, MAX_WAYPOINTS};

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

/// A validated mission and its progress.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    waypoints: Vec<Waypoint, MAX_WAYPOINTS>,
    /// Guidance geometry.
    pub geometry: MissionGeometry,
    leg: usize,
    frame: LegFrame,
    last_distance_m: f32,
    growing_steps: u8,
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
        Ok(Self {
            waypoints: m.waypoints.clone(),
            geometry,
            leg: 0,
            frame,
            last_distance_m: f32::INFINITY,
            growing_steps: 0,
        })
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

    /// Restarts at leg 0.
    pub fn restart(&mut self) {
        self.set_leg(0);
    }

    fn set_leg(&mut self, leg: usize) {
        if let (Some(a), Some(b)) = (self.waypoints.get(leg), self.waypoints.get(leg + 1)) {
            if let Some(f) = LegFrame::new(a.position_ned_m, b.position_ned_m) {
                self.frame = f;
                self.leg = leg;
            }
        }
        self.last_distance_m = f32::INFINITY;
        self.growing_steps = 0;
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
        if self.leg + 2 < self.waypoints.len() {
            self.set_leg(self.leg + 1);
            LegSwitch::Next
        } else {
            LegSwitch::Complete
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn upload(points: &[[f32; 3]]) -> MissionUpload {
        let mut w = Vec::new();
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
            waypoints: w,
        }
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
            Err(MissionError::WaypointCount {
                count: 1,
                min: 2,
                max: MAX_WAYPOINTS
            })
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
