//! 6-DOF kinetics of the truth plant, in Fossen's (2011) matrix-vector form (chapter 7):
//!
//! `M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau`, `nu_r = nu - (R^T v_c, 0)`,
//!
//! the structure of Børhaug & Pettersen (2005) eq. (36) with the paper's M (section VI), C
//! built from M (Fossen (2011) Theorem 3.2, eq. (3.46), applied to M = M_RB + M_A, so the
//! added-mass Munk moments are included and C is skew-symmetric), the damping and fin model
//! of `firmware::model::params` and restoring forces for CG below CB.
//!
//! # Design
//! - Ocean current: for an irrotational, constant current the rigid-body terms in absolute
//!   velocity equal the same terms in relative velocity,
//!   `M_RB nu_dot + C_RB(nu) nu = M_RB nu_r_dot + C_RB(nu_r) nu_r` (Fossen (2011) section
//!   8.3; Fossen, "How to incorporate wind, waves and ocean currents in the marine craft
//!   equations of motion", IFAC MCMC 2012). So the model with hydrodynamic terms in nu_r
//!   and rigid-body terms in nu can be written wholly in `nu_r`, while the state keeps the
//!   ground-relative `nu`: `nu_dot = nu_r_dot + nu_c_dot` with `nu_c = (R^T v_c, 0)`,
//!   `nu_c_dot = (R^T v_c_dot - omega x R^T v_c, 0)`.
//!   For a slowly varying uniform current (Froude-Krylov force at the CB plus added mass
//!   on the relative acceleration) this neglects `(W - B)/g R^T v_c_dot` and
//!   `m r_g x R^T v_c_dot`: zero for a constant current; for the neutral HUGIN
//!   (z_g = 6.6 cm) 0.08 N m at a 1e-3 m/s^2 current change, the BG restoring moment of
//!   1e-4 rad of pitch.
//! - M is used whole: the vehicle file gives M = M_RB + M_A, not the split, and C(nu_r) nu_r
//!   from the whole M equals C_RB(nu_r) nu_r + C_A(nu_r) nu_r because Theorem 3.2 is linear
//!   in M.
//! - Everything is fixed-size (nalgebra `Matrix6`/`Vector6`), no allocation: the derivative
//!   is evaluated four times per RK4 sub-step.
//! - All functions return the terms with the sign they have on the left-hand side of the
//!   model (Fossen's convention), except [`control_force`] (tau, right-hand side) and
//!   [`generalized_force`] (the whole right-hand side after moving terms across).
#![warn(missing_docs)]

use firmware::model::VehicleParams;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::kinematics::{eta_dot, skew, EulerTrig};
use super::{State, StateDot};
use crate::actuators::{thrust_n, ActuatorPosition};
use crate::environment::CurrentSample;
use crate::vehicle::PlantForm;

/// The truth model's coefficients in f64, built from [`VehicleParams`] and a [`PlantForm`].
///
/// Fields are public so tests can build reduced models (e.g. no damping) from real data;
/// if you change `mass`, rebuild `mass_inv` with [`Model::set_mass`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// Hull-lift and fin-force form.
    pub form: PlantForm,
    /// 6x6 mass matrix M = M_RB + M_A (section VI), symmetric positive definite.
    pub mass: Matrix6<f64>,
    /// Its inverse.
    pub mass_inv: Matrix6<f64>,
    /// Linear surge damping d11, kg/s.
    pub d11: f64,
    /// Quadratic surge damping d1u, kg/m.
    pub d1u: f64,
    /// Linear roll damping d44, N m s/rad.
    pub d44: f64,
    /// Hull lift per unit surge speed (sway and heave), kg/m.
    pub body_lift_per_u: f64,
    /// Hull lift moment per unit surge speed, kg.
    pub body_lift_moment_per_u: f64,
    /// Y_v|v|, kg/m (<= 0).
    pub y_vv: f64,
    /// Z_w|w|, kg/m (<= 0).
    pub z_ww: f64,
    /// K_p|p|, kg m^2 (<= 0).
    pub k_pp: f64,
    /// M_q|q|, kg m^2 (<= 0).
    pub m_qq: f64,
    /// N_r|r|, kg m^2 (<= 0).
    pub n_rr: f64,
    /// Effective fin lift slope L = fin_lift_per_u2 * fin_scale, kg/(m rad).
    pub fin_lift: f64,
    /// Fin position along body x, m (< 0).
    pub x_fin_m: f64,
    /// Propeller thrust coefficient K_n, N/RPM^2.
    pub thrust_per_rpm2: f64,
    /// Weight W, N.
    pub weight_n: f64,
    /// Buoyancy B, N.
    pub buoyancy_n: f64,
    /// CG below CB, m.
    pub z_g_m: f64,
    /// Paper-form freeze speed U0, m/s.
    pub reference_speed_mps: f64,
}

