//! The whole-run figures of one-leg runs, the status shares, the extremes and the table,
//! against hand-built sample sequences with known answers.

use super::test_support::{close, ctx, run};
use super::*;

#[test]
fn exponential_decay_crosses_each_threshold_at_tau_ln_ratio() {
    // y = 50 exp(-t/10) reaches a threshold c at t = 10 ln(50/c); z = -30 exp(-t/5)
    // at 5 ln(30/c). Sampled at 0.1 s, the linear interpolation of a convex decay errs
    // by far less than a step.
    let samples = run(
        0.1,
        1501,
        |t| 50.0 * (-t / 10.0).exp(),
        |t| -30.0 * (-t / 5.0).exp(),
    );
    let s = summarize(&samples, &ctx(&[]));
    assert!(close(
        s.cross_track.unwrap().time_below_1m_s,
        39.120_230,
        2e-3
    ));
    assert!(close(
        s.cross_track.unwrap().time_below_0_5m_s,
        46.051_702,
        2e-3
    ));
    assert!(close(
        s.cross_track.unwrap().time_below_0_1m_s,
        62.146_081,
        2e-3
    ));
    assert!(close(
        s.vertical_track.unwrap().time_below_1m_s,
        17.005_987,
        2e-3
    ));
    assert!(close(
        s.vertical_track.unwrap().time_below_0_5m_s,
        20.471_723,
        2e-3
    ));
    assert!(close(
        s.vertical_track.unwrap().time_below_0_1m_s,
        28.518_912,
        2e-3
    ));
    // Monotone decay never crosses the path.
    assert_eq!(s.cross_track.unwrap().overshoot_m, 0.0);
    assert_eq!(s.vertical_track.unwrap().overshoot_m, 0.0);
    // Final values at t = 150 s.
    assert!((s.cross_track.unwrap().final_abs_m - 50.0 * (-15.0_f64).exp()).abs() < 1e-12);
    assert!((s.vertical_track.unwrap().final_abs_m - 30.0 * (-30.0_f64).exp()).abs() < 1e-15);
    assert!((s.duration_s - 150.0).abs() < 1e-9);
    assert_eq!(s.samples, 1501);
}

#[test]
fn threshold_time_is_the_last_entry_not_the_first() {
    // |y| dips below 1 m at t = 2 (sample), rises to 3 m at t = 3, then 0.5 m from t = 4
    // on: the entry between t = 3 (3 m) and t = 4 (0.5 m) at 1 m is t = 3 + 2/2.5 = 3.8.
    let ys = [5.0, 2.0, 0.5, 3.0, 0.5, 0.4, 0.3];
    let samples = run(1.0, ys.len(), |t| ys[t as usize], |_| 0.0);
    let s = summarize(&samples, &ctx(&[]));
    assert!(close(s.cross_track.unwrap().time_below_1m_s, 3.8, 1e-12));
    // Never below 0.1 m: None.
    assert_eq!(s.cross_track.unwrap().time_below_0_1m_s, None);
    // z = 0 throughout: inside every band from the first sample.
    assert_eq!(s.vertical_track.unwrap().time_below_0_1m_s, Some(0.0));
}

#[test]
fn error_outside_at_the_last_sample_never_converged() {
    let ys = [5.0, 0.2, 0.2, 0.2, 1.5];
    let samples = run(1.0, ys.len(), |t| ys[t as usize], |_| f64::NAN);
    let s = summarize(&samples, &ctx(&[]));
    assert_eq!(s.cross_track.unwrap().time_below_1m_s, None);
    // A NaN error is outside every band.
    assert_eq!(s.vertical_track.unwrap().time_below_1m_s, None);
}

#[test]
fn overshoot_is_the_largest_excursion_past_the_path() {
    // Starts at +5 m, crosses, reaches -0.7 m, comes back to +0.3 m (same side as the
    // start: not an overshoot), then -0.4 m.
    let ys = [5.0, 2.0, -0.3, -0.7, -0.5, 0.3, -0.4, 0.0];
    let samples = run(1.0, ys.len(), |t| ys[t as usize], |t| -ys[t as usize]);
    let s = summarize(&samples, &ctx(&[]));
    assert!((s.cross_track.unwrap().overshoot_m - 0.7).abs() < 1e-12);
    // The mirrored signal starts below the path and overshoots by the same amount.
    assert!((s.vertical_track.unwrap().overshoot_m - 0.7).abs() < 1e-12);
}

