//! Plant speed sanity (a measurement, not a timed test: it asserts only that the run is
//! sane). Run with
//! `cargo test --release -p host-sim --test plant_speed -- --ignored --nocapture`.

use std::hint::black_box;
use std::time::Instant;

use host_sim::actuators::{ActuatorDemand, ActuatorPosition};
use host_sim::environment::{CurrentConfig, CurrentVariation};
use host_sim::plant::{IntegratorConfig, Plant, PlantForm, State};
use host_sim::sensors::SensorModel;
use host_sim::vehicle::hugin_1000;

#[test]
#[ignore = "measurement; run in release with --ignored --nocapture"]
fn simulate_150_s_at_10_hz_with_default_substeps() {
    let p = hugin_1000().unwrap();
    let current = CurrentConfig {
        velocity_ned_mps: [0.1, 0.05, 0.0],
        variation: CurrentVariation::GaussMarkov {
            sigma_ned_mps: [0.05, 0.05, 0.0],
            time_constant_s: 100.0,
            knot_interval_s: 1.0,
            seed: 1,
        },
    };
    let integ = IntegratorConfig::default();
    let runs = 200;
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    for _ in 0..runs {
        let t = Instant::now();
        let mut plant = Plant::new(
            &p,
            PlantForm::Realistic,
            &integ,
            &current,
            State::from_arrays([0.0, 50.0, 30.0, 0.0, 0.0, 0.0], [0.0; 6]),
        )
        .unwrap();
        plant.set_actuator_position(ActuatorPosition::default());
        let mut sensors = SensorModel::ideal();
        for k in 0..1500u32 {
            let f = sensors.measure(k, plant.time_s(), plant.state(), &plant.current_ned());
            // A crude stand-in for the autopilot: fixed RPM, rudders from the frame.
            let demand = ActuatorDemand {
                rpm: 120.0,
                dive_rudder_rad: 0.1 * f64::from(f.attitude_rad[1]),
                steering_rudder_rad: -0.2 * f64::from(f.rates_body_radps[2]),
            };
            plant.step(black_box(&demand), 0.1).unwrap();
        }
        black_box(plant.state());
        let dt = t.elapsed().as_secs_f64();
        best = best.min(dt);
        total += dt;
        assert!(plant.state().nu[0] > 0.5);
    }
    let mean = total / f64::from(runs);
    println!(
        "150 s at 10 Hz, {} sub-steps: best {:.3} ms, mean {:.3} ms per run; {:.0}x real time (best), {:.0}x (mean)",
        integ.substeps,
        best * 1e3,
        mean * 1e3,
        150.0 / best,
        150.0 / mean
    );
}
