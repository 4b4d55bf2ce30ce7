//! Actuator quality: how much each actuator chatters, how far it travels and how often it
//! sits at its limit, from the positions applied to the plant ([`Sample::rpm`],
//! [`Sample::delta_d_rad`], [`Sample::delta_s_rad`]).
//!
//! # Definitions
//! With `x_k` the actuator position at sample k and `d_k = x_k - x_(k-1)` its step-to-step
//! change, a *rate reversal* at sample k is `d_k * d_(k+1) < 0` with both `|d_k|` and
//! `|d_(k+1)|` above the step threshold ([`RUDDER_STEP_THRESHOLD_DEG`], [`RPM_STEP_THRESHOLD`]):
//! the actuator was moving one way and moves back the next step, both times by more than a
//! threshold that ignores numerical dither. The reversal's time is sample k's. A pair with a
//! non-finite position counts as no movement. *Total variation* is `sum |d_k|` over the finite
//! pairs. The *share at the limit* counts the samples with `|x| >= limit - tolerance`, where
//! limit is the vehicle's (the actual deflection, not the command's saturation flag).

use serde::Serialize;

use super::Sample;
use crate::report::context::ActuatorLimits;

/// Smallest per-step rudder move counted in a reversal, degrees.
pub const RUDDER_STEP_THRESHOLD_DEG: f64 = 0.1;
/// Smallest per-step propeller-speed change counted in a reversal, RPM (0.4 % of HUGIN's
/// 230 RPM, about what a 0.1 deg rudder step is of 20 deg: 0.5 %).
pub const RPM_STEP_THRESHOLD: f64 = 1.0;
/// Distance from the limit within which a rudder counts as at its limit, degrees.
pub const RUDDER_LIMIT_TOLERANCE_DEG: f64 = 0.1;
/// Distance from the limit within which the propeller counts as at its limit, RPM.
pub const RPM_LIMIT_TOLERANCE: f64 = 1.0;
/// Length of the window of [`ActuatorQuality::max_reversals_in_window`], seconds.
pub const REVERSAL_WINDOW_S: f64 = 10.0;

/// Quality figures of one actuator, in the unit the name of its [`ActuatorSummary`] field
/// carries (degrees or RPM).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ActuatorQuality {
    /// Number of rate reversals over the run.
    pub reversals: usize,
    /// Largest number of reversals whose times fall in one window `[t, t + 10 s)`.
    pub max_reversals_in_window: usize,
    /// Sum of the absolute step-to-step changes (degrees or RPM).
    pub total_variation: f64,
    /// Share of samples, in [0, 1], with the actual position within the tolerance of the
    /// vehicle's limit.
    pub at_limit_fraction: f64,
    /// The vehicle's limit used (degrees or RPM).
    pub limit: f64,
    /// Tolerance of the share at the limit (degrees or RPM).
    pub limit_tolerance: f64,
    /// Step threshold of a reversal (degrees or RPM).
    pub step_threshold: f64,
}

/// [`ActuatorQuality`] of the three actuators.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ActuatorSummary {
    /// Propeller speed, RPM.
    pub propeller_rpm: ActuatorQuality,
    /// Dive rudder delta_D, degrees.
    pub dive_rudder_deg: ActuatorQuality,
    /// Steering rudder delta_S, degrees.
    pub steering_rudder_deg: ActuatorQuality,
}

/// The [`ActuatorSummary`] of a run against the vehicle's `limits`.
pub fn actuator_summary(samples: &[Sample], limits: &ActuatorLimits) -> ActuatorSummary {
    let rudder = |x: fn(&Sample) -> f64| {
        quality(
            samples,
            |s| x(s).to_degrees(),
            limits.rudder_max_rad.to_degrees(),
            RUDDER_STEP_THRESHOLD_DEG,
            RUDDER_LIMIT_TOLERANCE_DEG,
        )
    };
    ActuatorSummary {
        propeller_rpm: quality(
            samples,
            |s| s.rpm,
            limits.rpm_max,
            RPM_STEP_THRESHOLD,
            RPM_LIMIT_TOLERANCE,
        ),
        dive_rudder_deg: rudder(|s| s.delta_d_rad),
        steering_rudder_deg: rudder(|s| s.delta_s_rad),
    }
}