#[test]
fn overshoot_side_is_taken_from_the_first_nonzero_error() {
    // On the path at first, then drifts to -2 m: that is the starting side, no overshoot.
    let ys = [0.0, 0.0, -2.0, -1.0, -0.1];
    let samples = run(1.0, ys.len(), |t| ys[t as usize], |_| 0.0);
    assert_eq!(
        summarize(&samples, &ctx(&[]))
            .cross_track
            .unwrap()
            .overshoot_m,
        0.0
    );
}

#[test]
fn rms_uses_only_the_last_30_seconds() {
    // 100 s at 1 s steps: 10 m until t = 69, then alternating 0.3 / 0.4 m from t = 70 to
    // 100 (31 samples: sixteen 0.3s and fifteen 0.4s).
    let samples = run(
        1.0,
        101,
        |t| match t {
            t if t < 70.0 => 10.0,
            t if (t as i64) % 2 == 0 => 0.3,
            _ => -0.4,
        },
        |_| 0.0,
    );
    let s = summarize(&samples, &ctx(&[]));
    let expected = ((16.0 * 0.09 + 15.0 * 0.16) / 31.0_f64).sqrt();
    assert!((s.cross_track.unwrap().rms_last_30s_m - expected).abs() < 1e-12);
    assert_eq!(s.vertical_track.unwrap().rms_last_30s_m, 0.0);
}

#[test]
fn speed_settles_by_band_after_each_step() {
    // u approaches each step's u_d exponentially with time constant 4 s from the speed at
    // the step: step 1 from rest to 1.25 (band 0.025 m/s) settles at 4 ln(1.25/0.025);
    // step 2, 1.25 -> 1.75 (band 0.02 m/s, the floor, since 2 % of 0.5 is 0.01)
    // at 4 ln(0.5/0.02) after t = 70 (u has reached 1.25 to within 3e-8 by then).
    let steps = [(0.0, 1.25), (70.0, 1.75), (110.0, 1.50)];
    let tau = 4.0_f64;
    let u_at = |t: f64| {
        let u70 = 1.25 * (1.0 - (-70.0 / tau).exp());
        let u110 = 1.75 + (u70 - 1.75) * (-40.0 / tau).exp();
        if t < 70.0 {
            1.25 * (1.0 - (-t / tau).exp())
        } else if t < 110.0 {
            1.75 + (u70 - 1.75) * (-(t - 70.0) / tau).exp()
        } else {
            1.50 + (u110 - 1.50) * (-(t - 110.0) / tau).exp()
        }
    };
    let samples: Vec<Sample> = (0..=1500)
        .map(|i| {
            let t_s = i as f64 * 0.1;
            Sample {
                t_s,
                u_mps: u_at(t_s),
                ..Sample::default()
            }
        })
        .collect();
    let s = summarize(&samples, &ctx(&steps));
    let settling = s.speed_settling.expect("one leg");
    assert_eq!(settling.len(), 3);
    let [a, b, c] = [settling[0], settling[1], settling[2]];
    assert!((a.step_size_mps - 1.25).abs() < 1e-12);
    assert!((a.band_mps - 0.025).abs() < 1e-12);
    assert!(close(
        a.settling_time_s,
        tau * (1.25_f64 / 0.025).ln(),
        2e-3
    ));
    assert!((b.step_size_mps - 0.5).abs() < 1e-12);
    assert!((b.band_mps - 0.02).abs() < 1e-12);
    assert!(close(b.settling_time_s, tau * (0.5_f64 / 0.02).ln(), 2e-3));
    // Step 3 down by 0.25: band 0.02 (floor), settles at 4 ln(0.25/0.02).
    assert!((c.step_size_mps - 0.25).abs() < 1e-12);
    assert!(close(c.settling_time_s, tau * (0.25_f64 / 0.02).ln(), 2e-3));
    assert!(c.settling_time_s.is_some_and(|t| t > 0.0));
}