/// The mass matrix is not invertible (only possible for unvalidated parameters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("mass matrix is not symmetric positive definite (Cholesky failed)")]
pub struct SingularMass;

impl Model {
    /// Builds the model. `params` should have passed `vehicle::check_vehicle`; only M's
    /// invertibility is re-checked here.
    pub fn new(params: &VehicleParams, form: PlantForm) -> Result<Self, SingularMass> {
        let c = f64::from;
        let d = &params.damping;
        let a = &params.actuation;
        let m = &params.mass;
        let rows = params.mass_matrix();
        let mass = Matrix6::from_fn(|i, j| c(rows[i][j]));
        let mut model = Self {
            form,
            mass,
            mass_inv: Matrix6::identity(),
            d11: c(d.d11),
            d1u: c(d.d1u),
            d44: c(d.d44),
            body_lift_per_u: c(d.body_lift_per_u),
            body_lift_moment_per_u: c(d.body_lift_moment_per_u),
            y_vv: c(d.y_vv),
            z_ww: c(d.z_ww),
            k_pp: c(d.k_pp),
            m_qq: c(d.m_qq),
            n_rr: c(d.n_rr),
            // L = fin_lift_per_u2 * fin_scale, in f64 (params.rs module doc).
            fin_lift: c(a.fin_lift_per_u2) * c(a.fin_scale),
            x_fin_m: c(a.x_fin_m),
            thrust_per_rpm2: c(a.thrust_per_rpm2),
            weight_n: c(m.weight_n),
            buoyancy_n: c(m.buoyancy_n),
            z_g_m: c(m.z_g_m),
            reference_speed_mps: c(params.reference_speed_mps),
        };
        model.set_mass(mass)?;
        Ok(model)
    }

    /// Replaces M (symmetrised, as Fossen's `m2c` does) and recomputes its inverse.
    pub fn set_mass(&mut self, mass: Matrix6<f64>) -> Result<(), SingularMass> {
        let sym = (mass + mass.transpose()) * 0.5;
        let chol = nalgebra::Cholesky::new(sym).ok_or(SingularMass)?;
        self.mass = sym;
        self.mass_inv = chol.inverse();
        Ok(())
    }

    /// The speeds the lift terms use for water-relative surge `u_r`:
    /// `(s, s_signed, s_fin)` = `(|u_r|, u_r, u_r|u_r|)` (realistic) or `(U0, U0, U0^2)`
    /// (paper form, eq. (36) coefficients frozen at U0).
    pub fn lift_speeds(&self, u_r: f64) -> (f64, f64, f64) {
        match self.form {
            PlantForm::Realistic => (u_r.abs(), u_r, u_r * u_r.abs()),
            PlantForm::PaperForm => {
                let u0 = self.reference_speed_mps;
                (u0, u0, u0 * u0)
            }
        }
    }
}

/// Fossen's Coriolis-centripetal matrix from a mass matrix, Fossen (2011) Theorem 3.2,
/// eq. (3.46): `C(nu) = [[0, -S(M11 nu1 + M12 nu2)], [-S(M11 nu1 + M12 nu2),
/// -S(M21 nu1 + M22 nu2)]]`. Skew-symmetric for every `nu` when M is symmetric.
pub fn coriolis_matrix(mass: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let mnu = mass * nu;
    let sa = skew(&mnu.fixed_rows::<3>(0).into_owned());
    let sb = skew(&mnu.fixed_rows::<3>(3).into_owned());
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sa));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-sa));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-sb));
    c
}

