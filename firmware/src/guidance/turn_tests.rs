//! Tests of the fillet geometry against independent f64 constructions.
use super::*;
use crate::guidance::LegFrame;

type P = [f64; 3];

fn f32p(p: P) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

fn unit2(a: P, b: P) -> [f64; 2] {
    let (n, e) = (b[0] - a[0], b[1] - a[1]);
    let h = n.hypot(e);
    [n / h, e / h]
}

/// f64 construction from the bisector: the centre lies on the bisector of the corner's
/// interior angle `pi - |chi|`, at `R / sin((pi - |chi|) / 2) = R / cos(|chi| / 2)` from p1;
/// W and X are its feet on the two legs.
fn construct(p0: P, p1: P, p2: P, r: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let (a, b) = (unit2(p0, p1), unit2(p1, p2));
    let chi = (a[0] * b[0] + a[1] * b[1]).clamp(-1.0, 1.0).acos();
    let bis = [b[0] - a[0], b[1] - a[1]];
    let bl = bis[0].hypot(bis[1]);
    let d = r / ((core::f64::consts::PI - chi) / 2.0).sin();
    let c = [p1[0] + d * bis[0] / bl, p1[1] + d * bis[1] / bl];
    let foot = |dir: [f64; 2]| {
        let t = (c[0] - p1[0]) * dir[0] + (c[1] - p1[1]) * dir[1];
        [p1[0] + t * dir[0], p1[1] + t * dir[1]]
    };
    (c, foot(a), foot(b))
}

fn close2(a: [f32; 2], b: [f64; 2], tol: f64) -> bool {
    (f64::from(a[0]) - b[0]).abs() < tol && (f64::from(a[1]) - b[1]).abs() < tol
}

const CORNERS: [(P, P, P); 4] = [
    ([0.0, 0.0, 100.0], [300.0, 0.0, 100.0], [300.0, 300.0, 70.0]),
    (
        [300.0, 0.0, 100.0],
        [300.0, 300.0, 70.0],
        [600.0, 300.0, 70.0],
    ),
    (
        [10.0, -20.0, 50.0],
        [-80.0, 130.0, 60.0],
        [-300.0, 90.0, 40.0],
    ),
    ([0.0, 0.0, 0.0], [200.0, 0.0, 0.0], [150.0, 200.0, 0.0]),
];

#[test]
fn tangent_points_and_centre_match_the_bisector_construction() {
    for (p0, p1, p2) in CORNERS {
        let t = Turn::new(f32p(p0), f32p(p1), f32p(p2), 20.0).unwrap();
        assert!((t.radius_m - 20.0).abs() < 1e-4);
        let (c, w, x) = construct(p0, p1, p2, 20.0);
        assert!(close2(t.center_ne_m, c, 2e-3), "{:?} {c:?}", t.center_ne_m);
        let tw = [t.wheel_over_ned_m[0], t.wheel_over_ned_m[1]];
        let tx = [t.exit_ned_m[0], t.exit_ned_m[1]];
        assert!(close2(tw, w, 2e-3) && close2(tx, x, 2e-3));
        // W and X lie on the arc: zero cross-track error there.
        for q in [t.wheel_over_ned_m, t.exit_ned_m] {
            let e = t.errors(&q, &[0.0; 3], 0.0);
            assert!(e.errors.cross_m.abs() < 2e-3 && e.errors.vertical_m.abs() < 2e-3);
        }
    }
}

#[test]
fn arc_errors_are_signed_distances_to_the_circle_and_helix() {
    for (p0, p1, p2) in CORNERS {
        let t = Turn::new(f32p(p0), f32p(p1), f32p(p2), 20.0).unwrap();
        let (c, w, _) = construct(p0, p1, p2, 20.0);
        let s = t.change_rad.signum() as f64;
        let a0 = (w[1] - c[1]).atan2(w[0] - c[0]);
        let total = f64::from(t.change_rad.abs());
        let (dw, dx) = (f64::from(t.wheel_over_ned_m[2]), f64::from(t.exit_ned_m[2]));
        let gamma = (dw - dx).atan2(20.0 * total);
        for k in 0..=10 {
            let alpha = total * k as f64 / 10.0;
            let ang = a0 + s * alpha;
            for (off, dd) in [(-3.0, 0.0), (0.0, 2.0), (4.0, -1.5)] {
                // `off` outward from the circle, `dd` below the helix.
                let r = 20.0 + off;
                let depth = dw + (dx - dw) * alpha / total + dd;
                let q = [c[0] + r * ang.cos(), c[1] + r * ang.sin(), depth];
                let e = t.errors(&f32p(q), &[0.0; 3], 0.0);
                // Outside a right turn is left of the path: y = -off; mirrored for left.
                let y = -s * off;
                assert!((f64::from(e.errors.cross_m) - y).abs() < 2e-3, "{e:?}");
                assert!((f64::from(e.errors.vertical_m) - dd * gamma.cos()).abs() < 2e-3);
                assert!((f64::from(e.errors.along_m) - 20.0 * alpha).abs() < 1e-2);
                // The course is the tangent: the direction of increasing arc angle.
                let tang = (s * ang.cos()).atan2(-s * ang.sin());
                let dc = (f64::from(e.course_rad) - tang).rem_euclid(core::f64::consts::TAU);
                assert!(!(1e-4..=core::f64::consts::TAU - 1e-4).contains(&dc));
            }
        }
    }
}

