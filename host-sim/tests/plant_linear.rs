//! Open-loop linearisation about straight, level flight at U0 against a hand derivation
//! from the vehicle parameters (params.rs force model, C from M per Fossen (2011) Theorem
//! 3.2 linearised about nu = (U0, 0, ..., 0), restoring Fossen (2011) eq. (4.6)), and the
//! eigenvalues docs/vehicle-model.md quotes for the scaled-REMUS HUGIN:
//! about +0.37 /s (sway-yaw) and +0.13 +- 0.26i /s (heave-pitch) at 4 kn, fin_scale = 1.

use host_sim::actuators::ActuatorPosition;
use host_sim::environment::CurrentSample;
use host_sim::plant::dynamics::{derivative, generalized_force, Model};
use host_sim::plant::kinematics::EulerTrig;
use host_sim::plant::{PlantForm, State};
use host_sim::vehicle::hugin_1000;
use nalgebra::{Complex, Matrix2, Matrix3, SMatrix, Vector6};

/// The hand-derived linear coefficients at surge speed `u` (all lift ~ u).
struct Hand {
    m2: Matrix2<f64>,
    n2: Matrix2<f64>,
    m3: Matrix2<f64>,
    n3: Matrix2<f64>,
    zg_w: f64,
}

fn hand(u: f64) -> Hand {
    let p = hugin_1000().unwrap();
    let f = |x: f32| f64::from(x);
    let (m, d, a) = (&p.mass, &p.damping, &p.actuation);
    let l = f(a.fin_lift_per_u2) * f(a.fin_scale);
    let (kb, km, xf) = (
        f(d.body_lift_per_u),
        f(d.body_lift_moment_per_u),
        f(a.x_fin_m),
    );
    let (m11, m22, m33, m26, m35) = (f(m.m11), f(m.m22), f(m.m33), f(m.m26), f(m.m35));
    // Damping from Y_fin = -L u (v + x_f r), N_fin = x_f Y_fin, hull Y = -k_b u v,
    // N = +k_m u v (D(6,2) = -k_m u), mirrored in heave/pitch (params.rs doc).
    let d22 = (kb + l) * u;
    let d26 = l * xf * u;
    let d62 = (xf * l - km) * u;
    let d66 = l * xf * xf * u;
    let d33 = (kb + l) * u;
    let d35 = -l * xf * u;
    let d53 = (km - xf * l) * u;
    let d55 = l * xf * xf * u;
    // Linearised C(nu) nu about (u, 0, ...): sway m11 u r; yaw (m22 - m11) u v + m26 u r;
    // heave -m11 u q; pitch -(m33 - m11) u w - m35 u q (left-hand-side terms).
    Hand {
        m2: Matrix2::new(m22, m26, m26, f(m.m66)),
        n2: Matrix2::new(d22, d26 + m11 * u, d62 + (m22 - m11) * u, d66 + m26 * u),
        m3: Matrix2::new(m33, m35, m35, f(m.m55)),
        n3: Matrix2::new(d33, d35 - m11 * u, d53 - (m33 - m11) * u, d55 - m35 * u),
        zg_w: f(m.z_g_m) * f(m.weight_n),
    }
}

fn eig2(a: &Matrix2<f64>) -> (f64, f64) {
    let tr = a.trace();
    let det = a.determinant();
    let disc = tr * tr / 4.0 - det;
    assert!(disc >= 0.0, "complex pair where a real pair was expected");
    (tr / 2.0 + disc.sqrt(), tr / 2.0 - disc.sqrt())
}

/// Sway-yaw and heave-pitch A matrices of the hand model.
fn hand_a(u: f64) -> (Matrix2<f64>, Matrix3<f64>) {
    let h = hand(u);
    let a2 = -h.m2.try_inverse().unwrap() * h.n2;
    let m3i = h.m3.try_inverse().unwrap();
    let a_wq = -m3i * h.n3;
    let a_th = -m3i * nalgebra::Vector2::new(0.0, h.zg_w);
    #[rustfmt::skip]
    let a3 = Matrix3::new(
        a_wq[(0, 0)], a_wq[(0, 1)], a_th[0],
        a_wq[(1, 0)], a_wq[(1, 1)], a_th[1],
        0.0, 1.0, 0.0,
    );
    (a2, a3)
}

