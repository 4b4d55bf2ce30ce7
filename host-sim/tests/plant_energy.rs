//! Energy properties of the 6-DOF model (Fossen (2011) Theorem 3.2: C(nu) from M is
//! skew-symmetric, so without damping, restoring and control the kinetic energy
//! 0.5 nu^T M nu is conserved; with restoring forces the total energy including the
//! hydrostatic potential is conserved; with damping it can only decrease).

use host_sim::actuators::ActuatorPosition;
use host_sim::environment::CurrentSample;
use host_sim::plant::dynamics::{
    coriolis_force, coriolis_matrix, damping_force, derivative, Model,
};
use host_sim::plant::{rk4_step, PlantForm, State};
use host_sim::vehicle::hugin_1000;
use nalgebra::{Matrix6, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn model(form: PlantForm) -> Model {
    Model::new(&hugin_1000().unwrap(), form).unwrap()
}

/// The real HUGIN M and C, with every damping, restoring and fin term removed.
fn conservative(mut m: Model, keep_restoring: bool) -> Model {
    m.d11 = 0.0;
    m.d1u = 0.0;
    m.d44 = 0.0;
    m.body_lift_per_u = 0.0;
    m.body_lift_moment_per_u = 0.0;
    m.y_vv = 0.0;
    m.z_ww = 0.0;
    m.k_pp = 0.0;
    m.m_qq = 0.0;
    m.n_rr = 0.0;
    m.fin_lift = 0.0;
    if !keep_restoring {
        m.z_g_m = 0.0;
        m.buoyancy_n = m.weight_n;
    }
    m
}

fn random_nu(rng: &mut ChaCha8Rng, lin: f64, ang: f64) -> Vector6<f64> {
    Vector6::from_fn(|i, _| rng.random_range(-1.0..1.0) * if i < 3 { lin } else { ang })
}

/// Hydrostatic potential for CB at the origin, CG at (0, 0, z_g) (the potential whose
/// gradient is Fossen (2011) eq. (4.6)): V = (B - W) down + z_g W (1 - cos phi cos theta).
fn potential(m: &Model, s: &State) -> f64 {
    (m.buoyancy_n - m.weight_n) * s.eta[2]
        + m.z_g_m * m.weight_n * (1.0 - s.eta[3].cos() * s.eta[4].cos())
}

#[test]
fn coriolis_matrix_is_skew_symmetric_and_does_no_work() {
    let m = model(PlantForm::Realistic);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut worst_power = 0.0f64;
    for _ in 0..1000 {
        let nu = random_nu(&mut rng, 3.0, 1.0);
        let c = coriolis_matrix(&m.mass, &nu);
        assert!((c + c.transpose()).abs().max() == 0.0, "C + C^T != 0");
        let f = coriolis_force(&m.mass, &nu);
        assert!(
            (c * nu - f).norm() <= 1e-10 * (1.0 + f.norm()),
            "C(nu) nu != coriolis_force"
        );
        // nu^T C nu relative to the size of the terms.
        worst_power = worst_power.max(nu.dot(&f).abs() / (nu.norm() * f.norm()).max(1e-30));
    }
    assert!(
        worst_power < 1e-14,
        "nu^T C(nu) nu / (|nu||C nu|) = {worst_power:e}"
    );
}

#[test]
fn coriolis_has_the_munk_moment_of_an_independent_derivation() {
    // Fossen (2011) section 6.3: for pure surge + sway the added-mass yaw moment is
    // N = -(m22 - m11) u v (destabilising Munk moment) and the sway force is -m11 u r for
    // pure surge + yaw. Independent of the matrix code: from the entries of M.
    let m = model(PlantForm::Realistic);
    let (u, v, r) = (2.0, 0.3, 0.0);
    let f = coriolis_force(&m.mass, &Vector6::new(u, v, 0.0, 0.0, 0.0, r));
    let (m11, m22) = (m.mass[(0, 0)], m.mass[(1, 1)]);
    assert!(
        (-f[5] - (-(m22 - m11) * u * v)).abs() < 1e-9,
        "N = {}",
        -f[5]
    );
    let f = coriolis_force(&m.mass, &Vector6::new(u, 0.0, 0.0, 0.0, 0.0, 0.2));
    assert!((-f[1] - (-m11 * u * 0.2)).abs() < 1e-9, "Y = {}", -f[1]);
}

#[test]
fn kinetic_energy_is_conserved_without_damping_restoring_and_control() {
    let m = conservative(model(PlantForm::Realistic), false);
    let act = ActuatorPosition::default();
    let cur = CurrentSample::default();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut worst = 0.0f64;
    for _ in 0..5 {
        let mut s = State {
            eta: Vector6::zeros(),
            nu: random_nu(&mut rng, 2.0, 0.3),
        };
        let e0 = s.kinetic_energy(&m.mass);
        let h = 0.02;
        for _ in 0..50_000 {
            // With g = 0 and no current, nu_dot does not depend on eta; holding eta at zero
            // keeps the free tumbling body away from the Euler singularity.
            s.eta = Vector6::zeros();
            s = rk4_step(&s, h, |_, x| derivative(&m, x, &act, &cur));
        }
        let drift = (s.kinetic_energy(&m.mass) - e0).abs() / e0;
        worst = worst.max(drift);
    }
    println!("kinetic energy: worst relative drift over 1000 s at h = 20 ms: {worst:.3e}");
    assert!(worst < 1e-6, "relative energy drift {worst:e}");
}

#[test]
fn total_energy_is_conserved_with_restoring_forces() {
    let mut m = conservative(model(PlantForm::Realistic), true);
    m.buoyancy_n = m.weight_n + 60.0; // slightly buoyant: (B - W) down term active
    let act = ActuatorPosition::default();
    let cur = CurrentSample::default();
    // Worst |E(t) - E(0)| / (KE(0) + z_g W) over 200 s from random initial states, step h.
    let worst_drift = |h: f64| {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut worst = 0.0f64;
        for _ in 0..5 {
            let mut s = State::from_arrays(
                [
                    0.0,
                    0.0,
                    50.0,
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.3..0.3),
                    1.0,
                ],
                random_nu(&mut rng, 0.3, 0.05).into(),
            );
            let energy = |s: &State| s.kinetic_energy(&m.mass) + potential(&m, s);
            let e0 = energy(&s);
            let scale = s.kinetic_energy(&m.mass) + m.z_g_m * m.weight_n;
            for _ in 0..(200.0 / h).round() as usize {
                s = rk4_step(&s, h, |_, x| derivative(&m, x, &act, &cur));
                assert!(s.eta[4].abs() < 1.2, "pitch left the test's range");
                worst = worst.max((energy(&s) - e0).abs() / scale);
            }
        }
        worst
    };
    let (d1, d2) = (worst_drift(0.02), worst_drift(0.01));
    println!(
        "total energy (kinetic + hydrostatic), worst drift / scale over 200 s: {d1:.3e} at 20 ms, \
         {d2:.3e} at 10 ms (ratio {:.1})",
        d1 / d2
    );
    // The vehicle rises ever faster without damping (60 N buoyancy), so the drift is pure
    // integration error: small, and vanishing at RK4's order (ratio 16 for 4th order).
    assert!(d1 < 1e-5, "energy drift {d1:e}");
    assert!(
        d1 / d2 > 10.0,
        "drift does not shrink like an integration error: {d1:e} -> {d2:e}"
    );
}

