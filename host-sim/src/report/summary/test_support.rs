//! Builders shared by the summary tests.

use super::Sample;
use crate::report::context::{ActuatorLimits, PlannedPath, RunContext};

/// Samples at `dt_s` steps from t = 0 with cross-track error `y(t)` and vertical-track
/// error `z(t)`.
pub fn run(dt_s: f64, n: usize, y: impl Fn(f64) -> f64, z: impl Fn(f64) -> f64) -> Vec<Sample> {
    (0..n)
        .map(|i| {
            let t_s = i as f64 * dt_s;
            Sample {
                t_s,
                cross_track_m: y(t_s),
                vertical_track_m: z(t_s),
                ..Sample::default()
            }
        })
        .collect()
}

/// Whether `a` is `Some` and within `tol` of `b`.
pub fn close(a: Option<f64>, b: f64, tol: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() <= tol)
}

/// A context with the given speed profile, a 400 m leg north and HUGIN's limits.
pub fn ctx(speed_steps: &[(f64, f64)]) -> RunContext {
    ctx_path(speed_steps, vec![[0.0, 0.0, 10.0], [400.0, 0.0, 10.0]])
}

/// A context with the given speed profile and way-points, and HUGIN's limits.
pub fn ctx_path(speed_steps: &[(f64, f64)], waypoints_ned_m: Vec<[f64; 3]>) -> RunContext {
    RunContext {
        scenario_name: "test".to_string(),
        scenario_path: Some("dir/test.toml".to_string()),
        speed_steps: speed_steps.to_vec(),
        path: PlannedPath::straight(waypoints_ned_m),
        actuator_limits: ActuatorLimits {
            rpm_max: 230.0,
            rudder_max_rad: 20.0_f64.to_radians(),
        },
    }
}