#[test]
fn speed_that_never_settles_reports_none() {
    // Stuck at 1.0 m/s while 1.5 is asked: never inside the 0.02 m/s band.
    let samples: Vec<Sample> = (0..100)
        .map(|i| Sample {
            t_s: f64::from(i),
            u_mps: 1.0,
            ..Sample::default()
        })
        .collect();
    let s = summarize(&samples, &ctx(&[(10.0, 1.5), (200.0, 1.0)]));
    let settling = s.speed_settling.expect("one leg");
    assert!((settling[0].band_mps - 0.02).abs() < 1e-12);
    assert_eq!(settling[0].settling_time_s, None);
    // The second step starts after the last sample: no sample, None.
    assert_eq!(settling[1].settling_time_s, None);
}

#[test]
fn status_fractions_count_each_bit() {
    // 8 samples: bit 0 in 2, bit 1 in 4, bit 2 in 1, bit 3 in 0, bit 4 in 8.
    let flags = [
        0b10011, 0b10010, 0b10001, 0b10010, 0b10010, 0b10100, 0b10000, 0b10000,
    ];
    let samples: Vec<Sample> = flags
        .iter()
        .map(|&status| Sample {
            status,
            ..Sample::default()
        })
        .collect();
    let f = summarize(&samples, &ctx(&[])).status_fractions;
    assert_eq!(f.rpm_saturated, 0.25);
    assert_eq!(f.dive_rudder_saturated, 0.5);
    assert_eq!(f.steering_rudder_saturated, 0.125);
    assert_eq!(f.input_rejected, 0.0);
    assert_eq!(f.low_authority, 1.0);
}

#[test]
fn attitude_and_speed_extremes() {
    let pitches_deg = [3.0_f64, -25.0, 10.0];
    let samples: Vec<Sample> = pitches_deg
        .iter()
        .enumerate()
        .map(|(i, &p)| Sample {
            t_s: i as f64,
            pitch_rad: p.to_radians(),
            roll_rad: (-p / 10.0).to_radians(),
            u_mps: 1.0 - p / 100.0,
            ..Sample::default()
        })
        .collect();
    let s = summarize(&samples, &ctx(&[]));
    assert!((s.max_abs_pitch_deg - 25.0).abs() < 1e-12);
    assert!((s.max_abs_roll_deg - 2.5).abs() < 1e-12);
    assert!((s.min_u_mps - 0.9).abs() < 1e-12);
    let mut diverged = samples;
    diverged[1].pitch_rad = f64::NAN;
    assert!(summarize(&diverged, &ctx(&[])).max_abs_pitch_deg.is_nan());
}

#[test]
fn empty_run_summarizes_to_nothing() {
    let s = summarize(&[], &ctx(&[(0.0, 1.25)]));
    assert_eq!(s.samples, 0);
    assert_eq!(s.duration_s, 0.0);
    assert_eq!(s.cross_track.unwrap().time_below_1m_s, None);
    assert_eq!(
        s.speed_settling.as_ref().map(|v| v[0].settling_time_s),
        Some(None)
    );
    assert!(s.legs.is_empty());
    assert_eq!(s.min_u_mps, 0.0);
}

#[test]
fn table_columns_line_up_and_show_the_values() {
    let samples = run(
        0.1,
        1501,
        |t| 50.0 * (-t / 10.0).exp(),
        |t| -30.0 * (-t / 5.0).exp(),
    );
    let table = print_table(&summarize(&samples, &ctx(&[(0.0, 1.25), (70.0, 1.75)])));
    // Blocks are separated by blank lines; within a block every line has the same width.
    for block in table.trim_end().split("\n\n").skip(1) {
        let widths: Vec<usize> = block.lines().map(|l| l.chars().count()).collect();
        assert!(widths.windows(2).all(|w| w[0] == w[1]), "{block}");
    }
    assert!(table.contains("39.12"), "{table}");
    assert!(table.contains("17.01"), "{table}");
    // u = 0 throughout: the speed never settles.
    assert!(table.contains("never"), "{table}");
    assert!(table.starts_with("run: 150.00 s simulated, 1501 samples"));
    // The 1 m row's numbers are right-aligned in their columns: they end where the header
    // cells end.
    let header = table.lines().nth(2).unwrap_or_default();
    let row = table.lines().nth(3).unwrap_or_default();
    assert_eq!(
        header.find("cross-track y").map(|i| i + 13),
        row.find("39.12").map(|i| i + 5)
    );
}
