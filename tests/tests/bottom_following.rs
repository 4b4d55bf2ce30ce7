//! Bottom following and operational limits, closed loop on the realistic plant. The firmware
//! knows only the DVL altitude in the sensor frame; the truth (altitude above the seabed under
//! the vehicle) comes from the plant and the scenario's seabed.
//!
//! Longer run with plots: `host-sim run host-sim/scenarios/bottom-following.toml`.

use host_sim::report::Sample;
use host_sim::runner::RunOutput;
use host_sim::scenario::{scenarios_dir, Scenario};
use integration_tests::run_captured;
use protocol::FailsafeReason;

/// Convergence allowance from the start of the altitude leg, s.
const CONVERGED_AFTER_S: f64 = 150.0;

fn shipped(name: &str) -> Scenario {
    Scenario::load(scenarios_dir().join(name)).expect("shipped scenario loads")
}

/// The shipped bottom-following scenario at `speed_mps` (leg speed and initial surge).
fn bottom_following(speed_mps: f64) -> Scenario {
    let mut s = shipped("bottom-following.toml");
    for w in &mut s.mission.waypoints {
        w.speed_mps = speed_mps;
    }
    s.initial.velocity_body_mps[0] = speed_mps;
    s
}

/// Altitude error (truth minus commanded), RMS after convergence, and the minimum altitude
/// over the whole run.
fn altitude_figures(out: &RunOutput, commanded_m: f64) -> (f64, f64) {
    let tracked: Vec<&Sample> = out
        .samples
        .iter()
        .filter(|r| r.t_s >= CONVERGED_AFTER_S && r.mode_name() == "tracking")
        .collect();
    assert!(tracked.len() > 1000, "{} samples", tracked.len());
    let rms = (tracked
        .iter()
        .map(|r| (r.altitude_m - commanded_m).powi(2))
        .sum::<f64>()
        / tracked.len() as f64)
        .sqrt();
    let min = out
        .samples
        .iter()
        .map(|r| r.altitude_m)
        .fold(f64::INFINITY, f64::min);
    (rms, min)
}

fn run(s: &Scenario) -> RunOutput {
    run_captured(s).expect("the run ends without seabed contact")
}

#[test]
fn bottom_following_at_1_5_and_2_0_mps_holds_10_m() {
    for speed in [1.5, 2.0] {
        let out = run(&bottom_following(speed));
        let (rms, min) = altitude_figures(&out, 10.0);
        println!("{speed} m/s: altitude RMS error {rms:.3} m after {CONVERGED_AFTER_S} s, min altitude {min:.2} m");
        assert!(rms <= 1.0, "{speed} m/s: RMS {rms}");
        assert!(min >= 5.0, "{speed} m/s: min altitude {min}");
        assert_eq!(out.samples.last().map(Sample::mode_name), Some("complete"));
        // The firmware tracked the altitude (vertical mode 1) on the altitude leg.
        let mut tracking = out.samples.iter().filter(|r| r.mode_name() == "tracking");
        assert!(tracking.all(|r| r.vertical_mode == 1));
    }
}

#[test]
fn dvl_dropout_over_a_flat_seabed_falls_back_to_depth_hold_and_resumes() {
    let mut s = shipped("bottom-following.toml");
    let synthetic = s
        .seabed
        .as_mut()
        .and_then(|b| b.synthetic.as_mut())
        .unwrap();
    synthetic.slope_deg = 0.0;
    synthetic.ridges.clear();
    s.dvl.dropouts_s = vec![[200.0, 220.0]];
    s.duration_s = 400.0;
    host_sim::scenario_check::prepare(&mut s).unwrap();
    let out = run(&s);
    assert!(
        out.samples.iter().all(|r| r.mode_name() == "tracking"),
        "no failsafe"
    );
    let during: Vec<&Sample> = out
        .samples
        .iter()
        .filter(|r| (200.5..220.0).contains(&r.t_s))
        .collect();
    assert!(during
        .iter()
        .all(|r| r.vertical_mode == 2 && r.altitude_measured_m.is_nan()));
    // Depth hold at the last locked depth less the margin: a little higher than before.
    let before = out
        .samples
        .iter()
        .rev()
        .find(|r| r.t_s < 200.0)
        .unwrap()
        .down_m;
    let margin = f64::from(firmware::guidance::altitude::BOTTOM_LOCK_MARGIN_M);
    let last = during.last().unwrap().down_m;
    assert!(
        (last - (before - margin)).abs() < 1.0,
        "before {before}, end of dropout {last}"
    );
    let after: Vec<&Sample> = out.samples.iter().filter(|r| r.t_s >= 220.0).collect();
    assert!(
        after.iter().all(|r| r.vertical_mode == 1),
        "altitude hold resumes"
    );
    let settled = after.iter().filter(|r| r.t_s > 320.0);
    assert!(settled.clone().count() > 100);
    for r in settled {
        assert!((r.altitude_m - 10.0).abs() < 0.5, "{r:?}");
    }
}

