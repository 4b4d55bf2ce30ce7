//! A current across the track (plain and integral LOS) and a plant whose damping and fin
//! coefficients are 30 % off the firmware's model (README, "Faults, Monte Carlo, currents").
//!
//! The sensor frames carry the over-ground body velocity (guidance) and the DVL water-track
//! velocity (dynamics); the firmware estimates the current from the two and bridges
//! water-track outages with the estimate (`firmware::navigation`). Before that split the
//! over-ground velocity fed the yaw sliding surface and a 0.2 m/s cross current drove the
//! vehicle 370 m off the track.
//!
//! Longer runs: `host-sim run host-sim/scenarios/current-cross-track.toml` and
//! `host-sim run host-sim/scenarios/current-cross-track-ilos.toml`.

use host_sim::link::{InProcessLink, Link, LinkError};
use host_sim::report::Sample;
use host_sim::runner::{in_process_link, run, RunOptions, RunOutput};
use host_sim::scenario::{scenarios_dir, Scenario};
use host_sim::vehicle::Mismatch;
use integration_tests::run_captured;
use protocol::{encode_vehicle_bound, VehicleBound, VehicleDecoder, MAX_VEHICLE_BOUND_FRAME};
use std::time::Duration;

/// Removes the water-track velocity from every sensor frame from `from_seq` on: the DVL
/// loses its water track (or the navigation system never had one, `from_seq` = 0).
struct WaterTrackLoss {
    inner: InProcessLink,
    decoder: VehicleDecoder,
    from_seq: u32,
}

impl Link for WaterTrackLoss {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        let mut out = Vec::new();
        for m in self.decoder.feed(bytes).flatten() {
            let mut m = m;
            if let VehicleBound::Sensor(f) = &mut m {
                if f.seq >= self.from_seq {
                    f.water_velocity_body_mps = None;
                }
            }
            let mut buf = [0u8; MAX_VEHICLE_BOUND_FRAME];
            out.extend_from_slice(encode_vehicle_bound(&m, &mut buf).expect("fits"));
        }
        self.inner.send(&out)
    }
    fn recv(&mut self, out: &mut Vec<u8>, timeout: Duration) -> Result<usize, LinkError> {
        self.inner.recv(out, timeout)
    }
    fn board_time(&mut self, now_ms: u32) -> Result<(), LinkError> {
        self.inner.board_time(now_ms)
    }
    fn vehicle_key(&self) -> Option<host_sim::keys::KeyMaterial> {
        self.inner.vehicle_key()
    }
}

fn run_water_track_loss(name: &str, from_seq: u32) -> RunOutput {
    let s = Scenario::load(scenarios_dir().join(name)).expect("shipped scenario loads");
    let link = WaterTrackLoss {
        inner: in_process_link(&s).unwrap(),
        decoder: VehicleDecoder::new(),
        from_seq,
    };
    let opts = RunOptions {
        capture: false,
        timeout: Duration::ZERO,
        key: None,
    };
    run(&s, link, &opts, &mut |_| {}).expect("runs")
}

/// Plain-LOS steady offset under a cross current `vc` at surge speed `u` through the water
/// (Borhaug, Pavlov & Pettersen 2008): the vehicle crabs by `asin(vc / u)`, which the LOS
/// angle `atan(y / Delta)` must supply.
fn plain_los_theory(delta: f64, vc: f64, u: f64) -> f64 {
    delta * (vc / u).asin().tan()
}

fn run_file(name: &str) -> RunOutput {
    let s = Scenario::load(scenarios_dir().join(name)).expect("shipped scenario loads");
    run_captured(&s).expect("runs")
}

fn window(out: &RunOutput, from_s: f64) -> impl Iterator<Item = &Sample> {
    out.samples.iter().filter(move |x| x.t_s >= from_s)
}

fn mean_y(out: &RunOutput, from_s: f64) -> f64 {
    let (n, sum) = window(out, from_s).fold((0.0, 0.0), |(n, s), x| (n + 1.0, s + x.cross_track_m));
    sum / n
}