#[test]
fn damping_is_dissipative_in_every_block_forward_and_reverse() {
    // D(nu_r) couples surge, roll, sway-yaw and heave-pitch only within each block, so each
    // block's power nu_r^T D(nu_r) nu_r must be >= 0 on its own, for any relative velocity,
    // including astern (u_r < 0: lift and fin damping use |u_r|).
    for form in [PlantForm::Realistic, PlantForm::PaperForm] {
        let m = model(form);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..100_000 {
            let nu = random_nu(&mut rng, 3.0, 0.5);
            let d = damping_force(&m, &nu);
            let blocks = [
                nu[0] * d[0],
                nu[3] * d[3],
                nu[1] * d[1] + nu[5] * d[5],
                nu[2] * d[2] + nu[4] * d[4],
            ];
            for (b, power) in ["surge", "roll", "sway-yaw", "heave-pitch"]
                .iter()
                .zip(blocks)
            {
                assert!(power >= -1e-12, "{form:?} {b}: power {power} at {nu:?}");
            }
        }
    }
}

#[test]
fn damping_only_removes_energy_in_both_forms_forward_and_reverse() {
    // Full model, no thrust, fins neutral: D(nu_r) is dissipative, so the total energy is
    // non-increasing along the flow (checked at every step, up to RK4 error).
    for form in [PlantForm::Realistic, PlantForm::PaperForm] {
        let m = model(form);
        let act = ActuatorPosition::default();
        let cur = CurrentSample::default();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for case in 0..6 {
            let mut nu = random_nu(&mut rng, 0.5, 0.1);
            nu[0] = if case % 2 == 0 { 2.0 } else { -1.0 };
            let mut s = State::from_arrays([0.0, 0.0, 20.0, 0.1, -0.1, 0.0], nu.into());
            let energy = |s: &State| s.kinetic_energy(&m.mass) + potential(&m, s);
            let mut e = energy(&s);
            let e0 = e;
            for _ in 0..5_000 {
                s = rk4_step(&s, 0.02, |_, x| derivative(&m, x, &act, &cur));
                let e1 = energy(&s);
                assert!(
                    e1 <= e + 1e-9 * e0,
                    "{form:?} case {case}: energy rose {e} -> {e1}"
                );
                e = e1;
            }
            assert!(
                e < 0.5 * e0,
                "{form:?} case {case}: energy only fell to {e} of {e0}"
            );
        }
    }
}

