//! The control model's premultiplied blocks (`surge_pitch_block`, `yaw_block`,
//! `nonlinear_term_sc`, built once from M^-1 and the speed-independent pieces of D and B_tau)
//! against the defining formulas of eq. (25), `A = -M^-1 D(u_s)`, `B = M^-1 B_tau(u_s)`,
//! `f = M^-1 (-C nu - D_n nu - g)`, recomputed here in f64 from the vehicle parameters at
//! every evaluation, over many speeds of both signs.
// Test code may panic: the workspace's panic lints are for the library (root Cargo.toml).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]
mod common;

use firmware::model::{ControlModel, VehicleParams};
use nalgebra::{SMatrix, SVector};

type M5 = SMatrix<f64, 5, 5>;
type M53 = SMatrix<f64, 5, 3>;
type V5 = SVector<f64, 5>;

/// M without the roll row and column, from the 6-DOF matrix of the parameters.
fn mass(vp: &VehicleParams) -> M5 {
    let m6 = vp.mass_matrix();
    let keep = [0, 1, 2, 4, 5];
    M5::from_fn(|i, j| f64::from(m6[keep[i]][keep[j]]))
}

/// D(u) of params.rs: hull lift ~ u (moment ~ u signed), fin lift ~ |u|.
fn damping(vp: &VehicleParams, u: f64) -> M5 {
    let d = &vp.damping;
    let (l, x) = (f64::from(vp.fin_lift()), f64::from(vp.actuation.x_fin_m));
    let (bl, bm) = (
        f64::from(d.body_lift_per_u),
        f64::from(d.body_lift_moment_per_u),
    );
    let au = u.abs();
    let mut m = M5::zeros();
    m[(0, 0)] = f64::from(d.d11);
    m[(1, 1)] = (bl + l) * au;
    m[(1, 4)] = l * x * au;
    m[(2, 2)] = (bl + l) * au;
    m[(2, 3)] = -l * x * au;
    m[(3, 2)] = bm * u - l * x * au;
    m[(3, 3)] = l * x * x * au;
    m[(4, 1)] = -bm * u + l * x * au;
    m[(4, 4)] = l * x * x * au;
    m
}

/// B_tau(u): thrust on surge, fin force ~ u|u|.
fn actuation(vp: &VehicleParams, u: f64) -> M53 {
    let (l, x) = (f64::from(vp.fin_lift()), f64::from(vp.actuation.x_fin_m));
    let uu = u * u.abs();
    let mut b = M53::zeros();
    b[(0, 0)] = 1.0;
    b[(1, 2)] = l * uu;
    b[(2, 1)] = -l * uu;
    b[(3, 1)] = l * x * uu;
    b[(4, 2)] = l * x * uu;
    b
}

/// `f(nu, theta)` of eq. (25) with the linear part at `u_s`, in f64 (C nu from the model,
/// whose Coriolis term is not what is tested here; quadratic damping and g from the params).
fn nonlinear_ref(vp: &VehicleParams, m64: &ControlModel<f64>, nu: &V5, theta: f64, u_s: f64) -> V5 {
    let d = &vp.damping;
    let mp = &vp.mass;
    let (u, v, w, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4]);
    let quad = V5::new(
        f64::from(d.d1u) * u.abs() * u,
        -f64::from(d.y_vv) * v.abs() * v,
        -f64::from(d.z_ww) * w.abs() * w,
        -f64::from(d.m_qq) * q.abs() * q,
        -f64::from(d.n_rr) * r.abs() * r,
    );
    // W - B and z_G W as the f32 parameters define them (like `fin_lift()`).
    let wb = f64::from(mp.weight_n - mp.buoyancy_n);
    let zgw = f64::from(mp.z_g_m * mp.weight_n);
    let g = V5::new(
        wb * theta.sin(),
        0.0,
        -wb * theta.cos(),
        zgw * theta.sin(),
        0.0,
    );
    let dn = quad + (damping(vp, u) - damping(vp, u_s)) * nu;
    let m_inv = mass(vp).try_inverse().unwrap();
    m_inv * (-m64.coriolis_force(nu) - dn - g)
}

