//! Figures of merit of a run: convergence times, overshoot, residual errors, speed settling,
//! saturation and attitude extremes (the printed table and `summary.json`).
//!
//! # Design
//! All metrics are computed from the recorded samples alone, so they can be recomputed from
//! `trajectory.csv`. Samples must be in time order. Times at which a signal enters a band are
//! linearly interpolated between the last sample outside the band and the first inside it, so
//! the metrics do not jump by a control period when the rate changes. A non-finite error counts
//! as outside every band, so a diverged run never reports convergence.

use serde::Serialize;

use super::sample::Sample;

/// Error thresholds of the convergence times, metres: [`AxisSummary::time_below_1m_s`] and
/// its siblings, in that order.
pub const THRESHOLDS_M: [f64; 3] = [1.0, 0.5, 0.1];
/// Length of the trailing window of [`AxisSummary::rms_last_30s_m`], seconds.
pub const RMS_WINDOW_S: f64 = 30.0;
/// Speed settling band as a fraction of the step size (2 %).
pub const SPEED_BAND_FRACTION: f64 = 0.02;
/// Smallest speed settling band, m/s.
pub const SPEED_BAND_MIN_MPS: f64 = 0.02;

/// Convergence figures of one path-error coordinate (cross-track y or vertical-track z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisSummary {
    /// First time (s, run clock) after which |e| < 1 m for the rest of the run; `None` if
    /// |e| >= 1 m at the last sample.
    pub time_below_1m_s: Option<f64>,
    /// As `time_below_1m_s`, for 0.5 m.
    pub time_below_0_5m_s: Option<f64>,
    /// As `time_below_1m_s`, for 0.1 m.
    pub time_below_0_1m_s: Option<f64>,
    /// Largest excursion to the side of the path opposite the starting side, metres (>= 0);
    /// 0 if the error never changes sign.
    pub overshoot_m: f64,
    /// |e| at the last sample, metres.
    pub final_abs_m: f64,
    /// Root mean square of e over the samples of the last [`RMS_WINDOW_S`] seconds (the whole
    /// run if shorter), metres.
    pub rms_last_30s_m: f64,
}

/// Settling of the surge speed after one step of the desired-speed profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedSettling {
    /// Time of the step, seconds (run clock).
    pub step_time_s: f64,
    /// Desired surge speed after the step, m/s.
    pub u_d_mps: f64,
    /// Size of the step, m/s: the change from the previous desired speed, or for the first
    /// step from the surge speed of the first sample at or after it.
    pub step_size_mps: f64,
    /// Half-width of the settling band: max(2 % of the step size, 0.02 m/s).
    pub band_mps: f64,
    /// Time after the step (s) from which |u - u_d| stays strictly inside the band until the
    /// next step (or the end of the run); `None` if it is outside at the last sample of that
    /// interval or the interval holds no sample.
    pub settling_time_s: Option<f64>,
}

/// Share of samples, in [0, 1], with each status flag of [`Sample::status`] set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StatusFractions {
    /// RPM command at its limit (bit 0).
    pub rpm_saturated: f64,
    /// Dive rudder at its deflection limit (bit 1).
    pub dive_rudder_saturated: f64,
    /// Steering rudder at its deflection limit (bit 2).
    pub steering_rudder_saturated: f64,
    /// Sensor frame rejected by the autopilot (bit 3).
    pub input_rejected: f64,
    /// Fin authority too low for attitude control (bit 4).
    pub low_authority: f64,
}

/// Figures of merit of one run, written as `summary.json` and printed by [`print_table`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Simulated duration, seconds: time of the last sample minus time of the first.
    pub duration_s: f64,
    /// Number of samples (control steps) recorded.
    pub samples: usize,
    /// Cross-track error y figures.
    pub cross_track: AxisSummary,
    /// Vertical-track error z figures.
    pub vertical_track: AxisSummary,
    /// One entry per step of the desired-speed profile, in the given order.
    pub speed_settling: Vec<SpeedSettling>,
    /// Saturation and other status flag shares.
    pub status_fractions: StatusFractions,
    /// Largest |pitch|, degrees.
    pub max_abs_pitch_deg: f64,
    /// Largest |roll|, degrees.
    pub max_abs_roll_deg: f64,
    /// Smallest surge speed u, m/s.
    pub min_u_mps: f64,
}

