//! The firmware's f32 gain synthesis against an f64 recomputation: the autopilot builds its
//! gain table in f32 on its f32 control model (no f64 arithmetic in the image); here the same
//! table is built in f64 on the f64 model, and the f32 gains are checked in f64 on the f64
//! model's own matrices: the placed poles (eqs. (29), (35)), the zero eigenvalue of the sliding
//! surfaces (eqs. (31), (34)), the sliding-mode closed loop (eq. (33)) and the table itself,
//! node by node and interpolated, for the realistic and the paper-form model.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::gains::linalg::char_poly;
use firmware::gains::synthesis::{surge_pitch_system, yaw_system};
use firmware::gains::{GainSchedule, ScheduleBuilder, ScheduledGains, SCHEDULE_SPEEDS_MPS};
use firmware::model::{ControlModel, ControlModelForm, VehicleParams};
use firmware::{AutopilotConfig, DEFAULT_TUNING};
use nalgebra::{SMatrix, SVector};

/// Relative tolerance on every placed pole (the f32 gains in the f64 model).
const POLE_TOL: f64 = 2e-4;
/// Tolerance on the zero-eigenvalue residuals, relative to |A_c|.
const SURFACE_TOL: f64 = 1e-5;
/// Tolerance on each gain array against the f64 table, relative to its norm.
const GAIN_TOL: f64 = 1e-4;

fn paper_form() -> VehicleParams {
    let mut p = common::hugin();
    p.control_model = ControlModelForm::PaperForm;
    p
}

/// The autopilot's table (f32 synthesis on the f32 model) and the f64 recomputation, both
/// with the default tuning and configuration.
fn tables(p: &VehicleParams) -> (GainSchedule, GainSchedule) {
    let cfg = AutopilotConfig::default();
    let t = firmware::wire::tuning(&DEFAULT_TUNING);
    let m32 = ControlModel::<f32>::new(p).unwrap();
    let m64 = ControlModel::<f64>::new(p).unwrap();
    let t32 = ScheduleBuilder::new(t.synthesis(cfg.thrust_weight), cfg.pole_reference_speed_mps)
        .finish(&m32)
        .unwrap();
    let t64 = ScheduleBuilder::new(
        t.synthesis(cfg.thrust_weight),
        f64::from(cfg.pole_reference_speed_mps),
    )
    .finish(&m64)
    .unwrap();
    (t32, t64)
}

/// The requested poles at node speed `u` (scaled below the pole reference speed, unscaled in
/// the paper's form), in f64.
fn requested(p: &VehicleParams, u: f64) -> ([f64; 4], [f64; 2]) {
    let cfg = AutopilotConfig::default();
    let s = match p.control_model {
        ControlModelForm::PaperForm => 1.0,
        ControlModelForm::Realistic => (u / f64::from(cfg.pole_reference_speed_mps)).min(1.0),
    };
    let t = DEFAULT_TUNING;
    (
        t.surge_pitch_poles.map(|x| f64::from(x) * s),
        t.yaw_poles.map(|x| f64::from(x) * s),
    )
}

/// Real roots of a monic polynomial `s^N + c[N-1] s^(N-1) + ... + c[0]` whose roots are real
/// and distinct, by bisection between sign changes on a fine grid over [lo, 0] (independent of
/// the synthesis' Faddeev-LeVerrier check, which only compares coefficients).
fn real_roots<const N: usize>(c: &[f64; N], lo: f64) -> Vec<f64> {
    let eval = |s: f64| c.iter().rev().fold(1.0, |acc, &ck| acc * s + ck);
    let steps = 200_000;
    let mut out = Vec::new();
    let mut a = lo;
    for i in 1..=steps {
        let b = lo * (1.0 - f64::from(i) / f64::from(steps));
        if eval(a) == 0.0 {
            out.push(a);
        } else if eval(a) * eval(b) < 0.0 {
            let (mut x0, mut x1) = (a, b);
            for _ in 0..200 {
                let m = 0.5 * (x0 + x1);
                if eval(x0) * eval(m) <= 0.0 {
                    x1 = m;
                } else {
                    x0 = m;
                }
            }
            out.push(0.5 * (x0 + x1));
        }
        a = b;
    }
    out
}

fn assert_poles(c_got: &[f64], want: &[f64], what: &str) {
    assert_eq!(
        c_got.len(),
        want.len(),
        "{what}: roots {c_got:?}, want {want:?}"
    );
    let mut got = c_got.to_vec();
    let mut want = want.to_vec();
    got.sort_by(f64::total_cmp);
    want.sort_by(f64::total_cmp);
    for (g, w) in got.iter().zip(&want) {
        let err = (g - w).abs() / w.abs();
        assert!(
            err <= POLE_TOL,
            "{what}: pole {w} placed at {g} (rel {err:e})"
        );
    }
}

fn g64(g: &ScheduledGains) -> [Vec<f64>; 7] {
    [
        g.k1.iter().map(|&x| f64::from(x)).collect(),
        g.h1.iter().map(|&x| f64::from(x)).collect(),
        g.h1_a1c.iter().map(|&x| f64::from(x)).collect(),
        g.g1.iter().map(|&x| f64::from(x)).collect(),
        g.k2.iter().map(|&x| f64::from(x)).collect(),
        g.h2.iter().map(|&x| f64::from(x)).collect(),
        vec![f64::from(g.g2)],
    ]
}

