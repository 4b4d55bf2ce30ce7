//! The shipped lawnmower survey (`host-sim/scenarios/survey-lawnmower.toml`: 6 lines of
//! 1,000 m, 50 m apart, 1.5 m/s): on every survey line the vehicle holds |y| < 1 m from 30 m
//! after the line's start and |z| < 0.5 m, computed here from the truth positions and the
//! way-points (not from the firmware's own errors), and it flies every leg in order.

use host_sim::scenario::{scenarios_dir, Scenario};
use integration_tests::run_captured;

#[test]
fn every_survey_line_is_held_from_30_m_after_its_start() {
    let s = Scenario::load(scenarios_dir().join("survey-lawnmower.toml")).expect("loads");
    let wps = &s.mission.waypoints;
    assert_eq!(wps.len(), 12, "6 lines of 2 way-points");
    let out = run_captured(&s).expect("runs");
    assert_eq!(
        out.last_telemetry.map(|t| t.mode),
        Some(protocol::Mode::Complete)
    );
    let mut legs: Vec<u32> = Vec::new();
    for x in &out.samples {
        if legs.last() != Some(&x.active_leg) {
            legs.push(x.active_leg);
        }
    }
    assert_eq!(legs, (0..11).collect::<Vec<_>>(), "legs in order");
    // Survey lines are the legs 0, 2, ..., 10 (the odd legs are the 50 m cross-overs).
    for leg in (0..wps.len() - 1).step_by(2) {
        let (p, q) = (wps[leg].position_ned_m, wps[leg + 1].position_ned_m);
        let c = (q[1] - p[1]).atan2(q[0] - p[0]);
        let (mut max_y, mut max_z, mut n) = (0.0f64, 0.0f64, 0);
        for x in out.samples.iter().filter(|x| x.active_leg as usize == leg) {
            let along = (x.north_m - p[0]) * c.cos() + (x.east_m - p[1]) * c.sin();
            let y = -(x.north_m - p[0]) * c.sin() + (x.east_m - p[1]) * c.cos();
            if along >= 30.0 {
                max_y = max_y.max(y.abs());
                max_z = max_z.max((x.down_m - p[2]).abs());
                n += 1;
            }
        }
        println!(
            "line {}: {n} samples from 30 m, max |y| {max_y:.3} m, max |z| {max_z:.3} m",
            leg / 2
        );
        assert!(n > 5000, "line {leg} flown from 30 m: {n} samples");
        assert!(max_y < 1.0, "line {leg}: max |y| {max_y} m");
        assert!(max_z < 0.5, "line {leg}: max |z| {max_z} m");
    }
}