/// Jacobian of the code's generalized force (tau - C nu - D nu - g) with respect to nu, at
/// surge speed u, level. Central differences leave an error `k h` from each `k |x| x` term
/// (its central difference at 0 is `k h`, its derivative 0); `2 J(h/2) - J(h)` removes it.
fn force_jacobian(m: &Model, u: f64) -> SMatrix<f64, 6, 6> {
    let trig = EulerTrig::new(0.0, 0.0, 0.0);
    let act = ActuatorPosition::default();
    let nu0 = Vector6::new(u, 0.0, 0.0, 0.0, 0.0, 0.0);
    let central = |h: f64| {
        SMatrix::<f64, 6, 6>::from_fn(|i, j| {
            let mut e = Vector6::zeros();
            e[j] = h;
            let fp = generalized_force(m, &trig, &(nu0 + e), &act);
            let fm = generalized_force(m, &trig, &(nu0 - e), &act);
            (fp[i] - fm[i]) / (2.0 * h)
        })
    };
    central(0.5e-5) * 2.0 - central(1e-5)
}

#[test]
fn code_linearisation_equals_the_hand_derivation() {
    let p = hugin_1000().unwrap();
    for form in [PlantForm::PaperForm, PlantForm::Realistic] {
        let m = Model::new(&p, form).unwrap();
        let u0 = m.reference_speed_mps;
        let j = force_jacobian(&m, u0);
        let h = hand(u0);
        // Rows/columns (sway, yaw) = (1, 5) and (heave, pitch) = (2, 4): J = -N.
        for (r, c, want) in [
            (1, 1, h.n2[(0, 0)]),
            (1, 5, h.n2[(0, 1)]),
            (5, 1, h.n2[(1, 0)]),
            (5, 5, h.n2[(1, 1)]),
            (2, 2, h.n3[(0, 0)]),
            (2, 4, h.n3[(0, 1)]),
            (4, 2, h.n3[(1, 0)]),
            (4, 4, h.n3[(1, 1)]),
        ] {
            assert!(
                (-j[(r, c)] - want).abs() < 1e-6 * want.abs().max(1.0),
                "{form:?} ({r},{c}): {} vs {want}",
                -j[(r, c)]
            );
        }
    }
}

#[test]
fn sway_yaw_and_heave_pitch_eigenvalues_at_u0_match_vehicle_data() {
    let p = hugin_1000().unwrap();
    let m = Model::new(&p, PlantForm::PaperForm).unwrap();
    let u0 = m.reference_speed_mps;
    assert_eq!(p.actuation.fin_scale, 1.0);
    // From the code's Jacobian, reduced with the same 2x2 / 3x3 mass blocks.
    let j = force_jacobian(&m, u0);
    let h = hand(u0);
    let n2_code = -Matrix2::new(j[(1, 1)], j[(1, 5)], j[(5, 1)], j[(5, 5)]);
    let (l1, l2) = eig2(&(-h.m2.try_inverse().unwrap() * n2_code));
    let (a2, a3) = hand_a(u0);
    let (h1, h2) = eig2(&a2);
    println!("sway-yaw at U0 = {u0} m/s: code {l1:.4}, {l2:.4} /s; hand {h1:.4}, {h2:.4} /s");
    assert!((l1 - h1).abs() < 1e-6 && (l2 - h2).abs() < 1e-6);
    // VEHICLE-DATA.md: "about +0.37 /s". The shipped file re-derives the fin terms from one
    // fin coefficient (d66_fin/u 514.4 vs 515.03 in the approximation file), so allow 0.02.
    assert!(
        (l1 - 0.37).abs() < 0.02,
        "unstable sway-yaw eigenvalue {l1}"
    );
    assert!(l2 < 0.0);
    let ev3 = a3.complex_eigenvalues();
    let mut ev3: Vec<Complex<f64>> = ev3.iter().copied().collect();
    ev3.sort_by(|a, b| b.re.total_cmp(&a.re));
    println!("heave-pitch (w, q, theta) at U0: {ev3:?}");
    let pair = ev3
        .iter()
        .find(|c| c.im > 0.0)
        .expect("oscillatory heave-pitch pair");
    // VEHICLE-DATA.md: "+0.13 +- 0.26i /s".
    assert!(
        (pair.re - 0.13).abs() < 0.02 && (pair.im - 0.26).abs() < 0.02,
        "{pair}"
    );
}

