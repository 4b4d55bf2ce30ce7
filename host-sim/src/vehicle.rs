//! Vehicle files: TOML to [`VehicleParams`], validated, plus the plant's model form and a
//! model-mismatch helper.
//!
//! A vehicle file is the serde form of `firmware::model::VehicleParams` (one source of truth
//! for the firmware's control model and the simulator's truth model), e.g.
//! `vehicles/hugin-1000.toml`. Loading checks, in order: TOML syntax and field names
//! (`toml` names the bad key and line), `VehicleParams::validate()` (finite, in range, M
//! positive definite), and the simulator's physical-consistency checks below. Every error
//! names the file, the field and its value.
//!
//! # Simulator checks (beyond `validate()`)
//! - `mass.weight_n / mass.mass_kg` is a plausible gravity, 9.7..=9.9 m/s^2 (W = m g).
//! - `mass.m15 = mass.mass_kg * mass.z_g_m` within 2 % (the M_RB coupling of Fossen (2011),
//!   eq. (3.44), with r_g = (0, 0, z_g), must agree with the restoring moment's BG).
//! - `mass.m11`, `mass.m22`, `mass.m33 >= mass.mass_kg` (translational added mass is
//!   non-negative: m_ii = m - X_udot etc., X_udot <= 0).
//! - `|mass.buoyancy_n - mass.weight_n| <= 0.1 W` (a survey AUV is trimmed near neutral; a
//!   larger difference is almost always a typo).
#![warn(missing_docs)]

use std::fmt;
use std::path::{Path, PathBuf};

use firmware::model::{ParamError, VehicleParams};
use serde::{Deserialize, Serialize};

/// The shipped HUGIN 1000 approximation, embedded so tests and benchmarks need no path.
///
/// It is an APPROXIMATION (scaled REMUS 100 coefficients), see the file's header and
/// docs/vehicle-model.md.
pub const HUGIN_1000_TOML: &str = include_str!("../../vehicles/hugin-1000.toml");

/// Directory holding the shipped vehicle files (`vehicles/` at the repository root).
pub fn vehicles_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles")
}

/// Parses and checks the embedded HUGIN 1000 approximation ([`HUGIN_1000_TOML`]).
pub fn hugin_1000() -> Result<VehicleParams, VehicleError> {
    parse_vehicle(
        HUGIN_1000_TOML,
        Path::new("vehicles/hugin-1000.toml (embedded)"),
    )
}

/// How the truth plant evaluates hull lift and fin forces.
///
/// Scenario TOML spelling: `"realistic"` or `"paper_form"`.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum PlantForm {
    /// Speed-dependent (physically right): hull lift ~ |u_r|, fin force = fin angle of attack
    /// times u_r|u_r| (params.rs module doc). Fins have no authority at rest.
    #[default]
    Realistic,
    /// The paper's constant-coefficient form, eq. (36) of Børhaug & Pettersen (2005): the
    /// linear lift damping and B_tau are frozen at `reference_speed_mps` (U0); surge damping
    /// keeps its d11 + d1u|u| form and the quadratic cross-flow terms stay.
    PaperForm,
}

/// A vehicle file could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VehicleError {
    /// The file could not be read.
    #[error("cannot read vehicle file {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax error, unknown or missing field, or a value of the wrong type.
    #[error("vehicle file {}: {source}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (names the key and line).
        source: Box<toml::de::Error>,
    },
    /// `VehicleParams::validate()` rejected a field.
    #[error("vehicle file {}: {error}{}", path.display(), FieldValue(*value))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The firmware's validation error (names the field).
        error: ParamError,
        /// The offending value, when the error names a single field.
        value: Option<f32>,
    },
    /// A simulator physical-consistency check failed (module doc, "Simulator checks").
    #[error("vehicle file {}: `{field}` = {value} is inconsistent: {reason}", path.display())]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// Dotted field name, e.g. `mass.m15`.
        field: &'static str,
        /// Its value (as stored, f32).
        value: f32,
        /// What it should satisfy.
        reason: String,
    },
    /// A [`Mismatch`] factor is not finite and positive.
    #[error("mismatch factor `{name}` = {value} must be finite and > 0")]
    BadMismatch {
        /// Factor name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
}

/// Formats `Some(v)` as ` (value v)`.
struct FieldValue(Option<f32>);

impl fmt::Display for FieldValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(v) => write!(f, " (value {v})"),
            None => Ok(()),
        }
    }
}

/// Reads, parses and checks a vehicle file.
pub fn load_vehicle(path: impl AsRef<Path>) -> Result<VehicleParams, VehicleError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| VehicleError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_vehicle(&text, path)
}