/// Computes the [`Summary`] of a run.
///
/// `samples` are in time order. `speed_steps` is the desired-speed profile as
/// `(time_s, u_d_mps)` pairs in time order, each value holding from its time to the next
/// pair's time (the case study: `[(0.0, 1.25), (70.0, 1.75), (110.0, 1.5)]`). An empty
/// `samples` gives a summary with zero duration, `None` times and zero extremes.
pub fn summarize(samples: &[Sample], speed_steps: &[(f64, f64)]) -> Summary {
    let duration_s = match (samples.first(), samples.last()) {
        (Some(first), Some(last)) => last.t_s - first.t_s,
        _ => 0.0,
    };
    Summary {
        duration_s,
        samples: samples.len(),
        cross_track: axis_summary(samples, |s| s.cross_track_m),
        vertical_track: axis_summary(samples, |s| s.vertical_track_m),
        speed_settling: speed_settling(samples, speed_steps),
        status_fractions: StatusFractions {
            rpm_saturated: fraction(samples, Sample::rpm_saturated),
            dive_rudder_saturated: fraction(samples, Sample::dive_rudder_saturated),
            steering_rudder_saturated: fraction(samples, Sample::steering_rudder_saturated),
            input_rejected: fraction(samples, Sample::input_rejected),
            low_authority: fraction(samples, Sample::low_authority),
        },
        max_abs_pitch_deg: max_abs(samples.iter().map(|s| s.pitch_rad)).to_degrees(),
        max_abs_roll_deg: max_abs(samples.iter().map(|s| s.roll_rad)).to_degrees(),
        min_u_mps: min_or_zero(samples.iter().map(|s| s.u_mps)),
    }
}

fn axis_summary(samples: &[Sample], error: impl Fn(&Sample) -> f64) -> AxisSummary {
    let below = |limit: f64| entry_time(samples.iter().map(|s| (s.t_s, error(s).abs())), limit);
    let [t1, t05, t01] = THRESHOLDS_M;
    AxisSummary {
        time_below_1m_s: below(t1),
        time_below_0_5m_s: below(t05),
        time_below_0_1m_s: below(t01),
        overshoot_m: overshoot(samples.iter().map(&error)),
        final_abs_m: samples.last().map_or(0.0, |s| error(s).abs()),
        rms_last_30s_m: rms_tail(samples, &error, RMS_WINDOW_S),
    }
}

/// First time after which `distance < limit` holds up to the last point, linearly interpolated
/// between the last point outside and the first inside; the first point's time if all are
/// inside; `None` if the last point is outside or there are no points.
fn entry_time(points: impl Iterator<Item = (f64, f64)>, limit: f64) -> Option<f64> {
    let mut entry = None;
    let mut previous: Option<(f64, f64)> = None;
    for (t, distance) in points {
        let inside = distance < limit;
        if !inside {
            entry = None;
        } else if entry.is_none() {
            entry = Some(match previous {
                // `previous` is outside here (else `entry` would be set): interpolate the
                // crossing where the distance passes `limit`.
                Some((t_prev, d_prev)) if d_prev.is_finite() => {
                    t_prev + (d_prev - limit) / (d_prev - distance) * (t - t_prev)
                }
                Some(_) | None => t,
            });
        }
        previous = Some((t, distance));
    }
    entry
}

/// Largest value of `-side * e`, where `side` is the sign of the first non-zero finite `e`;
/// 0 if the signal never reaches the opposite side.
fn overshoot(errors: impl Iterator<Item = f64>) -> f64 {
    let mut side = 0.0_f64;
    let mut largest = 0.0_f64;
    for e in errors {
        if side == 0.0 {
            if e != 0.0 && e.is_finite() {
                side = e.signum();
            }
        } else if -side * e > largest {
            largest = -side * e;
        }
    }
    largest
}

/// RMS of `error` over the samples with `t >= t_last - window_s`; 0 without samples.
fn rms_tail(samples: &[Sample], error: impl Fn(&Sample) -> f64, window_s: f64) -> f64 {
    let Some(last) = samples.last() else {
        return 0.0;
    };
    let start = last.t_s - window_s;
    let (sum_sq, n) = samples
        .iter()
        .filter(|s| s.t_s >= start)
        .fold((0.0, 0_usize), |(sum, n), s| {
            (sum + error(s).powi(2), n + 1)
        });
    // n >= 1: the last sample is always in its own window.
    (sum_sq / n as f64).sqrt()
}