#[test]
fn plain_los_settles_at_the_theoretical_offset_under_a_cross_current() {
    let out = run_file("current-cross-track.toml");
    let theory = plain_los_theory(20.0, 0.2, 1.5);
    let y_ss = mean_y(&out, 300.0);
    let spread = window(&out, 300.0)
        .map(|x| (x.cross_track_m - y_ss).abs())
        .fold(0.0, f64::max);
    println!("plain LOS: y_ss {y_ss:.4} m (theory {theory:.4} m), spread {spread:.2e} m");
    // Measured: 2.6907 m (theory 2.6907 m), spread 4e-7 m. The target is 10 %; the
    // figure is within 1 %, held at 2 % here.
    // The current pushes east (+y); the vehicle settles down-current.
    assert!(
        ((y_ss - theory) / theory).abs() < 0.02,
        "y_ss {y_ss} m vs theory {theory} m"
    );
    assert!(spread < 0.01, "not steady: {spread} m");
}

#[test]
fn integral_los_removes_the_cross_current_offset_with_bounded_overshoot() {
    let out = run_file("current-cross-track-ilos.toml");
    let y_ss = mean_y(&out, 300.0);
    let worst = window(&out, 300.0)
        .map(|x| x.cross_track_m.abs())
        .fold(0.0, f64::max);
    let s = out
        .summary
        .cross_track
        .as_ref()
        .expect("one-leg run: whole-run figures");
    println!("integral LOS: mean y {y_ss:.4} m, max |y| after 300 s {worst:.4} m, {s:?}");
    // Measured: max |y| 0.0015 m after 300 s, overshoot 0.017 m (start 10 m off the track).
    assert!(worst < 0.05, "max |y| after 300 s {worst} m");
    assert!(s.overshoot_m < 0.5, "overshoot {} m", s.overshoot_m);
}

#[test]
fn case_study_converges_with_damping_and_fins_30_percent_off() {
    for damping in [0.7, 1.0, 1.3] {
        for fin in [0.7, 1.0, 1.3] {
            let mut s = Scenario::case_study().unwrap();
            s.mismatch = Mismatch { damping, fin };
            let out = run_captured(&s).expect("runs");
            let (y, z) = out
                .summary
                .whole_run()
                .expect("one-leg run: whole-run figures");
            let case = format!("damping x{damping}, fin x{fin}: {y:?} {z:?}");
            println!("{case}");
            // Nominal: y 78.4 s, z 101.4 s. Measured worst: y 93.9 s (damping x1.3),
            // z 121.6 s (damping x1.3, fin x0.7), final |z| 0.20 m (x0.7, x0.7).
            assert!(y.time_below_0_5m_s.is_some_and(|t| t <= 100.0), "{case}");
            assert!(z.time_below_0_5m_s.is_some_and(|t| t <= 130.0), "{case}");
            assert!(y.final_abs_m < 0.05 && z.final_abs_m < 0.25, "{case}");
            assert!(y.overshoot_m < 1.0 && z.overshoot_m < 1.0, "{case}");
            assert!(out.summary.max_abs_pitch_deg < 45.0, "{case}");
        }
    }
}

#[test]
fn a_lost_water_track_is_bridged_by_the_current_estimate() {
    // Water track until t = 200 s (seq 2000 at 10 Hz), then over-ground velocity only: the
    // firmware subtracts its held current estimate, so the plain-LOS offset stays.
    let theory = plain_los_theory(20.0, 0.2, 1.5);
    let out = run_water_track_loss("current-cross-track.toml", 2000);
    let y_ss = mean_y(&out, 300.0);
    println!("water track lost at 200 s: y_ss {y_ss:.4} m (theory {theory:.4} m)");
    assert!(((y_ss - theory) / theory).abs() < 0.05, "y_ss {y_ss} m");
    // Control: never a water track, so no estimate: the dynamics see the current as motion
    // through the water and the vehicle is pushed far off (measured: -370 m and drifting).
    let blind = run_water_track_loss("current-cross-track.toml", 0);
    let y_blind = mean_y(&blind, 300.0);
    println!("no water track at all: y {y_blind:.1} m");
    assert!(y_blind.abs() > 10.0 * theory, "y {y_blind} m");
}
