//! A seeded synthetic seabed: a tilted plane with ridges, a wall and random roughness,
//! rendered to the same [`SeabedGrid`] a file gives.
//!
//! Elevation (m, positive up) at north `n`, east `e`:
//! `-base_depth_m - tan(slope_deg) (n cos ψ + e sin ψ) + Σ ridges + wall + roughness`,
//! ψ = `slope_direction_deg`, the compass direction in which the seabed gets deeper.

use super::{SeabedError, SeabedGrid};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use std::f64::consts::PI;

/// A straight ridge with a raised-cosine cross-section: `height_m` on the crest line,
/// falling smoothly to zero at `half_width_m` either side (zero beyond).
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Ridge {
    /// North of a point on the crest line, m.
    pub north_m: f64,
    /// East of a point on the crest line, m.
    pub east_m: f64,
    /// Crest height above the surrounding seabed, m (> 0).
    pub height_m: f64,
    /// Distance from the crest to the ridge's foot, m (> 0).
    pub half_width_m: f64,
    /// Compass direction of the crest line, degrees from north.
    pub orientation_deg: f64,
}

/// A step in the seabed along a straight line: `height_m` higher on the starboard side of
/// the line (looking along `orientation_deg`), unchanged on the port side.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// North of a point on the line, m.
    pub north_m: f64,
    /// East of a point on the line, m.
    pub east_m: f64,
    /// Step height, m (negative: a drop).
    pub height_m: f64,
    /// Compass direction of the line, degrees from north.
    pub orientation_deg: f64,
}

/// Seeded roughness: `count` plane sinusoids with directions, wavelengths and phases drawn
/// from ChaCha8 (`seed`), each of amplitude `amplitude_m / count`, so |roughness| ≤ `amplitude_m`.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Roughness {
    /// ChaCha8 seed.
    pub seed: u64,
    /// Bound on the summed roughness, m (≥ 0).
    pub amplitude_m: f64,
    /// Number of sinusoids (≥ 1).
    pub count: usize,
    /// Shortest wavelength, m (> 0).
    pub wavelength_min_m: f64,
    /// Longest wavelength, m (≥ `wavelength_min_m`).
    pub wavelength_max_m: f64,
}

/// A synthetic seabed description (serde: a `synthetic = { ... }` table).
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SyntheticSeabed {
    /// Depth at the NED origin before ridges, wall and roughness, m, positive down.
    pub base_depth_m: f64,
    /// Slope angle, degrees (0 ≤ slope < 90).
    #[serde(default)]
    pub slope_deg: f64,
    /// Compass direction in which the seabed deepens, degrees from north.
    #[serde(default)]
    pub slope_direction_deg: f64,
    /// Ridges.
    #[serde(default)]
    pub ridges: Vec<Ridge>,
    /// An optional step.
    #[serde(default)]
    pub wall: Option<Wall>,
    /// Optional seeded roughness.
    #[serde(default)]
    pub roughness: Option<Roughness>,
    /// Southernmost cell centre, m.
    pub north_min_m: f64,
    /// Northern limit, m (the last cell centre at or below it).
    pub north_max_m: f64,
    /// Westernmost cell centre, m.
    pub east_min_m: f64,
    /// Eastern limit, m (the last cell centre at or below it).
    pub east_max_m: f64,
    /// Cell size, m (> 0).
    pub cell_size_m: f64,
}

/// One roughness component: elevation amplitude · sin(kn n + ke e + phase).
#[derive(Debug, Clone, Copy)]
struct Wave {
    amplitude_m: f64,
    k_north_per_m: f64,
    k_east_per_m: f64,
    phase_rad: f64,
}

/// Signed distance of (n, e) from the line through (n0, e0) in compass direction θ,
/// positive to starboard.
fn starboard_offset_m(n: f64, e: f64, n0: f64, e0: f64, orientation_deg: f64) -> f64 {
    let (s, c) = orientation_deg.to_radians().sin_cos();
    -(n - n0) * s + (e - e0) * c
}