fn speed_settling(samples: &[Sample], speed_steps: &[(f64, f64)]) -> Vec<SpeedSettling> {
    speed_steps
        .iter()
        .enumerate()
        .map(|(k, &(step_time_s, u_d_mps))| {
            let end_s = speed_steps.get(k + 1).map_or(f64::INFINITY, |next| next.0);
            let window = || {
                samples
                    .iter()
                    .filter(move |s| s.t_s >= step_time_s && s.t_s < end_s)
            };
            let previous = match k.checked_sub(1).and_then(|j| speed_steps.get(j)) {
                Some(&(_, u_d_prev)) => Some(u_d_prev),
                None => window().next().map(|s| s.u_mps),
            };
            let step_size_mps = previous.map_or(0.0, |u| (u_d_mps - u).abs());
            let band_mps = (SPEED_BAND_FRACTION * step_size_mps).max(SPEED_BAND_MIN_MPS);
            let entry = entry_time(
                window().map(|s| (s.t_s, (s.u_mps - u_d_mps).abs())),
                band_mps,
            );
            SpeedSettling {
                step_time_s,
                u_d_mps,
                step_size_mps,
                band_mps,
                settling_time_s: entry.map(|t| t - step_time_s),
            }
        })
        .collect()
}

fn fraction(samples: &[Sample], flag: impl Fn(&Sample) -> bool) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    samples.iter().filter(|s| flag(s)).count() as f64 / samples.len() as f64
}

/// Largest |x|; NaN if any x is NaN (a diverged run must not look tame); 0 if empty.
fn max_abs(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |acc: f64, x| {
        if acc.is_nan() || x.is_nan() {
            f64::NAN
        } else {
            acc.max(x.abs())
        }
    })
}

/// Smallest x; NaN if any x is NaN; 0 if empty.
fn min_or_zero(mut values: impl Iterator<Item = f64>) -> f64 {
    let Some(first) = values.next() else {
        return 0.0;
    };
    values.fold(first, |acc, x| {
        if acc.is_nan() || x.is_nan() {
            f64::NAN
        } else {
            acc.min(x)
        }
    })
}

/// Formats a summary as an aligned plain-text table for the terminal (ends with a newline).
pub fn print_table(summary: &Summary) -> String {
    let mut out = format!(
        "run: {:.2} s simulated, {} samples\n\n",
        summary.duration_s, summary.samples
    );

    let (y, z) = (&summary.cross_track, &summary.vertical_track);
    let mut errors = Table::new(["path error", "cross-track y", "vertical-track z"]);
    for (label, ty, tz) in [
        (
            "time to |e| < 1 m [s]",
            y.time_below_1m_s,
            z.time_below_1m_s,
        ),
        (
            "time to |e| < 0.5 m [s]",
            y.time_below_0_5m_s,
            z.time_below_0_5m_s,
        ),
        (
            "time to |e| < 0.1 m [s]",
            y.time_below_0_1m_s,
            z.time_below_0_1m_s,
        ),
    ] {
        errors.row([label.to_string(), time(ty), time(tz)]);
    }
    for (label, vy, vz) in [
        ("overshoot [m]", y.overshoot_m, z.overshoot_m),
        ("final |e| [m]", y.final_abs_m, z.final_abs_m),
        ("RMS last 30 s [m]", y.rms_last_30s_m, z.rms_last_30s_m),
    ] {
        errors.row([label.to_string(), format!("{vy:.3}"), format!("{vz:.3}")]);
    }
    out.push_str(&errors.render());

    if !summary.speed_settling.is_empty() {
        let mut speed = Table::new([
            "speed step",
            "at [s]",
            "u_d [m/s]",
            "size [m/s]",
            "band [m/s]",
            "settling [s]",
        ]);
        for (k, step) in summary.speed_settling.iter().enumerate() {
            speed.row([
                format!("{}", k + 1),
                format!("{:.2}", step.step_time_s),
                format!("{:.3}", step.u_d_mps),
                format!("{:.3}", step.step_size_mps),
                format!("{:.3}", step.band_mps),
                time(step.settling_time_s),
            ]);
        }
        out.push('\n');
        out.push_str(&speed.render());
    }

    let f = &summary.status_fractions;
    let mut flags = Table::new([
        "share of samples",
        "rpm sat.",
        "dive rudder sat.",
        "steering rudder sat.",
        "low authority",
        "input rejected",
    ]);
    flags.row([
        "[%]".to_string(),
        percent(f.rpm_saturated),
        percent(f.dive_rudder_saturated),
        percent(f.steering_rudder_saturated),
        percent(f.low_authority),
        percent(f.input_rejected),
    ]);
    out.push('\n');
    out.push_str(&flags.render());

    let mut extremes = Table::new(["extremes", "value"]);
    extremes.row([
        "max |pitch| [deg]".to_string(),
        format!("{:.2}", summary.max_abs_pitch_deg),
    ]);
    extremes.row([
        "max |roll| [deg]".to_string(),
        format!("{:.2}", summary.max_abs_roll_deg),
    ]);
    extremes.row([
        "min u [m/s]".to_string(),
        format!("{:.3}", summary.min_u_mps),
    ]);
    out.push('\n');
    out.push_str(&extremes.render());
    out
}

