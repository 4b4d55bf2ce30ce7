//! Ocean current through the water-relative velocity (Fossen (2011) section 8.3): a uniform
//! constant current is a Galilean change of frame for the relative motion, and a vehicle at
//! rest without thrust is carried along until it moves with the current.

use host_sim::actuators::{ActuatorDemand, ActuatorPosition};
use host_sim::environment::{CurrentConfig, CurrentVariation};
use host_sim::plant::kinematics::EulerTrig;
use host_sim::plant::{IntegratorConfig, Plant, PlantForm, State};
use host_sim::vehicle::hugin_1000;
use nalgebra::{Vector3, Vector6};

fn plant(current: CurrentConfig, s0: State) -> Plant {
    Plant::new(
        &hugin_1000().unwrap(),
        PlantForm::Realistic,
        &IntegratorConfig::default(),
        &current,
        s0,
    )
    .unwrap()
}

fn body_current(s: &State, vc: &Vector3<f64>) -> Vector6<f64> {
    let b = EulerTrig::from_eta(&s.eta).rotation().transpose() * vc;
    Vector6::new(b[0], b[1], b[2], 0.0, 0.0, 0.0)
}

#[test]
fn constant_current_is_a_galilean_change_of_frame() {
    // Same relative initial condition, same inputs: with current v_c the pose is the no-current
    // pose plus v_c t, the attitude and the relative velocity are identical.
    let vc = Vector3::new(0.4, -0.3, 0.05);
    let eta0 = [10.0, 20.0, 30.0, 0.05, -0.1, 0.7];
    let nu_r0 = [1.5, 0.1, -0.05, 0.01, 0.02, 0.03];
    let a0 = State::from_arrays(eta0, nu_r0);
    let mut b0 = a0;
    b0.nu += body_current(&a0, &vc);
    let mut a = plant(CurrentConfig::default(), a0);
    let cfg = CurrentConfig {
        velocity_ned_mps: vc.into(),
        variation: CurrentVariation::Constant,
    };
    let mut b = plant(cfg, b0);
    for p in [&mut a, &mut b] {
        p.set_actuator_position(ActuatorPosition {
            rpm: 140.0,
            ..Default::default()
        });
    }
    let demand = ActuatorDemand {
        rpm: 140.0,
        dive_rudder_rad: 0.03,
        steering_rudder_rad: -0.05,
    };
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..1000 {
        a.step(&demand, 0.1).unwrap();
        b.step(&demand, 0.1).unwrap();
        let (sa, sb) = (a.state(), b.state());
        let dp = (sb.position_ned() - sa.position_ned() - vc * b.time_s()).norm();
        let da = (sb.attitude() - sa.attitude()).norm();
        let dv = (sb.nu - body_current(sb, &vc) - sa.nu).norm();
        assert!((b.relative_velocity() - a.relative_velocity()).norm() < 1e-6);
        worst = (worst.0.max(dp), worst.1.max(da), worst.2.max(dv));
    }
    println!(
        "Galilean check over 100 s: |dp| {:.2e} m, |dTheta| {:.2e} rad, |dnu_r| {:.2e}",
        worst.0, worst.1, worst.2
    );
    assert!(
        worst.0 < 1e-6 && worst.1 < 1e-9 && worst.2 < 1e-9,
        "{worst:?}"
    );
    // The turn really happened (so the check covers the rotating-frame term omega x v_c).
    assert!((a.state().eta[5] - 0.7).abs() > 0.5);
}

#[test]
fn vehicle_at_rest_without_thrust_drifts_with_the_current() {
    let vc = Vector3::new(0.3, 0.2, 0.02);
    let s0 = State::at_rest([0.0, 0.0, 50.0], 0.0);
    let mut p = plant(
        CurrentConfig {
            velocity_ned_mps: vc.into(),
            ..Default::default()
        },
        s0,
    );
    let mut rel_speed = Vec::new();
    for k in 0..30_000 {
        p.step(&ActuatorDemand::default(), 0.1).unwrap();
        if k % 1000 == 999 {
            rel_speed.push((p.state().velocity_ned() - vc).norm());
        }
    }
    let end = *rel_speed.last().unwrap();
    println!(
        "|v_ground - v_c| every 100 s (m/s, |v_c| = {:.3}): {:?}",
        vc.norm(),
        rel_speed
            .iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
    );
    // Only quadratic drag acts at zero relative surge speed (no lift without flow), so the
    // approach is algebraic, not exponential: u_r ~ m11 / (d1u t). After 3000 s less than
    // 5 % of the current remains, and the remainder keeps shrinking.
    assert!(end < 0.05 * vc.norm(), "{end}");
    assert!(
        rel_speed.windows(2).skip(2).all(|w| w[1] <= w[0]),
        "{rel_speed:?}"
    );
    // The displacement is that of the current minus the initial lag.
    let disp = p.state().position_ned() - Vector3::new(0.0, 0.0, 50.0);
    assert!((disp - vc * p.time_s()).norm() < 0.2 * vc.norm() * p.time_s());
}

#[test]
fn slowly_varying_current_is_followed_by_a_drifting_vehicle() {
    // Gauss-Markov current; a neutral vehicle without thrust that already moves with the
    // current keeps moving with it: the relative velocity stays zero (the model carries a
    // neutral vehicle like the surrounding water, plant::dynamics design note), which needs
    // the R^T v_c_dot term of nu_c_dot.
    let cfg = CurrentConfig {
        velocity_ned_mps: [0.2, 0.0, 0.0],
        variation: CurrentVariation::GaussMarkov {
            sigma_ned_mps: [0.1, 0.1, 0.01],
            time_constant_s: 60.0,
            knot_interval_s: 1.0,
            seed: 5,
        },
    };
    let mut s0 = State::at_rest([0.0, 0.0, 40.0], 0.3);
    s0.nu += body_current(&s0, &Vector3::new(0.2, 0.0, 0.0));
    let mut p = plant(cfg, s0);
    let mut max_rel = 0.0f64;
    let mut max_current_change = 0.0f64;
    for _ in 0..3000 {
        p.step(&ActuatorDemand::default(), 0.1).unwrap();
        max_rel = max_rel.max(p.relative_velocity().norm());
        max_current_change =
            max_current_change.max((p.current_ned() - Vector3::new(0.2, 0.0, 0.0)).norm());
    }
    println!("varying current: max |nu_r| {max_rel:.2e}, current deviation up to {max_current_change:.3} m/s");
    assert!(max_current_change > 0.05, "the current did vary");
    assert!(max_rel < 1e-9, "{max_rel}");
}
