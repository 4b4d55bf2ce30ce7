//! Control: reference model, the two sliding-mode controllers and actuator allocation.
pub mod allocation;
pub mod reference;
pub mod surge_pitch;
pub mod yaw;

pub use allocation::{allocate, ActuatorLimits, Allocation};
pub use reference::{AngleReference, SpeedReference};
pub use surge_pitch::{SurgePitchInput, SurgePitchOutput, SurgePitchState};
pub use yaw::{YawInput, YawOutput};
