//! Gain synthesis against independent computations: characteristic polynomials of the closed
//! loops (Faddeev-LeVerrier, independent of the placement method), the zero-eigenvalue
//! property of h, and the sliding dynamics' eigenvalues.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::gains::linalg::char_poly;
use firmware::gains::synthesis::{surge_pitch_system, synthesize, yaw_system, SynthesisTuning};
use firmware::gains::{GainSchedule, SynthesisError};
use firmware::model::ControlModel;
use nalgebra::{SMatrix, SVector};

const POLES: [f64; 4] = [-0.3, -0.35, -0.6, -0.7];
const YAW: [f64; 2] = [-0.6, -0.7];

fn tuning() -> SynthesisTuning<f64> {
    SynthesisTuning {
        surge_pitch_poles: POLES,
        yaw_poles: YAW,
        thrust_weight: 1.0,
        k_sigma_pitch: 0.5,
    }
}

/// Roots of a monic polynomial by Durand-Kerner in complex f64 (independent of nalgebra).
fn roots<const N: usize>(c: &[f64; N]) -> Vec<(f64, f64)> {
    let eval = |z: (f64, f64)| {
        let mut acc = (1.0, 0.0);
        for k in (0..N).rev() {
            acc = (acc.0 * z.0 - acc.1 * z.1 + c[k], acc.0 * z.1 + acc.1 * z.0);
        }
        acc
    };
    let mut z: Vec<(f64, f64)> = (0..N)
        .map(|k| {
            let a = 0.4 + 0.9 * k as f64;
            (a.cos() * 0.9, a.sin() * 0.9)
        })
        .collect();
    for _ in 0..2000 {
        for i in 0..N {
            let num = eval(z[i]);
            let mut den = (1.0, 0.0);
            for j in 0..N {
                if i != j {
                    let d = (z[i].0 - z[j].0, z[i].1 - z[j].1);
                    den = (den.0 * d.0 - den.1 * d.1, den.0 * d.1 + den.1 * d.0);
                }
            }
            let m = den.0 * den.0 + den.1 * den.1;
            let q = (
                (num.0 * den.0 + num.1 * den.1) / m,
                (num.1 * den.0 - num.0 * den.1) / m,
            );
            z[i] = (z[i].0 - q.0, z[i].1 - q.1);
        }
    }
    z
}

fn assert_roots_equal(got: Vec<(f64, f64)>, want: &[f64], rel: f64) {
    for w in want {
        let best = got
            .iter()
            .map(|z| ((z.0 - w).powi(2) + z.1.powi(2)).sqrt())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best <= rel * w.abs(),
            "pole {w}: nearest root off by {best}; roots {got:?}"
        );
    }
}

#[test]
fn f64_closed_loop_eigenvalues_equal_requested_poles_and_h_is_a_zero_eigenvector() {
    let model = ControlModel::<f64>::new(&common::hugin()).unwrap();
    for &u in &[0.5, 1.0, 1.25, 2.058, 3.0] {
        let g = synthesize(&model, u, &tuning()).unwrap();
        let (a1, b1) = surge_pitch_system(&model, u);
        let mut kbar = SMatrix::<f64, 2, 5>::zeros();
        kbar.fixed_view_mut::<2, 4>(0, 0).copy_from(&g.k1);
        let a1c = a1 - b1 * kbar;
        let a11c = a1c.fixed_view::<4, 4>(0, 0).into_owned();
        assert_roots_equal(roots(&char_poly(&a11c)), &POLES, 1e-6);
        // h1 is the zero-eigenvector of A1c^T with its speed-integral component removed,
        // so h1^T A1c = -(h0/n) * (row 0 of A1c) = c * e_u: zero except in the u column.
        assert_eq!(g.h1[0], 0.0);
        assert!((g.h1.norm() - 1.0).abs() < 1e-12);
        assert!((g.h1_a1c - a1c.transpose() * g.h1).norm() < 1e-9);
        let tol = 1e-9 * (1.0 + a1c.norm());
        for (i, r) in g.h1_a1c.iter().enumerate() {
            assert!(i == 1 || r.abs() < tol, "u={u}: residual {}", g.h1_a1c);
        }
        // The sliding-mode closed loop A1c - B1 g1 (h1^T A1c + k h1^T) has -k as an eigenvalue
        // (h1 is its left eigenvector: sigma1_dot = -k sigma1) and is Hurwitz.
        let k = 0.5;
        let acl = a1c - b1 * g.g1 * (g.h1_a1c.transpose() + g.h1.transpose() * k);
        let r = roots(&char_poly(&acl));
        assert_roots_equal(r.clone(), &[-k], 1e-6);
        assert!(r.iter().all(|z| z.0 < 0.0), "{r:?}");
        assert!((acl.transpose() * g.h1 + g.h1 * k).norm() < 1e-9);

        let (a2, b2) = yaw_system(&model, u);
        let kbar2 = SVector::<f64, 3>::new(g.k2[0], g.k2[1], 0.0);
        let a2c = a2 - b2 * kbar2.transpose();
        let a22c = a2c.fixed_view::<2, 2>(0, 0).into_owned();
        assert_roots_equal(roots(&char_poly(&a22c)), &YAW, 1e-6);
        assert!((a2c.transpose() * g.h2).norm() < 1e-9);
        assert!((g.h2.dot(&b2) * g.g2 - 1.0).abs() < 1e-12);
    }
}