/// The failsafe reason of a run's last telemetry.
fn reason(out: &RunOutput) -> FailsafeReason {
    out.last_telemetry.expect("telemetry").failsafe_reason
}

/// Ascent figures after the failsafe: the shallowest depth reached and the largest |pitch|.
fn ascent(out: &RunOutput) -> (f64, f64) {
    let failsafe = out.samples.iter().filter(|r| r.mode_name() == "failsafe");
    failsafe.fold((f64::INFINITY, 0.0f64), |(d, p), r| {
        (d.min(r.down_m), p.max(r.pitch_rad.abs()))
    })
}

#[test]
fn a_seabed_too_steep_for_the_fins_trips_min_altitude_and_surfaces() {
    let out = run(&shipped("limit-altitude.toml"));
    assert_eq!(reason(&out), FailsafeReason::AltitudeLimit);
    let s = shipped("limit-altitude.toml");
    let l = s.limits.unwrap();
    let (shallowest, max_pitch) = ascent(&out);
    println!("surfaced to {shallowest:.2} m, |pitch| <= {max_pitch:.3} rad");
    assert!(shallowest < 1.0, "reached {shallowest} m");
    assert!(max_pitch <= l.max_pitch_rad, "{max_pitch}");
    let min = out
        .samples
        .iter()
        .map(|r| r.altitude_m)
        .fold(f64::INFINITY, f64::min);
    assert!(min > 0.0, "no contact: min altitude {min}");
}

#[test]
fn each_limit_trips_with_its_reason_and_action() {
    let cases = [
        ("limit-depth.toml", FailsafeReason::DepthLimit),
        ("limit-pitch.toml", FailsafeReason::PitchLimit),
        (
            "limit-vertical-speed.toml",
            FailsafeReason::VerticalSpeedLimit,
        ),
        ("limit-area.toml", FailsafeReason::AreaLimit),
    ];
    for (file, want) in cases {
        let s = shipped(file);
        let out = run(&s);
        assert_eq!(reason(&out), want, "{file}");
        let l = s.limits.unwrap();
        match l.action {
            host_sim::limits_config::ActionConfig::Surface => {
                let (shallowest, max_pitch) = ascent(&out);
                println!("{file}: surfaced to {shallowest:.2} m, |pitch| <= {max_pitch:.3} rad");
                assert!(shallowest < 1.0, "{file}: reached {shallowest} m");
                assert!(max_pitch <= l.max_pitch_rad, "{file}: {max_pitch}");
                // The drop-weight flag is in every failsafe command exactly when asked for.
                let failsafe = out.samples.iter().filter(|r| r.mode_name() == "failsafe");
                let flagged = |r: &&Sample| r.has_status(protocol::status::DROP_WEIGHT);
                assert!(
                    failsafe.clone().all(|r| flagged(&r) == l.drop_weight),
                    "{file}"
                );
            }
            host_sim::limits_config::ActionConfig::Stop => {
                // Propeller spun down and rudders centred 30 s after the failsafe.
                let failsafe = out.samples.iter().filter(|r| r.mode_name() == "failsafe");
                let stopped: Vec<&Sample> = failsafe.skip(300).collect();
                assert!(!stopped.is_empty(), "{file}");
                for r in stopped {
                    assert!(
                        r.rpm.abs() < 0.01 && r.delta_d_rad.abs() < 1e-9,
                        "{file}: {r:?}"
                    );
                    assert_eq!(r.vertical_mode, 0, "{file}");
                }
            }
        }
    }
}
