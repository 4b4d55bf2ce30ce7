//! Vehicle parameters and the 5-DOF control model of eqs. (1) and (25).
pub mod params;
pub use params::{
    ActuationParams, ControlModelForm, DampingParams, MassParams, ParamError, VehicleParams,
};
pub mod control_model;
pub use control_model::{ControlModel, Mat5, Mat5x3, ModelError, Vec5};
