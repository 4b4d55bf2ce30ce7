//! The exact heave/pitch trim (`ControlModel::pitch_trim_exact`, closed form with the quadratic
//! heave damping) against an independent computation: the heave and pitch force rows of the
//! full model (`M * acceleration`, the defining formula of eq. (25)) vanish at the trim, the
//! slope matches a central finite difference, the inverse (`trim_sin_for_deflection`)
//! returns the pitch whose trim needs exactly that deflection, and without `Z_w|w|` the trim
//! is the linear one of `pitch_trim` times `sin(theta)`. Both model forms.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::model::{ControlModel, ControlModelForm, Vec5, VehicleParams};
use nalgebra::SVector;

fn forms() -> [VehicleParams; 2] {
    let mut paper = common::hugin();
    paper.control_model = ControlModelForm::PaperForm;
    [common::hugin(), paper]
}

/// Heave and pitch force (N, N m) of the model at `(u, 0, w, 0, 0)`, pitch `theta`, dive
/// rudder `delta`, no thrust.
fn heave_pitch_force(m: &ControlModel<f64>, u: f64, w: f64, theta: f64, delta: f64) -> [f64; 2] {
    let nu = Vec5::new(u, 0.0, w, 0.0, 0.0);
    let tau = SVector::<f64, 3>::new(0.0, delta, 0.0);
    let f = m.mass_matrix() * m.acceleration(&nu, theta, &tau);
    [f[2], f[3]]
}

#[test]
fn exact_trim_zeroes_the_heave_and_pitch_forces() {
    for vp in forms() {
        let m = ControlModel::<f64>::new(&vp).unwrap();
        let zg_w = f64::from(vp.mass.z_g_m) * f64::from(vp.mass.weight_n);
        for u in [0.8, 1.25, 1.75, 2.5] {
            for s in [-0.5, -0.2, 0.0, 0.1, 0.3, 0.5] {
                let theta = f64::asin(s);
                let t = m.pitch_trim_exact(u, s);
                let [fz, fm] = heave_pitch_force(&m, u, t.w, theta, t.delta);
                assert!(
                    fz.abs() < 1e-9 * zg_w && fm.abs() < 1e-9 * zg_w,
                    "{fz} {fm}"
                );
                // The slope against a central difference of the closed form (1e-4: the
                // second derivative jumps at w = 0, where the difference straddles it).
                let h = 1e-6;
                let fd =
                    (m.pitch_trim_exact(u, s + h).w - m.pitch_trim_exact(u, s - h).w) / (2.0 * h);
                assert!(
                    (fd - t.dw_dsin).abs() < 1e-4 * fd.abs().max(1e-3),
                    "{fd} {}",
                    t.dw_dsin
                );
                // Odd in sin(theta).
                let neg = m.pitch_trim_exact(u, -s);
                assert!((neg.w + t.w).abs() < 1e-15 && (neg.delta + t.delta).abs() < 1e-15);
            }
        }
    }
}

#[test]
fn the_inverse_gives_the_pitch_a_deflection_holds() {
    for vp in forms() {
        let m = ControlModel::<f64>::new(&vp).unwrap();
        for u in [0.8, 1.25, 1.75, 2.5] {
            for d in [0.05, 0.2, 0.349] {
                let s = m.trim_sin_for_deflection(u, d);
                assert!(s > 0.0 && s <= 1.0);
                if s < 1.0 {
                    let t = m.pitch_trim_exact(u, s);
                    assert!(
                        (t.delta.abs() - d).abs() < 1e-9,
                        "u {u}: {} vs {d}",
                        t.delta
                    );
                }
            }
        }
    }
}

#[test]
fn without_quadratic_heave_damping_the_trim_is_the_linear_one() {
    for mut vp in forms() {
        vp.damping.z_ww = 0.0;
        let m = ControlModel::<f64>::new(&vp).unwrap();
        for u in [0.8, 1.25, 2.5] {
            let (w1, d1) = m.pitch_trim(u);
            for s in [-0.4, 0.25] {
                let t = m.pitch_trim_exact(u, s);
                assert!((t.w - w1 * s).abs() < 1e-12 && (t.delta - d1 * s).abs() < 1e-12);
                assert!((t.dw_dsin - w1).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn the_quadratic_term_matters_on_the_shipped_vehicle() {
    // The linear trim overstates the pitch the fins hold (the reason for the exact form).
    let m = ControlModel::<f64>::new(&common::hugin()).unwrap();
    let (_, d1) = m.pitch_trim(1.25);
    let linear = f64::asin((0.349 / d1.abs()).min(1.0));
    let exact = f64::asin(m.trim_sin_for_deflection(1.25, 0.349));
    println!("pitch held by 20 deg of fin at 1.25 m/s: linear {linear:.4}, exact {exact:.4} rad");
    assert!(exact < 0.9 * linear);
}