impl SyntheticSeabed {
    /// The later example: a 10° slope deepening to the east from 100 m at the origin, a
    /// 20 m high, 200 m half-width ridge running north-south at east 2000 m, over
    /// 4 km × 4 km (north and east 0..4000 m) at 10 m cells, no wall, no roughness.
    pub fn slope_and_ridge_example() -> Self {
        Self {
            base_depth_m: 100.0,
            slope_deg: 10.0,
            slope_direction_deg: 90.0,
            ridges: vec![Ridge {
                north_m: 0.0,
                east_m: 2000.0,
                height_m: 20.0,
                half_width_m: 200.0,
                orientation_deg: 0.0,
            }],
            wall: None,
            roughness: None,
            north_min_m: 0.0,
            north_max_m: 4000.0,
            east_min_m: 0.0,
            east_max_m: 4000.0,
            cell_size_m: 10.0,
        }
    }

    fn check(&self) -> Result<(), SeabedError> {
        let fail = |field: &str, value: f64, expected: &str| {
            Err(SeabedError::BadSynthetic {
                field: field.to_string(),
                value,
                expected: expected.to_string(),
            })
        };
        let finite = [
            ("base_depth_m", self.base_depth_m),
            ("slope_direction_deg", self.slope_direction_deg),
            ("north_min_m", self.north_min_m),
            ("north_max_m", self.north_max_m),
            ("east_min_m", self.east_min_m),
            ("east_max_m", self.east_max_m),
        ];
        for (f, v) in finite {
            if !v.is_finite() {
                return fail(f, v, "a finite number");
            }
        }
        if !(0.0..90.0).contains(&self.slope_deg) {
            return fail("slope_deg", self.slope_deg, "0 <= slope_deg < 90");
        }
        if !(self.cell_size_m.is_finite() && self.cell_size_m > 0.0) {
            return fail("cell_size_m", self.cell_size_m, "a number > 0");
        }
        if self.north_max_m < self.north_min_m {
            return fail(
                "north_max_m",
                self.north_max_m,
                "north_max_m >= north_min_m",
            );
        }
        if self.east_max_m < self.east_min_m {
            return fail("east_max_m", self.east_max_m, "east_max_m >= east_min_m");
        }
        for r in &self.ridges {
            if !(r.half_width_m.is_finite() && r.half_width_m > 0.0) {
                return fail("ridges.half_width_m", r.half_width_m, "a number > 0");
            }
            if !r.height_m.is_finite() {
                return fail("ridges.height_m", r.height_m, "a finite number");
            }
        }
        if let Some(w) = &self.roughness {
            if !(w.amplitude_m.is_finite() && w.amplitude_m >= 0.0) {
                return fail("roughness.amplitude_m", w.amplitude_m, "a number >= 0");
            }
            if w.count == 0 {
                return fail("roughness.count", 0.0, "an integer >= 1");
            }
            if !(w.wavelength_min_m.is_finite() && w.wavelength_min_m > 0.0) {
                return fail(
                    "roughness.wavelength_min_m",
                    w.wavelength_min_m,
                    "a number > 0",
                );
            }
            if !(w.wavelength_max_m.is_finite() && w.wavelength_max_m >= w.wavelength_min_m) {
                return fail(
                    "roughness.wavelength_max_m",
                    w.wavelength_max_m,
                    "a number >= wavelength_min_m",
                );
            }
        }
        Ok(())
    }

    /// The roughness sinusoids drawn from the seed (empty without roughness).
    fn waves(&self) -> Vec<Wave> {
        let Some(r) = &self.roughness else {
            return Vec::new();
        };
        let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
        (0..r.count)
            .map(|_| {
                let dir = rng.random_range(0.0..2.0 * PI);
                let wavelength_m = if r.wavelength_max_m > r.wavelength_min_m {
                    rng.random_range(r.wavelength_min_m..r.wavelength_max_m)
                } else {
                    r.wavelength_min_m
                };
                let phase_rad = rng.random_range(0.0..2.0 * PI);
                let k = 2.0 * PI / wavelength_m;
                Wave {
                    amplitude_m: r.amplitude_m / r.count as f64,
                    k_north_per_m: k * dir.cos(),
                    k_east_per_m: k * dir.sin(),
                    phase_rad,
                }
            })
            .collect()
    }

