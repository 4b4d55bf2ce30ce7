//! Tests of the route (legs and fillets).
use super::*;
use crate::guidance::{MissionStart, Waypoint};

fn route(points: &[[f32; 3]], accept_m: f32) -> Route {
    let up = crate::guidance::test_fixtures::mission_start(points, accept_m);
    let limits = TurnLimits {
        yaw_rate_max_radps: 0.12,
        reference_speed_mps: 1.5,
    };
    Route::new(Mission::new(&up, 3.0).unwrap(), limits)
}

#[test]
fn flies_leg_arc_leg_in_order_with_continuous_errors() {
    let mut r = route(
        &[
            [0.0; 3],
            [300.0, 0.0, 0.0],
            [300.0, 300.0, 0.0],
            [0.0, 300.0, 0.0],
        ],
        10.0,
    );
    let t = *r.turn().unwrap();
    // 1.5 m/s at TURN_RATE_SHARE x 0.12 rad/s; T = R for 90 deg.
    let share = crate::guidance::turn::TURN_RATE_SHARE;
    assert!((t.radius_m - 1.5 / (share * 0.12)).abs() < 1e-3);
    assert!((t.tangent_m - t.radius_m).abs() < 1e-3);
    // Fly the ideal path point by point: leg 0, the arc, leg 1.
    let mut events: heapless::Vec<(RouteEvent, usize), 8> = heapless::Vec::new();
    let mut pts: heapless::Vec<[f32; 3], 512> = heapless::Vec::new();
    let w = t.wheel_over_ned_m[0];
    for k in 0..w as usize {
        pts.push([k as f32, 0.0, 0.0]).unwrap();
    }
    let c = t.center_ne_m;
    for k in 0..=100 {
        let a = core::f32::consts::FRAC_PI_2 * (k as f32 / 100.0 - 1.0);
        let q = [
            c[0] + t.radius_m * a.cos(),
            c[1] + t.radius_m * a.sin(),
            0.0,
        ];
        pts.push(q).unwrap();
    }
    for k in 0..50 {
        pts.push([300.0, t.exit_ned_m[1] + 0.5 + k as f32, 0.0])
            .unwrap();
    }
    for p in &pts {
        let ev = r.update(p, 0.0);
        if ev != RouteEvent::Stay {
            events.push((ev, r.mission().active_leg())).unwrap();
        }
        let e = r.reference(p, &[0.0; 3], 0.0).errors;
        assert!(
            e.cross_m.abs() < 1e-2 && e.vertical_m.abs() < 1e-3,
            "{p:?} {e:?}"
        );
    }
    assert_eq!(
        events.as_slice(),
        [(RouteEvent::TurnStarted, 1), (RouteEvent::TurnEnded, 1)]
    );
    // The next fillet (east to south at (300, 300): 90 deg right) is planned.
    assert!(r.turn().unwrap().change_rad > 0.0);
}

#[test]
fn radius_and_lead_follow_the_speed_scaling_of_the_yaw_loop() {
    let l = TurnLimits::from_config(&crate::config::AutopilotConfig::default());
    // Above the reference speed the rate limit is constant: R ~ U.
    assert!((l.radius_m(3.0) / l.radius_m(1.5) - 2.0).abs() < 1e-5);
    // Below it the limit scales with U (down to 0.2 of it): R constant.
    assert!((l.radius_m(0.75) - l.radius_m(1.5)).abs() < 1e-4);
    assert!(l.radius_m(0.1) < l.radius_m(0.3));
    // Lead: the lag times the speed, at least the reference speed; bounded.
    assert!((l.lead_m(2.0, 4.0) - 8.0).abs() < 1e-6);
    assert!((l.lead_m(0.5, 4.0) - 6.0).abs() < 1e-6);
    assert_eq!(l.lead_m(1.5, f32::NAN), 0.0);
    assert!((l.lead_m(1.5, f32::INFINITY) - MAX_LAG_S * 1.5).abs() < 1e-3);
}