/// Parses and checks vehicle TOML text; `origin` names the file in error messages.
pub fn parse_vehicle(text: &str, origin: &Path) -> Result<VehicleParams, VehicleError> {
    let params: VehicleParams = toml::from_str(text).map_err(|e| VehicleError::Parse {
        path: origin.to_path_buf(),
        source: Box::new(e),
    })?;
    check_vehicle(&params, origin)?;
    Ok(params)
}

/// Runs `VehicleParams::validate()` and the simulator checks (module doc) on `params`.
pub fn check_vehicle(params: &VehicleParams, origin: &Path) -> Result<(), VehicleError> {
    params.validate().map_err(|error| VehicleError::Invalid {
        path: origin.to_path_buf(),
        error,
        value: match error {
            ParamError::NonFinite(name) | ParamError::OutOfRange(name) => field_value(params, name),
            _ => None,
        },
    })?;
    let m = &params.mass;
    let inconsistent = |field: &'static str, value: f32, reason: String| {
        Err(VehicleError::Inconsistent {
            path: origin.to_path_buf(),
            field,
            value,
            reason,
        })
    };
    let mass = f64::from(m.mass_kg);
    let g_implied = f64::from(m.weight_n) / mass;
    if !(9.7..=9.9).contains(&g_implied) {
        return inconsistent(
            "mass.weight_n",
            m.weight_n,
            format!("W / mass_kg = {g_implied:.4} m/s^2, expected 9.7..=9.9 (W = m g)"),
        );
    }
    let m15_rb = mass * f64::from(m.z_g_m);
    let m15 = f64::from(m.m15);
    if (m15 - m15_rb).abs() > 0.02 * m15.abs().max(m15_rb.abs()) + 1e-6 {
        return inconsistent(
            "mass.m15",
            m.m15,
            format!("expected mass_kg * z_g_m = {m15_rb:.4} kg m within 2 % (Fossen eq. (3.44))"),
        );
    }
    for (field, v) in [
        ("mass.m11", m.m11),
        ("mass.m22", m.m22),
        ("mass.m33", m.m33),
    ] {
        if f64::from(v) < mass {
            return inconsistent(
                field,
                v,
                format!("must be >= mass_kg = {mass} (added mass is non-negative)"),
            );
        }
    }
    let w = f64::from(m.weight_n);
    if (f64::from(m.buoyancy_n) - w).abs() > 0.1 * w {
        return inconsistent(
            "mass.buoyancy_n",
            m.buoyancy_n,
            format!("differs from weight_n = {w} by more than 10 %"),
        );
    }
    Ok(())
}

/// Looks up a dotted field name (as `ParamError` names it) in the serialised parameters, so
/// the error can print the value without a hand-written field list.
fn field_value(params: &VehicleParams, dotted: &str) -> Option<f32> {
    let root = toml::Value::try_from(params).ok()?;
    let v = dotted.split('.').try_fold(&root, |v, key| v.get(key))?;
    v.as_float().map(|x| x as f32)
}

/// Model-mismatch factors: a "truth" vehicle that differs from the one the controller was
/// designed for. Factors multiply; 1.0 leaves the parameter unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Mismatch {
    /// Multiplies every damping coefficient: d11, d1u, d44, hull lift and its moment, and the
    /// quadratic cross-flow and rotational terms (> 0, default 1).
    pub damping: f64,
    /// Multiplies `actuation.fin_scale`, i.e. every fin-lift term in damping and control
    /// (> 0, default 1).
    pub fin: f64,
}

impl Default for Mismatch {
    fn default() -> Self {
        Self {
            damping: 1.0,
            fin: 1.0,
        }
    }
}

impl Mismatch {
    /// Returns `params` with the factors applied, checked like a loaded file (`origin` names
    /// the base vehicle in errors).
    pub fn apply(
        &self,
        params: &VehicleParams,
        origin: &Path,
    ) -> Result<VehicleParams, VehicleError> {
        for (name, value) in [("damping", self.damping), ("fin", self.fin)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(VehicleError::BadMismatch { name, value });
            }
        }
        let (kd, kf) = (self.damping as f32, self.fin as f32);
        let mut p = *params;
        let d = &mut p.damping;
        for c in [
            &mut d.d11,
            &mut d.d1u,
            &mut d.d44,
            &mut d.body_lift_per_u,
            &mut d.body_lift_moment_per_u,
            &mut d.y_vv,
            &mut d.z_ww,
            &mut d.k_pp,
            &mut d.m_qq,
            &mut d.n_rr,
        ] {
            *c *= kd;
        }
        p.actuation.fin_scale *= kf;
        check_vehicle(&p, origin)?;
        Ok(p)
    }
}
