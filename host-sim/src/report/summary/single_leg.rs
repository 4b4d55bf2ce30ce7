//! Whole-run figures of a run that flies one leg: convergence times, overshoot, residual
//! errors and speed settling. On a run that switches legs they mix errors measured against
//! different lines, so [`super::summarize`] leaves them out there (see [`super::legs`]).

use serde::Serialize;

use super::{entry_time, Sample};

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

/// The whole-run figures of one path-error coordinate of `samples`.
pub(super) fn axis_summary(samples: &[Sample], error: impl Fn(&Sample) -> f64) -> AxisSummary {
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

/// Largest value of `-side * e`, where `side` is the sign of the first non-zero finite `e`;
/// 0 if the signal never reaches the opposite side.
pub(super) fn overshoot(errors: impl Iterator<Item = f64>) -> f64 {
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

/// One [`SpeedSettling`] per step of `speed_steps`.
pub(super) fn speed_settling(samples: &[Sample], speed_steps: &[(f64, f64)]) -> Vec<SpeedSettling> {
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