#[test]
fn without_an_arc_the_mission_rules_switch() {
    // Collinear legs: no fillet; the sphere of acceptance switches as without turns.
    let mut r = route(&[[0.0; 3], [100.0, 0.0, 0.0], [200.0, 0.0, 0.0]], 5.0);
    assert!(r.turn().is_none());
    assert_eq!(r.update(&[50.0, 0.0, 0.0], 4.0), RouteEvent::Stay);
    assert_eq!(r.update(&[96.0, 0.0, 0.0], 4.0), RouteEvent::Switched);
    assert_eq!(r.update(&[200.0, 0.0, 0.0], 4.0), RouteEvent::Complete);
}

#[test]
fn back_to_back_fillets_keep_the_lead_course_continuous() {
    // Lawnmower ends 50 m apart at 2.058 m/s: R = 28.6 m does not fit, both arcs shrink to
    // 25 m and meet with no straight between; the lead (14 m) spans the joint.
    let pts = [
        [0.0, 0.0, 0.0],
        [300.0, 0.0, 0.0],
        [300.0, 50.0, 0.0],
        [0.0, 50.0, 0.0],
    ];
    let mut w = heapless::Vec::new();
    for p in &pts {
        w.push(Waypoint {
            vertical: crate::guidance::Vertical::Depth,
            position_ned_m: *p,
            speed_mps: 2.058,
        })
        .unwrap();
    }
    let up = MissionStart {
        lookahead_horizontal_m: 20.0,
        lookahead_vertical_m: 20.0,
        acceptance_radius_m: 5.0,
        total_waypoints: w.len() as u32,
        waypoints: w,
    };
    let limits = TurnLimits {
        yaw_rate_max_radps: 0.12,
        reference_speed_mps: 1.5,
    };
    let mut r = Route::new(Mission::new(&up, 3.0).unwrap(), limits);
    let t1 = *r.turn().unwrap();
    let t2 = Turn::new(pts[1], pts[2], pts[3], limits.radius_m(2.058)).unwrap();
    assert!((t1.radius_m - 25.0).abs() < 1e-3 && (t2.radius_m - 25.0).abs() < 1e-3);
    // The ideal path: north to W1, arc 1, arc 2, south; 0.25 m steps.
    let mut path: heapless::Vec<[f32; 3], 2048> = heapless::Vec::new();
    let mut n = 0.0f32;
    while n < t1.wheel_over_ned_m[0] {
        path.push([n, 0.0, 0.0]).unwrap();
        n += 0.25;
    }
    for t in [&t1, &t2] {
        let c = t.center_ne_m;
        let w = t.wheel_over_ned_m;
        let a0 = (w[1] - c[1]).atan2(w[0] - c[0]);
        let steps = (t.arc_length_m() / 0.25) as usize;
        for k in 0..steps {
            let a = a0 + t.change_rad * k as f32 / steps as f32;
            path.push([c[0] + 25.0 * a.cos(), c[1] + 25.0 * a.sin(), 0.0])
                .unwrap();
        }
    }
    for k in 0..200 {
        path.push([t2.exit_ned_m[0] - k as f32 * 0.25, 50.0, 0.0])
            .unwrap();
    }
    let lag_s = 7.1;
    let mut events: heapless::Vec<(RouteEvent, usize), 8> = heapless::Vec::new();
    let mut last: Option<f32> = None;
    for p in &path {
        let ev = r.update(p, lag_s);
        if ev != RouteEvent::Stay {
            events.push((ev, r.mission().active_leg())).unwrap();
        }
        let refr = r.reference(p, &[0.0; 3], lag_s);
        assert!(refr.errors.cross_m.abs() < 0.05, "{p:?} {refr:?}");
        if let Some(c) = last {
            // 0.25 m along a 25 m arc turns the tangent by 0.01 rad.
            let d = crate::math::wrap_pi(refr.course_rad - c).abs();
            assert!(d < 0.012, "course jump {d} rad at {p:?} after {events:?}");
        }
        last = Some(refr.course_rad);
    }
    // The second arc starts in the step the first one ends (reported as its start).
    use RouteEvent::{TurnEnded, TurnStarted};
    assert_eq!(
        events.as_slice(),
        [(TurnStarted, 1), (TurnStarted, 2), (TurnEnded, 2)]
    );
}
