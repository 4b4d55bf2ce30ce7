//! Equilibria against analytic values: neutral buoyancy at rest, steady surge speed at
//! constant thrust (T = d11 u + d1u u|u|, Børhaug & Pettersen (2005) section VI D(nu)), and
//! the return to upright under BG restoring (Fossen (2011) eq. (4.6)).

use host_sim::actuators::{ActuatorDemand, ActuatorPosition};
use host_sim::environment::{CurrentConfig, CurrentSample};
use host_sim::plant::dynamics::{derivative, Model};
use host_sim::plant::{IntegratorConfig, Plant, PlantForm, State};
use host_sim::vehicle::hugin_1000;

#[test]
fn neutral_buoyancy_at_rest_is_an_equilibrium() {
    let p = hugin_1000().unwrap();
    assert_eq!(
        p.mass.weight_n, p.mass.buoyancy_n,
        "shipped HUGIN is neutral"
    );
    for form in [PlantForm::Realistic, PlantForm::PaperForm] {
        let m = Model::new(&p, form).unwrap();
        for (pos, yaw) in [
            ([0.0, 0.0, 0.0], 0.0),
            ([123.0, -45.0, 300.0], 2.5),
            ([1.0, 2.0, 3.0], -3.0),
        ] {
            let d = derivative(
                &m,
                &State::at_rest(pos, yaw),
                &ActuatorPosition {
                    rpm: 0.0,
                    dive_rudder_rad: 0.2, // no flow, no fin force (realistic); see below
                    steering_rudder_rad: 0.0,
                },
                &CurrentSample::default(),
            );
            if form == PlantForm::Realistic {
                assert_eq!(d.eta.norm() + d.nu.norm(), 0.0, "{form:?}: {d:?}");
            }
            let d = derivative(
                &m,
                &State::at_rest(pos, yaw),
                &ActuatorPosition::default(),
                &CurrentSample::default(),
            );
            assert_eq!(d.eta.norm() + d.nu.norm(), 0.0, "{form:?}: {d:?}");
        }
    }
    // And it stays there for 100 s of plant stepping.
    let mut plant = Plant::new(
        &p,
        PlantForm::Realistic,
        &IntegratorConfig::default(),
        &CurrentConfig::default(),
        State::at_rest([5.0, 6.0, 7.0], 0.4),
    )
    .unwrap();
    for _ in 0..1000 {
        plant.step(&ActuatorDemand::default(), 0.1).unwrap();
    }
    assert_eq!(*plant.state(), State::at_rest([5.0, 6.0, 7.0], 0.4));
}

/// Analytic steady surge speed: solve T = d11 u + d1u u|u| for u.
fn steady_speed(d11: f64, d1u: f64, thrust: f64) -> f64 {
    let t = thrust.abs();
    let u = (-d11 + (d11 * d11 + 4.0 * d1u * t).sqrt()) / (2.0 * d1u);
    u * thrust.signum()
}

#[test]
fn steady_surge_speed_matches_the_analytic_value() {
    let p = hugin_1000().unwrap();
    for (form, d11, rpm) in [
        (PlantForm::Realistic, 0.0, 153.0),
        (PlantForm::Realistic, 0.0, 230.0),
        (PlantForm::Realistic, 0.0, -120.0), // reverse: damping stays dissipative
        (PlantForm::PaperForm, 0.0, 100.0),
        (PlantForm::Realistic, 60.0, 153.0), // with a linear term (MSS-style low-speed d11)
    ] {
        let mut m = Model::new(&p, form).unwrap();
        m.d11 = d11;
        // Straight flight is an unstable equilibrium of the scaled-REMUS vehicle (Munk
        // moment beats the fins, VEHICLE-DATA.md), and the m15 surge-pitch coupling excites
        // it while the vehicle accelerates. Stronger fins (the file's documented fin_scale
        // knob, about 2.5 for directional stability) make it stable; the steady surge speed
        // does not depend on the fins.
        m.fin_lift *= 3.0;
        if rpm < 0.0 {
            // In reverse the fins lead and the vehicle is directionally unstable whatever the
            // fin size (physically right); without the m15 coupling nothing excites the
            // lateral modes, so the reverse case flies straight by symmetry.
            let mut mass = m.mass;
            for (i, j) in [(0, 4), (4, 0), (1, 3), (3, 1)] {
                mass[(i, j)] = 0.0;
            }
            m.set_mass(mass).unwrap();
        }
        let limits = host_sim::actuators::ActuatorLimits::from_params(&p);
        let mut plant = Plant::from_parts(
            m,
            limits,
            &IntegratorConfig::default(),
            host_sim::environment::OceanCurrent::constant([0.0; 3]),
            State::at_rest([0.0, 0.0, 50.0], 0.0),
        )
        .unwrap();
        let demand = ActuatorDemand {
            rpm,
            ..Default::default()
        };
        for _ in 0..6000 {
            plant.step(&demand, 0.1).unwrap();
        }
        let thrust = m.thrust_per_rpm2 * rpm * rpm.abs();
        let u_expected = steady_speed(d11, m.d1u, thrust);
        let s = plant.state();
        println!(
            "{form:?} d11 = {d11}, {rpm} RPM: T = {thrust:.2} N, u = {:.6} m/s, analytic {u_expected:.6}",
            s.nu[0]
        );
        assert!(
            (s.nu[0] - u_expected).abs() < 1e-4 * u_expected.abs(),
            "u = {}",
            s.nu[0]
        );
        // Straight and level: no sway, heave, rotation.
        assert!(s.nu.rows(1, 5).norm() < 1e-9, "{:?}", s.nu);
        assert!(s.eta.rows(3, 3).norm() < 1e-9, "{:?}", s.eta);
    }
}

#[test]
fn pitched_and_rolled_vehicle_returns_upright() {
    let p = hugin_1000().unwrap();
    let mut plant = Plant::new(
        &p,
        PlantForm::Realistic,
        &IntegratorConfig::default(),
        &CurrentConfig::default(),
        State::from_arrays([0.0, 0.0, 30.0, 0.3, 0.25, 1.0], [0.0; 6]),
    )
    .unwrap();
    let mut peak_late = (0.0f64, 0.0f64);
    for k in 0..6000 {
        plant.step(&ActuatorDemand::default(), 0.1).unwrap();
        if k >= 5000 {
            let e = plant.state().eta;
            peak_late = (peak_late.0.max(e[3].abs()), peak_late.1.max(e[4].abs()));
        }
    }
    println!(
        "after 500-600 s: |roll| <= {:.2e} rad, |pitch| <= {:.4} rad (from 0.3, 0.25)",
        peak_late.0, peak_late.1
    );
    // Roll has linear damping d44 (zeta 0.3): gone. Pitch at zero speed has only the
    // quadratic M_q|q| damping (no lift without flow), so it decays like 1/t, slowly.
    assert!(peak_late.0 < 1e-6, "roll {}", peak_late.0);
    assert!(peak_late.1 < 0.25 * 0.5, "pitch {}", peak_late.1);
}
