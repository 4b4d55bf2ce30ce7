//! Gain synthesis (pure, fallible, run at start-up and on a parameter change, never in the
//! step; a table can be built one node per call, [`ScheduleBuilder`]): pole placement of K1 and k2, and the zero-eigenvalue sliding surfaces h1 and h2 of
//! section V, tabulated over surge speed.
pub mod linalg;
pub mod schedule;
pub mod synthesis;
pub mod tuning;

pub use schedule::{
    GainSchedule, ScheduleBuilder, ScheduledGains, SynthesisScalar, SCHEDULE_SPEEDS_MPS,
};
pub use synthesis::{check_tuning, synthesize, SubsystemGains, SynthesisError, SynthesisTuning};
pub use tuning::{tuning_ranges, validate_tuning, Interval, Tuning, TuningError, TuningField};
