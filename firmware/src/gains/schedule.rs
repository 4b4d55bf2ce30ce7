//! Gains tabulated over surge speed (gain scheduling) and their interpolation in the step.
//!
//! # Design
//! The fin force scales with `u|u|`, so one gain set cannot serve 0.5 m/s and 3 m/s. Synthesis
//! runs once per node of [`SCHEDULE_SPEEDS_MPS`] (at start-up or on a parameter change); the
//! step only interpolates linearly between the two nodes around the scheduling
//! speed (clamped to the table). Interpolated `h` no longer satisfies `A_c^T h = 0` exactly
//! between nodes (nor does `h1_a1c` match the interpolated loop exactly); the residual is
//! second order in the node spacing and is absorbed by `k_sigma` (measured in the tests).
//!
//! The table is generic over the synthesis scalar `T` and rounds to the loop's f32. The
//! firmware synthesises in f32 on the loop's own f32 control model (no f64 arithmetic in the
//! image: the Cortex-M4F does f64 in software); the tests also build it in f64 and check the
//! f32 table against that recomputation (`firmware/tests/synthesis_f32.rs`: placed poles, the
//! zero eigenvalue of the sliding surfaces, the gains node by node).

use super::synthesis::{synthesize, SubsystemGains, SynthesisError, SynthesisTuning};
use crate::model::ControlModel;
use nalgebra::{RealField, SMatrix, SVector};

/// Scheduling speeds (m/s) at which gains are synthesised.
pub const SCHEDULE_SPEEDS_MPS: [f32; 6] = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0];
/// Lowest scheduling speed, m/s.
pub const SCHEDULE_MIN_MPS: f32 = SCHEDULE_SPEEDS_MPS[0];
/// Highest scheduling speed, m/s.
pub const SCHEDULE_MAX_MPS: f32 = SCHEDULE_SPEEDS_MPS[5];

/// f32 gains at one speed, as the loop uses them.
pub type ScheduledGains = SubsystemGains<f32>;

/// The gain table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSchedule {
    nodes: [ScheduledGains; SCHEDULE_SPEEDS_MPS.len()],
}

/// A scalar synthesis can run in: f32 (the firmware) or f64 (the tests' recomputation).
pub trait SynthesisScalar: RealField + Copy {
    /// `x` in this scalar (exact).
    fn of_f32(x: f32) -> Self;
    /// Rounded to the nearest f32 (the identity for f32).
    fn round_f32(self) -> f32;
}

impl SynthesisScalar for f32 {
    fn of_f32(x: f32) -> Self {
        x
    }
    fn round_f32(self) -> f32 {
        self
    }
}

impl SynthesisScalar for f64 {
    fn of_f32(x: f32) -> Self {
        f64::from(x)
    }
    fn round_f32(self) -> f32 {
        // Nearest f32 (nalgebra's conversion, as before): the gains are finite (checked) and
        // far inside f32's range.
        nalgebra::convert(self)
    }
}

/// Rounds synthesis results to the loop's f32 (nearest; exact for f32; finiteness was checked).
fn to_f32<T: SynthesisScalar>(g: &SubsystemGains<T>) -> ScheduledGains {
    let c = |x: T| -> f32 { x.round_f32() };
    SubsystemGains {
        k1: g.k1.map(c),
        h1: g.h1.map(c),
        h1_a1c: g.h1_a1c.map(c),
        g1: g.g1.map(c),
        k2: g.k2.map(c),
        h2: g.h2.map(c),
        g2: c(g.g2),
    }
}

/// An all-zero gain set (the unfilled slots of a table under construction).
const ZERO_GAINS: ScheduledGains = SubsystemGains {
    k1: SMatrix::<f32, 2, 4>::from_array_storage(nalgebra::ArrayStorage([[0.0; 2]; 4])),
    h1: SVector::<f32, 5>::from_array_storage(nalgebra::ArrayStorage([[0.0; 5]; 1])),
    h1_a1c: SVector::<f32, 5>::from_array_storage(nalgebra::ArrayStorage([[0.0; 5]; 1])),
    g1: SVector::<f32, 2>::from_array_storage(nalgebra::ArrayStorage([[0.0; 2]; 1])),
    k2: SVector::<f32, 2>::from_array_storage(nalgebra::ArrayStorage([[0.0; 2]; 1])),
    h2: SVector::<f32, 3>::from_array_storage(nalgebra::ArrayStorage([[0.0; 3]; 1])),
    g2: 0.0,
};

/// The f32 gains of one node at speed `u` (m/s): the requested poles times `pole_scale(u)`,
/// unscaled for a paper-form model ([`GainSchedule::synthesize`]).
fn synthesize_node<T: SynthesisScalar>(
    model: &ControlModel<T>,
    tuning: &SynthesisTuning<T>,
    u: T,
    pole_scale: impl Fn(T) -> T,
) -> Result<ScheduledGains, SynthesisError> {
    let s = if model.is_paper_form() {
        T::one()
    } else {
        pole_scale(u)
    };
    let t = SynthesisTuning {
        surge_pitch_poles: tuning.surge_pitch_poles.map(|p| p * s),
        yaw_poles: tuning.yaw_poles.map(|p| p * s),
        thrust_weight: tuning.thrust_weight,
        k_sigma_pitch: tuning.k_sigma_pitch,
    };
    Ok(to_f32(&synthesize(model, u, &t)?))
}

