//! Figures of merit of a run: per-leg convergence, overshoot and heading overshoot, actuator
//! quality, status-flag shares and attitude extremes, plus the whole-run convergence and speed
//! settling of a one-leg run (`summary.json` and the printed table).
//!
//! # Design
//! All metrics are computed from the recorded samples and the [`RunContext`] alone, so they can
//! be recomputed from `trajectory.csv` and the scenario. Samples must be in time order. Times
//! at which a signal enters a band are linearly interpolated between the last sample outside
//! the band and the first inside it, so the metrics do not jump by a control period when the
//! rate changes. A non-finite error counts as outside every band, so a diverged run never
//! reports convergence.
//!
//! The whole-run figures ([`single_leg`]) measure the errors against one line; on a run whose
//! samples switch legs they would mix errors against different lines, so they are `None`
//! (absent from `summary.json`) there and the per-leg table ([`legs`]) holds the figures.

pub mod actuators;
pub mod legs;
pub mod single_leg;
mod table;

use serde::Serialize;

use super::context::RunContext;
use super::sample::Sample;
pub use actuators::{actuator_summary, ActuatorQuality, ActuatorSummary};
pub use legs::{leg_summaries, leg_switch_times_s, LegAxis, LegSummary};
pub use single_leg::{AxisSummary, SpeedSettling};
pub use table::print_table;

/// Share of samples, in [0, 1], with each status flag of [`Sample::status`] set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StatusFractions {
    /// RPM command at its limit (bit 0).
    pub rpm_saturated: f64,
    /// Dive rudder command at its deflection limit (bit 1).
    pub dive_rudder_saturated: f64,
    /// Steering rudder command at its deflection limit (bit 2).
    pub steering_rudder_saturated: f64,
    /// Sensor frame rejected by the autopilot (bit 3).
    pub input_rejected: f64,
    /// Fin authority too low for attitude control (bit 4).
    pub low_authority: f64,
}

/// Figures of merit of one run, written as `summary.json` and printed by [`print_table`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The scenario's short name.
    pub scenario_name: String,
    /// The scenario file as given; `None` for the compiled-in case study.
    pub scenario_path: Option<String>,
    /// Version of the `host-sim` package that produced the summary.
    pub host_sim_version: String,
    /// Simulated duration, seconds: time of the last sample minus time of the first.
    pub duration_s: f64,
    /// Number of samples (control steps) recorded.
    pub samples: usize,
    /// One entry per stretch of the run on one leg, in time order.
    pub legs: Vec<LegSummary>,
    /// Whole-run cross-track error y figures; `None` when the run switched legs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_track: Option<AxisSummary>,
    /// Whole-run vertical-track error z figures; `None` when the run switched legs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vertical_track: Option<AxisSummary>,
    /// One entry per step of the desired-speed profile, in the given order; `None` when the
    /// run switched legs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_settling: Option<Vec<SpeedSettling>>,
    /// Chatter, travel and time at the limit of each actuator.
    pub actuators: ActuatorSummary,
    /// Saturation and other status flag shares.
    pub status_fractions: StatusFractions,
    /// Largest |pitch|, degrees.
    pub max_abs_pitch_deg: f64,
    /// Largest |roll|, degrees.
    pub max_abs_roll_deg: f64,
    /// Smallest surge speed u, m/s.
    pub min_u_mps: f64,
}

impl Summary {
    /// The whole-run cross-track and vertical-track figures, present on a one-leg run only.
    pub fn whole_run(&self) -> Option<(&AxisSummary, &AxisSummary)> {
        self.cross_track.as_ref().zip(self.vertical_track.as_ref())
    }
}

/// Computes the [`Summary`] of a run.
///
/// `samples` are in time order; `context` names the scenario and gives the desired-speed
/// profile, the way-points (for the leg azimuths) and the actuator limits. An empty `samples`
/// gives a summary with zero duration, no legs, `None` times and zero extremes.
pub fn summarize(samples: &[Sample], context: &RunContext) -> Summary {
    let duration_s = match (samples.first(), samples.last()) {
        (Some(first), Some(last)) => last.t_s - first.t_s,
        _ => 0.0,
    };
    let one_leg = legs::leg_stretches(samples).len() <= 1;
    let whole_run =
        |error: fn(&Sample) -> f64| one_leg.then(|| single_leg::axis_summary(samples, error));
    Summary {
        scenario_name: context.scenario_name.clone(),
        scenario_path: context.scenario_path.clone(),
        host_sim_version: env!("CARGO_PKG_VERSION").to_string(),
        duration_s,
        samples: samples.len(),
        legs: leg_summaries(samples, &context.path),
        cross_track: whole_run(|s| s.cross_track_m),
        vertical_track: whole_run(|s| s.vertical_track_m),
        speed_settling: one_leg.then(|| single_leg::speed_settling(samples, &context.speed_steps)),
        actuators: actuator_summary(samples, &context.actuator_limits),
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

/// First time after which `distance < limit` holds up to the last point, linearly interpolated
/// between the last point outside and the first inside; the first point's time if all are
/// inside; `None` if the last point is outside or there are no points.
pub(crate) fn entry_time(points: impl Iterator<Item = (f64, f64)>, limit: f64) -> Option<f64> {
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

#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests_legs;
#[cfg(test)]
mod tests_single_leg;