#[test]
fn full_six_dof_linearisation_contains_the_unstable_modes() {
    // Finite-difference Jacobian of the whole 12-state derivative at the cruise equilibrium
    // (thrust balancing d1u U0^2). Roll couples in through m15 and m26, so the reduced
    // figures move slightly; report them and check they stay close.
    let p = hugin_1000().unwrap();
    let m = Model::new(&p, PlantForm::PaperForm).unwrap();
    let u0 = m.reference_speed_mps;
    let rpm = (m.d1u * u0 * u0 / m.thrust_per_rpm2).sqrt();
    let act = ActuatorPosition {
        rpm,
        ..Default::default()
    };
    let cur = CurrentSample::default();
    let x0 = State::from_arrays(
        [0.0, 0.0, 20.0, 0.0, 0.0, 0.0],
        [u0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let d0 = derivative(&m, &x0, &act, &cur);
    assert!(d0.nu.norm() < 1e-9, "not an equilibrium: {:?}", d0.nu);
    // Central differences with the |x| x correction of `force_jacobian`.
    let central = |h: f64| {
        SMatrix::<f64, 12, 12>::from_fn(|i, j| {
            let bump = |s: f64| {
                let mut x = x0;
                if j < 6 {
                    x.eta[j] += s
                } else {
                    x.nu[j - 6] += s
                }
                let d = derivative(&m, &x, &act, &cur);
                if i < 6 {
                    d.eta[i]
                } else {
                    d.nu[i - 6]
                }
            };
            (bump(h) - bump(-h)) / (2.0 * h)
        })
    };
    let jac = central(0.5e-5) * 2.0 - central(1e-5);
    let mut ev: Vec<Complex<f64>> = jac.complex_eigenvalues().iter().copied().collect();
    ev.sort_by(|a, b| b.re.total_cmp(&a.re));
    println!("12-state eigenvalues at U0 (paper form): {ev:.4?}");
    let real_unstable = ev
        .iter()
        .find(|c| c.im.abs() < 1e-9 && c.re > 0.1)
        .expect("sway-yaw mode");
    let pair = ev
        .iter()
        .find(|c| c.im > 0.1 && c.re > 0.0)
        .expect("heave-pitch pair");
    assert!((real_unstable.re - 0.37).abs() < 0.03, "{real_unstable}");
    assert!(
        (pair.re - 0.13).abs() < 0.03 && (pair.im - 0.26).abs() < 0.03,
        "{pair}"
    );
}

#[test]
fn realistic_form_eigenvalues_scale_with_speed() {
    // In the realistic form every sway-yaw coefficient (lift, fin, Munk) is proportional to
    // u, so A(u) = (u / U0) A(U0) and the eigenvalues scale with u: at the case study's
    // 1.25 m/s the instability is slower but still there.
    let p = hugin_1000().unwrap();
    let m = Model::new(&p, PlantForm::Realistic).unwrap();
    let u0 = m.reference_speed_mps;
    let h = hand(u0);
    let m2i = h.m2.try_inverse().unwrap();
    let eig_at = |u: f64| {
        let j = force_jacobian(&m, u);
        eig2(&(m2i * Matrix2::new(j[(1, 1)], j[(1, 5)], j[(5, 1)], j[(5, 5)])))
    };
    let (a0, b0) = eig_at(u0);
    let (a1, b1) = eig_at(1.25);
    println!("realistic sway-yaw: {a0:.4}, {b0:.4} at {u0} m/s; {a1:.4}, {b1:.4} at 1.25 m/s");
    let k = 1.25 / u0;
    assert!((a1 - k * a0).abs() < 1e-6 && (b1 - k * b0).abs() < 1e-6);
    // The paper form keeps the U0 coefficients for lift/fins but Munk scales with u: at
    // 1.25 m/s it is different from the realistic form (so the two forms really differ).
    let mp = Model::new(&p, PlantForm::PaperForm).unwrap();
    let j = force_jacobian(&mp, 1.25);
    let (ap, _) = eig2(&(m2i * Matrix2::new(j[(1, 1)], j[(1, 5)], j[(5, 1)], j[(5, 5)])));
    println!("paper form sway-yaw at 1.25 m/s: {ap:.4}");
    assert!((ap - a1).abs() > 0.05);
}
