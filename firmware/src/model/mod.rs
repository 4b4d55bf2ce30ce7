//! Vehicle parameters and the 5-DOF control model of eqs. (1) and (25).
pub mod params;
pub use params::{ActuationParams, DampingParams, MassParams, ParamError, VehicleParams};