#[test]
fn left_and_right_turns_are_mirror_images() {
    // Mirror east -> west: the course change flips sign, y flips, z and along stay.
    let m = |p: P| [p[0], -p[1], p[2]];
    for (p0, p1, p2) in CORNERS {
        let a = Turn::new(f32p(p0), f32p(p1), f32p(p2), 15.0).unwrap();
        let b = Turn::new(f32p(m(p0)), f32p(m(p1)), f32p(m(p2)), 15.0).unwrap();
        assert!((a.change_rad + b.change_rad).abs() < 1e-5);
        assert!((a.tangent_m - b.tangent_m).abs() < 1e-4);
        let q = [p1[0] - 5.0, p1[1] + 7.0, p1[2] + 3.0];
        let v = [0.8, -0.6, 0.1];
        let ea = a.errors(&f32p(q), &f32p(v), 3.0);
        let eb = b.errors(&f32p(m(q)), &f32p(m(v)), 3.0);
        assert!((ea.errors.cross_m + eb.errors.cross_m).abs() < 1e-3);
        assert!((ea.errors.cross_rate_mps + eb.errors.cross_rate_mps).abs() < 1e-4);
        assert!((ea.errors.vertical_m - eb.errors.vertical_m).abs() < 1e-3);
        assert!((ea.errors.along_m - eb.errors.along_m).abs() < 1e-2);
        assert!((ea.course_rad + eb.course_rad).abs() < 1e-4);
        assert!((ea.course_rate_radps + eb.course_rate_radps).abs() < 1e-5);
    }
}

#[test]
fn small_course_changes_approach_the_straight_leg() {
    let p0 = [0.0, 0.0, 100.0];
    let p1 = [400.0, 0.0, 100.0];
    let leg = LegFrame::new(p0, p1).unwrap();
    for chi in [0.2f32, 0.02, 0.004] {
        let p2 = [400.0 + 300.0 * chi.cos(), 300.0 * chi.sin(), 100.0];
        let t = Turn::new(p0, p1, p2, 20.0).unwrap();
        assert!((t.tangent_m - 20.0 * (0.5 * chi).tan()).abs() < 1e-3);
        // At the wheel-over point, 2 m to the side and moving along: the arc's errors and
        // course approach the leg's as chi -> 0 (first order in chi).
        let w = t.wheel_over_ned_m;
        let q = [w[0], w[1] + 2.0, 101.0];
        let v = [1.5, 0.1, 0.0];
        let (ea, el) = (t.errors(&q, &v, 0.0), leg.errors(&q, &v));
        assert!((ea.errors.cross_m - el.cross_m).abs() < 1e-3 + 0.1 * chi);
        assert!((ea.errors.vertical_m - el.vertical_m).abs() < 1e-4);
        assert!((ea.errors.cross_rate_mps - el.cross_rate_mps).abs() < 0.01 * chi + 1e-4);
        assert!(ea.course_rad.abs() < 0.2 * chi + 1e-4);
    }
    // Collinear legs: no arc at all.
    assert!(Turn::new(p0, p1, [500.0, 0.0, 90.0], 20.0).is_none());
}

#[test]
fn rates_match_finite_differences_of_the_errors_and_the_path_angle() {
    let (p0, p1, p2) = CORNERS[2];
    let t = Turn::new(f32p(p0), f32p(p1), f32p(p2), 25.0).unwrap();
    let c = t.center_ne_m;
    let start = t.wheel_over_ned_m;
    let d0 = [start[0] - c[0], start[1] - c[1]];
    let a0 = d0[1].atan2(d0[0]);
    let s = t.change_rad.signum();
    for (k, v) in [[1.2f32, -0.7, 0.05], [-0.3, 1.4, -0.2], [0.9, 0.9, 0.0]]
        .iter()
        .enumerate()
    {
        let ang = a0 + s * 0.3 * (k + 1) as f32;
        let q = [
            c[0] + 27.0 * ang.cos(),
            c[1] + 27.0 * ang.sin(),
            start[2] + 1.0,
        ];
        let h = 0.05f32;
        let at = |sg: f32| {
            t.errors(
                &[
                    q[0] + sg * h * v[0],
                    q[1] + sg * h * v[1],
                    q[2] + sg * h * v[2],
                ],
                v,
                0.0,
            )
        };
        let (ep, em, e0) = (at(1.0), at(-1.0), at(0.0));
        let fd = |a: f32, b: f32| (a - b) / (2.0 * h);
        let dcourse = wrap_pi(ep.course_rad - em.course_rad) / (2.0 * h);
        assert!(
            (dcourse - e0.course_rate_radps).abs() < 1e-3,
            "{dcourse} {e0:?}"
        );
        let dy = fd(ep.errors.cross_m, em.errors.cross_m);
        assert!((dy - e0.errors.cross_rate_mps).abs() < 5e-3);
        let dz = fd(ep.errors.vertical_m, em.errors.vertical_m);
        assert!((dz - e0.errors.vertical_rate_mps).abs() < 5e-3);
        let ds = fd(ep.errors.along_m, em.errors.along_m);
        assert!((ds - e0.errors.along_rate_mps).abs() < 5e-3);
        // Arc-length rate and course rate: d(course)/dt = (signed curvature) ds/dt.
        let c = t.course_rate_radps(e0.errors.along_rate_mps);
        assert!((c - e0.course_rate_radps).abs() < 1e-5);
    }
}

