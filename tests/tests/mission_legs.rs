//! A four-way-point mission (three legs, two 90 deg turns and a depth change) loaded from a
//! scenario file: the summary reports it per leg, with the file's name and path, and leaves
//! out the whole-run figures that only mean something on one leg.

use host_sim::report::print_table;
use host_sim::scenario::{scenarios_dir, Scenario};
use integration_tests::run_captured;
use std::path::PathBuf;

/// Writes the mission scenario into the test's temporary directory and returns its path.
fn mission_file() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mission_legs");
    std::fs::create_dir_all(&dir).expect("temp dir");
    let vehicle = scenarios_dir().join("../../vehicles/hugin-1000.toml");
    let text = format!(
        r#"
name = "square-mission"
description = "north 300 m, east 300 m, south 300 m while descending 10 m"
vehicle = "{}"
plant_form = "realistic"
duration_s = 900.0
control_rate_hz = 10.0

[initial]
position_ned_m = [0.0, 10.0, 105.0]
velocity_body_mps = [1.5, 0.0, 0.0]

[mission]
lookahead_horizontal_m = 20.0
lookahead_vertical_m = 20.0
acceptance_radius_m = 10.0
waypoints = [
    {{ position_ned_m = [0.0, 0.0, 100.0], speed_mps = 1.5 }},
    {{ position_ned_m = [300.0, 0.0, 100.0], speed_mps = 1.5 }},
    {{ position_ned_m = [300.0, 300.0, 100.0], speed_mps = 1.5 }},
    {{ position_ned_m = [0.0, 300.0, 110.0], speed_mps = 1.5 }},
]
"#,
        vehicle.display()
    );
    let path = dir.join("square-mission.toml");
    std::fs::write(&path, text).expect("scenario written");
    path
}

#[test]
fn four_waypoint_mission_is_summarized_per_leg() {
    let path = mission_file();
    let s = Scenario::load(&path).expect("mission loads");
    let out = run_captured(&s).expect("mission runs");
    let sum = &out.summary;
    println!("{}", print_table(sum));
    assert_eq!(sum.scenario_name, "square-mission");
    assert_eq!(
        sum.scenario_path.as_deref(),
        Some(path.display().to_string().as_str())
    );
    // Whole-run figures would mix three lines: absent.
    assert!(sum.cross_track.is_none() && sum.vertical_track.is_none());
    assert!(sum.speed_settling.is_none());
    // Every leg entered, in order; each switch is the next leg's start.
    let legs: Vec<u32> = sum.legs.iter().map(|l| l.leg).collect();
    assert_eq!(legs, [0, 1, 2]);
    for pair in sum.legs.windows(2) {
        assert_eq!(pair[0].switch_s, Some(pair[1].start_s));
    }
    assert_eq!(sum.legs[2].switch_s, None);
    // The two turns are +90 deg (north to east, starboard) and +90 deg (east to south).
    for leg in &sum.legs[1..] {
        let turn = leg.course_change_deg.expect("a turn");
        assert!((turn - 90.0).abs() < 1e-3, "{leg:?}");
        assert!(leg.heading_overshoot_deg.is_some_and(f64::is_finite));
    }
    // Measured (straight legs, no turn shaping): after each turn y overshoots by 19.3 m and
    // the heading by 35.7 deg; |y| < 0.5 m 57.4 s after the switch. Not asserted: the
    // figures a turn-shaping guidance is meant to improve.
    // Each leg is flown to within 0.5 m horizontally and vertically before it ends.
    for leg in &sum.legs {
        assert!(leg.cross_track.time_below_0_5m_s.is_some(), "{leg:?}");
        assert!(leg.vertical_track.time_below_0_5m_s.is_some(), "{leg:?}");
    }
}
