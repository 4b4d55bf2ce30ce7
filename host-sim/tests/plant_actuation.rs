//! Control forces and their sign conventions (params.rs module doc, hugin-1000-approx.toml
//! [actuation]: +delta_S trailing edge to port -> +Y, nose to port (N < 0); +delta_D
//! trailing edge down -> -Z, nose down (M < 0)), fin force ~ u|u| (realistic) or U0^2
//! (paper form), and the first response of the vehicle to each rudder.

use host_sim::actuators::{ActuatorDemand, ActuatorPosition};
use host_sim::environment::CurrentConfig;
use host_sim::plant::dynamics::{control_force, Model};
use host_sim::plant::{IntegratorConfig, Plant, PlantForm, State};
use host_sim::vehicle::hugin_1000;
use nalgebra::Vector6;

fn fin(rpm: f64, dive: f64, steer: f64) -> ActuatorPosition {
    ActuatorPosition {
        rpm,
        dive_rudder_rad: dive,
        steering_rudder_rad: steer,
    }
}

#[test]
fn fin_forces_follow_the_documented_signs_and_speed_laws() {
    let p = hugin_1000().unwrap();
    let l = f64::from(p.actuation.fin_lift_per_u2) * f64::from(p.actuation.fin_scale);
    let xf = f64::from(p.actuation.x_fin_m);
    let u0 = f64::from(p.reference_speed_mps);
    let d = 0.1;
    for (form, u, speed2) in [
        (PlantForm::Realistic, 1.25, 1.25 * 1.25),
        (PlantForm::Realistic, -1.0, -1.0),
        (PlantForm::Realistic, 0.0, 0.0),
        (PlantForm::PaperForm, 1.25, u0 * u0),
        (PlantForm::PaperForm, 0.0, u0 * u0),
    ] {
        let m = Model::new(&p, form).unwrap();
        let nu = Vector6::new(u, 0.0, 0.0, 0.0, 0.0, 0.0);
        let t = control_force(&m, &nu, &fin(0.0, 0.0, d));
        let want = Vector6::new(0.0, l * speed2 * d, 0.0, 0.0, 0.0, xf * l * speed2 * d);
        assert!(
            (t - want).norm() < 1e-9,
            "{form:?} u = {u}: steering {t:?} vs {want:?}"
        );
        let t = control_force(&m, &nu, &fin(0.0, d, 0.0));
        let want = Vector6::new(0.0, 0.0, -l * speed2 * d, 0.0, xf * l * speed2 * d, 0.0);
        assert!(
            (t - want).norm() < 1e-9,
            "{form:?} u = {u}: dive {t:?} vs {want:?}"
        );
        if speed2 > 0.0 {
            let ts = control_force(&m, &nu, &fin(0.0, 0.0, d));
            let td = control_force(&m, &nu, &fin(0.0, d, 0.0));
            assert!(ts[1] > 0.0 && ts[5] < 0.0, "+delta_S: +Y, nose to port");
            assert!(td[2] < 0.0 && td[4] < 0.0, "+delta_D: -Z, nose down");
        }
        // Thrust T = K_n n|n| along x only.
        let t = control_force(&m, &nu, &fin(-150.0, 0.0, 0.0));
        let k = f64::from(p.actuation.thrust_per_rpm2);
        assert!((t - Vector6::new(-k * 150.0 * 150.0, 0.0, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-9);
    }
}

#[test]
fn the_vehicle_first_turns_the_way_the_rudders_say() {
    // Cruising at 2 m/s; a small rudder for 2 s. Yaw and pitch are open-loop unstable, so only
    // the initial response is a sign check: +delta_S -> nose to port (r < 0, yaw falls),
    // +delta_D -> nose down (theta < 0), then the vehicle goes deeper.
    let p = hugin_1000().unwrap();
    for (dive, steer) in [(0.0, 0.05), (0.05, 0.0)] {
        let mut plant = Plant::new(
            &p,
            PlantForm::Realistic,
            &IntegratorConfig::default(),
            &CurrentConfig::default(),
            State::from_arrays(
                [0.0, 0.0, 30.0, 0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            ),
        )
        .unwrap();
        plant.set_actuator_position(fin(153.0, dive, steer));
        for _ in 0..20 {
            plant
                .step(
                    &ActuatorDemand {
                        rpm: 153.0,
                        dive_rudder_rad: dive,
                        steering_rudder_rad: steer,
                    },
                    0.1,
                )
                .unwrap();
        }
        let s = plant.state();
        if steer > 0.0 {
            assert!(s.nu[5] < 0.0 && s.eta[5] < 0.0, "steering: r = {}", s.nu[5]);
        } else {
            assert!(s.nu[4] < 0.0 && s.eta[4] < 0.0, "dive: q = {}", s.nu[4]);
        }
        for _ in 0..100 {
            plant
                .step(
                    &ActuatorDemand {
                        rpm: 153.0,
                        ..Default::default()
                    },
                    0.1,
                )
                .unwrap();
        }
        if dive > 0.0 {
            assert!(
                plant.state().eta[2] > 30.1,
                "depth {}",
                plant.state().eta[2]
            );
        }
    }
}

#[test]
fn no_initial_wrong_way_in_attitude_at_low_speed() {
    // The engagement speed of the case study (0.3 m/s) and its cruise (1.25 m/s): from the
    // first 10 Hz step on, a steering rudder moves the yaw and a dive rudder the pitch only the
    // way the rudder says (the lateral and vertical position may first go the other way; the
    // angles do not, so the attitude response is minimum phase).
    let p = hugin_1000().unwrap();
    for u in [0.3, 1.25] {
        for (dive, steer) in [(0.0, 0.35), (0.35, 0.0), (0.0, -0.35), (-0.35, 0.0)] {
            let mut plant = Plant::new(
                &p,
                PlantForm::Realistic,
                &IntegratorConfig::default(),
                &CurrentConfig::default(),
                State::from_arrays(
                    [0.0, 0.0, 30.0, 0.0, 0.0, 0.0],
                    [u, 0.0, 0.0, 0.0, 0.0, 0.0],
                ),
            )
            .unwrap();
            plant.set_actuator_position(fin(0.0, dive, steer));
            // +delta_S: yaw falls; +delta_D: pitch falls.
            let (index, sign) = if steer != 0.0 {
                (5, -f64::signum(steer))
            } else {
                (4, -f64::signum(dive))
            };
            for k in 0..20 {
                let demand = ActuatorDemand {
                    rpm: 0.0,
                    dive_rudder_rad: dive,
                    steering_rudder_rad: steer,
                };
                plant.step(&demand, 0.1).unwrap();
                let angle = plant.state().eta[index];
                assert!(
                    angle * sign > 0.0,
                    "u {u}, rudder ({dive}, {steer}), step {k}: angle {angle}"
                );
            }
        }
    }
}
