//! Schemas of types from the firmware and protocol crates: mirrors of `firmware::model`'s
//! vehicle parameters (the vehicle file) and of `protocol::ControllerTuning` (a scenario's
//! `[tuning]`) with a `JsonSchema` derive (those `no_std` crates stay free of it).
//!
//! Each mirror is a serde *remote* definition of the firmware struct (`#[serde(remote)]`), so
//! the compiler checks that it has exactly the firmware struct's fields with their types: a
//! field added to, removed from or retyped in the firmware fails to build here until the
//! mirror (and with it the schema) follows. The doc comments are the firmware's, with units
//! and ranges; `crate::formats` tests that the shipped vehicle reads the same through the
//! mirror as through the firmware's own `Deserialize` (and the same for a tuning).

use firmware::model::{
    ActuationParams, ControlModelForm, DampingParams, MassParams, VehicleParams,
};
use protocol::ControllerTuning;
use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

/// Rigid-body and added-mass data (the entries of the paper's M, section VI).
#[derive(Deserialize, JsonSchema)]
#[serde(remote = "MassParams", deny_unknown_fields)]
#[schemars(rename = "MassParams")]
pub struct MassDef {
    /// Mass m11 = m - X_udot, kg (> 0).
    pub m11: f32,
    /// Mass m22 = m - Y_vdot, kg (> 0).
    pub m22: f32,
    /// Mass m33 = m - Z_wdot, kg (> 0).
    pub m33: f32,
    /// Inertia m44 = Ix - K_pdot, kg m^2 (> 0).
    pub m44: f32,
    /// Inertia m55 = Iy - M_qdot, kg m^2 (> 0).
    pub m55: f32,
    /// Inertia m66 = Iz - N_rdot, kg m^2 (> 0).
    pub m66: f32,
    /// Coupling m15 = m z_G, kg m (M(1,5), M(5,1); M(2,4) = M(4,2) = -m15).
    pub m15: f32,
    /// Coupling m26 = -Y_rdot = -N_vdot, kg m.
    pub m26: f32,
    /// Coupling m35 = -Z_qdot = -M_wdot, kg m.
    pub m35: f32,
    /// Rigid-body mass m, kg (> 0), used by C_RB.
    pub mass_kg: f32,
    /// Vertical distance of the centre of gravity below the centre of buoyancy, m (>= 0).
    pub z_g_m: f32,
    /// Weight W = m g, N (> 0).
    pub weight_n: f32,
    /// Buoyancy B, N (> 0).
    pub buoyancy_n: f32,
}

/// Viscous damping data. Fossen's convention: the damping force is `-D(nu) nu`.
#[derive(Deserialize, JsonSchema)]
#[serde(remote = "DampingParams", deny_unknown_fields)]
#[schemars(rename = "DampingParams")]
pub struct DampingDef {
    /// Linear surge damping d11, kg/s (>= 0).
    pub d11: f32,
    /// Quadratic surge damping d1u = -X_u|u|, kg/m (> 0).
    pub d1u: f32,
    /// Linear roll damping d44, N m s/rad (> 0).
    pub d44: f32,
    /// Body (hull) lift in sway/heave per unit surge speed, kg/m: d22_body = d33_body = this * u.
    pub body_lift_per_u: f32,
    /// Body lift moment per unit surge speed, kg: D(6,2) = -this * u, D(5,3) = +this * u.
    pub body_lift_moment_per_u: f32,
    /// Cross-flow quadratic sway damping Y_v|v|, kg/m (<= 0).
    pub y_vv: f32,
    /// Cross-flow quadratic heave damping Z_w|w|, kg/m (<= 0).
    pub z_ww: f32,
    /// Quadratic roll damping K_p|p|, kg m^2 (<= 0).
    pub k_pp: f32,
    /// Quadratic pitch damping M_q|q|, kg m^2 (<= 0).
    pub m_qq: f32,
    /// Quadratic yaw damping N_r|r|, kg m^2 (<= 0).
    pub n_rr: f32,
}

