//! The 5-DOF control model of eqs. (1b) and (25), roll neglected, `nu = (u, v, w, q, r)`.
//!
//! `nu_dot = A(u_s) nu + B(u_s) tau + f(nu, theta)` with `A = -M^-1 D(u_s)`,
//! `B = M^-1 B_tau(u_s)` and `f = M^-1 (-C(nu) nu - D_n(nu) nu - g(theta))` (DESIGN.md 3: the
//! paper drops the sign of A). Deviation from the paper, and why: the paper freezes D and
//! B_tau at one speed; physically hull lift scales with `u` and fin force with `u|u|`
//! (params.rs), so here the linear part is evaluated at a scheduling speed `u_s` and the
//! difference to the true speed goes into `f`. With `u_s = u` the model is exact up to the
//! neglected roll; with `u_s = U0` it is the paper's constant-coefficient model.

use super::VehicleParams;
use nalgebra::{convert, RealField, SMatrix, SVector};

/// 5x5 matrix over `T`.
pub type Mat5<T> = SMatrix<T, 5, 5>;
/// 5x3 matrix over `T`.
pub type Mat5x3<T> = SMatrix<T, 5, 3>;
/// 5-vector over `T`.
pub type Vec5<T> = SVector<T, 5>;

/// Index of u in `nu`.
pub const U: usize = 0;
/// Index of v in `nu`.
pub const V: usize = 1;
/// Index of w in `nu`.
pub const W: usize = 2;
/// Index of q in `nu`.
pub const Q: usize = 3;
/// Index of r in `nu`.
pub const R: usize = 4;

/// The control model: M and its inverse plus the speed-dependent coefficients, over `T`.
#[derive(Debug, Clone, Copy)]
pub struct ControlModel<T: RealField + Copy> {
    /// 5-DOF mass matrix (section VI M without roll row and column).
    pub m: Mat5<T>,
    /// Its inverse.
    pub m_inv: Mat5<T>,
    p: Coeffs<T>,
}

#[derive(Debug, Clone, Copy)]
struct Coeffs<T> {
    d11: T,
    d1u: T,
    body_lift: T,
    body_moment: T,
    fin: T,
    x_fin: T,
    y_vv: T,
    z_ww: T,
    m_qq: T,
    n_rr: T,
    w_minus_b: T,
    zg_w: T,
    m15: T,
    m26: T,
    m35: T,
    m11: T,
    m22: T,
    m33: T,
    m55: T,
    m66: T,
}

/// The control model could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelError {
    /// The 5-DOF mass matrix is singular.
    SingularMass,
}

impl<T: RealField + Copy> ControlModel<T> {
    /// Builds the model from validated vehicle parameters.
    pub fn new(vp: &VehicleParams) -> Result<Self, ModelError> {
        let c = |x: f32| -> T { convert(f64::from(x)) };
        let mp = &vp.mass;
        let z = T::zero();
        #[rustfmt::skip]
        let m = Mat5::<T>::from_row_slice(&[
            c(mp.m11), z, z, c(mp.m15), z,
            z, c(mp.m22), z, z, c(mp.m26),
            z, z, c(mp.m33), c(mp.m35), z,
            c(mp.m15), z, c(mp.m35), c(mp.m55), z,
            z, c(mp.m26), z, z, c(mp.m66),
        ]);
        let m_inv = m.try_inverse().ok_or(ModelError::SingularMass)?;
        let d = &vp.damping;
        let p = Coeffs {
            d11: c(d.d11),
            d1u: c(d.d1u),
            body_lift: c(d.body_lift_per_u),
            body_moment: c(d.body_lift_moment_per_u),
            fin: c(vp.fin_lift()),
            x_fin: c(vp.actuation.x_fin_m),
            y_vv: c(d.y_vv),
            z_ww: c(d.z_ww),
            m_qq: c(d.m_qq),
            n_rr: c(d.n_rr),
            w_minus_b: c(mp.weight_n - mp.buoyancy_n),
            zg_w: c(mp.z_g_m * mp.weight_n),
            m15: c(mp.m15),
            m26: c(mp.m26),
            m35: c(mp.m35),
            m11: c(mp.m11),
            m22: c(mp.m22),
            m33: c(mp.m33),
            m55: c(mp.m55),
            m66: c(mp.m66),
        };
        Ok(Self { m, m_inv, p })
    }

    /// Linear damping matrix D(u_s) (Fossen convention, force = -D nu): hull lift ~ u_s, fin
    /// lift from the fin angle of attack ~ u_s (params.rs).
    pub fn damping_linear(&self, u_s: T) -> Mat5<T> {
        let p = &self.p;
        let au = u_s.abs();
        let z = T::zero();
        let (l, x) = (p.fin, p.x_fin);
        // Rows/columns (u, v, w, q, r).
        #[rustfmt::skip]
        let d = Mat5::<T>::new(
            p.d11, z, z, z, z,
            z, (p.body_lift + l) * au, z, z, l * x * au,
            z, z, (p.body_lift + l) * au, -l * x * au, z,
            z, z, p.body_moment * u_s - l * x * au, l * x * x * au, z,
            z, -p.body_moment * u_s + l * x * au, z, z, l * x * x * au,
        );
        d
    }

