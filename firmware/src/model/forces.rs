//! The force terms of the control model (Coriolis, restoring, nonlinear damping), the
//! nonlinear term `f` of eq. (25), the pitch trim and the model acceleration.

use super::{ControlModel, Vec5};
use nalgebra::{RealField, SVector};

impl<T: RealField + Copy> ControlModel<T> {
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
        let u = nu.x;
        self.damping_quadratic_force(nu) + (self.damping_linear(u) - self.damping_linear(u_s)) * nu
    }

    /// The quadratic part of [`Self::damping_nonlinear_force`].
    fn damping_quadratic_force(&self, nu: &Vec5<T>) -> Vec5<T> {
        let p = &self.p;
        let (u, v, w, q, r) = (nu.x, nu.y, nu.z, nu.w, nu.a);
        Vec5::<T>::new(
            p.d1u * u.abs() * u,
            -p.y_vv * v.abs() * v,
            -p.z_ww * w.abs() * w,
            -p.m_qq * q.abs() * q,
            -p.n_rr * r.abs() * r,
        )
    }

    /// `f(nu, theta) = M^-1 (-C(nu) nu - D_n(nu) nu - g(theta))`, eq. (25), with the linear
    /// part scheduled at `u_s` (the true-speed remainder is in `D_n`).
    pub fn nonlinear_term(&self, nu: &Vec5<T>, theta: T, u_s: T) -> Vec5<T> {
        self.nonlinear_term_sc(nu, theta.sin(), theta.cos(), u_s)
    }

    /// [`Self::nonlinear_term`] from `sin(theta)` and `cos(theta)` instead of `theta`. The
    /// linear-damping remainder `-M^-1 (D(u) - D(u_s)) nu` is
    /// `(|u| - |u_s|) A_abs nu + (u - u_s) A_u nu` (module doc, "Design").
    pub fn nonlinear_term_sc(&self, nu: &Vec5<T>, sin_theta: T, cos_theta: T, u_s: T) -> Vec5<T> {
        let force = -self.coriolis_force(nu)
            - self.damping_quadratic_force(nu)
            - self.restoring_force_sc(sin_theta, cos_theta);
        let (force1, force2) = Self::split(&force);
        let (nu1, nu2) = Self::split(nu);
        let u = nu.x;
        let (d_abs, d_u) = (u.abs() - u_s.abs(), u - u_s);
        let pre = &self.pre;
        let [_, a1_abs, a1_u] = &pre.a1;
        let [_, a2_abs, a2_u] = &pre.a2;
        let f1 = pre.m_inv1 * force1 + (a1_abs * nu1) * d_abs + (a1_u * nu1) * d_u;
        let f2 = pre.m_inv2 * force2 + (a2_abs * nu2) * d_abs + (a2_u * nu2) * d_u;
        Vec5::<T>::new(f1.x, f2.x, f1.y, f1.z, f2.y)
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