/// `C(nu) nu` without forming C (same equation as [`coriolis_matrix`]): with
/// `(a, b) = M nu`, `C(nu) nu = (nu2 x a, nu1 x a + nu2 x b)`.
pub fn coriolis_force(mass: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    let mnu = mass * nu;
    let a: Vector3<f64> = mnu.fixed_rows::<3>(0).into_owned();
    let b: Vector3<f64> = mnu.fixed_rows::<3>(3).into_owned();
    let nu1: Vector3<f64> = nu.fixed_rows::<3>(0).into_owned();
    let nu2: Vector3<f64> = nu.fixed_rows::<3>(3).into_owned();
    let top = nu2.cross(&a);
    let bottom = nu1.cross(&a) + nu2.cross(&b);
    Vector6::new(top[0], top[1], top[2], bottom[0], bottom[1], bottom[2])
}

/// Damping `D(nu_r) nu_r` (left-hand side sign: the hydrodynamic force is its negative).
///
/// Per row (params.rs module doc; Børhaug & Pettersen (2005) section VI D(nu); Fossen (2011)
/// section 6.4 for the quadratic terms), with `(s, s_signed, _) = model.lift_speeds(u_r)`,
/// L the fin lift slope and x_f the fin position:
/// - surge `(d11 + d1u |u_r|) u_r`;
/// - sway `k_b s v_r - Y_v|v| |v_r| v_r + L s (v_r + x_f r)`;
/// - heave `k_b s w_r - Z_w|w| |w_r| w_r + L s (w_r - x_f q)`;
/// - roll `d44 p - K_p|p| |p| p`;
/// - pitch `k_m s_signed w_r - x_f L s (w_r - x_f q) - M_q|q| |q| q`;
/// - yaw `-k_m s_signed v_r + x_f L s (v_r + x_f r) - N_r|r| |r| r`.
///
/// k_b = `body_lift_per_u`, k_m = `body_lift_moment_per_u` (D(6,2) = -k_m u, D(5,3) = +k_m u
/// in the params doc). The diagonal lift uses |u_r| so it stays dissipative in reverse; the
/// hull-lift moment keeps the sign of u_r (a fore-aft mirrored flow mirrors the moment).
pub fn damping_force(model: &Model, nu_r: &Vector6<f64>) -> Vector6<f64> {
    let (u, v, w, p, q, r) = (nu_r[0], nu_r[1], nu_r[2], nu_r[3], nu_r[4], nu_r[5]);
    let (s, s_signed, _) = model.lift_speeds(u);
    let l = model.fin_lift;
    let xf = model.x_fin_m;
    // Fin lift from the fin's local flow angle (v + x_f r)/u resp. (w - x_f q)/u (params doc),
    // as the force the fin exerts: Y_fin,d = -L s (v + x_f r), Z_fin,d = -L s (w - x_f q).
    let y_fin = -l * s * (v + xf * r);
    let z_fin = -l * s * (w - xf * q);
    let y = -model.body_lift_per_u * s * v + model.y_vv * v.abs() * v + y_fin;
    let z = -model.body_lift_per_u * s * w + model.z_ww * w.abs() * w + z_fin;
    let n = model.body_lift_moment_per_u * s_signed * v + xf * y_fin + model.n_rr * r.abs() * r;
    let m = -model.body_lift_moment_per_u * s_signed * w - xf * z_fin + model.m_qq * q.abs() * q;
    let x = -(model.d11 + model.d1u * u.abs()) * u;
    let k = -model.d44 * p + model.k_pp * p.abs() * p;
    // Forces computed above; D(nu_r) nu_r is their negative.
    -Vector6::new(x, y, z, k, m, n)
}