#[test]
fn a_fillet_that_does_not_fit_shrinks_to_half_the_shorter_leg() {
    // 90 deg corner, legs 300 m in and 30 m out: T = 15 m, so R = 15 m instead of 40 m.
    let t = Turn::new([0.0; 3], [300.0, 0.0, 0.0], [300.0, 30.0, 0.0], 40.0).unwrap();
    assert!((t.tangent_m - 15.0).abs() < 1e-3 && (t.radius_m - 15.0).abs() < 1e-3);
    // A near U-turn on 1-m legs would need a radius under MIN_RADIUS_M: no arc.
    let u = Turn::new([0.0; 3], [1.0, 0.0, 0.0], [0.0, 0.05, 0.0], 20.0);
    assert!(u.is_none());
    // The shorter way: a 270 deg "right" corner is a 90 deg left turn, never a full circle.
    let l = Turn::new([0.0; 3], [100.0, 0.0, 0.0], [100.0, -100.0, 0.0], 20.0).unwrap();
    assert!((l.change_rad + FRAC_PI_2).abs() < 1e-5);
}

#[test]
fn wheel_over_and_exit_lines() {
    let t = Turn::new([0.0; 3], [300.0, 0.0, 0.0], [300.0, 300.0, 0.0], 20.0).unwrap();
    assert!(!t.entered(&[279.0, 3.0, 0.0], 0.0) && t.entered(&[280.5, -3.0, 0.0], 0.0));
    assert!(t.entered(&[275.0, 3.0, 0.0], 5.5));
    assert!(!t.finished(&[295.0, 19.0, 0.0]) && t.finished(&[310.0, 20.5, 0.0]));
}

#[test]
fn radius_law_uses_the_rate_share_of_the_limit() {
    // Flying the arc at U needs U / R = TURN_RATE_SHARE of the limit.
    for (u, lim) in [(1.5f32, 0.12f32), (2.058, 0.12), (0.5, 0.04)] {
        let r = turn_radius_m(u, lim);
        assert!((u / r - TURN_RATE_SHARE * lim).abs() < 1e-6);
    }
    assert_eq!(turn_radius_m(1.5, 0.0), 0.0);
}

#[test]
fn lead_takes_the_tangent_ahead_and_the_lines_outside_the_arc() {
    // Right turn north -> east at (300, 0), R = 20: centre (280, 20), W (280, 0), X (300, 20).
    let t = Turn::new([0.0; 3], [300.0, 0.0, 0.0], [300.0, 300.0, 0.0], 20.0).unwrap();
    let lead = 5.0f32;
    for k in 0..=8 {
        // A point 1 m outside the arc at arc angle a; the course is the tangent at a + lead/R.
        let a = (k as f64) * core::f64::consts::FRAC_PI_2 / 8.0;
        let q = [280.0 + 21.0 * a.sin(), 20.0 - 21.0 * a.cos(), 0.0];
        let e = t.errors(&f32p(q), &[0.0; 3], lead);
        let ahead = (a + f64::from(lead) / 20.0).min(core::f64::consts::FRAC_PI_2);
        assert!((f64::from(e.course_rad) - ahead).abs() < 1e-4, "{a} {e:?}");
        assert!((e.errors.cross_m + 1.0).abs() < 1e-3);
    }
    // Before W (on the incoming line's side) and after X: distances to the tangent lines.
    let before = t.errors(&[270.0, 2.0, 0.0], &[1.0, 0.3, 0.0], lead);
    assert!((before.errors.cross_m - 2.0).abs() < 1e-4 && before.course_rad == 0.0);
    assert!((before.errors.cross_rate_mps - 0.3).abs() < 1e-6);
    // 3 m before W on the line with a 5 m lead: the tangent 2 m into the arc, 2 / 20 rad.
    let before_lead = t.errors(&[277.0, 0.0, 0.0], &[0.0; 3], lead);
    assert!((before_lead.course_rad - 0.1).abs() < 1e-5);
    assert!((before_lead.errors.along_m + 3.0).abs() < 1e-4);
    let after = t.errors(&[298.5, 30.0, 0.0], &[0.2, 1.5, 0.0], lead);
    assert!((after.errors.cross_m - 1.5).abs() < 1e-4);
    assert!((after.course_rad - FRAC_PI_2).abs() < 1e-6 && after.course_rate_radps == 0.0);
}
