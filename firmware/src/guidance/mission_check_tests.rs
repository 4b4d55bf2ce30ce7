//! Tests of mission validation.
extern crate std;
use super::*;
use protocol::NackReason;
use std::format;
use std::string::String;

fn upload(points: &[[f32; 3]]) -> MissionStart {
    crate::guidance::test_fixtures::mission_start(points, 5.0)
}

fn message(m: &MissionStart) -> String {
    format!("{}", check_upload(m, 3.0).unwrap_err())
}

#[test]
fn each_refusal_names_field_value_and_range() {
    let three = || upload(&[[0.0; 3], [100.0, 0.0, 0.0], [100.0, 50.0, 0.0]]);
    let mut m = three();
    m.waypoints[2].speed_mps = 3.5;
    assert_eq!(
        message(&m),
        "waypoints[2].speed_mps = 3.5 is out of range (0, 3]"
    );
    m.waypoints[2].speed_mps = 0.0;
    assert_eq!(
        message(&m),
        "waypoints[2].speed_mps = 0 is out of range (0, 3]"
    );
    let mut m = three();
    m.waypoints[1].position_ned_m[2] = f32::INFINITY;
    assert_eq!(
        message(&m),
        "waypoints[1].position_ned_m[2] = inf is not finite"
    );
    let mut m = three();
    m.waypoints[2].position_ned_m = [100.0, 0.0, 0.0];
    assert_eq!(
        message(&m),
        "waypoints[2].position_ned_m = [100, 0, 0] repeats the way-point before it \
         (a leg must be longer than 0.001 m)"
    );
    let mut m = three();
    m.acceptance_radius_m = -1.0;
    assert_eq!(
        message(&m),
        "acceptance_radius_m = -1 is out of range (0, inf)"
    );
    let m = upload(&[[0.0; 3]]);
    assert_eq!(
        message(&m),
        "waypoints has 1 way-point; at least 2 are needed"
    );
    let e = check_upload(&upload(&[]), 3.0).unwrap_err();
    assert_eq!(e, MissionError::WaypointCount { count: 0, min: 2 });
}

#[test]
fn more_than_announced_and_page_refusals_are_worded() {
    let mut m = upload(&[[0.0; 3], [100.0, 0.0, 0.0], [100.0, 50.0, 0.0]]);
    m.total_waypoints = 2;
    assert_eq!(
        message(&m),
        "waypoints: 3 way-points sent, more than the total_waypoints = 2 announced"
    );
    assert_eq!(
        NackReason::from(check_upload(&m, 3.0).unwrap_err()),
        NackReason::WaypointCount
    );
    let e = MissionError::PageOutOfOrder {
        first_index: 7,
        expected: 5,
    };
    assert_eq!(
        format!("{e}"),
        "page first_index = 7 does not continue the 5 way-points received (expected 5)"
    );
    assert_eq!(NackReason::from(e), NackReason::PageOutOfOrder);
    let e = MissionError::WindowFull {
        needed: 16,
        free: 3,
    };
    assert_eq!(
        format!("{e}"),
        "page of 16 way-points does not fit the mission window (3 free)"
    );
    assert_eq!(NackReason::from(e), NackReason::WindowFull);
}

#[test]
fn page_way_points_are_named_by_their_index_in_the_mission() {
    let prev = Waypoint {
        vertical: crate::guidance::Vertical::Depth,
        position_ned_m: [100.0, 0.0, 0.0],
        speed_mps: 1.5,
    };
    let w = |p: [f32; 3], v: f32| Waypoint {
        vertical: crate::guidance::Vertical::Depth,
        position_ned_m: p,
        speed_mps: v,
    };
    let e = check_waypoints(Some(&prev), 40, &[w([200.0, 0.0, 0.0], 9.0)], 3.0);
    assert_eq!(
        format!("{}", e.unwrap_err()),
        "waypoints[40].speed_mps = 9 is out of range (0, 3]"
    );
    // A page that starts on the way-point before it: a zero-length leg across the boundary.
    let e = check_waypoints(Some(&prev), 40, &[w([100.0, 0.0, 0.0], 1.0)], 3.0);
    assert_eq!(
        e,
        Err(MissionError::ZeroLengthLeg {
            index: 40,
            position_ned_m: [100.0, 0.0, 0.0]
        })
    );
    let e = check_waypoints(None, 3, &[w([1.0, f32::NAN, 0.0], 1.0)], 3.0);
    assert_eq!(
        format!("{}", e.unwrap_err()),
        "waypoints[3].position_ned_m[1] = NaN is not finite"
    );
}

#[test]
fn first_way_point_speed_belongs_to_no_leg() {
    let mut m = upload(&[[0.0; 3], [100.0, 0.0, 0.0]]);
    m.waypoints[0].speed_mps = 0.0;
    let f = check_upload(&m, 3.0).unwrap();
    // The first leg runs north, 100 m.
    assert!((f.length_m - 100.0).abs() < 1e-4 && f.azimuth_rad.abs() < 1e-6);
}