/// Effective inertia of DOF `i` when the other DOFs of `dofs` are free (Schur complement,
/// 1 / (M_sub^-1)_ii), computed here from M directly.
fn effective_inertia(mass: &Matrix6<f64>, dofs: &[usize], i: usize) -> f64 {
    let n = dofs.len();
    let sub = nalgebra::DMatrix::from_fn(n, n, |a, b| mass[(dofs[a], dofs[b])]);
    let inv = sub.try_inverse().unwrap();
    let k = dofs.iter().position(|&d| d == i).unwrap();
    1.0 / inv[(k, k)]
}

/// Angular frequency of `angle(t)` from its zero crossings (linear interpolation).
fn measured_frequency(m: &Model, s0: State, angle: usize, t_end: f64) -> f64 {
    let act = ActuatorPosition::default();
    let cur = CurrentSample::default();
    let h = 0.01;
    let mut s = s0;
    let mut t = 0.0;
    let mut crossings = Vec::new();
    while t < t_end {
        let next = rk4_step(&s, h, |_, x| derivative(m, x, &act, &cur));
        let (a0, a1) = (s.eta[angle], next.eta[angle]);
        if a0 != 0.0 && a0.signum() != a1.signum() {
            crossings.push(t + h * a0 / (a0 - a1));
        }
        s = next;
        t += h;
    }
    let n = crossings.len() - 1;
    let half_periods = (crossings[n] - crossings[0]) / n as f64;
    std::f64::consts::PI / half_periods
}

#[test]
fn pitch_and_roll_oscillate_at_the_bg_restoring_frequency_without_damping() {
    let m = conservative(model(PlantForm::Realistic), true);
    let zw = m.z_g_m * m.weight_n;
    // Pitch: at rest the pitch DOF couples to surge (m15) and heave (m35) through M.
    let m55_eff = effective_inertia(&m.mass, &[0, 2, 4], 4);
    let w_pitch = (zw / m55_eff).sqrt();
    let s0 = State::from_arrays([0.0, 0.0, 10.0, 0.0, 0.05, 0.0], [0.0; 6]);
    let w_meas = measured_frequency(&m, s0, 4, 200.0);
    println!(
        "pitch: measured {w_meas:.5} rad/s, sqrt(z_g W / m55_eff) = {w_pitch:.5}, \
         sqrt(z_g W / m55) = {:.5}",
        (zw / m.mass[(4, 4)]).sqrt()
    );
    assert!(
        (w_meas / w_pitch - 1.0).abs() < 1e-3,
        "pitch {w_meas} vs {w_pitch}"
    );
    // Roll: couples to sway (M(2,4) = -m15) and, through m26, to yaw.
    let m44_eff = effective_inertia(&m.mass, &[1, 3, 5], 3);
    let w_roll = (zw / m44_eff).sqrt();
    let s0 = State::from_arrays([0.0, 0.0, 10.0, 0.05, 0.0, 0.0], [0.0; 6]);
    let w_meas = measured_frequency(&m, s0, 3, 40.0);
    println!(
        "roll: measured {w_meas:.5} rad/s, sqrt(z_g W / m44_eff) = {w_roll:.5}, \
         sqrt(z_g W / m44) = {:.5}",
        (zw / m.mass[(3, 3)]).sqrt()
    );
    assert!(
        (w_meas / w_roll - 1.0).abs() < 1e-3,
        "roll {w_meas} vs {w_roll}"
    );
}
