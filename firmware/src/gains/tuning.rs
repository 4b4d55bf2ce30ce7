//! The controller's tuning ([`Tuning`], converted once from the wire's `ControllerTuning` by
//! `crate::wire::tuning`) and its range checks (gain synthesis is checked separately).
//!
//! Every field has one allowed interval, which depends on the loop period `T` where a rate is
//! involved: a pole, sliding gain or filter bandwidth must stay below `0.5 / T` (at most half
//! a radian per loop period, so the discrete loop follows the continuous design).
//!
//! | field | allowed |
//! |---|---|
//! | `surge_pitch_poles[i]`, `yaw_poles[i]` | (-0.5/T, 0) |
//! | `k_sigma_pitch`, `k_sigma_yaw` | (0, 0.5/T) |
//! | `reference_bandwidth_radps`, `speed_bandwidth_radps` | (0, 0.5/T) |
//! | `pitch_reference_limit_rad` | (0, 1.2] |
//! | `integral_los_gain` | [0, 1] |
//!
//! The checks run in three passes, so that the wire reason stays what it always was: first
//! any non-finite value (`NonFinite`), then any pole that is not negative (`UnstablePoles`),
//! then any value outside its interval (`BadGain`).

use super::schedule::SynthesisScalar;
use super::synthesis::SynthesisTuning;
use crate::control::LoopGains;
use core::fmt;

/// The controller's settings: closed-loop poles, sliding and reference gains, the pitch
/// reference limit and the integral-LOS gain (the fields of the wire's `ControllerTuning`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// Poles of (int u, u, w, q), 1/s.
    pub surge_pitch_poles: [f32; 4],
    /// Poles of (v, r), 1/s.
    pub yaw_poles: [f32; 2],
    /// Sliding-surface gain k_sigma1 of eq. (33), 1/s.
    pub k_sigma_pitch: f32,
    /// Sliding-surface gain of the yaw controller, 1/s.
    pub k_sigma_yaw: f32,
    /// Natural frequency of the pitch and yaw reference filters, rad/s.
    pub reference_bandwidth_radps: f32,
    /// Natural frequency of the surge-speed reference filter, rad/s.
    pub speed_bandwidth_radps: f32,
    /// Magnitude limit of the pitch reference, rad.
    pub pitch_reference_limit_rad: f32,
    /// Integral-LOS gain, 1/s (0: plain LOS).
    pub integral_los_gain: f32,
}

impl Tuning {
    /// The gains the loop uses directly (not synthesised).
    pub fn loop_gains(&self) -> LoopGains {
        LoopGains {
            k_sigma_pitch: self.k_sigma_pitch,
            k_sigma_yaw: self.k_sigma_yaw,
            reference_bandwidth_radps: self.reference_bandwidth_radps,
            speed_bandwidth_radps: self.speed_bandwidth_radps,
            pitch_reference_limit_rad: self.pitch_reference_limit_rad,
        }
    }

    /// The synthesis settings of this tuning with thrust weight `thrust_weight`, in `T` (f32 in
    /// the firmware, f64 for the tests' recomputation; exact either way).
    pub fn synthesis<T: SynthesisScalar>(&self, thrust_weight: f32) -> SynthesisTuning<T> {
        SynthesisTuning {
            surge_pitch_poles: self.surge_pitch_poles.map(T::of_f32),
            yaw_poles: self.yaw_poles.map(T::of_f32),
            thrust_weight: T::of_f32(thrust_weight),
            k_sigma_pitch: T::of_f32(self.k_sigma_pitch),
        }
    }
}

/// Largest accepted pitch-reference limit, rad (69 deg; the envelope's pitch limit).
pub const PITCH_REFERENCE_LIMIT_MAX_RAD: f32 = 1.2;

/// A real interval; each end is open or closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub min: f32,
    /// Upper end.
    pub max: f32,
    /// Whether `min` itself is allowed.
    pub min_closed: bool,
    /// Whether `max` itself is allowed.
    pub max_closed: bool,
}

impl Interval {
    /// `(min, max)`.
    pub const fn open(min: f32, max: f32) -> Self {
        Self {
            min,
            max,
            min_closed: false,
            max_closed: false,
        }
    }

    /// `[min, max]`.
    pub const fn closed(min: f32, max: f32) -> Self {
        Self {
            min,
            max,
            min_closed: true,
            max_closed: true,
        }
    }

    /// `(min, max]`.
    pub const fn open_closed(min: f32, max: f32) -> Self {
        Self {
            min,
            max,
            min_closed: false,
            max_closed: true,
        }
    }

    /// True if `x` lies in the interval (never for NaN).
    pub fn contains(&self, x: f32) -> bool {
        let above = if self.min_closed {
            x >= self.min
        } else {
            x > self.min
        };
        let below = if self.max_closed {
            x <= self.max
        } else {
            x < self.max
        };
        above && below
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_closed { '[' } else { '(' };
        let close = if self.max_closed { ']' } else { ')' };
        write!(f, "{open}{}, {}{close}", self.min, self.max)
    }
}

