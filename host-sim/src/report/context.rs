//! What a run is measured against besides its samples: the scenario's identity, the
//! desired-speed profile, the planned path and the actuator limits.
//!
//! # Design
//! The report code never sees the scenario, the plant or the runner; the runner fills a
//! [`RunContext`] once and hands it to [`super::summarize`] and [`super::write_all`]. The path
//! is kept as two lists on purpose: [`PlannedPath::waypoints_ned_m`] define the legs (their
//! azimuths, the per-leg metrics, the way-point markers), while
//! [`PlannedPath::planned_path_ned_m`] is only drawn. Today the drawn polyline is the
//! way-points themselves ([`PlannedPath::straight`]); a guidance that rounds the corners can
//! pass its denser polyline in the same field without any change to the report code.

/// The mission's geometry as the report uses it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlannedPath {
    /// Mission way-points (north, east, down), metres, local NED frame: leg k runs from
    /// way-point k to k + 1.
    pub waypoints_ned_m: Vec<[f64; 3]>,
    /// The path the vehicle is meant to fly (north, east, down), metres, as a polyline drawn
    /// in the path views; any density (straight legs: the way-points; rounded turns: the
    /// points along each fillet).
    pub planned_path_ned_m: Vec<[f64; 3]>,
}

impl PlannedPath {
    /// Straight legs between the way-points: the drawn polyline is the way-point list.
    pub fn straight(waypoints_ned_m: Vec<[f64; 3]>) -> Self {
        Self {
            planned_path_ned_m: waypoints_ned_m.clone(),
            waypoints_ned_m,
        }
    }

    /// Horizontal azimuth of leg `k` (way-point k to k + 1), radians, NED (0 = north, positive
    /// towards east); `None` if the leg does not exist or has no horizontal length.
    pub fn leg_azimuth_rad(&self, k: usize) -> Option<f64> {
        let a = self.waypoints_ned_m.get(k)?;
        let b = self.waypoints_ned_m.get(k + 1)?;
        let (dn, de) = (b[0] - a[0], b[1] - a[1]);
        (dn.hypot(de) > 1e-9).then(|| de.atan2(dn))
    }
}

/// Deflection and speed limits of the vehicle's actuators (the plant's, not the command's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorLimits {
    /// Propeller speed limit, RPM (> 0).
    pub rpm_max: f64,
    /// Deflection limit of both rudders, radians (> 0).
    pub rudder_max_rad: f64,
}

/// Everything [`super::summarize`] needs besides the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct RunContext {
    /// The scenario's short name.
    pub scenario_name: String,
    /// The scenario file's path as given on the command line; `None` for a scenario that did
    /// not come from a file (the compiled-in case study).
    pub scenario_path: Option<String>,
    /// The desired-speed profile as `(time_s, u_d_mps)` pairs in time order, each value holding
    /// from its time to the next pair's time.
    pub speed_steps: Vec<(f64, f64)>,
    /// Way-points and the planned path.
    pub path: PlannedPath,
    /// The vehicle's actuator limits, for the share of samples at a limit.
    pub actuator_limits: ActuatorLimits,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leg_azimuths_follow_ned() {
        let p = PlannedPath::straight(vec![
            [0.0, 0.0, 10.0],
            [100.0, 0.0, 10.0],
            [100.0, 100.0, 20.0],
            [100.0, 100.0, 50.0],
            [0.0, 0.0, 50.0],
        ]);
        assert_eq!(p.planned_path_ned_m, p.waypoints_ned_m);
        assert_eq!(p.leg_azimuth_rad(0), Some(0.0));
        assert!(p
            .leg_azimuth_rad(1)
            .is_some_and(|a| (a - std::f64::consts::FRAC_PI_2).abs() < 1e-12));
        // Straight down: no horizontal direction.
        assert_eq!(p.leg_azimuth_rad(2), None);
        // South-west: -135 deg.
        assert!(p
            .leg_azimuth_rad(3)
            .is_some_and(|a| (a.to_degrees() + 135.0).abs() < 1e-12));
        assert_eq!(p.leg_azimuth_rad(4), None);
    }
}