fn quality(
    samples: &[Sample],
    position: impl Fn(&Sample) -> f64,
    limit: f64,
    step_threshold: f64,
    limit_tolerance: f64,
) -> ActuatorQuality {
    let x: Vec<f64> = samples.iter().map(&position).collect();
    // d[i] = x[i + 1] - x[i], 0 for a pair with a non-finite end.
    let d: Vec<f64> = x
        .windows(2)
        .map(|w| w[1] - w[0])
        .map(|v| if v.is_finite() { v } else { 0.0 })
        .collect();
    let reversal_times: Vec<f64> = d
        .windows(2)
        .zip(samples.iter().skip(1))
        .filter(|(w, _)| {
            w[0] * w[1] < 0.0 && w[0].abs() > step_threshold && w[1].abs() > step_threshold
        })
        .map(|(_, s)| s.t_s)
        .collect();
    let at_limit = x
        .iter()
        .filter(|v| v.abs() >= limit - limit_tolerance)
        .count();
    ActuatorQuality {
        reversals: reversal_times.len(),
        max_reversals_in_window: max_in_window(&reversal_times, REVERSAL_WINDOW_S),
        total_variation: d.iter().map(|v| v.abs()).sum(),
        at_limit_fraction: if x.is_empty() {
            0.0
        } else {
            at_limit as f64 / x.len() as f64
        },
        limit,
        limit_tolerance,
        step_threshold,
    }
}