    /// Actuator configuration B_tau(u_s), columns (T, delta_D, delta_S), fin force ~ u_s|u_s|
    /// (section VI with the rudder columns in their corrected places, DESIGN.md 3).
    pub fn actuation(&self, u_s: T) -> Mat5x3<T> {
        let p = &self.p;
        let uu = u_s * u_s.abs();
        let z = T::zero();
        let (l, x) = (p.fin, p.x_fin);
        // Rows (u, v, w, q, r), columns (T, delta_D, delta_S).
        #[rustfmt::skip]
        let b = Mat5x3::<T>::new(
            T::one(), z, z,
            z, z, l * uu,
            z, -l * uu, z,
            z, l * x * uu, z,
            z, z, l * x * uu,
        );
        b
    }

    /// `A(u_s) = -M^-1 D(u_s)`, eq. (25) with the sign fixed.
    pub fn a_matrix(&self, u_s: T) -> Mat5<T> {
        -(self.m_inv * self.damping_linear(u_s))
    }

    /// `B(u_s) = M^-1 B_tau(u_s)`, eq. (25).
    pub fn b_matrix(&self, u_s: T) -> Mat5x3<T> {
        self.m_inv * self.actuation(u_s)
    }

    /// The surge/heave/pitch block of eq. (26): rows and columns `(u, w, q)` of `A(u_s)` and
    /// rows `(u, w, q)`, columns `(T, delta_D)` of `B(u_s)`.
    pub fn surge_pitch_block(&self, u_s: T) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, 2>) {
        let a = self.a_matrix(u_s);
        let b = self.b_matrix(u_s);
        #[rustfmt::skip]
        let a1 = SMatrix::<T, 3, 3>::new(
            a.m11, a.m13, a.m14,
            a.m31, a.m33, a.m34,
            a.m41, a.m43, a.m44,
        );
        let b1 = SMatrix::<T, 3, 2>::new(b.m11, b.m12, b.m31, b.m32, b.m41, b.m42);
        (a1, b1)
    }

    /// The sway/yaw block of eq. (27): rows and columns `(v, r)` of `A(u_s)` and rows `(v, r)`
    /// of the `delta_S` column of `B(u_s)`.
    pub fn yaw_block(&self, u_s: T) -> (SMatrix<T, 2, 2>, SVector<T, 2>) {
        let a = self.a_matrix(u_s);
        let b = self.b_matrix(u_s);
        (
            SMatrix::<T, 2, 2>::new(a.m22, a.m25, a.m52, a.m55),
            SVector::<T, 2>::new(b.m23, b.m53),
        )
    }

    /// Splits a 5-vector over `(u, v, w, q, r)` into its `(u, w, q)` and `(v, r)` parts.
    pub fn split(x: &Vec5<T>) -> (SVector<T, 3>, SVector<T, 2>) {
        (
            SVector::<T, 3>::new(x.x, x.z, x.w),
            SVector::<T, 2>::new(x.y, x.a),
        )
    }

    /// Coriolis-centripetal force `C(nu) nu` of the 6-DOF Fossen form built from M
    /// (rigid body + added mass, so the Munk moments are included), restricted to roll rate
    /// p = 0 and the five controlled rows.
    pub fn coriolis_force(&self, nu: &Vec5<T>) -> Vec5<T> {
        let p = &self.p;
        let (u, v, w, q, r) = (nu.x, nu.y, nu.z, nu.w, nu.a);
        // 6-DOF M nu with p = 0: a1 = M11 nu1 + M12 nu2, a2 = M21 nu1 + M22 nu2.
        let a1 = [
            p.m11 * u + p.m15 * q,
            p.m22 * v + p.m26 * r,
            p.m33 * w + p.m35 * q,
        ];
        let a2 = [
            -p.m15 * v,                        // roll row: -m15 v (m44 p = 0)
            p.m15 * u + p.m35 * w + p.m55 * q, // pitch row
            p.m26 * v + p.m66 * r,             // yaw row
        ];
        // Fossen (2011) eq. (6.43): C nu = [nu2 x a1 ; nu1 x a1 + nu2 x a2], nu2 = (0, q, r).
        let f_lin = [q * a1[2] - r * a1[1], r * a1[0], -q * a1[0]];
        let mom = [
            // (nu1 x a1)_y + (nu2 x a2)_y
            (w * a1[0] - u * a1[2]) + (r * a2[0]),
            (u * a1[1] - v * a1[0]) + (-q * a2[0]),
        ];
        Vec5::<T>::new(f_lin[0], f_lin[1], f_lin[2], mom[0], mom[1])
    }

    /// Restoring force g(theta) with roll neglected (Fossen eq. (4.6), CG at (0, 0, z_G)).
    pub fn restoring_force(&self, theta: T) -> Vec5<T> {
        self.restoring_force_sc(theta.sin(), theta.cos())
    }

    /// [`Self::restoring_force`] from `sin(theta)` and `cos(theta)`, for callers that have
    /// them (the loop computes them once per step with `math::sin_cos`, not through libm).
    pub fn restoring_force_sc(&self, s: T, c: T) -> Vec5<T> {
        let p = &self.p;
        Vec5::<T>::new(
            p.w_minus_b * s,
            T::zero(),
            -p.w_minus_b * c,
            p.zg_w * s,
            T::zero(),
        )
    }

    /// Nonlinear damping `D_n(nu) nu`: quadratic surge drag, cross-flow and rotational
    /// quadratic terms, and the difference between the true-speed and the scheduled linear
    /// damping.
    pub fn damping_nonlinear_force(&self, nu: &Vec5<T>, u_s: T) -> Vec5<T> {
        let p = &self.p;
        let (u, v, w, q, r) = (nu.x, nu.y, nu.z, nu.w, nu.a);
        let quad = Vec5::<T>::new(
            p.d1u * u.abs() * u,
            -p.y_vv * v.abs() * v,
            -p.z_ww * w.abs() * w,
            -p.m_qq * q.abs() * q,
            -p.n_rr * r.abs() * r,
        );
        quad + (self.damping_linear(u) - self.damping_linear(u_s)) * nu
    }

    /// `f(nu, theta) = M^-1 (-C(nu) nu - D_n(nu) nu - g(theta))`, eq. (25), with the linear
    /// part scheduled at `u_s` (the true-speed remainder is in `D_n`).
    pub fn nonlinear_term(&self, nu: &Vec5<T>, theta: T, u_s: T) -> Vec5<T> {
        self.nonlinear_term_sc(nu, theta.sin(), theta.cos(), u_s)
    }

    /// [`Self::nonlinear_term`] from `sin(theta)` and `cos(theta)` instead of `theta`.
    pub fn nonlinear_term_sc(&self, nu: &Vec5<T>, sin_theta: T, cos_theta: T, u_s: T) -> Vec5<T> {
        let force = -self.coriolis_force(nu)
            - self.damping_nonlinear_force(nu, u_s)
            - self.restoring_force_sc(sin_theta, cos_theta);
        self.m_inv * force
    }

    /// Heave/pitch trim per unit `sin(theta)` at surge speed `u_s`: the steady `(w, delta_D)`
    /// that hold a pitch angle against the restoring moment, from the heave and pitch force
    /// balances with `q = 0` (linear damping, fin force, Munk moment `(m33 - m11) u w`):
    /// `-D_ww w + B_wd delta = 0`, `(-D_qw + (m33 - m11) u) w + B_qd delta = z_G W sin(theta)`.
    /// Returns `(w, delta_D)` per unit `sin(theta)`, or zeros if the balance is singular (no
    /// fin authority). Why: the paper's `x1d` asks for `w = 0`, which is not an equilibrium
    /// once a pitch angle must be held against BG; the sliding surface then trades pitch error
    /// for heave speed and the vehicle settles off the path (measured in the case study).
    pub fn pitch_trim(&self, u_s: T) -> (T, T) {
        let p = &self.p;
        let d = self.damping_linear(u_s);
        let b = self.actuation(u_s);
        // d.m33 = D(w, w), d.m43 = D(q, w); b.m32 = B(w, delta_D), b.m42 = B(q, delta_D).
        let a11 = -d.m33;
        let a12 = b.m32;
        let a21 = -d.m43 + (p.m33 - p.m11) * u_s;
        let a22 = b.m42;
        let det = a11 * a22 - a12 * a21;
        let scale = (a11.abs() + a21.abs()) * (a12.abs() + a22.abs());
        if det.abs() <= scale * nalgebra::convert::<f64, T>(1e-9) || !det.is_finite() {
            return (T::zero(), T::zero());
        }
        // [w; delta] = inv([[a11, a12], [a21, a22]]) [0; z_G W]
        let rhs = p.zg_w;
        (-a12 * rhs / det, a11 * rhs / det)
    }

    /// Full model acceleration `nu_dot` at the true speed (for tests and prediction).
    pub fn acceleration(&self, nu: &Vec5<T>, theta: T, tau: &SVector<T, 3>) -> Vec5<T> {
        let u = nu.x;
        self.a_matrix(u) * nu + self.b_matrix(u) * tau + self.nonlinear_term(nu, theta, u)
    }
}