fn lerp_gains(a: &ScheduledGains, b: &ScheduledGains, t: f32) -> ScheduledGains {
    let s = 1.0 - t;
    SubsystemGains {
        k1: a.k1 * s + b.k1 * t,
        h1: a.h1 * s + b.h1 * t,
        h1_a1c: a.h1_a1c * s + b.h1_a1c * t,
        g1: a.g1 * s + b.g1 * t,
        k2: a.k2 * s + b.k2 * t,
        h2: a.h2 * s + b.h2 * t,
        g2: a.g2 * s + b.g2 * t,
    }
}

impl GainSchedule {
    /// Synthesises every node in `T`. `pole_scale(u)` multiplies the requested poles at speed
    /// `u` (see `control` for why the bandwidth is reduced at low speed). A paper-form model
    /// ([`ControlModel::is_paper_form`]) has the same coefficients at every speed and gets the
    /// requested poles unscaled at every node: the paper's one constant gain set.
    pub fn synthesize<T: SynthesisScalar>(
        model: &ControlModel<T>,
        tuning: &SynthesisTuning<T>,
        pole_scale: impl Fn(T) -> T,
    ) -> Result<Self, SynthesisError> {
        let mut nodes = [ZERO_GAINS; SCHEDULE_SPEEDS_MPS.len()];
        for (node, &u) in nodes.iter_mut().zip(SCHEDULE_SPEEDS_MPS.iter()) {
            *node = synthesize_node(model, tuning, T::of_f32(u), &pole_scale)?;
        }
        Ok(Self { nodes })
    }

    /// Gains at scheduling speed `u_mps` (clamped to the table; NaN gives the lowest node).
    pub fn at(&self, u_mps: f32) -> ScheduledGains {
        let speeds = &SCHEDULE_SPEEDS_MPS;
        let (first, last) = (SCHEDULE_MIN_MPS, SCHEDULE_MAX_MPS);
        let u = if u_mps.is_nan() {
            first
        } else {
            u_mps.max(first).min(last)
        };
        let mut prev_speed = first;
        let mut prev = &self.nodes[0];
        for (node, &s) in self.nodes.iter().zip(speeds.iter()).skip(1) {
            if u <= s {
                let t = (u - prev_speed) / (s - prev_speed);
                return lerp_gains(prev, node, t);
            }
            prev_speed = s;
            prev = node;
        }
        *prev
    }
}

/// A gain table synthesised one node per [`ScheduleBuilder::slice`] call: a bounded piece of
/// work (one synthesis at one speed, in `T`: f32 in the firmware) that a board runs between steps, so that a parameter
/// upload never delays a step by the whole synthesis (docs/design.md, Parameter uploads). The
/// poles are scaled by `min(u / pole_reference_speed, 1)` at node speed `u`, as the
/// autopilot's start-up synthesis does; the finished table equals
/// [`GainSchedule::synthesize`]'s bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduleBuilder<T: SynthesisScalar = f32> {
    tuning: SynthesisTuning<T>,
    pole_reference_speed_mps: T,
    next: usize,
    nodes: [ScheduledGains; SCHEDULE_SPEEDS_MPS.len()],
}

impl ScheduleBuilder {
    /// Slices of a whole table (one per scheduling speed), in any scalar.
    pub const SLICES: usize = SCHEDULE_SPEEDS_MPS.len();
}

impl<T: SynthesisScalar> ScheduleBuilder<T> {
    /// A table to build for `tuning`, poles scaled below `pole_reference_speed_mps` (> 0).
    pub fn new(tuning: SynthesisTuning<T>, pole_reference_speed_mps: T) -> Self {
        Self {
            tuning,
            pole_reference_speed_mps,
            next: 0,
            nodes: [ZERO_GAINS; SCHEDULE_SPEEDS_MPS.len()],
        }
    }

    /// The pole scale at speed `u`.
    fn pole_scale(&self, u: T) -> T {
        (u / self.pole_reference_speed_mps).min(T::one())
    }

    /// True once every node is synthesised.
    pub fn is_complete(&self) -> bool {
        self.next >= ScheduleBuilder::SLICES
    }

    /// Synthesises the next node; `Ok(true)` once the table is complete (and from then on).
    pub fn slice(&mut self, model: &ControlModel<T>) -> Result<bool, SynthesisError> {
        let Some(&u) = SCHEDULE_SPEEDS_MPS.get(self.next) else {
            return Ok(true);
        };
        let u = T::of_f32(u);
        let gains = synthesize_node(model, &self.tuning, u, |u| self.pole_scale(u))?;
        if let Some(node) = self.nodes.get_mut(self.next) {
            *node = gains;
        }
        self.next = self.next.saturating_add(1);
        Ok(self.is_complete())
    }

    /// The table, once complete ([`ScheduleBuilder::is_complete`]).
    pub fn table(&self) -> Option<GainSchedule> {
        if self.is_complete() {
            Some(GainSchedule { nodes: self.nodes })
        } else {
            None
        }
    }

    /// Runs the remaining slices at once and returns the table.
    pub fn finish(mut self, model: &ControlModel<T>) -> Result<GainSchedule, SynthesisError> {
        while !self.slice(model)? {}
        Ok(GainSchedule { nodes: self.nodes })
    }
}