    fn elevation_with(&self, waves: &[Wave], north_m: f64, east_m: f64) -> f64 {
        let (s, c) = self.slope_direction_deg.to_radians().sin_cos();
        let along_m = north_m * c + east_m * s;
        let mut z = -self.base_depth_m - self.slope_deg.to_radians().tan() * along_m;
        for r in &self.ridges {
            let d = starboard_offset_m(north_m, east_m, r.north_m, r.east_m, r.orientation_deg);
            if d.abs() < r.half_width_m {
                z += r.height_m * 0.5 * (1.0 + (PI * d / r.half_width_m).cos());
            }
        }
        if let Some(w) = &self.wall {
            if starboard_offset_m(north_m, east_m, w.north_m, w.east_m, w.orientation_deg) > 0.0 {
                z += w.height_m;
            }
        }
        for w in waves {
            z += w.amplitude_m
                * (w.k_north_per_m * north_m + w.k_east_per_m * east_m + w.phase_rad).sin();
        }
        z
    }

    /// The analytic elevation (m, positive up) at a point, without gridding.
    pub fn elevation_exact_m(&self, north_m: f64, east_m: f64) -> f64 {
        self.elevation_with(&self.waves(), north_m, east_m)
    }

    /// Renders the description to a grid (source "synthetic"): cell centres from
    /// (`north_min_m`, `east_min_m`) every `cell_size_m` up to the max limits.
    pub fn render(&self) -> Result<SeabedGrid, SeabedError> {
        self.check()?;
        let cells = |lo: f64, hi: f64| ((hi - lo) / self.cell_size_m + 1e-9).floor() as usize + 1;
        let ncols = cells(self.east_min_m, self.east_max_m);
        let nrows = cells(self.north_min_m, self.north_max_m);
        let waves = self.waves();
        let mut elevations_m = Vec::with_capacity(ncols * nrows);
        for row in 0..nrows {
            let north_m = self.north_min_m + (nrows - 1 - row) as f64 * self.cell_size_m;
            for col in 0..ncols {
                let east_m = self.east_min_m + col as f64 * self.cell_size_m;
                elevations_m.push(self.elevation_with(&waves, north_m, east_m));
            }
        }
        Ok(SeabedGrid::from_parts(
            "synthetic".to_string(),
            ncols,
            nrows,
            self.east_min_m,
            self.north_min_m,
            self.cell_size_m,
            None,
            elevations_m,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seabed_synthetic_slope_gradient_is_tan_10_deg() {
        let g = SyntheticSeabed::slope_and_ridge_example().render().unwrap();
        assert_eq!((g.nrows(), g.ncols()), (401, 401));
        let h = 25.0;
        // Far from the ridge (foot at east 1800 m): east 1000 m, between cell centres.
        let (n, e) = (1234.5, 1003.0);
        let grad_east = (g.depth_at(n, e + h).unwrap() - g.depth_at(n, e - h).unwrap()) / (2.0 * h);
        let grad_north =
            (g.depth_at(n + h, e).unwrap() - g.depth_at(n - h, e).unwrap()) / (2.0 * h);
        let tan10 = 10f64.to_radians().tan();
        assert!((grad_east - tan10).abs() < 1e-12, "{grad_east} vs {tan10}");
        assert!(grad_north.abs() < 1e-12, "{grad_north}");
        // Depth at the origin is the base depth.
        assert!((g.depth_at(0.0, 0.0).unwrap() - 100.0).abs() < 1e-12);
    }

    #[test]
    fn seabed_synthetic_oblique_slope() {
        let mut s = SyntheticSeabed::slope_and_ridge_example();
        s.ridges.clear();
        s.slope_direction_deg = 30.0;
        let g = s.render().unwrap();
        let (sd, cd) = 30f64.to_radians().sin_cos();
        let (n, e, h) = (2000.3, 1500.7, 40.0);
        let grad = (g.depth_at(n + h * cd, e + h * sd).unwrap()
            - g.depth_at(n - h * cd, e - h * sd).unwrap())
            / (2.0 * h);
        let across = (g.depth_at(n - h * sd, e + h * cd).unwrap()
            - g.depth_at(n + h * sd, e - h * cd).unwrap())
            / (2.0 * h);
        assert!((grad - 10f64.to_radians().tan()).abs() < 1e-9, "{grad}");
        assert!(across.abs() < 1e-9, "{across}");
    }

    #[test]
    fn seabed_synthetic_ridge_crest_is_20_m_above_slope() {
        let s = SyntheticSeabed::slope_and_ridge_example();
        let g = s.render().unwrap();
        let mut plain = s.clone();
        plain.ridges.clear();
        let p = plain.render().unwrap();
        for n in [500.0, 1234.5, 3000.0] {
            let lift = p.depth_at(n, 2000.0).unwrap() - g.depth_at(n, 2000.0).unwrap();
            assert!((lift - 20.0).abs() < 1e-9, "{lift}");
            // Half height halfway to the foot; nothing beyond it.
            let half = p.depth_at(n, 2100.0).unwrap() - g.depth_at(n, 2100.0).unwrap();
            assert!((half - 10.0).abs() < 1e-9, "{half}");
            assert_eq!(p.depth_at(n, 2200.0), g.depth_at(n, 2200.0));
        }
    }

    #[test]
    fn seabed_synthetic_wall_step() {
        let mut s = SyntheticSeabed::slope_and_ridge_example();
        s.slope_deg = 0.0;
        s.ridges.clear();
        // Line running north at east 1000 m: 15 m higher to its east (starboard).
        s.wall = Some(Wall {
            north_m: 0.0,
            east_m: 1005.0,
            height_m: 15.0,
            orientation_deg: 0.0,
        });
        let g = s.render().unwrap();
        assert_eq!(g.depth_at(100.0, 1000.0).unwrap(), 100.0);
        assert_eq!(g.depth_at(100.0, 1010.0).unwrap(), 85.0);
        assert_eq!(g.depth_at(100.0, 1005.0).unwrap(), 92.5);
    }

    fn rough(seed: u64) -> SeabedGrid {
        let mut s = SyntheticSeabed::slope_and_ridge_example();
        s.north_max_m = 500.0;
        s.east_max_m = 500.0;
        s.roughness = Some(Roughness {
            seed,
            amplitude_m: 2.0,
            count: 5,
            wavelength_min_m: 50.0,
            wavelength_max_m: 400.0,
        });
        s.render().unwrap()
    }

    #[test]
    fn seabed_synthetic_same_seed_same_seabed() {
        let (a, b, c) = (rough(7), rough(7), rough(8));
        assert_eq!(a, b);
        let bits = |g: &SeabedGrid| -> Vec<u64> {
            (1..=g.nrows())
                .flat_map(|r| (1..=g.ncols()).map(move |c| (r, c)))
                .map(|(r, col)| g.cell_elevation_m(r, col).to_bits())
                .collect()
        };
        assert_eq!(bits(&a), bits(&b));
        assert_ne!(bits(&a), bits(&c));
        // The roughness is bounded by its amplitude around the plain slope.
        let plain = {
            let mut s = SyntheticSeabed::slope_and_ridge_example();
            s.north_max_m = 500.0;
            s.east_max_m = 500.0;
            s.render().unwrap()
        };
        let mut max_dev: f64 = 0.0;
        for r in 1..=a.nrows() {
            for col in 1..=a.ncols() {
                let d = a.cell_elevation_m(r, col) - plain.cell_elevation_m(r, col);
                max_dev = max_dev.max(d.abs());
            }
        }
        assert!(max_dev > 0.5 && max_dev <= 2.0, "{max_dev}");
    }

    #[test]
    fn seabed_synthetic_bad_config_message() {
        let mut s = SyntheticSeabed::slope_and_ridge_example();
        s.cell_size_m = 0.0;
        assert_eq!(
            s.render().unwrap_err().to_string(),
            "synthetic: `cell_size_m` = 0, expected a number > 0"
        );
    }

    #[test]
    fn seabed_synthetic_outside_names_synthetic() {
        let g = SyntheticSeabed::slope_and_ridge_example().render().unwrap();
        assert_eq!(
            g.depth_at(-1.0, 10.0).unwrap_err().to_string(),
            "synthetic: position north -1 m, east 10 m is outside the grid (north 0..4000 m, \
             east 0..4000 m, between the outer cell centres)"
        );
    }

    #[test]
    fn seabed_synthetic_deserializes() {
        let s: SyntheticSeabed = toml::from_str(
            "base_depth_m = 100.0\nslope_deg = 10.0\nslope_direction_deg = 90.0\n\
             north_min_m = 0.0\nnorth_max_m = 100.0\neast_min_m = 0.0\neast_max_m = 100.0\n\
             cell_size_m = 10.0\n[[ridges]]\nnorth_m = 0.0\neast_m = 50.0\nheight_m = 20.0\n\
             half_width_m = 20.0\norientation_deg = 0.0\n",
        )
        .unwrap();
        assert_eq!(s.ridges.len(), 1);
        assert_eq!(s.render().unwrap().ncols(), 11);
    }
}