#[test]
fn f32_synthesis_matches_poles_to_1e_3() {
    let model = ControlModel::<f32>::new(&common::hugin()).unwrap();
    let t = SynthesisTuning {
        surge_pitch_poles: POLES.map(|p| p as f32),
        yaw_poles: YAW.map(|p| p as f32),
        thrust_weight: 1.0f32,
        k_sigma_pitch: 0.5f32,
    };
    for &u in &[0.5f32, 1.25, 2.058] {
        let g = synthesize(&model, u, &t).unwrap();
        let (a1, b1) = surge_pitch_system(&model, u);
        let mut kbar = SMatrix::<f32, 2, 5>::zeros();
        kbar.fixed_view_mut::<2, 4>(0, 0).copy_from(&g.k1);
        let a11c = (a1 - b1 * kbar)
            .fixed_view::<4, 4>(0, 0)
            .into_owned()
            .map(f64::from);
        assert_roots_equal(roots(&char_poly(&a11c)), &POLES, 1e-3);
        let (a2, b2) = yaw_system(&model, u);
        let a22c = (a2 - b2 * SVector::<f32, 3>::new(g.k2[0], g.k2[1], 0.0).transpose())
            .fixed_view::<2, 2>(0, 0)
            .into_owned()
            .map(f64::from);
        assert_roots_equal(roots(&char_poly(&a22c)), &YAW, 1e-3);
    }
}

#[test]
fn weighted_pseudo_inverse_keeps_the_pitch_surface_off_the_thruster() {
    let model = ControlModel::<f64>::new(&common::hugin()).unwrap();
    let mut t = tuning();
    t.thrust_weight = 0.0;
    let g = synthesize(&model, 1.5, &t).unwrap();
    let (_, b1) = surge_pitch_system(&model, 1.5);
    assert_eq!(g.g1[0], 0.0);
    // Still a right inverse of h1^T B1: h1^T B1 g1 = 1.
    assert!(((b1.transpose() * g.h1).dot(&g.g1) - 1.0).abs() < 1e-12);
    let paper = synthesize(&model, 1.5, &tuning()).unwrap();
    assert!(
        paper.g1[0].abs() > 0.0,
        "the paper's form does put the surface on the thruster"
    );
}

#[test]
fn bad_tunings_are_typed_errors() {
    let model = ControlModel::<f64>::new(&common::hugin()).unwrap();
    let mut t = tuning();
    t.surge_pitch_poles[2] = 0.1;
    assert_eq!(
        synthesize(&model, 1.5, &t),
        Err(SynthesisError::UnstablePole("surge_pitch_poles"))
    );
    let mut t = tuning();
    t.yaw_poles = [-0.5, -0.5];
    assert_eq!(
        synthesize(&model, 1.5, &t),
        Err(SynthesisError::RepeatedPole("yaw_poles"))
    );
    let mut t = tuning();
    t.thrust_weight = 2.0;
    assert_eq!(
        synthesize(&model, 1.5, &t),
        Err(SynthesisError::ThrustWeightOutOfRange)
    );
    // No fins, no control of sway/yaw: uncontrollable.
    let mut p = common::hugin();
    p.actuation.fin_lift_per_u2 = 0.0;
    let m0 = ControlModel::<f64>::new(&p).unwrap();
    assert!(synthesize(&m0, 1.5, &tuning()).is_err());
}

#[test]
fn schedule_interpolates_between_nodes_and_matches_them() {
    let model = ControlModel::<f64>::new(&common::hugin()).unwrap();
    let s = GainSchedule::synthesize(&model, &tuning(), |_| 1.0).unwrap();
    let direct = synthesize(&model, 1.5, &tuning()).unwrap();
    let at = s.at(1.5);
    assert!((at.k1.map(f64::from) - direct.k1).norm() < 1e-3 * direct.k1.norm());
    // Between nodes the residual of A_c^T h is small relative to |A|.
    let g = s.at(1.25);
    let m32 = ControlModel::<f32>::new(&common::hugin()).unwrap();
    let (a1, b1) = surge_pitch_system(&m32, 1.25);
    let mut kbar = SMatrix::<f32, 2, 5>::zeros();
    kbar.fixed_view_mut::<2, 4>(0, 0).copy_from(&g.k1);
    let a1c = a1 - b1 * kbar;
    let residual = (a1c.transpose() * g.h1).norm() / a1c.norm();
    assert!(residual < 0.05, "relative residual {residual}");
    assert!(s.at(f32::NAN).k1.iter().all(|x| x.is_finite()));
}
