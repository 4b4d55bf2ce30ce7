//! A current across the track (plain and integral LOS) and a plant whose damping and fin
//! coefficients are 30 % off the firmware's model (issue 6).
//!
//! **Currents fail today** (both tests ignored with the measured values): the firmware feeds
//! the DVL's over-ground body velocity into the yaw sliding surface (`v`, desired 0) and the
//! speed-scheduled model as if it were water-relative. Under a current these differ by the
//! current, so the controller turns the wrong way: a 0.05 m/s cross current gives y = -14 m
//! (up-current; theory +0.67 m), 0.1 m/s gives -80 m, 0.2 m/s drifts away (-370 m at
//! 300-400 s, still growing); a 0.2 m/s along-track current oscillates between -34 and
//! +12 m. Zero current: |y| < 1e-10 m. With the sensor frames' velocity made
//! water-relative (what a DVL water track gives; [`WaterTrack`] below) the loop handles the
//! current: plain LOS settles steadily at +4.01 m (theory 2.69 m, 49 % more), integral LOS
//! at 0.037 m mean (max 0.065 m) over 300-400 s.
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

/// Rewrites each sensor frame's body velocity from over ground to through the water,
/// `v_r = v - R^T v_c` (Fossen (2011) section 8.3), as a DVL water track would measure it.
struct WaterTrack {
    inner: InProcessLink,
    decoder: VehicleDecoder,
    current_ned_mps: [f32; 3],
}

impl Link for WaterTrack {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        let mut out = Vec::new();
        for m in self.decoder.feed(bytes).flatten() {
            let mut m = m;
            if let VehicleBound::Sensor(f) = &mut m {
                let [phi, theta, psi] = f.attitude_rad;
                // Columns of R(phi, theta, psi) are the body axes in NED: (R^T v_c)_i = col_i . v_c.
                let e = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
                for (i, axis) in e.iter().enumerate() {
                    let col = firmware::autopilot::body_to_ned(phi, theta, psi, axis);
                    let vc: f32 = col
                        .iter()
                        .zip(&self.current_ned_mps)
                        .map(|(a, b)| a * b)
                        .sum();
                    f.velocity_body_mps[i] -= vc;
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
}

fn run_water_track(name: &str) -> RunOutput {
    let s = Scenario::load(scenarios_dir().join(name)).expect("shipped scenario loads");
    let link = WaterTrack {
        inner: in_process_link(&s).unwrap(),
        decoder: VehicleDecoder::new(),
        current_ned_mps: s.current.velocity_ned_mps.map(|x| x as f32),
    };
    let opts = RunOptions {
        capture: false,
        timeout: Duration::ZERO,
    };
    run(&s, link, &opts, &mut |_| {}).expect("runs")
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
#[ignore = "firmware: measured mean y -370 m over 300-400 s and drifting (theory +2.69 m); \
            over-ground DVL velocity used as water-relative in the yaw loop, see module docs"]
fn plain_los_settles_at_the_theoretical_offset_under_a_cross_current() {
    let out = run_file("current-cross-track.toml");
    let (delta, vc, u) = (20.0f64, 0.2f64, 1.5f64);
    let theory = delta * (vc / u).asin().tan();
    let y_ss = mean_y(&out, 300.0);
    let spread = window(&out, 300.0)
        .map(|x| (x.cross_track_m - y_ss).abs())
        .fold(0.0, f64::max);
    println!("plain LOS: y_ss {y_ss:.4} m (theory {theory:.4} m), spread {spread:.4} m");
    // The current pushes east (+y); the vehicle settles down-current.
    assert!(
        ((y_ss - theory) / theory).abs() < 0.10,
        "y_ss {y_ss} m vs theory {theory} m"
    );
    assert!(spread < 0.05, "not steady: {spread} m");
}

#[test]
#[ignore = "firmware: measured mean y -370 m over 300-400 s (gain 0.2; the integral is reset \
            outside the 15 m corridor); same cause as the plain-LOS case"]
fn integral_los_removes_the_cross_current_offset_with_bounded_overshoot() {
    let out = run_file("current-cross-track-ilos.toml");
    let y_ss = mean_y(&out, 300.0);
    let worst = window(&out, 300.0)
        .map(|x| x.cross_track_m.abs())
        .fold(0.0, f64::max);
    let s = &out.summary.cross_track;
    println!("integral LOS: mean y {y_ss:.4} m, max |y| after 300 s {worst:.4} m, {s:?}");
    assert!(worst < 0.05, "max |y| after 300 s {worst} m");
    assert!(s.overshoot_m < 2.0, "overshoot {} m", s.overshoot_m);
}

#[test]
fn case_study_converges_with_damping_and_fins_30_percent_off() {
    for damping in [0.7, 1.0, 1.3] {
        for fin in [0.7, 1.0, 1.3] {
            let mut s = Scenario::case_study().unwrap();
            s.mismatch = Mismatch { damping, fin };
            let out = run_captured(&s).expect("runs");
            let y = &out.summary.cross_track;
            let z = &out.summary.vertical_track;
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
fn with_water_relative_velocity_the_loop_handles_the_cross_current() {
    // The diagnosis of the ignored tests above: the same scenarios, velocity through water.
    let theory = 20.0 * (0.2f64 / 1.5).asin().tan();
    let plain = run_water_track("current-cross-track.toml");
    let y_ss = mean_y(&plain, 300.0);
    let spread = window(&plain, 300.0)
        .map(|x| (x.cross_track_m - y_ss).abs())
        .fold(0.0, f64::max);
    println!(
        "water track, plain LOS: y_ss {y_ss:.4} m (theory {theory:.4} m), spread {spread:.2e}"
    );
    // Steady, on the down-current side, within 1.6x the theory (measured 4.01 m).
    assert!(spread < 0.01, "not steady: {spread} m");
    assert!(y_ss > theory && y_ss < 1.6 * theory, "y_ss {y_ss} m");
    let ilos = run_water_track("current-cross-track-ilos.toml");
    let worst = window(&ilos, 300.0)
        .map(|x| x.cross_track_m.abs())
        .fold(0.0, f64::max);
    let s = &ilos.summary.cross_track;
    println!("water track, integral LOS: max |y| after 300 s {worst:.4} m, {s:?}");
    assert!(worst < 0.1 && s.final_abs_m < 0.05, "{s:?}");
    assert!(s.overshoot_m < 0.5, "{s:?}");
}
