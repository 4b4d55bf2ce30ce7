//! Constant 3-D currents on a straight leg: integral LOS on both axes (firmware
//! `guidance::integral`) against plain LOS and its theoretical steady offsets.
//!
//! 0.3 m/s horizontal toward every 45 deg, each with +-0.05 m/s vertical (down positive), on a
//! 5 km north-going leg at 1.5 m/s through the water, 600 s from on the path. host-sim's
//! `[current] velocity_ned_mps` is already a 3-D NED vector (host-sim/src/environment.rs).

use firmware::DEFAULT_TUNING;
use host_sim::report::Sample;
use host_sim::runner::RunOutput;
use host_sim::scenario::{scenarios_dir, Scenario};
use integration_tests::run_captured;

const DELTA_M: f64 = 20.0;
const SPEED_MPS: f64 = 1.5;
const HORIZONTAL_MPS: f64 = 0.3;
const VERTICAL_MPS: f64 = 0.05;
/// The gain of host-sim/scenarios/current-cross-track-ilos.toml.
const GAIN: f32 = 0.2;

fn scenario(current_ned_mps: [f64; 3], gain: f32) -> Scenario {
    let mut s = Scenario::load(scenarios_dir().join("current-cross-track.toml"))
        .expect("shipped scenario loads");
    s.duration_s = 600.0;
    s.initial.position_ned_m = [0.0, 0.0, 100.0];
    s.current.velocity_ned_mps = current_ned_mps;
    s.tuning = Some(protocol::ControllerTuning {
        integral_los_gain: gain,
        ..DEFAULT_TUNING
    });
    s
}

/// The 16 currents: (direction the current flows toward, deg; vertical m/s; NED vector).
fn currents() -> Vec<(f64, f64, [f64; 3])> {
    let mut c = Vec::new();
    for k in 0..8 {
        let dir = f64::from(k) * 45.0;
        for w in [VERTICAL_MPS, -VERTICAL_MPS] {
            let (s, co) = dir.to_radians().sin_cos();
            c.push((dir, w, [HORIZONTAL_MPS * co, HORIZONTAL_MPS * s, w]));
        }
    }
    c
}

fn last_100_s(out: &RunOutput) -> Vec<&Sample> {
    let end = out.samples.last().map_or(0.0, |x| x.t_s);
    out.samples
        .iter()
        .filter(|x| x.t_s >= end - 100.0)
        .collect()
}

fn run(current: [f64; 3], gain: f32) -> RunOutput {
    let out = run_captured(&scenario(current, gain)).expect("runs");
    assert!(
        out.samples.last().is_some_and(|x| x.t_s > 599.0),
        "ran the full 600 s"
    );
    out
}

/// Plain-LOS steady offset (Børhaug, Pavlov & Pettersen 2008): the vehicle crabs by
/// `asin(V / u)`, which the LOS angle `atan(e / Delta)` must supply.
fn theory(v_mps: f64) -> f64 {
    DELTA_M * (v_mps / SPEED_MPS).asin().tan()
}

#[test]
fn integral_los_removes_both_offsets_for_currents_from_every_direction() {
    let mut worst = (0.0f64, 0.0f64);
    for (dir, w, c) in currents() {
        let out = run(c, GAIN);
        let tail = last_100_s(&out);
        let y = tail
            .iter()
            .map(|x| x.cross_track_m.abs())
            .fold(0.0, f64::max);
        let z = tail
            .iter()
            .map(|x| x.vertical_track_m.abs())
            .fold(0.0, f64::max);
        println!("integral: toward {dir:>3} deg, w {w:+.2}: max |y| {y:.4} m, max |z| {z:.4} m");
        assert!(y < 0.1 && z < 0.1, "{dir} deg, w {w}: |y| {y} m, |z| {z} m");
        worst = (worst.0.max(y), worst.1.max(z));
    }
    println!(
        "integral worst over the last 100 s: |y| {:.4} m, |z| {:.4} m",
        worst.0, worst.1
    );
}

#[test]
fn plain_los_keeps_the_theoretical_horizontal_offset() {
    for (dir, w, c) in currents() {
        let out = run(c, 0.0);
        let tail = last_100_s(&out);
        let n = tail.len() as f64;
        let y = tail.iter().map(|x| x.cross_track_m).sum::<f64>() / n;
        let z = tail.iter().map(|x| x.vertical_track_m).sum::<f64>() / n;
        // The leg runs north: y is east, so V_perp is the east component; the vehicle settles
        // down-current.
        let v_perp = c[1];
        let expect = theory(v_perp);
        // Vertical, not asserted: measured 0.746 m for 0.05 m/s against the crab theory's
        // 0.667 m (+12 %: holding a pitch angle the vehicle also heaves with its trim; the
        // same figure as before the vertical integral existed).
        let z_theory = theory(w);
        println!(
            "plain: toward {dir:>3} deg, w {w:+.2}: y {y:+.4} m (theory {expect:+.4}), \
             z {z:+.4} m (theory {z_theory:+.4})"
        );
        if v_perp.abs() > 1e-9 {
            assert!(
                ((y - expect) / expect).abs() < 0.1,
                "{dir} deg: y {y} vs {expect}"
            );
        } else {
            // Current along the leg: theory says no offset; held at 10 % of the smallest
            // nonzero offset here (0.3 m/s x sin 45 deg across: 2.89 m).
            let bound = 0.1 * theory(HORIZONTAL_MPS * core::f64::consts::FRAC_1_SQRT_2);
            assert!(y.abs() < bound, "{dir} deg: y {y} m");
        }
    }
}
