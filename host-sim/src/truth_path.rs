//! The simulator's own leg geometry, in f64: the truth path errors of the vehicle against the
//! mission's straight legs, independent of the firmware's f32 `LegFrame`.
//!
//! A leg `a -> b` has the unit vector `x = (b - a) / |b - a|` along it, the horizontal unit
//! vector `y` to its right (east of a northbound leg; east for a vertical leg) and `z = x × y`
//! (down for a level leg). The errors of a position `p` are the components of `p - a` on
//! `x` (along), `y` (cross-track) and `z` (vertical-track).

/// One straight leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthLeg {
    start: [f64; 3],
    axes: [[f64; 3]; 3],
}

/// Along-, cross- and vertical-track error of a position, m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackErrors {
    /// Along the leg from its start.
    pub along_m: f64,
    /// Cross-track, positive to the right of the leg.
    pub cross_m: f64,
    /// Vertical-track, positive below a level leg.
    pub vertical_m: f64,
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl TruthLeg {
    /// The leg `from -> to`; `None` if it is shorter than 1 mm or not finite.
    pub fn new(from: [f64; 3], to: [f64; 3]) -> Option<Self> {
        let d = [to[0] - from[0], to[1] - from[1], to[2] - from[2]];
        let length = dot(&d, &d).sqrt();
        if !length.is_finite() || length <= 1e-3 {
            return None;
        }
        let x = d.map(|c| c / length);
        let horiz = d[0].hypot(d[1]);
        let y = if horiz > 1e-6 {
            [-d[1] / horiz, d[0] / horiz, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let z = [
            x[1] * y[2] - x[2] * y[1],
            x[2] * y[0] - x[0] * y[2],
            x[0] * y[1] - x[1] * y[0],
        ];
        Some(Self {
            start: from,
            axes: [x, y, z],
        })
    }

    /// The errors of position `pos_ned_m`.
    pub fn errors(&self, pos_ned_m: &[f64; 3]) -> TrackErrors {
        let s = &self.start;
        let rel = [
            pos_ned_m[0] - s[0],
            pos_ned_m[1] - s[1],
            pos_ned_m[2] - s[2],
        ];
        let [x, y, z] = &self.axes;
        TrackErrors {
            along_m: dot(x, &rel),
            cross_m: dot(y, &rel),
            vertical_m: dot(z, &rel),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_legs() {
        // Northbound, level: cross = east, vertical = down.
        let n = TruthLeg::new([0.0, 0.0, 10.0], [100.0, 0.0, 10.0]).unwrap();
        let e = n.errors(&[30.0, 4.0, 12.5]);
        assert_eq!((e.along_m, e.cross_m, e.vertical_m), (30.0, 4.0, 2.5));
        // Eastbound: right of the leg is south.
        let east = TruthLeg::new([0.0; 3], [0.0, 50.0, 0.0]).unwrap();
        let e = east.errors(&[-3.0, 20.0, 0.0]);
        assert_eq!((e.along_m, e.cross_m, e.vertical_m), (20.0, 3.0, 0.0));
        // Climbing north at 45 deg: a point 1 m straight below the start is at along
        // -sqrt(1/2) (behind) and vertical +sqrt(1/2).
        let c = TruthLeg::new([0.0; 3], [10.0, 0.0, -10.0]).unwrap();
        let e = c.errors(&[0.0, 0.0, 1.0]);
        let h = 0.5f64.sqrt();
        assert!((e.along_m + h).abs() < 1e-15 && (e.vertical_m - h).abs() < 1e-15);
        assert_eq!(e.cross_m, 0.0);
        assert!(TruthLeg::new([1.0; 3], [1.0, 1.0, 1.0005]).is_none());
        assert!(TruthLeg::new([0.0; 3], [f64::NAN, 0.0, 0.0]).is_none());
    }

    #[test]
    fn agrees_with_the_firmware_leg_frame_to_f32_rounding() {
        // The firmware's f32 frame is an independent construction (azimuth and elevation
        // angles); both must give the same errors up to f32 rounding.
        let mut seed = 5u64;
        let mut r = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let a = [300.0 * r(), 300.0 * r(), 50.0 * r()];
            let b = [300.0 * r(), 300.0 * r(), 50.0 * r()];
            let p = [400.0 * r(), 400.0 * r(), 80.0 * r()];
            let f32v = |v: [f64; 3]| v.map(|x| x as f32);
            let (Some(t), Some(f)) = (
                TruthLeg::new(a, b),
                firmware::guidance::LegFrame::new(f32v(a), f32v(b)),
            ) else {
                continue;
            };
            let e = t.errors(&p);
            let g = f.errors(&f32v(p), &[0.0; 3]);
            for (x, y) in [
                (e.along_m, g.along_m),
                (e.cross_m, g.cross_m),
                (e.vertical_m, g.vertical_m),
            ] {
                assert!((x - f64::from(y)).abs() < 1e-3, "{x} vs {y}");
            }
        }
    }
}
