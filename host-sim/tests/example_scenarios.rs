//! The example scenarios of `docs/scenario-format.md` (`host-sim/scenarios/`), each run in
//! process and checked for what it is meant to show; the figures in the comments are the
//! measured ones.

use anyhow::{Context, Result};
use host_sim::report::{mode_code, Sample};
use host_sim::runner::{run_in_process, RunOptions, RunOutput};
use host_sim::scenario::{scenarios_dir, Scenario};
use protocol::Mode;

fn load(name: &str) -> Result<Scenario> {
    Ok(Scenario::load(scenarios_dir().join(name))?)
}

fn run(s: &Scenario) -> Result<RunOutput> {
    run_in_process(s, &RunOptions::default(), &mut |_| {})
}

fn max_abs_y_after(samples: &[Sample], t0: f64) -> f64 {
    samples
        .iter()
        .filter(|s| s.t_s >= t0)
        .map(|s| s.cross_track_m.abs())
        .fold(0.0, f64::max)
}

#[test]
fn noisy_sensors_still_converge_and_the_noise_reaches_the_steering_rudder() -> Result<()> {
    let noisy = run(&load("sensors-noisy.toml")?)?;
    let clean = run(&load("hugin-case-study.toml")?)?;
    let (y, z) = noisy.summary.whole_run().context("one leg")?;
    // Measured: |y| < 0.5 m from 82.7 s (78.4 s on ideal sensors), RMS of the last 30 s
    // 0.17 m, z 0.08 m.
    assert!(y.time_below_0_5m_s.is_some_and(|t| t < 100.0), "{y:?}");
    assert!(
        y.rms_last_30s_m < 0.5 && z.rms_last_30s_m < 0.5,
        "{y:?} {z:?}"
    );
    // Measured: total variation 1357 deg against 98 deg, 627 reversals against 0.
    let tv = |o: &RunOutput| o.summary.actuators.steering_rudder_deg.total_variation;
    assert!(
        tv(&noisy) > 5.0 * tv(&clean),
        "{} vs {}",
        tv(&noisy),
        tv(&clean)
    );
    assert!(noisy.summary.actuators.steering_rudder_deg.reversals > 100);
    Ok(())
}

#[test]
fn a_bad_link_is_counted_on_the_link_channel_and_the_run_recovers() -> Result<()> {
    let out = run(&load("faults-link.toml")?)?;
    assert_eq!(out.samples.len(), 1500, "ran to the end");
    let last = out.samples.last().context("samples")?.link;
    let f = &out.fault_stats;
    // The per-step counters end where the run's totals do.
    assert_eq!(last.injected_lost_up, f.up.dropped + f.up.outage_lost);
    assert_eq!(last.injected_lost_down, f.down.dropped + f.down.outage_lost);
    assert_eq!(last.injected_corrupted_down, f.down.corrupted);
    // Only the shutdown's ack comes after the last step.
    let after = out.host_counters;
    assert_eq!(
        (last.host.crc_errors, last.host.cobs_errors),
        (after.crc_errors, after.cobs_errors)
    );
    assert!(
        (0..=1).contains(&(after.frames_ok - last.host.frames_ok)),
        "{after:?}"
    );
    assert!(
        last.injected_lost_up > 20 && last.injected_lost_down > 20,
        "{last:?}"
    );
    // Every corrupted copy the host received was dropped by its CRC or COBS check.
    let h = last.host;
    let host_errors = u64::from(h.crc_errors + h.cobs_errors + h.decode_errors);
    assert_eq!(host_errors, f.down.corrupted);
    // Each held command is one step whose reply was lost.
    let lost = out.samples.iter().filter(|s| s.link.reply_lost).count();
    assert_eq!(lost, out.held_command_times_s.len());
    assert!(lost > 40, "{lost} replies lost");
    // The outage at 60 s trips the watchdog into failsafe; the vehicle recovers and the
    // path is held at the end (measured final |y| 0.002 m).
    let failsafe = mode_code(Mode::Failsafe);
    let first_failsafe = out.samples.iter().find(|s| s.mode == failsafe);
    let t_failsafe = first_failsafe.map(|s| s.t_s).context("no failsafe")?;
    assert!(
        (60.0..62.0).contains(&t_failsafe),
        "failsafe at {t_failsafe} s"
    );
    let end = out.samples.last().context("samples")?;
    assert_eq!(end.mode, mode_code(Mode::Tracking));
    let (y, z) = out.summary.whole_run().context("one leg")?;
    assert!(y.final_abs_m < 0.1 && z.final_abs_m < 0.1, "{y:?} {z:?}");
    Ok(())
}

#[test]
fn a_mismatched_plant_converges_later_than_the_nominal_one() -> Result<()> {
    let off = run(&load("mismatch-plant.toml")?)?;
    let nominal = run(&load("hugin-case-study.toml")?)?;
    let (y, z) = off.summary.whole_run().context("one leg")?;
    let (y0, z0) = nominal.summary.whole_run().context("one leg")?;
    // Measured: |y| < 0.5 m from 93.6 s (nominal 78.4 s), |z| from 117.9 s (101.4 s).
    let t =
        |a: &host_sim::report::summary::AxisSummary| a.time_below_0_5m_s.unwrap_or(f64::INFINITY);
    assert!(t(y) < 120.0 && t(z) < 140.0, "{y:?} {z:?}");
    assert!(
        t(y) > t(y0) + 5.0 && t(z) > t(z0) + 5.0,
        "{y:?} vs {y0:?}, {z:?} vs {z0:?}"
    );
    assert!(y.final_abs_m < 0.2 && z.final_abs_m < 0.2, "{y:?} {z:?}");
    Ok(())
}

#[test]
fn integral_los_follows_a_varying_current_where_plain_los_sits_off_the_track() -> Result<()> {
    let s = load("current-varying.toml")?;
    let ilos = run(&s)?;
    // Measured: |y| < 0.5 m from 230 s to the end of the 400 s run.
    let y_ilos = max_abs_y_after(&ilos.samples, 250.0);
    assert!(y_ilos < 0.5, "integral LOS: max |y| {y_ilos} m after 250 s");
    let mut plain = s.clone();
    plain
        .tuning
        .as_mut()
        .context("the scenario sets a tuning")?
        .integral_los_gain = 0.0;
    let plain = run(&plain)?;
    // The constant part alone puts plain LOS 2.69 m down-current (current-cross-track.toml).
    let late: Vec<f64> = plain
        .samples
        .iter()
        .filter(|x| x.t_s >= 250.0)
        .map(|x| x.cross_track_m)
        .collect();
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    assert!(mean.abs() > 1.5, "plain LOS: mean y {mean} m after 250 s");
    Ok(())
}
