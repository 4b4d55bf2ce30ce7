//! Integration accuracy: halving the RK4 step changes a 100 s open-loop trajectory with
//! fixed rudders by < 1 cm; the step error shrinks at RK4's fourth order.

use host_sim::actuators::{ActuatorDemand, ActuatorPosition};
use host_sim::environment::CurrentConfig;
use host_sim::plant::{IntegratorConfig, Plant, PlantForm, State};
use host_sim::vehicle::hugin_1000;

/// 100 s at 10 Hz from cruise with fixed rudders; returns the sampled positions.
fn run(form: PlantForm, substeps: u32, rudders_deg: (f64, f64)) -> Vec<nalgebra::Vector3<f64>> {
    let p = hugin_1000().unwrap();
    let mut plant = Plant::new(
        &p,
        form,
        &IntegratorConfig { substeps },
        &CurrentConfig::default(),
        State::from_arrays(
            [0.0, 0.0, 30.0, 0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ),
    )
    .unwrap();
    plant.set_actuator_position(ActuatorPosition {
        rpm: 153.0,
        ..Default::default()
    });
    let demand = ActuatorDemand {
        rpm: 153.0,
        dive_rudder_rad: rudders_deg.0.to_radians(),
        steering_rudder_rad: rudders_deg.1.to_radians(),
    };
    (0..1000)
        .map(|_| {
            plant.step(&demand, 0.1).unwrap();
            plant.state().position_ned()
        })
        .collect()
}

fn max_diff(a: &[nalgebra::Vector3<f64>], b: &[nalgebra::Vector3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
}

#[test]
fn halving_the_step_changes_a_100_s_trajectory_by_less_than_a_centimetre() {
    let default = IntegratorConfig::default().substeps;
    for form in [PlantForm::Realistic, PlantForm::PaperForm] {
        for rudders in [(-2.0, 3.0), (5.0, -10.0)] {
            let a = run(form, default, rudders);
            let b = run(form, 2 * default, rudders);
            let c = run(form, 4 * default, rudders);
            let d_ab = max_diff(&a, &b);
            let d_bc = max_diff(&b, &c);
            let travelled = a.last().unwrap().norm();
            println!(
                "{form:?} rudders {rudders:?} deg: substeps {default} vs {}: {d_ab:.2e} m, {} vs {}: \
                 {d_bc:.2e} m (ratio {:.1}); end point {:.1} m from start",
                2 * default,
                2 * default,
                4 * default,
                d_ab / d_bc,
                travelled
            );
            assert!(d_ab < 0.01, "{form:?} {rudders:?}: {d_ab} m");
            // The trajectory really manoeuvres (not a trivially straight line).
            assert!(a.iter().any(|p| p[1].abs() > 10.0), "no turn");
            // Convergence: RK4 divides the difference by 16 per halving on smooth stretches;
            // the rudder-slew corners inside a sub-step (input only piecewise smooth) are
            // second order, so require at least a factor 3 (while above round-off).
            if d_bc > 1e-9 {
                assert!(d_ab / d_bc > 3.0, "order ratio {}", d_ab / d_bc);
            }
        }
    }
}

#[test]
fn even_one_substep_per_control_period_is_accurate_to_a_millimetre() {
    // A documented margin rather than a requirement: at h = 100 ms the open-loop trajectory
    // is still within 1 mm of the h = 5 ms one; the default of 5 sub-steps leaves room for
    // closed-loop rudder activity (every command a new slew corner).
    let a = run(PlantForm::Realistic, 1, (-2.0, 3.0));
    let b = run(PlantForm::Realistic, 20, (-2.0, 3.0));
    let d = max_diff(&a, &b);
    println!("1 vs 20 sub-steps: {d:.3e} m");
    assert!(d < 1e-3, "{d}");
}

#[test]
fn nan_demands_are_flown_as_neutral_and_counted() {
    // A NaN command must not reach the state: the plant flies it as 0 RPM / 0 rad, exactly
    // like an explicit neutral command, and counts it.
    let p = hugin_1000().unwrap();
    let s0 = State::from_arrays(
        [0.0, 0.0, 30.0, 0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let mk = || {
        let mut plant = Plant::new(
            &p,
            PlantForm::Realistic,
            &IntegratorConfig::default(),
            &CurrentConfig::default(),
            s0,
        )
        .unwrap();
        plant.set_actuator_position(ActuatorPosition {
            rpm: 153.0,
            dive_rudder_rad: 0.05,
            steering_rudder_rad: -0.05,
        });
        plant
    };
    let (mut a, mut b) = (mk(), mk());
    let nan = ActuatorDemand {
        rpm: f64::NAN,
        dive_rudder_rad: f64::NAN,
        steering_rudder_rad: f64::NAN,
    };
    for _ in 0..100 {
        a.step(&nan, 0.1).unwrap();
        b.step(&ActuatorDemand::default(), 0.1).unwrap();
    }
    assert_eq!(a.state(), b.state());
    assert!(a.state().nu.iter().all(|x| x.is_finite()));
    assert_eq!(a.actuators().non_finite_counts().total(), 300);
    assert_eq!(b.actuators().non_finite_counts().total(), 0);
}