/// Largest `|got - want|` over the entries, relative to the largest `|want|` of the same row
/// (entries of one row are summed with each other in the loop, so that is the scale of their
/// rounding), and relative to the entry itself where it is not tiny against its row.
fn row_errors<const R: usize, const C: usize>(
    got: &SMatrix<f64, R, C>,
    want: &SMatrix<f64, R, C>,
) -> (f64, f64) {
    let (mut to_row, mut to_entry) = (0.0f64, 0.0f64);
    for i in 0..R {
        let scale = (0..C).map(|j| want[(i, j)].abs()).fold(0.0, f64::max);
        for j in 0..C {
            let err = (got[(i, j)] - want[(i, j)]).abs();
            if scale > 0.0 {
                to_row = to_row.max(err / scale);
            } else {
                to_row = to_row.max(err);
            }
            if want[(i, j)].abs() > 1e-3 * scale {
                to_entry = to_entry.max(err / want[(i, j)].abs());
            }
        }
    }
    (to_row, to_entry)
}

fn speeds() -> impl Iterator<Item = f64> {
    // -3.5 ..= 3.5 m/s in 5 mm steps, both signs, through 0 and the schedule nodes.
    (-700..=700).map(|k| f64::from(k) * 0.005)
}

#[test]
fn premultiplied_blocks_match_the_defining_formula_at_every_speed() {
    let vp = common::hugin();
    let m32 = ControlModel::<f32>::new(&vp).unwrap();
    let m64 = ControlModel::<f64>::new(&vp).unwrap();
    let m_inv = mass(&vp).try_inverse().unwrap();
    // M^-1 from the blocks against nalgebra's 5x5 inverse, and M against the parameters.
    assert_eq!(m64.mass_matrix(), mass(&vp));
    assert!((m64.mass_inverse() - m_inv).amax() <= 1e-15 * m_inv.amax());
    let (uwq, vr) = ([0usize, 2, 3], [1usize, 4]);
    let (mut worst32, mut worst64) = ((0.0f64, 0.0f64), (0.0f64, 0.0f64));
    let worst = |w: &mut (f64, f64), e: (f64, f64)| *w = (w.0.max(e.0), w.1.max(e.1));
    for u in speeds() {
        let a = -(m_inv * damping(&vp, u));
        let b = m_inv * actuation(&vp, u);
        let a1 = SMatrix::<f64, 3, 3>::from_fn(|i, j| a[(uwq[i], uwq[j])]);
        let b1 = SMatrix::<f64, 3, 2>::from_fn(|i, j| b[(uwq[i], j)]);
        let a2 = SMatrix::<f64, 2, 2>::from_fn(|i, j| a[(vr[i], vr[j])]);
        let b2 = SVector::<f64, 2>::new(b[(1, 2)], b[(4, 2)]);

        let (g_a1, g_b1) = m32.surge_pitch_block(u as f32);
        let (g_a2, g_b2) = m32.yaw_block(u as f32);
        // The f32 model is evaluated at the f32 speed; the reference at that same speed.
        let uf = f64::from(u as f32);
        let a_f = -(m_inv * damping(&vp, uf));
        let b_f = m_inv * actuation(&vp, uf);
        let a1_f = SMatrix::<f64, 3, 3>::from_fn(|i, j| a_f[(uwq[i], uwq[j])]);
        let b1_f = SMatrix::<f64, 3, 2>::from_fn(|i, j| b_f[(uwq[i], j)]);
        let a2_f = SMatrix::<f64, 2, 2>::from_fn(|i, j| a_f[(vr[i], vr[j])]);
        let b2_f = SVector::<f64, 2>::new(b_f[(1, 2)], b_f[(4, 2)]);
        worst(&mut worst32, row_errors(&g_a1.map(f64::from), &a1_f));
        worst(&mut worst32, row_errors(&g_b1.map(f64::from), &b1_f));
        worst(&mut worst32, row_errors(&g_a2.map(f64::from), &a2_f));
        worst(&mut worst32, row_errors(&g_b2.map(f64::from), &b2_f));

        let (h_a1, h_b1) = m64.surge_pitch_block(u);
        let (h_a2, h_b2) = m64.yaw_block(u);
        worst(&mut worst64, row_errors(&h_a1, &a1));
        worst(&mut worst64, row_errors(&h_b1, &b1));
        worst(&mut worst64, row_errors(&h_a2, &a2));
        worst(&mut worst64, row_errors(&h_b2, &b2));
    }
    eprintln!(
        "blocks, worst error (to row, to entry): f32 ({:.2e}, {:.2e}), f64 ({:.2e}, {:.2e})",
        worst32.0, worst32.1, worst64.0, worst64.1
    );
    // f32: a few ulps (f32::EPSILON = 1.2e-7) of the row, and of every entry that matters.
    assert!(
        worst32.0 < 4.0 * f64::from(f32::EPSILON),
        "f32, to row: {worst32:?}"
    );
    assert!(worst32.1 < 2e-6, "f32, to entry: {worst32:?}");
    assert!(worst64.0 < 1e-14 && worst64.1 < 1e-12, "f64: {worst64:?}");
}

