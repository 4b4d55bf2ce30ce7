//! Kinematics J(eta) (Fossen (2011) eqs. (2.18), (2.28), (2.40)) against an independent
//! rotation built from elementary axis rotations, by finite differences.

use host_sim::plant::kinematics::{eta_dot, j_matrix, rotation_body_to_ned, wrap_angle, EulerTrig};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Body -> NED as Rz(psi) Ry(theta) Rx(phi) from nalgebra's axis-angle rotations (not from
/// the code under test).
fn reference_rotation(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), psi);
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), theta);
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), phi);
    (rz * ry * rx).into_inner()
}

#[test]
fn rotation_matches_elementary_axis_rotations() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..1000 {
        let (phi, theta, psi) = (
            rng.random_range(-3.1..3.1),
            rng.random_range(-1.5..1.5),
            rng.random_range(-6.0..6.0),
        );
        let r = rotation_body_to_ned(phi, theta, psi);
        assert!((r - reference_rotation(phi, theta, psi)).abs().max() < 1e-14);
        assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-14);
    }
}

#[test]
fn j_maps_body_velocity_to_the_finite_difference_rate_of_the_pose() {
    // Position: p_dot = R v. Attitude: the Euler-angle rates T(Theta) omega must make the
    // reference rotation evolve as R_dot = R S(omega), i.e. R^T R_dot = S(omega).
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let h = 1e-6;
    for _ in 0..500 {
        let eta = Vector6::new(
            rng.random_range(-100.0..100.0),
            rng.random_range(-100.0..100.0),
            rng.random_range(0.0..100.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.3..1.3),
            rng.random_range(-3.1..3.1),
        );
        let nu =
            Vector6::from_fn(|i, _| rng.random_range(-1.0..1.0) * if i < 3 { 2.0 } else { 0.5 });
        let jd = j_matrix(&eta) * nu;
        let trig = EulerTrig::from_eta(&eta);
        assert!((eta_dot(&trig, &nu) - jd).norm() < 1e-12);
        let att = |e: &Vector6<f64>| reference_rotation(e[3], e[4], e[5]);
        // Position rate: the NED displacement of the body origin for body velocity v.
        let v = Vector3::new(nu[0], nu[1], nu[2]);
        assert!((att(&eta) * v - jd.fixed_rows::<3>(0)).norm() < 1e-12);
        // Attitude rate by central differences of the reference rotation along eta_dot.
        let r_plus = att(&(eta + jd * h));
        let r_minus = att(&(eta - jd * h));
        let r_dot = (r_plus - r_minus) / (2.0 * h);
        let s = att(&eta).transpose() * r_dot;
        let omega_fd = Vector3::new(s[(2, 1)], s[(0, 2)], s[(1, 0)]);
        let omega = Vector3::new(nu[3], nu[4], nu[5]);
        assert!(
            (omega_fd - omega).norm() < 1e-7,
            "{omega_fd:?} vs {omega:?}"
        );
        // And S is skew (a rotation's derivative).
        assert!((s + s.transpose()).abs().max() < 1e-7);
    }
}

#[test]
fn wrap_angle_lands_in_the_half_open_interval() {
    use std::f64::consts::PI;
    for (a, w) in [
        (0.0, 0.0),
        (PI, PI),
        (-PI, PI),
        (3.0 * PI, PI),
        (7.0, 7.0 - 2.0 * PI),
        (-7.0, -7.0 + 2.0 * PI),
    ] {
        assert!(
            (wrap_angle(a) - w).abs() < 1e-12,
            "{a} -> {}",
            wrap_angle(a)
        );
    }
}