/// Control-surface and propeller data.
#[derive(Deserialize, JsonSchema)]
#[serde(remote = "ActuationParams", deny_unknown_fields)]
#[schemars(rename = "ActuationParams")]
pub struct ActuationDef {
    /// Fin lift coefficient L per unit u^2, kg/(m rad) (> 0): one rudder pair's lift slope.
    pub fin_lift_per_u2: f32,
    /// Fin position along x, m (< 0: aft of the centre of buoyancy).
    pub x_fin_m: f32,
    /// Modelling knob on every fin-lift term (D fin parts and B), dimensionless (> 0).
    pub fin_scale: f32,
    /// Propeller thrust coefficient K_n in T = K_n n|n|, N/RPM^2 (> 0).
    pub thrust_per_rpm2: f32,
    /// Propeller speed first-order time constant, s (> 0).
    pub propeller_time_constant_s: f32,
    /// Propeller speed limit, RPM (> 0); the paper's 230.
    pub rpm_max: f32,
    /// Rudder deflection limit, rad (> 0); the paper's 20 deg.
    pub rudder_max_rad: f32,
    /// Rudder slew-rate limit, rad/s (> 0); the paper's 10 deg/s.
    pub rudder_rate_max_radps: f32,
}

/// The form in which the firmware builds its control model: `"realistic"` (the default when
/// the field is absent) or `"paper_form"`, the same words as the simulator's plant forms.
#[derive(Deserialize, Serialize, JsonSchema)]
#[serde(remote = "ControlModelForm", rename_all = "snake_case")]
#[schemars(rename = "ControlModelForm")]
pub enum ControlModelFormDef {
    /// Speed-scheduled: hull lift ~ `u`, fin force ~ `u|u|`, linear part evaluated at the
    /// scheduling speed, gains tabulated over speed with the low-speed pole scaling.
    Realistic,
    /// The paper's form, eq. (36): D and B_tau frozen at `reference_speed_mps` (U0), one gain
    /// set (every schedule node equal, no pole scaling).
    PaperForm,
}

/// Everything physical about one vehicle.
#[derive(Deserialize, JsonSchema)]
#[serde(remote = "VehicleParams", deny_unknown_fields)]
#[schemars(rename = "VehicleParams")]
pub struct VehicleDef {
    /// Reference speed at which the paper-form (constant-coefficient) model is frozen, m/s
    /// (> 0).
    pub reference_speed_mps: f32,
    /// Form of the firmware's control model: `realistic` (speed-scheduled, the default) or
    /// `paper_form` (constant coefficients at `reference_speed_mps`, one gain set).
    #[serde(default, with = "ControlModelFormDef")]
    pub control_model: ControlModelForm,
    /// Mass, inertia and restoring data.
    #[serde(with = "MassDef")]
    pub mass: MassParams,
    /// Damping data.
    #[serde(with = "DampingDef")]
    pub damping: DampingParams,
    /// Fins and propeller.
    #[serde(with = "ActuationDef")]
    pub actuation: ActuationParams,
}

/// Controller tuning: the human settings that gain synthesis turns into coefficients.
#[derive(Deserialize, JsonSchema)]
#[serde(remote = "ControllerTuning", deny_unknown_fields)]
#[schemars(rename = "ControllerTuning")]
pub struct TuningDef {
    /// Closed-loop poles of the surge/heave/pitch subsystem (int u, u, w, q), 1/s, real, < 0,
    /// distinct.
    pub surge_pitch_poles: [f32; 4],
    /// Closed-loop poles of the sway/yaw subsystem (v, r), 1/s, real, < 0, distinct.
    pub yaw_poles: [f32; 2],
    /// Sliding-surface gain k_sigma1 of eq. (33), 1/s (> 0).
    pub k_sigma_pitch: f32,
    /// Sliding-surface gain k_sigma2 of the yaw controller, 1/s (> 0).
    pub k_sigma_yaw: f32,
    /// Natural frequency of the pitch/yaw reference filters, rad/s (> 0).
    pub reference_bandwidth_radps: f32,
    /// Natural frequency of the surge-speed reference filter, rad/s (> 0).
    pub speed_bandwidth_radps: f32,
    /// Magnitude limit of the pitch reference theta_d, radians (0, 1.2].
    pub pitch_reference_limit_rad: f32,
    /// Integral-LOS gain (1/s); 0 disables integral LOS.
    pub integral_los_gain: f32,
}

/// Reads a scenario's optional `[tuning]` through [`TuningDef`], so an unknown key there is
/// refused as everywhere else in a scenario (`ControllerTuning` itself accepts them).
pub fn optional_tuning<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<Option<ControllerTuning>, D::Error> {
    #[derive(Deserialize)]
    struct Checked(#[serde(with = "TuningDef")] ControllerTuning);
    Ok(Option::<Checked>::deserialize(d)?.map(|c| c.0))
}
