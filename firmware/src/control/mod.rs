//! Control: reference model, the two sliding-mode controllers, actuator allocation, and the
//! controller step that runs them ([`controller::step`]).
pub mod allocation;
pub mod conditioning;
pub mod controller;
pub mod reference;
pub mod surge_pitch;
pub mod yaw;

pub use allocation::{allocate, ActuatorLimits, Allocation, Saturation};
pub use controller::{Demands, LoopGains, NavState, ReferenceLimits, References};
pub use reference::{AngleReference, AngleReferenceConfig, SpeedReference, SpeedReferenceConfig};
pub use surge_pitch::{SurgePitchInput, SurgePitchOutput, SurgePitchState};
pub use yaw::{YawInput, YawOutput};