/// Largest number of the (sorted) `times` inside one half-open window of `window` length.
fn max_in_window(times: &[f64], window: f64) -> usize {
    let mut best = 0;
    let mut first = 0;
    for (last, &t) in times.iter().enumerate() {
        while times.get(first).is_some_and(|&t0| t - t0 >= window) {
            first += 1;
        }
        best = best.max(last + 1 - first);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> ActuatorLimits {
        ActuatorLimits {
            rpm_max: 230.0,
            rudder_max_rad: 20.0_f64.to_radians(),
        }
    }

    /// Samples at 0.1 s with the dive rudder at `dd_deg(k)`, steering and RPM at zero.
    fn dive(n: usize, dd_deg: impl Fn(usize) -> f64) -> Vec<Sample> {
        (0..n)
            .map(|k| Sample {
                t_s: k as f64 * 0.1,
                delta_d_rad: dd_deg(k).to_radians(),
                ..Sample::default()
            })
            .collect()
    }

    #[test]
    fn sinusoid_reverses_twice_per_period() {
        // 5 deg amplitude, period 2 s (20 samples), 30 s: a reversal at every crest and
        // trough. With the phase offset of 0.25 rad no two neighbouring samples are equal, so
        // each extremum is one sign change of d; the extrema are at k = 4.2 + 10 n, 30 of
        // them in 0 < k < 300. The smallest step next to an extremum is 0.145 deg, above the
        // 0.1 deg threshold.
        let x = |k: usize| 5.0 * (std::f64::consts::PI * k as f64 / 10.0 + 0.25).sin();
        let samples = dive(301, x);
        let q = actuator_summary(&samples, &limits()).dive_rudder_deg;
        assert_eq!(q.reversals, 30);
        // 10 s hold exactly 10 extrema (one every 1 s, window half-open).
        assert_eq!(q.max_reversals_in_window, 10);
        // Total variation: exactly sum |x_k - x_(k-1)|, and close to the continuous
        // signal's 4 amplitudes per period times 15 periods = 300 deg.
        let tv: f64 = (1..301).map(|k| (x(k) - x(k - 1)).abs()).sum();
        assert!((q.total_variation - tv).abs() < 1e-9);
        assert!((tv - 300.0).abs() < 3.0, "{tv}");
        assert_eq!(q.at_limit_fraction, 0.0);
        // The other actuators never move.
        let s = actuator_summary(&samples, &limits());
        assert_eq!(s.steering_rudder_deg.reversals, 0);
        assert_eq!(s.propeller_rpm.total_variation, 0.0);
    }

    #[test]
    fn small_steps_and_a_pause_are_not_reversals() {
        // Up by 0.05 deg and back (below the threshold: no reversal), hold, up 1 to k = 4,
        // down 1 (a reversal at k = 4), up 1 (a reversal at k = 5), hold, down 1 (the hold
        // breaks the pair: no reversal at k = 6 or 7).
        let xs = [0.0, 0.05, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        let q = actuator_summary(&dive(xs.len(), |k| xs[k]), &limits()).dive_rudder_deg;
        assert_eq!(q.reversals, 2, "k = 4 (up, down) and k = 5 (down, up)");
        assert!((q.total_variation - 4.1).abs() < 1e-9);
    }

    #[test]
    fn chatter_burst_is_counted_in_its_window() {
        // At -20 deg, with every odd sample from k = 87 to 127 (21 samples) at -11 deg: 42
        // moves of 9 deg from (86, 87) to (127, 128), alternating, so 41 reversals at
        // t = 8.7 ... 12.7 s, all inside one 10 s window.
        let xs = |k: usize| {
            if (86..=128).contains(&k) && k % 2 == 1 {
                -11.0
            } else {
                -20.0
            }
        };
        let q = actuator_summary(&dive(300, xs), &limits()).dive_rudder_deg;
        assert_eq!(q.reversals, 41);
        assert_eq!(q.max_reversals_in_window, 41);
        assert!((q.total_variation - 42.0 * 9.0).abs() < 1e-9);
        // At -20 deg (the limit) in all but the 21 samples at -11.
        assert!((q.at_limit_fraction - (300.0 - 21.0) / 300.0).abs() < 1e-12);
    }

    #[test]
    fn saturated_stretch_share_uses_the_actual_deflection() {
        // 100 samples; steering rudder at +20 deg for 25 of them, at -19.95 (inside the
        // 0.1 deg tolerance) for 5, at 19.8 (outside) for 10, and the saturation flags set on
        // every sample (the flags are not used): 30 % at the limit.
        let samples: Vec<Sample> = (0..100)
            .map(|k| Sample {
                t_s: f64::from(k) * 0.1,
                delta_s_rad: match k {
                    0..25 => 20.0_f64,
                    25..30 => -19.95,
                    30..40 => 19.8,
                    _ => 0.0,
                }
                .to_radians(),
                rpm: if k < 40 { 230.0 } else { 229.5 - f64::from(k) },
                status: 0b111,
                ..Sample::default()
            })
            .collect();
        let s = actuator_summary(&samples, &limits());
        assert!((s.steering_rudder_deg.at_limit_fraction - 0.30).abs() < 1e-12);
        assert_eq!(s.dive_rudder_deg.at_limit_fraction, 0.0);
        // RPM: 230 for 40 samples and 189.5 at k = 40 (outside 1 RPM), going down from there.
        assert!((s.propeller_rpm.at_limit_fraction - 0.40).abs() < 1e-12);
        assert_eq!(s.propeller_rpm.limit, 230.0);
        assert_eq!(s.propeller_rpm.limit_tolerance, RPM_LIMIT_TOLERANCE);
        assert_eq!(
            s.steering_rudder_deg.limit_tolerance,
            RUDDER_LIMIT_TOLERANCE_DEG
        );
    }

    #[test]
    fn window_counts_are_half_open() {
        assert_eq!(max_in_window(&[], 10.0), 0);
        assert_eq!(max_in_window(&[0.0, 10.0, 20.0], 10.0), 1);
        // 19.5 - 9.5 is exactly 10: 19.5 is outside [9.5, 19.5).
        assert_eq!(max_in_window(&[0.0, 9.5, 10.0, 19.25, 19.5], 10.0), 3);
        assert_eq!(max_in_window(&[0.0, 9.5, 10.0, 19.25, 19.4], 10.0), 4);
    }

    #[test]
    fn non_finite_positions_do_not_count() {
        let xs = [0.0, 1.0, f64::NAN, 1.0, 0.0];
        let q = actuator_summary(&dive(xs.len(), |k| xs[k]), &limits()).dive_rudder_deg;
        assert_eq!(q.reversals, 0);
        assert!((q.total_variation - 2.0).abs() < 1e-9);
    }
}
