//! Exact heave/pitch trim: the steady `(w, delta_D)` that hold a pitch angle, quadratic heave
//! damping `Z_w|w| |w| w` included, in closed form.
//!
//! With `q = v = r = 0` the heave and pitch rows of eq. (25) in force form are
//! `a11 w + Z_ww |w| w + a12 delta = 0` and `a21 w + a22 delta = z_G W sin(theta)`, with
//! `a11 = -D_ww(u_s)`, `a12 = B_wd(u_s)`, `a21 = -D_qw(u_s) + (m33 - m11) u_s` (the Munk
//! moment) and `a22 = B_qd(u_s)`. Eliminating `delta` from the first gives the odd scalar
//! equation `alpha w + beta |w| w = z_G W sin(theta)` with `alpha = a21 - a22 a11 / a12` and
//! `beta = -a22 Z_ww / a12`; for `alpha > 0`, `beta >= 0` (every vehicle with the fins aft
//! and a stable Munk balance, checked) it is monotone and its root is
//! `w = 2 c / (alpha + sqrt(alpha^2 + 4 beta |c|))`, `c = z_G W sin(theta)` (the form without
//! cancellation). The inverse, the pitch a deflection holds, is closed form the same way.

use super::ControlModel;
use nalgebra::{convert, RealField};

/// A trim point: heave speed, dive-rudder deflection and the slope `dw / d sin(theta)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchTrim<T> {
    /// Trim heave speed `w`, m/s.
    pub w: T,
    /// Trim dive-rudder deflection, rad.
    pub delta: T,
    /// `dw / d sin(theta)` at this trim, m/s (for the reference's `w_d_dot`).
    pub dw_dsin: T,
}

/// The coefficients of the two balances (module doc).
struct Balance<T> {
    a11: T,
    a12: T,
    a21: T,
    a22: T,
    z_ww: T,
    zg_w: T,
}

/// The root of `a x + b |x| x = c` for `a > 0`, `b >= 0`.
fn odd_quadratic_root<T: RealField + Copy>(a: T, b: T, c: T) -> T {
    let two: T = convert(2.0);
    let four: T = convert(4.0);
    two * c / (a + (a * a + four * b * c.abs()).sqrt())
}

impl<T: RealField + Copy> ControlModel<T> {
    fn balance(&self, u_s: T) -> Balance<T> {
        let p = &self.p;
        let u_lift = p.lift_speed(u_s);
        let d = p.damping_linear(u_lift);
        let b = p.actuation(u_lift);
        // d.m33 = D(w, w), d.m43 = D(q, w); b.m32 = B(w, delta_D), b.m42 = B(q, delta_D).
        Balance {
            a11: -d.m33,
            a12: b.m32,
            a21: -d.m43 + (p.m33 - p.m11) * u_s,
            a22: b.m42,
            z_ww: p.z_ww,
            zg_w: p.zg_w,
        }
    }

    /// `(alpha, beta)` of the module doc, or `None` where the balance is not monotone (no fin
    /// authority, or a vehicle outside the closed form's assumptions).
    fn trim_coefficients(b: &Balance<T>) -> Option<(T, T)> {
        let tiny: T = convert(1e-9);
        let scale = (b.a11.abs() + b.a21.abs()) * (b.a12.abs() + b.a22.abs());
        if b.a12 == T::zero() || !b.a12.is_finite() || !scale.is_finite() {
            return None;
        }
        let alpha = b.a21 - b.a22 * b.a11 / b.a12;
        let beta = -b.a22 * b.z_ww / b.a12;
        let ok = alpha * b.a12.abs() > scale * tiny && beta >= T::zero() && alpha.is_finite();
        ok.then_some((alpha, beta))
    }

    /// The exact trim that holds `sin(theta) = sin_theta` at surge speed `u_s` (module doc),
    /// or zeros where the balance has no monotone solution (no fin authority). Why: the
    /// paper's `x1d` asks for `w = 0`, which is not an equilibrium once a pitch angle must be
    /// held against BG; the sliding surface then trades pitch error for heave speed and the
    /// vehicle settles off the path (docs/deviations.md, item 7).
    pub fn pitch_trim_exact(&self, u_s: T, sin_theta: T) -> PitchTrim<T> {
        let b = self.balance(u_s);
        let Some((alpha, beta)) = Self::trim_coefficients(&b) else {
            let z = T::zero();
            return PitchTrim {
                w: z,
                delta: z,
                dw_dsin: z,
            };
        };
        let c = b.zg_w * sin_theta;
        let w = odd_quadratic_root(alpha, beta, c);
        let two: T = convert(2.0);
        PitchTrim {
            w,
            delta: -(b.a11 * w + b.z_ww * w.abs() * w) / b.a12,
            dw_dsin: b.zg_w / (alpha + two * beta * w.abs()),
        }
    }

    /// The largest `sin(theta)` (>= 0) whose exact trim needs at most `|delta_max|` of dive
    /// rudder at `u_s`, or 1 where the balance has no monotone solution (no limit known).
    pub fn trim_sin_for_deflection(&self, u_s: T, delta_max: T) -> T {
        let b = self.balance(u_s);
        if Self::trim_coefficients(&b).is_none() || b.zg_w <= T::zero() {
            return T::one();
        }
        // Heave row for w given delta: (-a11) w - Z_ww |w| w = a12 delta, both >= 0.
        let delta = delta_max.abs();
        let rhs = b.a12 * delta;
        let w = odd_quadratic_root(-b.a11, -b.z_ww, rhs);
        let s = ((b.a21 * w + b.a22 * delta) / b.zg_w).abs();
        if s.is_finite() {
            s.min(T::one())
        } else {
            T::one()
        }
    }
}