#[test]
fn premultiplied_nonlinear_term_matches_the_defining_formula() {
    let vp = common::hugin();
    let m32 = ControlModel::<f32>::new(&vp).unwrap();
    let m64 = ControlModel::<f64>::new(&vp).unwrap();
    let (mut worst32, mut worst64) = (0.0f64, 0.0f64);
    for (k, u) in speeds().enumerate() {
        let s = k as f64;
        // A state near u with sway, heave and rates of either sign, and a scheduling speed
        // that is u clamped to the table (as in the loop) or off it by up to 0.4 m/s.
        let nu = V5::new(
            u,
            0.3 * (0.7 * s).sin(),
            0.2 * (1.3 * s).cos(),
            0.1 * (0.9 * s).sin(),
            0.15 * (1.7 * s).cos(),
        );
        let theta = 0.4 * (0.37 * s).sin();
        let u_s = if k % 2 == 0 {
            u.clamp(0.5, 3.0)
        } else {
            u + 0.4 * (2.3 * s).sin()
        };
        let nu32 = nu.map(|x| x as f32);
        let (t32, us32) = (theta as f32, u_s as f32);
        let got32 = m32.nonlinear_term_sc(&nu32, t32.sin(), t32.cos(), us32);
        let want32 = nonlinear_ref(
            &vp,
            &m64,
            &nu32.map(f64::from),
            f64::from(t32),
            f64::from(us32),
        );
        let got64 = m64.nonlinear_term_sc(&nu, theta.sin(), theta.cos(), u_s);
        let want64 = nonlinear_ref(&vp, &m64, &nu, theta, u_s);
        // Relative to the vector's size: f is a sum of terms of that size.
        worst32 = worst32.max((got32.map(f64::from) - want32).amax() / want32.amax());
        worst64 = worst64.max((got64 - want64).amax() / want64.amax());
        // The library's own defining formula agrees too (f64, no rounding to speak of).
        let old = m64.mass_inverse()
            * (-m64.coriolis_force(&nu)
                - m64.damping_nonlinear_force(&nu, u_s)
                - m64.restoring_force(theta));
        assert!((old - want64).amax() <= 1e-12 * want64.amax());
    }
    eprintln!("nonlinear term, worst error relative to |f|: f32 {worst32:e}, f64 {worst64:e}");
    assert!(worst32 < 2e-6, "f32: {worst32}");
    assert!(worst64 < 1e-12, "f64: {worst64}");
}

#[test]
fn full_acceleration_still_matches_the_blocks() {
    // `acceleration` (the defining formula at the true speed) and the loop's blocks give the
    // same `nu_dot` for the controlled rows.
    let vp = common::hugin();
    let m64 = ControlModel::<f64>::new(&vp).unwrap();
    for u in speeds() {
        let nu = V5::new(u, 0.1, -0.05, 0.02, -0.03);
        let tau = SVector::<f64, 3>::new(40.0, 0.1, -0.2);
        let theta = 0.1;
        let want = m64.acceleration(&nu, theta, &tau);
        let (a1, b1) = m64.surge_pitch_block(u);
        let (a2, b2) = m64.yaw_block(u);
        let f = m64.nonlinear_term(&nu, theta, u);
        let (nu1, nu2) = ControlModel::split(&nu);
        let (f1, f2) = ControlModel::split(&f);
        let g1 = a1 * nu1 + b1 * SVector::<f64, 2>::new(tau[0], tau[1]) + f1;
        let g2 = a2 * nu2 + b2 * tau[2] + f2;
        let got = V5::new(g1[0], g2[0], g1[1], g1[2], g2[1]);
        assert!(
            (got - want).amax() <= 1e-12 * want.amax().max(1.0),
            "u = {u}"
        );
    }
}
