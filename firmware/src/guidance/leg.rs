//! The leg frame of a straight 3-D leg from way-point k to k+1.
//!
//! The paper (section III) places the inertial frame in the previous way-point with x toward
//! the next one, so that y is the horizontal cross-track error and z the vertical-track error.
//! For a leg with azimuth `chi` and elevation `gamma` (positive climbing) the leg axes in NED
//! are `x_p = (cos g cos c, cos g sin c, -sin g)`, `y_p = (-sin c, cos c, 0)` (horizontal) and
//! `z_p = x_p x y_p = (sin g cos c, sin g sin c, cos g)`.

use crate::math::{atan2, sin_cos, sqrt};

/// Along-track, cross-track and vertical-track errors and their rates in the leg frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathErrors {
    /// Along-track distance from the leg start, m.
    pub along_m: f32,
    /// Horizontal cross-track error y, m (positive to the right of the leg).
    pub cross_m: f32,
    /// Vertical-track error z, m (positive below the leg).
    pub vertical_m: f32,
    /// Rate of y, m/s.
    pub cross_rate_mps: f32,
    /// Rate of z, m/s.
    pub vertical_rate_mps: f32,
    /// Along-track speed, m/s.
    pub along_rate_mps: f32,
}

/// Geometry of one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegFrame {
    /// Leg start, NED m.
    pub start_ned_m: [f32; 3],
    /// Leg length, m (> 0).
    pub length_m: f32,
    /// Azimuth chi of the leg, rad (NED, from north toward east).
    pub azimuth_rad: f32,
    /// Elevation gamma of the leg, rad (positive = climbing, i.e. decreasing down).
    pub elevation_rad: f32,
    axes: [[f32; 3]; 3],
}

fn dot(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl LegFrame {
    /// The frame of the leg `from -> to`; `None` if the leg has (near) zero length or a
    /// non-finite end.
    pub fn new(from: [f32; 3], to: [f32; 3]) -> Option<Self> {
        let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
        let horiz = sqrt(d[0] * d[0] + d[1] * d[1]);
        let length = sqrt(horiz * horiz + d[2] * d[2]);
        if length.is_nan() || length <= 1e-3 || !length.is_finite() {
            return None;
        }
        let chi = if horiz > 1e-6 { atan2(d[1], d[0]) } else { 0.0 };
        let gamma = atan2(-d[2], horiz);
        let ((sc, cc), (sg, cg)) = (sin_cos(chi), sin_cos(gamma));
        let axes = [
            [cg * cc, cg * sc, -sg],
            [-sc, cc, 0.0],
            [sg * cc, sg * sc, cg],
        ];
        Some(Self {
            start_ned_m: from,
            length_m: length,
            azimuth_rad: chi,
            elevation_rad: gamma,
            axes,
        })
    }

    /// Rotates a NED vector into the leg frame (x along, y cross, z vertical-track).
    pub fn to_leg(&self, v_ned: &[f32; 3]) -> [f32; 3] {
        [
            dot(&self.axes[0], v_ned),
            dot(&self.axes[1], v_ned),
            dot(&self.axes[2], v_ned),
        ]
    }

    /// Rotates a leg-frame vector back to NED.
    pub fn to_ned(&self, v_leg: &[f32; 3]) -> [f32; 3] {
        let a = &self.axes;
        [
            a[0][0] * v_leg[0] + a[1][0] * v_leg[1] + a[2][0] * v_leg[2],
            a[0][1] * v_leg[0] + a[1][1] * v_leg[1] + a[2][1] * v_leg[2],
            a[0][2] * v_leg[0] + a[1][2] * v_leg[1] + a[2][2] * v_leg[2],
        ]
    }

    /// Path errors of a vehicle at `pos_ned_m` moving with NED velocity `vel_ned_mps`.
    pub fn errors(&self, pos_ned_m: &[f32; 3], vel_ned_mps: &[f32; 3]) -> PathErrors {
        let s = &self.start_ned_m;
        let rel = [
            pos_ned_m[0] - s[0],
            pos_ned_m[1] - s[1],
            pos_ned_m[2] - s[2],
        ];
        let e = self.to_leg(&rel);
        let ed = self.to_leg(vel_ned_mps);
        PathErrors {
            along_m: e[0],
            cross_m: e[1],
            vertical_m: e[2],
            along_rate_mps: ed[0],
            cross_rate_mps: ed[1],
            vertical_rate_mps: ed[2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn north_leg_errors_are_east_and_down_offsets() {
        let leg = LegFrame::new([0.0, 0.0, 10.0], [100.0, 0.0, 10.0]).unwrap();
        let e = leg.errors(&[30.0, 50.0, 40.0], &[1.0, 0.5, -0.2]);
        assert!((e.along_m - 30.0).abs() < 1e-5);
        assert!((e.cross_m - 50.0).abs() < 1e-5);
        assert!((e.vertical_m - 30.0).abs() < 1e-5);
        assert!((e.cross_rate_mps - 0.5).abs() < 1e-6);
        assert!((e.vertical_rate_mps + 0.2).abs() < 1e-6);
    }

    #[test]
    fn east_leg_has_azimuth_90_and_left_is_negative_cross_track() {
        let leg = LegFrame::new([0.0, 0.0, 0.0], [0.0, 100.0, 0.0]).unwrap();
        assert!((leg.azimuth_rad - core::f32::consts::FRAC_PI_2).abs() < 1e-6);
        // North of an eastbound leg is to its left: y < 0.
        let e = leg.errors(&[5.0, 20.0, 0.0], &[0.0; 3]);
        assert!((e.cross_m + 5.0).abs() < 1e-5);
        assert!((e.along_m - 20.0).abs() < 1e-5);
    }

    #[test]
    fn climbing_leg_geometry_and_round_trip() {
        // 100 m north, 100 m up: elevation +45 deg.
        let leg = LegFrame::new([0.0, 0.0, 200.0], [100.0, 0.0, 100.0]).unwrap();
        assert!((leg.elevation_rad - core::f32::consts::FRAC_PI_4).abs() < 1e-6);
        assert!((leg.length_m - 141.42136).abs() < 1e-3);
        // The end point is at (length, 0, 0) in the leg frame.
        let e = leg.errors(&[100.0, 0.0, 100.0], &[0.0; 3]);
        assert!((e.along_m - leg.length_m).abs() < 1e-3 && e.cross_m.abs() < 1e-4);
        assert!(e.vertical_m.abs() < 1e-4);
        // Round trip of arbitrary vectors, and orthonormality (length preserved).
        for v in [[1.0, 2.0, 3.0], [-4.0, 0.5, 7.0], [0.0, -1.0, 0.0]] {
            let back = leg.to_ned(&leg.to_leg(&v));
            for k in 0..3 {
                assert!((back[k] - v[k]).abs() < 1e-5);
            }
            let l = leg.to_leg(&v);
            assert!((dot(&l, &l) - dot(&v, &v)).abs() < 1e-4);
        }
    }

    #[test]
    fn zero_length_and_nan_legs_are_rejected() {
        assert!(LegFrame::new([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]).is_none());
        assert!(LegFrame::new([f32::NAN, 0.0, 0.0], [1.0, 2.0, 3.0]).is_none());
    }
}
