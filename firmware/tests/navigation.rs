//! Body/NED rotation and the current estimate (`firmware::navigation`), against independent
//! computations: the rotation as a product of the three elementary rotations in f64, and the
//! filter against its closed-form step response.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use firmware::navigation::{
    body_to_ned, ned_to_body, usable_water_velocity, CurrentEstimate, Rotation,
    CURRENT_FILTER_TIME_S, MAX_CURRENT_MPS,
};

type M3 = [[f64; 3]; 3];

fn rot(att: &[f32; 3]) -> Rotation {
    Rotation::new(att[0], att[1], att[2])
}

fn mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// R = Rz(psi) Ry(theta) Rx(phi), Fossen (2011) eq. (2.18), built from its factors in f64.
fn rotation64(phi: f64, theta: f64, psi: f64) -> M3 {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]];
    let ry = [[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]];
    let rz = [[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]];
    mul(&rz, &mul(&ry, &rx))
}

fn angles() -> impl Iterator<Item = (f32, f32, f32)> {
    let phis = [-0.6f32, -0.1, 0.0, 0.3];
    let thetas = [-1.2f32, -0.4, 0.0, 0.25, 1.0];
    let psis = [-3.1f32, -1.5, 0.0, 0.7, 2.5, 6.0];
    phis.into_iter().flat_map(move |f| {
        thetas
            .into_iter()
            .flat_map(move |t| psis.into_iter().map(move |p| (f, t, p)))
    })
}

#[test]
fn rotation_matches_the_product_of_elementary_rotations_and_its_transpose_inverts_it() {
    let v = [1.3f32, -0.4, 0.25];
    for (phi, theta, psi) in angles() {
        let r = rotation64(phi.into(), theta.into(), psi.into());
        let got = body_to_ned(phi, theta, psi, &v);
        for (i, row) in r.iter().enumerate() {
            let want: f64 = row.iter().zip(v).map(|(a, b)| a * f64::from(b)).sum();
            assert!(
                (f64::from(got[i]) - want).abs() < 1e-6,
                "{phi} {theta} {psi}"
            );
        }
        let back = ned_to_body(phi, theta, psi, &got);
        for (b, x) in back.iter().zip(v) {
            assert!((b - x).abs() < 1e-6, "round trip {phi} {theta} {psi}");
        }
        // A rotation keeps the length.
        let n = |a: &[f32; 3]| a.iter().map(|x| x * x).sum::<f32>().sqrt();
        assert!((n(&got) - n(&v)).abs() < 1e-6);
    }
    // Known geometry: heading east, level, surge maps to east.
    let e = body_to_ned(0.0, 0.0, core::f32::consts::FRAC_PI_2, &[1.0, 0.0, 0.0]);
    assert!(e[0].abs() < 1e-6 && (e[1] - 1.0).abs() < 1e-6 && e[2].abs() < 1e-6);
}

#[test]
fn a_constant_current_is_measured_at_once_and_bridges_a_water_track_outage() {
    let vc = [0.05f32, 0.2, 0.0];
    let att = [0.02f32, -0.1, 0.4];
    let water = [1.5f32, -0.02, 0.03];
    // The over-ground velocity a current adds: v_g = v_r + R^T v_c.
    let vc_body = ned_to_body(att[0], att[1], att[2], &vc);
    let ground: [f32; 3] = std::array::from_fn(|i| water[i] + vc_body[i]);

    let mut est = CurrentEstimate::default();
    assert_eq!(est.current_ned_mps(), None);
    // No estimate yet, no water track: the over-ground velocity as it is.
    assert_eq!(est.update(&rot(&att), &ground, None, 0.1), ground);
    assert_eq!(est.update(&rot(&att), &ground, Some(water), 0.1), water);
    let c = est.current_ned_mps().unwrap();
    for (a, b) in c.iter().zip(vc) {
        assert!((a - b).abs() < 1e-6, "{c:?}");
    }
    for _ in 0..100 {
        est.update(&rot(&att), &ground, Some(water), 0.1);
    }
    // Water track lost: the held estimate recovers the water-relative velocity.
    let bridged = est.update(&rot(&att), &ground, None, 0.1);
    for (a, b) in bridged.iter().zip(water) {
        assert!((a - b).abs() < 1e-5, "{bridged:?}");
    }
}

#[test]
fn the_estimate_follows_a_current_step_with_its_time_constant() {
    let att = [0.0f32; 3];
    let ground = [1.5f32, 0.0, 0.0];
    let mut est = CurrentEstimate::default();
    est.update(&rot(&att), &ground, Some(ground), 0.1); // no current
                                                        // The current steps to 0.3 m/s north: v_r = v_g - 0.3.
    let water = [1.2f32, 0.0, 0.0];
    let dt = 0.1f32;
    let mut t = 0.0f32;
    let mut at_tau = None;
    for _ in 0..3000 {
        est.update(&rot(&att), &ground, Some(water), dt);
        t += dt;
        if at_tau.is_none() && t >= CURRENT_FILTER_TIME_S - 1e-3 {
            at_tau = est.current_ned_mps();
        }
    }
    // First-order lag: 1 - 1/e of the step after one time constant. The filter is the Pade
    // form dt/(T + dt): (1 - 1/201)^200 = 0.3670 left vs exp(-1) = 0.3679.
    let frac = f64::from(at_tau.unwrap()[0]) / 0.3;
    let pade = 1.0 - (1.0 - 1.0 / 201.0f64).powi(200);
    assert!((frac - pade).abs() < 1e-3, "{frac} vs {pade}");
    assert!((frac - (1.0 - (-1.0f64).exp())).abs() < 2e-3);
    let end = est.current_ned_mps().unwrap();
    assert!(
        (end[0] - 0.3).abs() < 1e-4 && end[1].abs() < 1e-6,
        "{end:?}"
    );
}

#[test]
fn usable_water_track_values_and_the_current_limit() {
    assert_eq!(usable_water_velocity(None), None);
    assert_eq!(
        usable_water_velocity(Some([1.0, -2.0, 10.0])),
        Some([1.0, -2.0, 10.0])
    );
    for bad in [
        [f32::NAN, 0.0, 0.0],
        [0.0, f32::INFINITY, 0.0],
        [0.0, 0.0, -10.001],
        [f32::MAX, 0.0, 0.0],
    ] {
        assert_eq!(usable_water_velocity(Some(bad)), None, "{bad:?}");
    }
    // A water track 9 m/s below the over-ground velocity measures a 9 m/s current, which
    // no sea has: the estimate saturates at the limit and stays finite.
    let mut est = CurrentEstimate::default();
    est.update(
        &rot(&[0.0; 3]),
        &[9.5, 0.0, 0.0],
        Some([0.5, 0.0, 0.0]),
        0.1,
    );
    assert_eq!(est.current_ned_mps().unwrap()[0], MAX_CURRENT_MPS);
}
