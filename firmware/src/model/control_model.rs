//! The 5-DOF control model of eqs. (1b) and (25), roll neglected, `nu = (u, v, w, q, r)`.
//!
//! `nu_dot = A(u_s) nu + B(u_s) tau + f(nu, theta)` with `A = -M^-1 D(u_s)`,
//! `B = M^-1 B_tau(u_s)` and `f = M^-1 (-C(nu) nu - D_n(nu) nu - g(theta))` (docs/deviations.md,
//! item 1: the paper drops the sign of A). Deviation from the paper, and why: the paper freezes D
//! and B_tau at one speed; physically hull lift scales with `u` and fin force with `u|u|`
//! (params.rs), so here the linear part is evaluated at a scheduling speed `u_s` and the
//! difference to the true speed goes into `f`. With `u_s = u` the model is exact up to the
//! neglected roll; with `u_s = U0` it is the paper's constant-coefficient model.
//!
//! The vehicle's `control_model` field ([`ControlModelForm`]) selects the form: `Realistic`
//! as above, or `PaperForm`, where D and B_tau are the paper's constants at U0 =
//! `reference_speed_mps` whatever the scheduling speed (the simulator's `paper_form` plant,
//! eq. (36)); the speed remainder in `f` is then zero and only the surge damping
//! `d11 + d1u |u|` and the quadratic terms depend on the motion.
//!
//! # Design
//! The loop needs `A(u_s)`, `B(u_s)` and `f` every step, at a scheduling speed that changes
//! every step. D is affine in `|u_s|` and `u_s` and B_tau affine in `u_s|u_s|`, so
//! `A(u_s) = A_0 + |u_s| A_abs + u_s A_u` and `B(u_s) = B_0 + u_s|u_s| B_2` exactly, with the
//! pieces `-M^-1 D_*` and `M^-1 B_tau,*` computed once in `T` when the model is built (f32 in
//! the firmware: no f64 arithmetic in the image, where the Cortex-M4F does f64 in software);
//! the step only scales and adds (CHANGELOG.md, session 4: rebuilding and
//! multiplying the 5x5 matrices every step cost ~8,000 instructions on the Cortex-M4F). M, D and
//! B_tau couple nothing between `(u, w, q)` and `(v, r)`, so the pieces are kept as those two
//! blocks, and `f`'s speed remainder is `(|u| - |u_s|) A_abs nu + (u - u_s) A_u nu`. This is the
//! same model, not an approximation: [`ControlModel::a_matrix`] and [`ControlModel::b_matrix`] keep
//! the defining formula, and `firmware/tests/control_model.rs` checks the blocks against an f64
//! recomputation at 1,401 speeds (f32: within 1 ulp of each row's size).

use super::{ControlModelForm, VehicleParams};
use crate::gains::SynthesisScalar;

mod trim;
use nalgebra::{convert, RealField, SMatrix, SVector};
pub use trim::PitchTrim;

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

/// The control model: the vehicle coefficients and the premultiplied pieces of `A`, `B` and
/// `f` (module doc, "Design"), over `T`.
#[derive(Debug, Clone, Copy)]
pub struct ControlModel<T: RealField + Copy> {
    p: Coeffs<T>,
    pre: Premultiplied<T>,
}

/// The speed-independent pieces of `A`, `B` and `f`, multiplied by M^-1, as the `(u, w, q)`
/// and `(v, r)` blocks (module doc, "Design").
#[derive(Debug, Clone, Copy)]
struct Premultiplied<T: RealField + Copy> {
    /// `A1(u_s) = a1[0] + |u_s| a1[1] + u_s a1[2]`, rows and columns `(u, w, q)`.
    a1: [SMatrix<T, 3, 3>; 3],
    /// `B1(u_s) = b1[0] + u_s|u_s| b1[1]`, rows `(u, w, q)`, columns `(T, delta_D)`.
    b1: [SMatrix<T, 3, 2>; 2],
    /// `A2(u_s) = a2[0] + |u_s| a2[1] + u_s a2[2]`, rows and columns `(v, r)`.
    a2: [SMatrix<T, 2, 2>; 3],
    /// `b2(u_s) = b2[0] + u_s|u_s| b2[1]`, the `delta_S` column, rows `(v, r)`.
    b2: [SVector<T, 2>; 2],
    /// The `(u, w, q)` block of M^-1.
    m_inv1: SMatrix<T, 3, 3>,
    /// The `(v, r)` block of M^-1.
    m_inv2: SMatrix<T, 2, 2>,
}

/// The 5x5 matrix with `x1` in rows and columns `(u, w, q)`, `x2` in `(v, r)`, zero elsewhere.
fn place<T: RealField + Copy>(x1: &SMatrix<T, 3, 3>, x2: &SMatrix<T, 2, 2>) -> Mat5<T> {
    // Position of each `nu` index in its block: (block, index).
    const AT: [(u8, usize); 5] = [(1, 0), (2, 0), (1, 1), (1, 2), (2, 1)];
    Mat5::<T>::from_fn(|i, j| match (AT.get(i), AT.get(j)) {
        (Some(&(1, a)), Some(&(1, b))) => x1.get((a, b)).copied().unwrap_or_else(T::zero),
        (Some(&(2, a)), Some(&(2, b))) => x2.get((a, b)).copied().unwrap_or_else(T::zero),
        _ => T::zero(),
    })
}