/// A field of [`Tuning`] (named as in the wire's `ControllerTuning`); the pole arrays carry
/// the element index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TuningField {
    /// `surge_pitch_poles[i]`.
    SurgePitchPole(usize),
    /// `yaw_poles[i]`.
    YawPole(usize),
    /// `k_sigma_pitch`.
    KSigmaPitch,
    /// `k_sigma_yaw`.
    KSigmaYaw,
    /// `reference_bandwidth_radps`.
    ReferenceBandwidth,
    /// `speed_bandwidth_radps`.
    SpeedBandwidth,
    /// `pitch_reference_limit_rad`.
    PitchReferenceLimit,
    /// `integral_los_gain`.
    IntegralLosGain,
}

impl TuningField {
    /// The field's name in `ControllerTuning` (and in a scenario's `[tuning]`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::SurgePitchPole(_) => "surge_pitch_poles",
            Self::YawPole(_) => "yaw_poles",
            Self::KSigmaPitch => "k_sigma_pitch",
            Self::KSigmaYaw => "k_sigma_yaw",
            Self::ReferenceBandwidth => "reference_bandwidth_radps",
            Self::SpeedBandwidth => "speed_bandwidth_radps",
            Self::PitchReferenceLimit => "pitch_reference_limit_rad",
            Self::IntegralLosGain => "integral_los_gain",
        }
    }

    /// The array index, for a pole.
    pub fn index(&self) -> Option<usize> {
        match self {
            Self::SurgePitchPole(i) | Self::YawPole(i) => Some(*i),
            _ => None,
        }
    }
}

impl fmt::Display for TuningField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index() {
            Some(i) => write!(f, "{}[{i}]", self.name()),
            None => f.write_str(self.name()),
        }
    }
}

/// Why a tuning was refused: the first offending field, its value and its allowed interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TuningError {
    /// The value is NaN or infinite (wire reason `NonFinite`).
    NonFinite {
        /// The field.
        field: TuningField,
        /// Its value.
        value: f32,
        /// Its allowed interval.
        range: Interval,
    },
    /// A pole is not negative (wire reason `UnstablePoles`).
    UnstablePole {
        /// The field.
        field: TuningField,
        /// Its value.
        value: f32,
        /// Its allowed interval.
        range: Interval,
    },
    /// The value is outside its interval (wire reason `BadGain`).
    OutOfRange {
        /// The field.
        field: TuningField,
        /// Its value.
        value: f32,
        /// Its allowed interval.
        range: Interval,
    },
}

impl TuningError {
    /// The offending field, its value and its allowed interval.
    pub fn parts(&self) -> (TuningField, f32, Interval) {
        match *self {
            Self::NonFinite {
                field,
                value,
                range,
            }
            | Self::UnstablePole {
                field,
                value,
                range,
            }
            | Self::OutOfRange {
                field,
                value,
                range,
            } => (field, value, range),
        }
    }
}

impl fmt::Display for TuningError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (field, value, range) = self.parts();
        write!(f, "{field} = {value} is out of range {range}")
    }
}

/// Every field of `t` with its value and allowed interval at loop period `loop_period_s`.
pub fn tuning_ranges(t: &Tuning, loop_period_s: f32) -> [(TuningField, f32, Interval); 12] {
    let fastest = 0.5 / loop_period_s;
    let pole = Interval::open(-fastest, 0.0);
    let rate = Interval::open(0.0, fastest);
    let [s0, s1, s2, s3] = t.surge_pitch_poles;
    let [y0, y1] = t.yaw_poles;
    use TuningField as F;
    [
        (F::SurgePitchPole(0), s0, pole),
        (F::SurgePitchPole(1), s1, pole),
        (F::SurgePitchPole(2), s2, pole),
        (F::SurgePitchPole(3), s3, pole),
        (F::YawPole(0), y0, pole),
        (F::YawPole(1), y1, pole),
        (F::KSigmaPitch, t.k_sigma_pitch, rate),
        (F::KSigmaYaw, t.k_sigma_yaw, rate),
        (F::ReferenceBandwidth, t.reference_bandwidth_radps, rate),
        (F::SpeedBandwidth, t.speed_bandwidth_radps, rate),
        (
            F::PitchReferenceLimit,
            t.pitch_reference_limit_rad,
            Interval::open_closed(0.0, PITCH_REFERENCE_LIMIT_MAX_RAD),
        ),
        (
            F::IntegralLosGain,
            t.integral_los_gain,
            Interval::closed(0.0, 1.0),
        ),
    ]
}

/// Validates tuning ranges (not synthesis) against the loop period (module doc).
pub fn validate_tuning(t: &Tuning, loop_period_s: f32) -> Result<(), TuningError> {
    let all = tuning_ranges(t, loop_period_s);
    if let Some(&(field, value, range)) = all.iter().find(|e| !e.1.is_finite()) {
        return Err(TuningError::NonFinite {
            field,
            value,
            range,
        });
    }
    let is_pole =
        |f: &TuningField| matches!(f, TuningField::SurgePitchPole(_) | TuningField::YawPole(_));
    if let Some(&(field, value, range)) = all.iter().find(|e| is_pole(&e.0) && e.1 >= 0.0) {
        return Err(TuningError::UnstablePole {
            field,
            value,
            range,
        });
    }
    if let Some(&(field, value, range)) = all.iter().find(|e| !e.2.contains(e.1)) {
        return Err(TuningError::OutOfRange {
            field,
            value,
            range,
        });
    }
    Ok(())
}

#[cfg(test)]
#[path = "tuning_tests.rs"]
mod tests;
