//! Tests of the mission (leg switching, paging).
use super::*;

fn upload(points: &[[f32; 3]]) -> MissionStart {
    crate::guidance::test_fixtures::mission_start(points, 5.0)
}

fn page(first_index: u32, points: &[[f32; 3]]) -> WaypointPage {
    let mut w = heapless::Vec::new();
    for p in points {
        w.push(Waypoint {
            vertical: crate::guidance::Vertical::Depth,
            position_ned_m: *p,
            speed_mps: 1.5,
        })
        .unwrap();
    }
    WaypointPage {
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
    let mut m = Mission::new(&up, 3.0).unwrap();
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
    let mut m = Mission::new(&up, 3.0).unwrap();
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
    let mut m = Mission::new(&up, 3.0).unwrap();
    let pts: heapless::Vec<[f32; 3], 16> = (2..16).map(zigzag).collect();
    up.total_waypoints = 15;
    let mut short = Mission::new(&up, 3.0).unwrap();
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
    let mut m = Mission::new(&up, 3.0).unwrap();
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
    assert!(Mission::new(&ok, 3.0).is_ok());
    let mut zero = upload(&[[0.0; 3], [0.0; 3]]);
    assert_eq!(
        Mission::new(&zero, 3.0),
        Err(MissionError::ZeroLengthLeg {
            index: 1,
            position_ned_m: [0.0; 3]
        })
    );
    zero.waypoints[1].position_ned_m[0] = f32::NAN;
    assert!(matches!(
        Mission::new(&zero, 3.0),
        Err(MissionError::NonFinite {
            field: MissionField::Position { index: 1, axis: 0 },
            value,
        }) if value.is_nan()
    ));
    let one = upload(&[[0.0; 3]]);
    assert_eq!(
        Mission::new(&one, 3.0),
        Err(MissionError::WaypointCount { count: 1, min: 2 })
    );
    let mut bad = ok.clone();
    bad.lookahead_horizontal_m = 0.0;
    assert_eq!(
        Mission::new(&bad, 3.0),
        Err(MissionError::BadGeometry {
            field: MissionField::LookaheadHorizontal,
            value: 0.0
        })
    );
    let mut fast = ok;
    fast.waypoints[1].speed_mps = 9.0;
    assert_eq!(
        Mission::new(&fast, 3.0),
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
    let mut m = Mission::new(&up, 3.0).unwrap();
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
