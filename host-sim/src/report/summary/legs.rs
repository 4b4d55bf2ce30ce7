//! Per-leg figures of a mission: for every stretch of the run on one leg, how the vehicle
//! came onto the new line after the switch and how well it held it.
//!
//! # Definitions
//! - A *stretch* is a maximal run of consecutive samples with the same
//!   [`Sample::active_leg`]; it starts at its first sample's time (the switch onto the leg, or
//!   the run's start for the first stretch) and ends where the next stretch starts (the next
//!   switch) or at the last sample. A leg entered twice gives two stretches.
//! - *Overshoot* of y (or z) on a stretch: the side the vehicle arrives from is the sign of
//!   the first non-zero finite error of the stretch; the overshoot is the largest error to the
//!   opposite side, `max(-side * e)`, metres, 0 if it never crosses the line.
//! - *Time back under 0.5 m*: seconds from the stretch's start to the first time after which
//!   |e| < 0.5 m for the rest of the stretch, interpolated as the whole-run convergence times
//!   are; `None` if |e| >= 0.5 m at the stretch's last sample.
//! - *RMS after convergence*: RMS of e over the stretch's samples at or after that time.
//! - *Heading overshoot*, for a leg k >= 1 whose way-points and those of leg k - 1 have
//!   horizontal length: the course change is `dchi = wrap(chi_k - chi_(k-1))` (the leg
//!   azimuths from the way-points, turning the short way). The unwrapped heading psi over the
//!   stretch is compared with the new azimuth on the branch reached by turning `dchi` from
//!   the old azimuth's branch nearest the heading at the switch; the overshoot is the largest
//!   `sign(dchi) * (psi - chi_k)`, degrees, 0 if psi never passes the new azimuth. `None`
//!   without a course change.

use std::ops::Range;

use serde::Serialize;

use super::single_leg::overshoot;
use super::{entry_time, Sample};
use crate::report::angles::{unwrap, wrap};
use crate::report::context::PlannedPath;

/// Error band of [`LegAxis::time_below_0_5m_s`], metres.
pub const LEG_BAND_M: f64 = 0.5;

/// How one path-error coordinate behaved on one stretch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegAxis {
    /// Error at the stretch's first sample, metres (signed).
    pub at_switch_m: f64,
    /// Largest excursion past the leg's line after the switch, metres (>= 0); see the module
    /// documentation.
    pub overshoot_m: f64,
    /// Seconds after the stretch's start from which |e| < [`LEG_BAND_M`] until its end.
    pub time_below_0_5m_s: Option<f64>,
    /// RMS of e from that time to the stretch's end, metres; `None` when it never converged.
    pub rms_after_convergence_m: Option<f64>,
}

/// The figures of one stretch of the run on one leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegSummary {
    /// Leg index k (way-point k to k + 1).
    pub leg: u32,
    /// Time of the switch onto the leg (the stretch's first sample), seconds, run clock.
    pub start_s: f64,
    /// Time the next leg started, seconds, run clock; `None` if the run ended on this leg.
    pub switch_s: Option<f64>,
    /// Cross-track error y.
    pub cross_track: LegAxis,
    /// Vertical-track error z.
    pub vertical_track: LegAxis,
    /// Course change onto this leg, degrees (+ = to starboard); `None` for leg 0 or when a leg
    /// has no horizontal direction.
    pub course_change_deg: Option<f64>,
    /// Largest heading excursion past the new leg's azimuth, degrees (>= 0); `None` when
    /// there is no course change.
    pub heading_overshoot_deg: Option<f64>,
}

/// The index ranges of the stretches of consecutive samples on the same leg, in time order.
pub fn leg_stretches(samples: &[Sample]) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, pair) in samples.windows(2).enumerate() {
        if pair[1].active_leg != pair[0].active_leg {
            out.push(start..i + 1);
            start = i + 1;
        }
    }
    if start < samples.len() {
        out.push(start..samples.len());
    }
    out
}

/// Times of the leg switches, seconds: the first sample of every stretch but the first.
pub fn leg_switch_times_s(samples: &[Sample]) -> Vec<f64> {
    leg_stretches(samples)
        .iter()
        .skip(1)
        .filter_map(|r| samples.get(r.start).map(|s| s.t_s))
        .collect()
}

/// One [`LegSummary`] per stretch of `samples`, leg azimuths from `path`'s way-points.
pub fn leg_summaries(samples: &[Sample], path: &PlannedPath) -> Vec<LegSummary> {
    let stretches = leg_stretches(samples);
    stretches
        .iter()
        .enumerate()
        .filter_map(|(i, range)| {
            let leg = samples.get(range.clone())?;
            let first = leg.first()?;
            let k = first.active_leg as usize;
            let course_change = k.checked_sub(1).and_then(|prev| {
                Some(wrap(path.leg_azimuth_rad(k)? - path.leg_azimuth_rad(prev)?))
            });
            let course_change = course_change.filter(|d| d.abs() > 1e-9);
            let heading_overshoot_deg = course_change.and_then(|dchi| {
                let chi_prev = path.leg_azimuth_rad(k - 1)?;
                Some(heading_overshoot_rad(leg, chi_prev, dchi).to_degrees())
            });
            Some(LegSummary {
                leg: first.active_leg,
                start_s: first.t_s,
                switch_s: stretches
                    .get(i + 1)
                    .and_then(|next| samples.get(next.start))
                    .map(|s| s.t_s),
                cross_track: leg_axis(leg, |s| s.cross_track_m),
                vertical_track: leg_axis(leg, |s| s.vertical_track_m),
                course_change_deg: course_change.map(f64::to_degrees),
                heading_overshoot_deg,
            })
        })
        .collect()
}

fn leg_axis(leg: &[Sample], error: impl Fn(&Sample) -> f64) -> LegAxis {
    let start_s = leg.first().map_or(0.0, |s| s.t_s);
    let converged = entry_time(leg.iter().map(|s| (s.t_s, error(s).abs())), LEG_BAND_M);
    let rms = converged.and_then(|t| {
        let tail: Vec<f64> = leg
            .iter()
            .filter(|s| s.t_s >= t)
            .map(|s| error(s).powi(2))
            .collect();
        (!tail.is_empty()).then(|| (tail.iter().sum::<f64>() / tail.len() as f64).sqrt())
    });
    LegAxis {
        at_switch_m: leg.first().map_or(0.0, &error),
        overshoot_m: overshoot(leg.iter().map(&error)),
        time_below_0_5m_s: converged.map(|t| t - start_s),
        rms_after_convergence_m: rms,
    }
}

/// Largest `sign(dchi) * (psi - chi_new)` over the stretch, radians (>= 0); see the module
/// documentation for the branch of the new azimuth.
fn heading_overshoot_rad(leg: &[Sample], chi_prev_rad: f64, dchi_rad: f64) -> f64 {
    let yaw = unwrap(leg.iter().map(|s| s.yaw_rad));
    let Some(&psi0) = yaw.first() else {
        return 0.0;
    };
    let chi_new = psi0 + wrap(chi_prev_rad - psi0) + dchi_rad;
    yaw.iter()
        .map(|psi| dchi_rad.signum() * (psi - chi_new))
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
}
