//! The path the firmware flies, drawn for the plots and the MCAP scene: the mission's legs
//! joined by the same circular-arc fillets the firmware builds (`firmware::guidance::Turn` at
//! the radius of `TurnLimits` for the corner's speed, as `firmware::guidance::Route` does).

use crate::report::PlannedPath;
use firmware::guidance::{Turn, TurnLimits};

/// Points per fillet arc in the drawn polyline (both ends included).
pub const ARC_POINTS: usize = 24;

/// The planned path of way-points `waypoints_ned_m` (NED, m) with leg speeds `speeds_mps`
/// (`speeds_mps[k]` is the speed of the leg ending at way-point k) for turn limits `limits`.
pub fn planned_path(
    waypoints_ned_m: &[[f64; 3]],
    speeds_mps: &[f64],
    limits: &TurnLimits,
) -> PlannedPath {
    let f32s = |p: &[f64; 3]| p.map(|x| x as f32);
    let mut line: Vec<[f64; 3]> = Vec::with_capacity(waypoints_ned_m.len() * ARC_POINTS);
    line.extend(waypoints_ned_m.first());
    for k in 1..waypoints_ned_m.len().saturating_sub(1) {
        let (a, b, c) = (
            &waypoints_ned_m[k - 1],
            &waypoints_ned_m[k],
            &waypoints_ned_m[k + 1],
        );
        let speed = speeds_mps[k].max(speeds_mps[k + 1]) as f32;
        match Turn::new(f32s(a), f32s(b), f32s(c), limits.radius_m(speed)) {
            Some(t) => line.extend(arc_points(&t)),
            None => line.push(*b),
        }
    }
    if waypoints_ned_m.len() > 1 {
        line.extend(waypoints_ned_m.last());
    }
    PlannedPath {
        waypoints_ned_m: waypoints_ned_m.to_vec(),
        planned_path_ned_m: line,
    }
}

/// [`ARC_POINTS`] points from the fillet's wheel-over point to its exit, the depth linear in
/// the turned angle (the firmware's helix).
fn arc_points(t: &Turn) -> Vec<[f64; 3]> {
    let (w, x) = (
        t.wheel_over_ned_m.map(f64::from),
        t.exit_ned_m.map(f64::from),
    );
    let c = t.center_ne_m.map(f64::from);
    let r = f64::from(t.radius_m);
    let start = (w[1] - c[1]).atan2(w[0] - c[0]);
    let change = f64::from(t.change_rad);
    (0..ARC_POINTS)
        .map(|i| {
            let f = i as f64 / (ARC_POINTS - 1) as f64;
            let a = start + change * f;
            [
                c[0] + r * a.cos(),
                c[1] + r * a.sin(),
                w[2] + (x[2] - w[2]) * f,
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: TurnLimits = TurnLimits {
        yaw_rate_max_radps: 0.12,
        reference_speed_mps: 1.5,
    };

    #[test]
    fn fillets_are_arcs_tangent_to_both_legs() {
        // North 300 m, then east: a 90 deg right turn at (300, 0), climbing 10 m on the way.
        let w = [[0.0, 0.0, 100.0], [300.0, 0.0, 100.0], [300.0, 300.0, 90.0]];
        let p = planned_path(&w, &[1.5; 3], &LIMITS);
        let pts = &p.planned_path_ned_m;
        assert_eq!(pts.len(), 2 + ARC_POINTS);
        assert_eq!((pts[0], *pts.last().unwrap()), (w[0], w[2]));
        // R = U / (0.6 r_max) = 1.5 / (0.6 * 0.12) = 20.83 m: the arc from (300 - R, 0) to
        // (300, R), centred at (300 - R, R), every point R from it.
        let r = 1.5 / (0.6 * 0.12);
        let arc = &pts[1..=ARC_POINTS];
        for q in arc {
            let d = ((q[0] - (300.0 - r)).powi(2) + (q[1] - r).powi(2)).sqrt();
            assert!((d - r).abs() < 1e-3, "{q:?} is {d} m from the centre");
        }
        let (first, last) = (arc[0], arc[ARC_POINTS - 1]);
        assert!(
            (first[0] - (300.0 - r)).abs() < 1e-3 && first[1].abs() < 1e-3,
            "{first:?}"
        );
        assert!(
            (last[0] - 300.0).abs() < 1e-3 && (last[1] - r).abs() < 1e-3,
            "{last:?}"
        );
        // The depth follows the legs: 100 m at the wheel-over point, on the climbing leg's
        // line at the exit (10 m over 300 m: R / 30 above 100 m).
        assert!((first[2] - 100.0).abs() < 1e-4);
        assert!((last[2] - (100.0 - r / 30.0)).abs() < 1e-3, "{}", last[2]);
    }

    #[test]
    fn straight_corners_and_single_legs_keep_the_way_points() {
        let w = [[0.0, 0.0, 50.0], [100.0, 0.0, 50.0], [200.0, 0.0, 50.0]];
        let p = planned_path(&w, &[1.5; 3], &LIMITS);
        assert_eq!(p.planned_path_ned_m, w.to_vec());
        let one = planned_path(&w[..2], &[1.5; 2], &LIMITS);
        assert_eq!(one.planned_path_ned_m, w[..2].to_vec());
        assert_eq!(
            planned_path(&[], &[], &LIMITS).planned_path_ned_m,
            Vec::<[f64; 3]>::new()
        );
    }
}
