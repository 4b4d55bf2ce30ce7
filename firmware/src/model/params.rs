//! Physical vehicle parameters: the one source of truth for the firmware's control model and
//! the simulator's 6-DOF truth model.
//!
//! Structure follows Børhaug & Pettersen (CDC 2005), section VI, eq. (36):
//! `M nu_dot + C(nu) nu + D(nu) nu + g(eta) = B_tau tau`, `tau = (T, delta_D, delta_S)`.
//! Body frame x forward, y starboard, z down, origin at the centre of buoyancy.
//!
//! Speed dependence (the physics the paper's constant-coefficient form leaves out): body lift
//! scales with `u`, fin lift with the fin's angle of attack times `u^2`, i.e.
//! `Y_fin = L u|u| delta_S - L |u| (v + x_fin r)` for the steering rudder and
//! `Z_fin = -L u|u| delta_D - L |u| (w - x_fin q)` for the dive rudder, with moments
//! `N = x_fin Y_fin`, `M = -x_fin Z_fin`. `L = fin_lift_per_u2 * fin_scale`.

use serde::{Deserialize, Serialize};

/// Rigid-body and added-mass data (the entries of the paper's M, section VI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassParams {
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingParams {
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuationParams {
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

/// The form in which the firmware builds its control model (`crate::model::ControlModel`).
///
/// Vehicle TOML spelling: `control_model = "realistic"` (the default when the field is absent)
/// or `control_model = "paper_form"`, the same words as the simulator's plant forms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlModelForm {
    /// Speed-scheduled: hull lift ~ `u`, fin force ~ `u|u|` (module doc), linear part evaluated
    /// at the scheduling speed, gains tabulated over speed with the low-speed pole scaling.
    #[default]
    Realistic,
    /// The paper's form, eq. (36): D and B_tau frozen at `reference_speed_mps` (U0), one gain
    /// set (every schedule node equal, no pole scaling).
    PaperForm,
}

/// Everything physical about one vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Reference speed at which the paper-form (constant-coefficient) model is frozen, m/s.
    pub reference_speed_mps: f32,
    /// Form of the firmware's control model; default `realistic` ([`ControlModelForm`]).
    #[serde(default)]
    pub control_model: ControlModelForm,
    /// Mass, inertia and restoring data.
    pub mass: MassParams,
    /// Damping data.
    pub damping: DampingParams,
    /// Fins and propeller.
    pub actuation: ActuationParams,
}

/// A vehicle parameter that failed validation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParamError {
    /// The named field is NaN or infinite.
    NonFinite(&'static str),
    /// The named field is outside its documented range.
    OutOfRange(&'static str),
    /// The mass matrix is not positive definite.
    MassNotPositiveDefinite,
}

impl core::fmt::Display for ParamError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NonFinite(n) => write!(f, "vehicle parameter `{n}` is not finite"),
            Self::OutOfRange(n) => write!(f, "vehicle parameter `{n}` is out of range"),
            Self::MassNotPositiveDefinite => write!(f, "mass matrix is not positive definite"),
        }
    }
}

fn check(name: &'static str, v: f32, ok: bool) -> Result<(), ParamError> {
    if !v.is_finite() {
        Err(ParamError::NonFinite(name))
    } else if !ok {
        Err(ParamError::OutOfRange(name))
    } else {
        Ok(())
    }
}

impl VehicleParams {
    /// Effective fin lift slope `L = fin_lift_per_u2 * fin_scale`, kg/(m rad).
    pub fn fin_lift(&self) -> f32 {
        self.actuation.fin_lift_per_u2 * self.actuation.fin_scale
    }

    /// The 6x6 mass matrix of section VI (row-major), including added mass.
    pub fn mass_matrix(&self) -> [[f32; 6]; 6] {
        let m = &self.mass;
        [
            [m.m11, 0.0, 0.0, 0.0, m.m15, 0.0],
            [0.0, m.m22, 0.0, -m.m15, 0.0, m.m26],
            [0.0, 0.0, m.m33, 0.0, m.m35, 0.0],
            [0.0, -m.m15, 0.0, m.m44, 0.0, 0.0],
            [m.m15, 0.0, m.m35, 0.0, m.m55, 0.0],
            [0.0, m.m26, 0.0, 0.0, 0.0, m.m66],
        ]
    }

    /// Checks every field against its documented range and M for positive definiteness.
    pub fn validate(&self) -> Result<(), ParamError> {
        let m = &self.mass;
        let d = &self.damping;
        let a = &self.actuation;
        check(
            "reference_speed_mps",
            self.reference_speed_mps,
            self.reference_speed_mps > 0.0,
        )?;
        for (n, v) in [
            ("mass.m11", m.m11),
            ("mass.m22", m.m22),
            ("mass.m33", m.m33),
            ("mass.m44", m.m44),
            ("mass.m55", m.m55),
            ("mass.m66", m.m66),
            ("mass.mass_kg", m.mass_kg),
            ("mass.weight_n", m.weight_n),
            ("mass.buoyancy_n", m.buoyancy_n),
            ("damping.d1u", d.d1u),
            ("damping.d44", d.d44),
            ("actuation.fin_lift_per_u2", a.fin_lift_per_u2),
            ("actuation.fin_scale", a.fin_scale),
            ("actuation.thrust_per_rpm2", a.thrust_per_rpm2),
            (
                "actuation.propeller_time_constant_s",
                a.propeller_time_constant_s,
            ),
            ("actuation.rpm_max", a.rpm_max),
            ("actuation.rudder_max_rad", a.rudder_max_rad),
            ("actuation.rudder_rate_max_radps", a.rudder_rate_max_radps),
        ] {
            check(n, v, v > 0.0)?;
        }
        for (n, v) in [
            ("mass.m15", m.m15),
            ("mass.m26", m.m26),
            ("mass.m35", m.m35),
        ] {
            check(n, v, true)?;
        }
        check("mass.z_g_m", m.z_g_m, m.z_g_m >= 0.0)?;
        check("damping.d11", d.d11, d.d11 >= 0.0)?;
        check(
            "damping.body_lift_per_u",
            d.body_lift_per_u,
            d.body_lift_per_u >= 0.0,
        )?;
        check(
            "damping.body_lift_moment_per_u",
            d.body_lift_moment_per_u,
            true,
        )?;
        for (n, v) in [
            ("damping.y_vv", d.y_vv),
            ("damping.z_ww", d.z_ww),
            ("damping.k_pp", d.k_pp),
            ("damping.m_qq", d.m_qq),
            ("damping.n_rr", d.n_rr),
        ] {
            check(n, v, v <= 0.0)?;
        }
        check("actuation.x_fin_m", a.x_fin_m, a.x_fin_m < 0.0)?;
        check(
            "actuation.rudder_max_rad",
            a.rudder_max_rad,
            a.rudder_max_rad < core::f32::consts::FRAC_PI_2,
        )?;
        if !positive_definite_6(&self.mass_matrix()) {
            return Err(ParamError::MassNotPositiveDefinite);
        }
        Ok(())
    }
}

/// Cholesky test for positive definiteness (the matrix is symmetric by construction), in f32
/// like the parameters (no f64 arithmetic in the firmware image).
fn positive_definite_6(m: &[[f32; 6]; 6]) -> bool {
    let mat = nalgebra::Matrix6::<f32>::from_fn(|i, j| {
        m.get(i).and_then(|row| row.get(j)).map_or(f32::NAN, |v| *v)
    });
    mat.iter().all(|v| v.is_finite()) && nalgebra::Cholesky::new(mat).is_some()
}