/// Each gain array of `a` within [`GAIN_TOL`] of `b`'s, relative to `b`'s norm.
fn assert_gains_close(a: &ScheduledGains, b: &ScheduledGains, what: &str) {
    const NAMES: [&str; 7] = ["k1", "h1", "h1_a1c", "g1", "k2", "h2", "g2"];
    for ((x, y), name) in g64(a).iter().zip(g64(b).iter()).zip(NAMES) {
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        let diff = x
            .iter()
            .zip(y)
            .map(|(p, q)| (p - q).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            diff <= GAIN_TOL * norm,
            "{what} {name}: f32 {x:?} vs f64 {y:?} (rel {:e})",
            diff / norm
        );
    }
}

/// At every node, the f32 gains in the f64 model: the poles as requested, h1 and h2 the zero
/// eigenvectors (h1 without the speed integral: `h1^T A1c` zero but in the u column), the
/// stored `h1^T A1c` the model's, `-k_sigma1` an eigenvalue of the sliding-mode loop with left
/// eigenvector h1, `h2^T b2 g2 = 1`.
fn check_nodes(p: &VehicleParams) {
    let (t32, _) = tables(p);
    let m64 = ControlModel::<f64>::new(p).unwrap();
    let ks = f64::from(DEFAULT_TUNING.k_sigma_pitch);
    for &u in &SCHEDULE_SPEEDS_MPS {
        let g = t32.at(u);
        let u = f64::from(u);
        let (sp, yaw) = requested(p, u);
        let what = format!("{:?} at {u} m/s", p.control_model);
        let (a1, b1) = surge_pitch_system(&m64, u);
        let mut kbar = SMatrix::<f64, 2, 5>::zeros();
        kbar.fixed_view_mut::<2, 4>(0, 0)
            .copy_from(&g.k1.map(f64::from));
        let a1c = a1 - b1 * kbar;
        let a11c = a1c.fixed_view::<4, 4>(0, 0).into_owned();
        assert_poles(&real_roots(&char_poly(&a11c), -20.0), &sp, &what);
        let h1 = g.h1.map(f64::from);
        assert_eq!(h1[0], 0.0, "{what}");
        assert!((h1.norm() - 1.0).abs() < 1e-6, "{what}: |h1| {}", h1.norm());
        let res1 = a1c.transpose() * h1;
        let tol = SURFACE_TOL * a1c.norm();
        for (i, r) in res1.iter().enumerate() {
            assert!(i == 1 || r.abs() <= tol, "{what}: h1^T A1c {res1}");
        }
        let stored = g.h1_a1c.map(f64::from);
        assert!((stored - res1).norm() <= tol, "{what}: {stored} vs {res1}");
        let acl = a1c - b1 * g.g1.map(f64::from) * (stored.transpose() + h1.transpose() * ks);
        assert!(
            (acl.transpose() * h1 + h1 * ks).norm() <= tol,
            "{what}: sliding-mode loop"
        );

        let (a2, b2) = yaw_system(&m64, u);
        let kbar2 = SVector::<f64, 3>::new(f64::from(g.k2[0]), f64::from(g.k2[1]), 0.0);
        let a2c = a2 - b2 * kbar2.transpose();
        let a22c = a2c.fixed_view::<2, 2>(0, 0).into_owned();
        assert_poles(&real_roots(&char_poly(&a22c), -20.0), &yaw, &what);
        let h2 = g.h2.map(f64::from);
        assert!(
            (a2c.transpose() * h2).norm() <= SURFACE_TOL * a2c.norm(),
            "{what}: A2c^T h2 {}",
            a2c.transpose() * h2
        );
        let reach = h2.dot(&b2) * f64::from(g.g2);
        assert!((reach - 1.0).abs() < 1e-5, "{what}: h2^T b2 g2 = {reach}");
    }
}

#[test]
fn f32_gains_place_the_poles_and_zero_eigenvalues_in_the_f64_model() {
    check_nodes(&common::hugin());
    check_nodes(&paper_form());
}

#[test]
fn f32_table_matches_the_f64_table_at_nodes_and_between() {
    for p in [common::hugin(), paper_form()] {
        let (t32, t64) = tables(&p);
        // Every node, the midpoints, and beyond both ends (clamped).
        let mut speeds: Vec<f32> = SCHEDULE_SPEEDS_MPS.to_vec();
        speeds.extend(SCHEDULE_SPEEDS_MPS.windows(2).map(|w| 0.5 * (w[0] + w[1])));
        speeds.extend([0.1, 1.25, 2.058, 3.5]);
        for u in speeds {
            let what = format!("{:?} at {u} m/s", p.control_model);
            assert_gains_close(&t32.at(u), &t64.at(u), &what);
        }
    }
}

#[test]
fn the_tolerances_can_fail() {
    // A gain set off by 2 * GAIN_TOL fails the table check; the bisection finds a known root
    // set exactly enough to fail POLE_TOL when a pole moves by twice it.
    let (t32, _) = tables(&common::hugin());
    let g = t32.at(1.5);
    let mut off = g;
    off.k1 *= 1.0 + 2.0 * GAIN_TOL as f32;
    assert!(std::panic::catch_unwind(|| assert_gains_close(&off, &g, "off")).is_err());
    // (s + 0.3)(s + 0.6) = s^2 + 0.9 s + 0.18
    let roots = real_roots(&[0.18, 0.9], -20.0);
    assert_poles(&roots, &[-0.3, -0.6], "exact");
    let moved = [-0.3 * (1.0 + 2.0 * POLE_TOL), -0.6];
    assert!(std::panic::catch_unwind(|| assert_poles(&roots, &moved, "moved")).is_err());
}
