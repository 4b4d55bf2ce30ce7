//! Pitch-reference conditioning: the surge-pitch law never asks the dive rudder for more than
//! it can reach in one step.
//!
//! # Why
//! On the shipped vehicle the surge-pitch surface is nearly orthogonal to the dive rudder's
//! input direction (`h1^T B1bar` is small: the fin's heave force and pitch moment almost
//! cancel in `sigma1`), so `g1 = 1 / (h1^T B1bar ...)` is large (about -70 at 1.75 m/s,
//! -370 at 1.25 m/s) and so is the law's state feedback: a 5 deg pitch error asks for some
//! 100 deg of rudder. The rudder moves at most `rate * dt` (1 deg per 10 Hz step). A
//! high-gain static law behind a rate limit is a relay on the rudder rate: the rudder always
//! lags the command, the state overshoots, the command reverses, and the loop settles into a
//! limit cycle (the case study's dive rudder sawed 30 times in 10 s). Halving the step (20 Hz)
//! or doubling the slew rate makes the lag smaller and the cycle weaker, which is why those
//! settings measured better; no gain setting removes it, because every admissible one is
//! still far above what the rudder can follow.
//!
//! # What
//! The conditioning technique (Hanus, Kinnaert and Henrotte, 1987): when the law's dive
//! rudder command lies outside the interval the rudder can reach this step (deflection limit
//! and slew), the pitch reference `theta_d` is moved to the value for which the law asks
//! exactly for the reachable deflection, and the reference model continues from there. The
//! law is affine in `theta_d` apart from the trim heave speed `w_d(sin(theta_d))`,
//! so one secant step (the law evaluated at `theta_d` and at `theta_d + 0.01 rad`) finds the
//! shift; the law is then evaluated at the conditioned reference, whose command is the
//! reachable one up to the curvature of `sin` (the allocation's slew clamp takes the rest).
//! The rudder then always does what the law asked, the law never sees a rudder that lags
//! it, and the loop stays in its linear region; the pitch reference instead carries the
//! rudder's limit, moving towards the guidance command at the reference model's own rate.
//!
//! One step moves the reference by at most `max_shift` (a tenth of its rate limit times the
//! step in the controller); what is left goes to the allocation's clamp. Without the bound,
//! sensor noise that throws the command out of reach drags the reference around.

use super::surge_pitch::{self, SurgePitchInput, SurgePitchOutput, SurgePitchState};
use crate::gains::ScheduledGains;
use crate::math::{clamp, sin_cos};

/// Secant step of the sensitivity `d delta_D / d theta_d`, rad.
const PROBE_RAD: f32 = 0.01;

/// Smallest `|d delta_D / d theta_d|` conditioned on (rad/rad); below it the reference has
/// no grip on the rudder and the command is left to the allocation's clamp.
const MIN_SENSITIVITY: f32 = 1e-3;

/// The dive-rudder interval `[lo, hi]` reachable from `previous_rad` within `slew_dt` s.
pub fn reachable(previous_rad: f32, max_rad: f32, rate_radps: f32, slew_dt: f32) -> (f32, f32) {
    let step = rate_radps * slew_dt;
    let lo = clamp(previous_rad - step, -max_rad, max_rad);
    let hi = clamp(previous_rad + step, -max_rad, max_rad);
    (lo, hi)
}

/// The law's input with the pitch reference moved to `theta_d`, and the trim heave speed and
/// its rate that go with it: `w_d` moves by `w_slope (sin(theta_d) - sin(theta_d0))`, which is
/// exact for the linear trim and first order for the exact one.
fn with_reference(i: &SurgePitchInput, theta_d: f32, w_slope: f32) -> SurgePitchInput {
    let (s, c) = sin_cos(theta_d);
    let (s0, _) = sin_cos(i.theta_d);
    SurgePitchInput {
        theta_d,
        w_d: i.w_d + w_slope * (s - s0),
        w_d_dot: w_slope * c * i.q_d,
        ..*i
    }
}

/// A conditioned step: the pitch reference and the law's output at it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditioned {
    /// The conditioned pitch reference, rad (within `[-limit, limit]`).
    pub theta_d: f32,
    /// The law's output at `theta_d`.
    pub output: SurgePitchOutput,
}

/// What bounds a conditioning step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// The reachable dive-rudder interval ([`reachable`]), rad.
    pub reach: (f32, f32),
    /// The step's pitch-reference limit: the conditioned reference stays in `[-limit, limit]`.
    pub limit: f32,
    /// Dive-rudder deflection limit, rad: a command beyond it is left to the clamp.
    pub max_rad: f32,
    /// Largest move of the reference in one step, rad (the reference's rate limit times the
    /// step): measurement noise that throws the command out of reach cannot drag the
    /// reference further than the reference itself may move.
    pub max_shift: f32,
    /// Slope of the trim heave speed, `d w_d / d sin(theta_d)`, m/s.
    pub w_slope: f32,
}

/// Conditions the pitch reference of `i` (module doc): `None` when `out` (the law at `i`)
/// already asks for a dive-rudder deflection in `b.reach`, or when the reference cannot move
/// it there (sensitivity below `MIN_SENSITIVITY` or not finite).
pub fn condition_pitch(
    gains: &ScheduledGains,
    k_sigma: f32,
    state: &SurgePitchState,
    i: &SurgePitchInput,
    out: &SurgePitchOutput,
    b: &Bounds,
) -> Option<Conditioned> {
    let (reach, limit, w_slope) = (b.reach, b.limit, b.w_slope);
    let cmd = out.tau[1];
    let want = clamp(cmd, reach.0, reach.1);
    if !cmd.is_finite() || want == cmd || want.abs() >= b.max_rad {
        return None;
    }
    let probe = surge_pitch::step(
        gains,
        k_sigma,
        state,
        &with_reference(i, i.theta_d + PROBE_RAD, w_slope),
    );
    let sensitivity = (probe.tau[1] - cmd) / PROBE_RAD;
    if !sensitivity.is_finite() || sensitivity.abs() < MIN_SENSITIVITY {
        return None;
    }
    let shift = clamp((want - cmd) / sensitivity, -b.max_shift, b.max_shift);
    let theta_d = i.theta_d + shift;
    if !theta_d.is_finite() || theta_d.abs() > limit {
        return None;
    }
    let output = surge_pitch::step(gains, k_sigma, state, &with_reference(i, theta_d, w_slope));
    Some(Conditioned { theta_d, output })
}