/// The submatrix of `x` with rows `rows` and columns `cols` (out-of-range indices read 0).
fn pick<T: RealField + Copy, const R: usize, const C: usize, const RO: usize, const CO: usize>(
    x: &SMatrix<T, R, C>,
    rows: [usize; RO],
    cols: [usize; CO],
) -> SMatrix<T, RO, CO> {
    SMatrix::<T, RO, CO>::from_fn(|i, j| match (rows.get(i), cols.get(j)) {
        (Some(&r), Some(&c)) => x.get((r, c)).copied().unwrap_or_else(T::zero),
        _ => T::zero(),
    })
}

impl<T: RealField + Copy> Premultiplied<T> {
    /// The pieces from the defining formula: `A_0 = A(0)`, `A_abs = (A(1) + A(-1)) / 2`,
    /// `A_u = (A(1) - A(-1)) / 2`, `B_0 = B(0)`, `B_2 = B(1) - B(0)` (exact for D affine in
    /// `|u_s|` and `u_s` and B_tau affine in `u_s|u_s|`, see [`Coeffs::damping_linear`] and
    /// [`Coeffs::actuation`]; the test recomputes A and B at many speeds).
    fn new(m_inv: &Mat5<T>, p: &Coeffs<T>) -> Self {
        let (zero, one) = (T::zero(), T::one());
        let half: T = convert(0.5);
        let a = |u: T| -(m_inv * p.damping_linear(p.lift_speed(u)));
        let (a_pos, a_neg) = (a(one), a(-one));
        let a = [a(zero), (a_pos + a_neg) * half, (a_pos - a_neg) * half];
        let b_0 = m_inv * p.actuation(p.lift_speed(zero));
        let b = [b_0, m_inv * p.actuation(p.lift_speed(one)) - b_0];
        let (uwq, vr) = ([U, W, Q], [V, R]);
        Self {
            a1: a.map(|a| pick(&a, uwq, uwq)),
            b1: b.map(|b| pick(&b, uwq, [0, 1])),
            a2: a.map(|a| pick(&a, vr, vr)),
            b2: b.map(|b| pick(&b, vr, [2])),
            m_inv1: pick(m_inv, uwq, uwq),
            m_inv2: pick(m_inv, vr, vr),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Coeffs<T> {
    /// `Some(U0)` in the paper's form: the lift speeds are frozen there.
    frozen_at: Option<T>,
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

impl<T: SynthesisScalar> Coeffs<T> {
    fn new(vp: &VehicleParams) -> Self {
        let c = T::of_f32;
        let (mp, d) = (&vp.mass, &vp.damping);
        let frozen_at = match vp.control_model {
            ControlModelForm::Realistic => None,
            ControlModelForm::PaperForm => Some(c(vp.reference_speed_mps)),
        };
        Self {
            frozen_at,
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
        }
    }
}

impl<T: RealField + Copy> Coeffs<T> {
    /// M^-1, from the inverses of its `(u, w, q)` and `(v, r)` blocks (M couples nothing
    /// between them), or `None` if either is singular.
    fn mass_inverse(&self) -> Option<Mat5<T>> {
        let m = self.mass();
        let (uwq, vr) = ([U, W, Q], [V, R]);
        let m1 = pick(&m, uwq, uwq).try_inverse()?;
        let m2 = pick(&m, vr, vr).try_inverse()?;
        Some(place(&m1, &m2))
    }

    /// The 5-DOF mass matrix.
    fn mass(&self) -> Mat5<T> {
        let z = T::zero();
        #[rustfmt::skip]
        let m = Mat5::<T>::new(
            self.m11, z, z, self.m15, z,
            z, self.m22, z, z, self.m26,
            z, z, self.m33, self.m35, z,
            self.m15, z, self.m35, self.m55, z,
            z, self.m26, z, z, self.m66,
        );
        m
    }

    /// The speed the lift terms are evaluated at: `u_s`, or U0 in the paper's form.
    #[inline(always)]
    fn lift_speed(&self, u_s: T) -> T {
        self.frozen_at.unwrap_or(u_s)
    }

    /// See [`ControlModel::damping_linear`]. Inlined so that a caller reading a few entries
    /// (`pitch_trim`, every step) does not build the whole matrix.
    #[inline(always)]
    fn damping_linear(&self, u_s: T) -> Mat5<T> {
        let au = u_s.abs();
        let z = T::zero();
        let (l, x) = (self.fin, self.x_fin);
        let (bl, bm) = (self.body_lift, self.body_moment);
        // Rows/columns (u, v, w, q, r).
        #[rustfmt::skip]
        let d = Mat5::<T>::new(
            self.d11, z, z, z, z,
            z, (bl + l) * au, z, z, l * x * au,
            z, z, (bl + l) * au, -l * x * au, z,
            z, z, bm * u_s - l * x * au, l * x * x * au, z,
            z, -bm * u_s + l * x * au, z, z, l * x * x * au,
        );
        d
    }

    /// See [`ControlModel::actuation`]; inlined like [`Self::damping_linear`].
    #[inline(always)]
    fn actuation(&self, u_s: T) -> Mat5x3<T> {
        let uu = u_s * u_s.abs();
        let z = T::zero();
        let (l, x) = (self.fin, self.x_fin);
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
}

impl<T: RealField + Copy> ControlModel<T> {
    /// Builds the model from validated vehicle parameters. M^-1 and the premultiplied pieces
    /// of `A`, `B` and `f` (module doc, "Design") are computed in `T`. Not inlined: its 5x5
    /// temporaries live in this frame only (inlined into `Autopilot::new`, they sat in the
    /// boot frame under the gain synthesis: the mps2-an386 stack peak, `cargo budget`).
    #[inline(never)]
    pub fn new(vp: &VehicleParams) -> Result<Self, ModelError>
    where
        T: SynthesisScalar,
    {
        let p = Coeffs::<T>::new(vp);
        let m_inv = p.mass_inverse().ok_or(ModelError::SingularMass)?;
        Ok(Self {
            p,
            pre: Premultiplied::new(&m_inv, &p),
        })
    }

    /// True if the model is in the paper's constant-coefficient form ([`ControlModelForm`]).
    pub fn is_paper_form(&self) -> bool {
        self.p.frozen_at.is_some()
    }

    /// 5-DOF mass matrix M (section VI M without the roll row and column).
    pub fn mass_matrix(&self) -> Mat5<T> {
        self.p.mass()
    }

    /// M^-1 (computed when the model was built).
    pub fn mass_inverse(&self) -> Mat5<T> {
        place(&self.pre.m_inv1, &self.pre.m_inv2)
    }

    /// Linear damping matrix D(u_s) (Fossen convention, force = -D nu): hull lift ~ u_s, fin
    /// lift from the fin angle of attack ~ u_s (params.rs); D(U0) at any `u_s` in the paper's
    /// form.
    pub fn damping_linear(&self, u_s: T) -> Mat5<T> {
        self.p.damping_linear(self.p.lift_speed(u_s))
    }

    /// Actuator configuration B_tau(u_s), columns (T, delta_D, delta_S), fin force ~ u_s|u_s|
    /// (section VI with the rudder columns in their corrected places, docs/deviations.md, item 2);
    /// B_tau(U0) at any `u_s` in the paper's form.
    pub fn actuation(&self, u_s: T) -> Mat5x3<T> {
        self.p.actuation(self.p.lift_speed(u_s))
    }

    /// `A(u_s) = -M^-1 D(u_s)`, eq. (25) with the sign fixed (the defining formula; the loop
    /// uses the blocks, [`Self::surge_pitch_block`] and [`Self::yaw_block`]).
    pub fn a_matrix(&self, u_s: T) -> Mat5<T> {
        -(self.mass_inverse() * self.damping_linear(u_s))
    }

    /// `B(u_s) = M^-1 B_tau(u_s)`, eq. (25) (the defining formula, see [`Self::a_matrix`]).
    pub fn b_matrix(&self, u_s: T) -> Mat5x3<T> {
        self.mass_inverse() * self.actuation(u_s)
    }

    /// The surge/heave/pitch block of eq. (26): rows and columns `(u, w, q)` of `A(u_s)` and
    /// rows `(u, w, q)`, columns `(T, delta_D)` of `B(u_s)`, from the premultiplied pieces.
    pub fn surge_pitch_block(&self, u_s: T) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, 2>) {
        let [a0, a_abs, a_u] = &self.pre.a1;
        let [b0, b2] = &self.pre.b1;
        (
            a0 + a_abs * u_s.abs() + a_u * u_s,
            b0 + b2 * (u_s * u_s.abs()),
        )
    }

    /// The sway/yaw block of eq. (27): rows and columns `(v, r)` of `A(u_s)` and rows `(v, r)`
    /// of the `delta_S` column of `B(u_s)`, from the premultiplied pieces.
    pub fn yaw_block(&self, u_s: T) -> (SMatrix<T, 2, 2>, SVector<T, 2>) {
        let [a0, a_abs, a_u] = &self.pre.a2;
        let [b0, b2] = &self.pre.b2;
        (
            a0 + a_abs * u_s.abs() + a_u * u_s,
            b0 + b2 * (u_s * u_s.abs()),
        )
    }

    /// Splits a 5-vector over `(u, v, w, q, r)` into its `(u, w, q)` and `(v, r)` parts.
    pub fn split(x: &Vec5<T>) -> (SVector<T, 3>, SVector<T, 2>) {
        (
            SVector::<T, 3>::new(x.x, x.z, x.w),
            SVector::<T, 2>::new(x.y, x.a),
        )
    }
}

// The force terms of eq. (1b) and the model acceleration.
#[path = "forces.rs"]
mod forces;