fn time(t: Option<f64>) -> String {
    t.map_or_else(|| "never".to_string(), |t| format!("{t:.2}"))
}

fn percent(share: f64) -> String {
    format!("{:.1}", 100.0 * share)
}

/// A text table: first column left-aligned, the others right-aligned, two spaces apart.
struct Table<const N: usize> {
    rows: Vec<[String; N]>,
}

impl<const N: usize> Table<N> {
    fn new(header: [&str; N]) -> Self {
        Self {
            rows: vec![header.map(str::to_string)],
        }
    }

    fn row(&mut self, cells: [String; N]) {
        self.rows.push(cells);
    }

    fn render(&self) -> String {
        let mut widths = [0_usize; N];
        for row in &self.rows {
            for (width, cell) in widths.iter_mut().zip(row) {
                *width = (*width).max(cell.chars().count());
            }
        }
        let mut out = String::new();
        for row in &self.rows {
            for (i, (cell, width)) in row.iter().zip(widths).enumerate() {
                if i == 0 {
                    out.push_str(&format!("{cell:<width$}"));
                } else {
                    out.push_str(&format!("  {cell:>width$}"));
                }
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples at `dt_s` steps from t = 0 with cross-track error `y(t)` and vertical-track
    /// error `z(t)`.
    fn run(dt_s: f64, n: usize, y: impl Fn(f64) -> f64, z: impl Fn(f64) -> f64) -> Vec<Sample> {
        (0..n)
            .map(|i| {
                let t_s = i as f64 * dt_s;
                Sample {
                    t_s,
                    cross_track_m: y(t_s),
                    vertical_track_m: z(t_s),
                    ..Sample::default()
                }
            })
            .collect()
    }

    fn close(a: Option<f64>, b: f64, tol: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() <= tol)
    }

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
        let s = summarize(&samples, &[]);
        assert!(close(s.cross_track.time_below_1m_s, 39.120_230, 2e-3));
        assert!(close(s.cross_track.time_below_0_5m_s, 46.051_702, 2e-3));
        assert!(close(s.cross_track.time_below_0_1m_s, 62.146_081, 2e-3));
        assert!(close(s.vertical_track.time_below_1m_s, 17.005_987, 2e-3));
        assert!(close(s.vertical_track.time_below_0_5m_s, 20.471_723, 2e-3));
        assert!(close(s.vertical_track.time_below_0_1m_s, 28.518_912, 2e-3));
        // Monotone decay never crosses the path.
        assert_eq!(s.cross_track.overshoot_m, 0.0);
        assert_eq!(s.vertical_track.overshoot_m, 0.0);
        // Final values at t = 150 s.
        assert!((s.cross_track.final_abs_m - 50.0 * (-15.0_f64).exp()).abs() < 1e-12);
        assert!((s.vertical_track.final_abs_m - 30.0 * (-30.0_f64).exp()).abs() < 1e-15);
        assert!((s.duration_s - 150.0).abs() < 1e-9);
        assert_eq!(s.samples, 1501);
    }

    #[test]
    fn threshold_time_is_the_last_entry_not_the_first() {
        // |y| dips below 1 m at t = 2 (sample), rises to 3 m at t = 3, then 0.5 m from t = 4
        // on: the entry between t = 3 (3 m) and t = 4 (0.5 m) at 1 m is t = 3 + 2/2.5 = 3.8.
        let ys = [5.0, 2.0, 0.5, 3.0, 0.5, 0.4, 0.3];
        let samples = run(1.0, ys.len(), |t| ys[t as usize], |_| 0.0);
        let s = summarize(&samples, &[]);
        assert!(close(s.cross_track.time_below_1m_s, 3.8, 1e-12));
        // Never below 0.1 m: None.
        assert_eq!(s.cross_track.time_below_0_1m_s, None);
        // z = 0 throughout: inside every band from the first sample.
        assert_eq!(s.vertical_track.time_below_0_1m_s, Some(0.0));
    }

    #[test]
    fn error_outside_at_the_last_sample_never_converged() {
        let ys = [5.0, 0.2, 0.2, 0.2, 1.5];
        let samples = run(1.0, ys.len(), |t| ys[t as usize], |_| f64::NAN);
        let s = summarize(&samples, &[]);
        assert_eq!(s.cross_track.time_below_1m_s, None);
        // A NaN error is outside every band.
        assert_eq!(s.vertical_track.time_below_1m_s, None);
    }

    #[test]
    fn overshoot_is_the_largest_excursion_past_the_path() {
        // Starts at +5 m, crosses, reaches -0.7 m, comes back to +0.3 m (same side as the
        // start: not an overshoot), then -0.4 m.
        let ys = [5.0, 2.0, -0.3, -0.7, -0.5, 0.3, -0.4, 0.0];
        let samples = run(1.0, ys.len(), |t| ys[t as usize], |t| -ys[t as usize]);
        let s = summarize(&samples, &[]);
        assert!((s.cross_track.overshoot_m - 0.7).abs() < 1e-12);
        // The mirrored signal starts below the path and overshoots by the same amount.
        assert!((s.vertical_track.overshoot_m - 0.7).abs() < 1e-12);
    }

    #[test]
    fn overshoot_side_is_taken_from_the_first_nonzero_error() {
        // On the path at first, then drifts to -2 m: that is the starting side, no overshoot.
        let ys = [0.0, 0.0, -2.0, -1.0, -0.1];
        let samples = run(1.0, ys.len(), |t| ys[t as usize], |_| 0.0);
        assert_eq!(summarize(&samples, &[]).cross_track.overshoot_m, 0.0);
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
        let s = summarize(&samples, &[]);
        let expected = ((16.0 * 0.09 + 15.0 * 0.16) / 31.0_f64).sqrt();
        assert!((s.cross_track.rms_last_30s_m - expected).abs() < 1e-12);
        assert_eq!(s.vertical_track.rms_last_30s_m, 0.0);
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
        let s = summarize(&samples, &steps);
        assert_eq!(s.speed_settling.len(), 3);
        let [a, b, c] = [
            s.speed_settling[0],
            s.speed_settling[1],
            s.speed_settling[2],
        ];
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
        let s = summarize(&samples, &[(10.0, 1.5), (200.0, 1.0)]);
        assert!((s.speed_settling[0].band_mps - 0.02).abs() < 1e-12);
        assert_eq!(s.speed_settling[0].settling_time_s, None);
        // The second step starts after the last sample: no sample, None.
        assert_eq!(s.speed_settling[1].settling_time_s, None);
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
        let f = summarize(&samples, &[]).status_fractions;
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
        let s = summarize(&samples, &[]);
        assert!((s.max_abs_pitch_deg - 25.0).abs() < 1e-12);
        assert!((s.max_abs_roll_deg - 2.5).abs() < 1e-12);
        assert!((s.min_u_mps - 0.9).abs() < 1e-12);
        let mut diverged = samples;
        diverged[1].pitch_rad = f64::NAN;
        assert!(summarize(&diverged, &[]).max_abs_pitch_deg.is_nan());
    }

    #[test]
    fn empty_run_summarizes_to_nothing() {
        let s = summarize(&[], &[(0.0, 1.25)]);
        assert_eq!(s.samples, 0);
        assert_eq!(s.duration_s, 0.0);
        assert_eq!(s.cross_track.time_below_1m_s, None);
        assert_eq!(s.speed_settling[0].settling_time_s, None);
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
        let table = print_table(&summarize(&samples, &[(0.0, 1.25), (70.0, 1.75)]));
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
}
