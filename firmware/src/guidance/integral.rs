//! Integral LOS on both axes: current compensation in the horizontal and the vertical plane.
//!
//! Each axis is an [`IntegralLos`] (Børhaug, Pavlov & Pettersen 2008 form) on the eq. (8)
//! error of its plane: `y` for the yaw LOS angle (eq. (9)), `z` for the pitch LOS angle
//! (eq. (8)). Both use the tuning's one `integral_los_gain` (gain 0: plain LOS, both errors
//! pass unchanged).
//!
//! # Design
//! - Bounds: each offset at most [`IntegralLos::LIMIT_M`]; reset outside
//!   [`IntegralLos::CORRIDOR_M`] of the path.
//! - Anti-windup (vertical): no integration while the pitch reference was at its limit in the
//!   direction the error pushes (conditional integration, the previous step's saturation).
//! - Path switches: a constant current is the same in NED on every path piece, but the
//!   horizontal integral holds only its component across the path, so it cannot be rotated
//!   into a new direction (the along component is not in it). Through a fillet the path
//!   direction is continuous and the across component changes at the turn rate: the
//!   integral is kept and adapts. At a switch without an arc (the direction jumps by the
//!   course change) it is reset. The vertical integral is always kept: the down component of
//!   the current does not depend on the path's azimuth, and the z axis turns only by the
//!   change in flight-path angle.

use super::los::IntegralLos;
use super::route::RouteEvent;

/// Horizontal and vertical integral LOS states.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IntegralLos3d {
    /// Integral on the cross-track error y.
    pub horizontal: IntegralLos,
    /// Integral on the vertical-track error z.
    pub vertical: IntegralLos,
    /// Sign of the pitch-reference saturation of the last step (+1 at the nose-up limit,
    /// -1 at the nose-down one, 0 inside).
    pitch_limit_side: f32,
}

impl IntegralLos3d {
    /// Applies the reset rule of a route event.
    pub fn on_route_event(&mut self, event: RouteEvent) {
        if event == RouteEvent::Switched {
            self.horizontal = IntegralLos::default();
        }
    }

    /// Advances both integrals and returns the effective errors `(y_eff, z_eff)`.
    pub fn update(
        &mut self,
        y_m: f32,
        z_m: f32,
        lookahead_m: [f32; 2],
        gain: f32,
        dt_s: f32,
    ) -> (f32, f32) {
        let [dy, dz] = lookahead_m;
        let y_eff = self.horizontal.update(y_m, dy, gain, dt_s);
        // A larger z gives a larger (nose-up) pitch command: hold when that deepens the limit.
        let hold = self.pitch_limit_side * z_m > 0.0;
        let z_eff = self.vertical.update_held(z_m, dz, gain, dt_s, hold);
        (y_eff, z_eff)
    }

    /// Records whether the unlimited pitch command `theta_raw_rad` exceeds `limit_rad`.
    pub fn record_pitch_limit(&mut self, theta_raw_rad: f32, limit_rad: f32) {
        self.pitch_limit_side = if theta_raw_rad > limit_rad {
            1.0
        } else if theta_raw_rad < -limit_rad {
            -1.0
        } else {
            0.0
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gain_zero_passes_both_errors_unchanged() {
        let mut i = IntegralLos3d::default();
        for k in 0..100 {
            let (y, z) = (k as f32 * 0.37 - 3.0, 2.0 - k as f32 * 0.11);
            assert_eq!(i.update(y, z, [20.0, 20.0], 0.0, 0.1), (y, z));
        }
    }

    #[test]
    fn integrals_match_a_quadrature_of_the_law_and_hold_at_the_pitch_limit() {
        // Constant errors: the state follows int_dot = D e / ((e + s int)^2 + D^2), checked
        // against an f64 Euler integration of the same law.
        let (d, s, dt) = (20.0f64, 0.2f64, 0.1f64);
        let mut i = IntegralLos3d::default();
        let (mut iy, mut iz) = (0.0f64, 0.0f64);
        for _ in 0..500 {
            i.update(1.0, -0.5, [20.0, 20.0], 0.2, 0.1);
            iy += dt * d * 1.0 / ((1.0 + s * iy).powi(2) + d * d);
            iz += dt * d * -0.5 / ((-0.5 + s * iz).powi(2) + d * d);
        }
        assert!((f64::from(i.horizontal.state_m) - iy).abs() < 1e-3 * iy.abs());
        assert!((f64::from(i.vertical.state_m) - iz).abs() < 1e-3 * iz.abs());
        // At the nose-down limit with z < 0 (pushing further down): z is held, y is not.
        i.record_pitch_limit(-0.9, 0.7);
        let before = i;
        i.update(1.0, -0.5, [20.0, 20.0], 0.2, 0.1);
        assert_eq!(i.vertical.state_m, before.vertical.state_m);
        assert!(i.horizontal.state_m > before.horizontal.state_m);
        // Unwinding (z > 0 at the nose-down limit) is allowed.
        i.update(1.0, 0.5, [20.0, 20.0], 0.2, 0.1);
        assert!(i.vertical.state_m > before.vertical.state_m);
        // A switch without an arc resets the horizontal integral only.
        i.on_route_event(RouteEvent::TurnStarted);
        assert!(i.horizontal.state_m != 0.0);
        i.on_route_event(RouteEvent::Switched);
        assert_eq!(i.horizontal.state_m, 0.0);
        assert!(i.vertical.state_m != 0.0);
    }
}