/// Control forces tau (right-hand side): thrust along x, and the fin forces from the rudder
/// angles, params.rs module doc / Børhaug & Pettersen (2005) B_tau (corrected, docs/deviations.md,
/// item 2): `Y = L s_fin delta_S`, `N = x_f Y`, `Z = -L s_fin delta_D`, `M = -x_f Z`, with
/// `s_fin = u_r|u_r|` (realistic) or `U0^2` (paper form).
pub fn control_force(model: &Model, nu_r: &Vector6<f64>, act: &ActuatorPosition) -> Vector6<f64> {
    let (_, _, s_fin) = model.lift_speeds(nu_r[0]);
    let l = model.fin_lift;
    let xf = model.x_fin_m;
    let y = l * s_fin * act.steering_rudder_rad;
    let z = -l * s_fin * act.dive_rudder_rad;
    let t = thrust_n(model.thrust_per_rpm2, act.rpm);
    Vector6::new(t, y, z, 0.0, -xf * z, xf * y)
}

/// Restoring forces g(eta) for a submerged body with CB at the origin and CG at (0, 0, z_g),
/// Fossen (2011) eq. (4.6): `g = ((W-B) sth, -(W-B) cth sphi, -(W-B) cth cphi,
/// z_g W cth sphi, z_g W sth, 0)` (left-hand side sign).
pub fn restoring_force(model: &Model, trig: &EulerTrig) -> Vector6<f64> {
    let wb = model.weight_n - model.buoyancy_n;
    let zw = model.z_g_m * model.weight_n;
    Vector6::new(
        wb * trig.sth,
        -wb * trig.cth * trig.sphi,
        -wb * trig.cth * trig.cphi,
        zw * trig.cth * trig.sphi,
        zw * trig.sth,
        0.0,
    )
}

/// Right-hand side `tau - C(nu_r) nu_r - D(nu_r) nu_r - g(eta)` of eq. (36) in relative
/// velocity, so that `M nu_r_dot = generalized_force(..)`.
pub fn generalized_force(
    model: &Model,
    trig: &EulerTrig,
    nu_r: &Vector6<f64>,
    act: &ActuatorPosition,
) -> Vector6<f64> {
    control_force(model, nu_r, act)
        - coriolis_force(&model.mass, nu_r)
        - damping_force(model, nu_r)
        - restoring_force(model, trig)
}

/// Water-relative velocity `nu_r = nu - (R^T v_c, 0)` (Fossen (2011) section 8.3).
pub fn relative_velocity(
    rotation: &Matrix3<f64>,
    nu: &Vector6<f64>,
    current_ned: &Vector3<f64>,
) -> Vector6<f64> {
    let vc_b = rotation.transpose() * current_ned;
    Vector6::new(
        nu[0] - vc_b[0],
        nu[1] - vc_b[1],
        nu[2] - vc_b[2],
        nu[3],
        nu[4],
        nu[5],
    )
}

/// The state derivative: `eta_dot = J(eta) nu` (Fossen (2011) eq. (2.40)) and
/// `nu_dot = M^-1 (tau - C(nu_r) nu_r - D(nu_r) nu_r - g(eta)) + nu_c_dot` (module doc).
/// Pure and allocation-free.
pub fn derivative(
    model: &Model,
    state: &State,
    act: &ActuatorPosition,
    current: &CurrentSample,
) -> StateDot {
    let trig = EulerTrig::from_eta(&state.eta);
    let rot = trig.rotation();
    let nu = &state.nu;
    let nu_r = relative_velocity(&rot, nu, &current.velocity_ned_mps);
    let vc_b: Vector3<f64> = (nu - nu_r).fixed_rows::<3>(0).into_owned();
    let nu_r_dot = model.mass_inv * generalized_force(model, &trig, &nu_r, act);
    // d/dt (R^T v_c) = R^T v_c_dot - omega x (R^T v_c), from R_dot = R S(omega)
    // (Fossen (2011) section 2.2.1).
    let omega = Vector3::new(nu[3], nu[4], nu[5]);
    let vc_dot = rot.transpose() * current.acceleration_ned_mps2 - omega.cross(&vc_b);
    StateDot {
        eta: eta_dot(&trig, nu),
        nu: nu_r_dot + Vector6::new(vc_dot[0], vc_dot[1], vc_dot[2], 0.0, 0.0, 0.0),
    }
}
