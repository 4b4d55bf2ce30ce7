//! DVL altitude model: the altitude above the seabed a Doppler velocity log reports, from the
//! slant ranges of its beams to the scenario's seabed.
//!
//! # Design
//! - Beams: `janus` (four beams at `beam_angle_deg` from the vehicle's vertical, forward, aft,
//!   starboard and port, as a 30 deg Janus DVL) or `vertical` (one beam straight down in the
//!   body frame). Each beam is rotated to NED with the vehicle's attitude and marched from the
//!   vehicle in steps of at most 1 m until it is below the seabed, then the crossing is refined
//!   by bisection to 1 mm.
//! - A beam returns when it meets the seabed within `max_range_m` inside the grid (no NODATA).
//!   Its range gets white noise of `noise_std_m` (seeded ChaCha8). The altitude is the mean of
//!   the returning beams' vertical components (range times the beam's NED down cosine), the
//!   NED-vertical altitude the firmware expects.
//! - Bottom lock needs three of the four Janus beams (one for `vertical`), and holds outside
//!   the `dropouts_s` windows; otherwise the frame's altitude is `None`.

use crate::environment::standard_normal;
use crate::plant::kinematics::EulerTrig;
use crate::seabed::SeabedGrid;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Beam geometry of the DVL.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum DvlBeams {
    /// Four beams at `beam_angle_deg` from the vertical (forward, aft, starboard, port).
    #[default]
    Janus,
    /// One beam along the body's vertical.
    Vertical,
}

/// DVL configuration (serde; a scenario embeds it as `[dvl]`, used with a `[seabed]`).
///
/// ```toml
/// [dvl]
/// beams = "janus"
/// max_range_m = 200.0
/// noise_std_m = 0.05
/// dropouts_s = [[100.0, 120.0]]
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DvlConfig {
    /// Beam geometry; default `janus`.
    pub beams: DvlBeams,
    /// Janus beam angle from the vertical, degrees, (0, 60]; default 30.
    pub beam_angle_deg: f64,
    /// Largest slant range with bottom lock, m, (0, 1000]; default 200 (a 300 kHz DVL).
    pub max_range_m: f64,
    /// White-noise standard deviation of each beam's range, m, [0, 10]; default 0.
    pub noise_std_m: f64,
    /// RNG seed of the range noise.
    pub seed: u64,
    /// Windows `[start, end)` of simulated time, s, without bottom lock (0 <= start < end,
    /// in increasing order, not overlapping).
    pub dropouts_s: Vec<[f64; 2]>,
}

impl Default for DvlConfig {
    fn default() -> Self {
        Self {
            beams: DvlBeams::Janus,
            beam_angle_deg: 30.0,
            max_range_m: 200.0,
            noise_std_m: 0.0,
            seed: 0,
            dropouts_s: Vec::new(),
        }
    }
}

impl DvlConfig {
    /// Checks every value; the message names the field (with index), value and range.
    pub fn check(&self) -> Result<(), String> {
        let range = |field: &str, v: f64, ok: bool, why: &str| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(format!("dvl.{field} = {v} is out of range {why}"))
            }
        };
        let a = self.beam_angle_deg;
        range("beam_angle_deg", a, a > 0.0 && a <= 60.0, "(0, 60]")?;
        let r = self.max_range_m;
        range("max_range_m", r, r > 0.0 && r <= 1000.0, "(0, 1000]")?;
        let n = self.noise_std_m;
        range("noise_std_m", n, (0.0..=10.0).contains(&n), "[0, 10]")?;
        let mut last_end = 0.0;
        for (i, w) in self.dropouts_s.iter().enumerate() {
            let field = format!("dropouts_s[{i}][0]");
            range(
                &field,
                w[0],
                w[0] >= last_end,
                &format!("[{last_end}, inf) (after the previous window)"),
            )?;
            let field = format!("dropouts_s[{i}][1]");
            range(&field, w[1], w[1] > w[0], &format!("({}, inf)", w[0]))?;
            last_end = w[1];
        }
        Ok(())
    }
}

/// The DVL of a run: configuration, beam directions and the noise stream.
#[derive(Debug, Clone)]
pub struct Dvl {
    config: DvlConfig,
    beams_body: Vec<Vector3<f64>>,
    rng: ChaCha8Rng,
}

/// Largest march step along a beam, m.
const MARCH_STEP_M: f64 = 1.0;
/// Bisection tolerance of a beam's range, m.
const RANGE_TOLERANCE_M: f64 = 1e-3;

impl Dvl {
    /// A DVL with a checked configuration.
    pub fn new(config: &DvlConfig) -> Self {
        let (s, c) = config.beam_angle_deg.to_radians().sin_cos();
        let beams_body = match config.beams {
            DvlBeams::Janus => vec![
                Vector3::new(s, 0.0, c),
                Vector3::new(-s, 0.0, c),
                Vector3::new(0.0, s, c),
                Vector3::new(0.0, -s, c),
            ],
            DvlBeams::Vertical => vec![Vector3::new(0.0, 0.0, 1.0)],
        };
        Self {
            config: config.clone(),
            beams_body,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
        }
    }

    /// Beams needed for bottom lock.
    fn beams_for_lock(&self) -> usize {
        match self.config.beams {
            DvlBeams::Janus => 3,
            DvlBeams::Vertical => 1,
        }
    }

    /// The altitude (m, along the NED vertical) the DVL reports at time `t_s` for a vehicle at
    /// `eta` (NED position and Euler angles) over `seabed`; `None` without bottom lock.
    pub fn measure(&mut self, t_s: f64, eta: &[f64; 6], seabed: &SeabedGrid) -> Option<f64> {
        let rot = EulerTrig::from_eta(&nalgebra::Vector6::from_column_slice(eta)).rotation();
        let p = Vector3::new(eta[0], eta[1], eta[2]);
        let mut sum = 0.0;
        let mut count = 0usize;
        for b in &self.beams_body {
            let d = rot * b;
            let Some(range) = beam_range(&p, &d, self.config.max_range_m, seabed) else {
                continue;
            };
            // One draw per returning beam (the stream stays reproducible for a given path).
            let noise = if self.config.noise_std_m > 0.0 {
                self.config.noise_std_m * standard_normal(&mut self.rng)
            } else {
                0.0
            };
            sum += (range + noise) * d[2];
            count += 1;
        }
        let dropped = self
            .config
            .dropouts_s
            .iter()
            .any(|w| (w[0]..w[1]).contains(&t_s));
        (count >= self.beams_for_lock() && !dropped).then(|| sum / count as f64)
    }
}

/// Height of the point `p + r d` above the seabed (m, positive above it); `None` outside the
/// grid or over NODATA.
fn clearance(p: &Vector3<f64>, d: &Vector3<f64>, r: f64, seabed: &SeabedGrid) -> Option<f64> {
    let q = p + d * r;
    seabed.depth_at(q[0], q[1]).ok().map(|z| z - q[2])
}

/// Slant range along the unit NED direction `d` from `p` to the seabed, within `max_m`.
pub fn beam_range(
    p: &Vector3<f64>,
    d: &Vector3<f64>,
    max_m: f64,
    seabed: &SeabedGrid,
) -> Option<f64> {
    if d[2] <= 0.0 {
        return None;
    }
    let mut lo = 0.0;
    if clearance(p, d, lo, seabed)? <= 0.0 {
        return Some(0.0);
    }
    let mut hi = lo;
    loop {
        if hi >= max_m {
            return None;
        }
        hi = (lo + MARCH_STEP_M).min(max_m);
        if clearance(p, d, hi, seabed)? <= 0.0 {
            break;
        }
        lo = hi;
    }
    while hi - lo > RANGE_TOLERANCE_M {
        let mid = 0.5 * (lo + hi);
        match clearance(p, d, mid, seabed) {
            Some(c) if c > 0.0 => lo = mid,
            _ => hi = mid,
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plane seabed: depth = 100 + tan(slope) * east over 0..1000 m, 10 m cells.
    fn sloped(slope_deg: f64) -> SeabedGrid {
        let t = slope_deg.to_radians().tan();
        let rows: Vec<Vec<f64>> = (0..101)
            .map(|_| (0..101).map(|i| -(100.0 + t * 10.0 * i as f64)).collect())
            .collect();
        SeabedGrid::from_rows("t", 0.0, 0.0, 10.0, &rows).unwrap()
    }

    #[test]
    fn level_vehicle_over_flat_seabed_reads_its_height() {
        let g = sloped(0.0);
        for beams in [DvlBeams::Janus, DvlBeams::Vertical] {
            let mut dvl = Dvl::new(&DvlConfig {
                beams,
                ..DvlConfig::default()
            });
            let a = dvl
                .measure(0.0, &[500.0, 500.0, 60.0, 0.0, 0.0, 0.7], &g)
                .unwrap();
            assert!((a - 40.0).abs() < 2e-3, "{beams:?}: {a}");
        }
    }

    /// Over a plane sloping 10 deg down to the east, a beam tilted by b from the vertical
    /// towards the deeper side meets it at r = h_v cos(s) / cos(b + s), one towards the
    /// shallower side at r = h_v cos(s) / cos(b - s) (h_v: vertical height above the plane).
    #[test]
    fn slant_range_over_a_slope_matches_the_closed_form() {
        let s = 10f64.to_radians();
        let g = sloped(10.0);
        let (n, e, down) = (500.0, 500.0, 100.0);
        let h_v = 100.0 + s.tan() * e - down; // vertical height above the seabed
        let b = 30f64.to_radians();
        let d_deep = Vector3::new(0.0, b.sin(), b.cos());
        let d_shallow = Vector3::new(0.0, -b.sin(), b.cos());
        let p = Vector3::new(n, e, down);
        let r_deep = beam_range(&p, &d_deep, 500.0, &g).unwrap();
        let r_shallow = beam_range(&p, &d_shallow, 500.0, &g).unwrap();
        assert!(
            (r_deep - h_v * s.cos() / (b + s).cos()).abs() < 2e-3,
            "{r_deep}"
        );
        assert!(
            (r_shallow - h_v * s.cos() / (b - s).cos()).abs() < 2e-3,
            "{r_shallow}"
        );
        // The mean vertical component of a symmetric pair is not h_v on a slope: the model
        // reports what a DVL would, and it is within a few per cent here.
        let v = 0.5 * (r_deep * d_deep[2] + r_shallow * d_shallow[2]);
        let closed = 0.5 * h_v * s.cos() * b.cos() * (1.0 / (b - s).cos() + 1.0 / (b + s).cos());
        assert!((v - closed).abs() < 2e-3);
    }

    #[test]
    fn no_lock_beyond_range_in_dropouts_or_pointing_up() {
        let g = sloped(0.0);
        let mut dvl = Dvl::new(&DvlConfig {
            max_range_m: 50.0,
            ..DvlConfig::default()
        });
        // 40 m below the vehicle, beams at 30 deg: 46.2 m slant, inside 50 m.
        assert!(dvl
            .measure(0.0, &[500.0, 500.0, 60.0, 0.0, 0.0, 0.0], &g)
            .is_some());
        // 45 m: 52 m slant, beyond.
        assert!(dvl
            .measure(0.0, &[500.0, 500.0, 55.0, 0.0, 0.0, 0.0], &g)
            .is_none());
        let cfg = DvlConfig {
            dropouts_s: vec![[10.0, 30.0]],
            ..DvlConfig::default()
        };
        let mut dvl = Dvl::new(&cfg);
        let eta = [500.0, 500.0, 60.0, 0.0, 0.0, 0.0];
        assert!(dvl.measure(9.9, &eta, &g).is_some());
        assert!(dvl.measure(10.0, &eta, &g).is_none());
        assert!(dvl.measure(29.9, &eta, &g).is_none());
        assert!(dvl.measure(30.0, &eta, &g).is_some());
        assert_eq!(
            beam_range(
                &Vector3::new(500.0, 500.0, 60.0),
                &Vector3::new(0.0, 0.0, -1.0),
                100.0,
                &g
            ),
            None
        );
    }

    #[test]
    fn noise_has_the_configured_spread() {
        let g = sloped(0.0);
        let cfg = DvlConfig {
            beams: DvlBeams::Vertical,
            noise_std_m: 0.2,
            seed: 7,
            ..DvlConfig::default()
        };
        let mut dvl = Dvl::new(&cfg);
        let eta = [500.0, 500.0, 60.0, 0.0, 0.0, 0.0];
        let xs: Vec<f64> = (0..4000)
            .map(|_| dvl.measure(0.0, &eta, &g).unwrap() - 40.0)
            .collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let std = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64).sqrt();
        assert!(
            mean.abs() < 0.02 && (std - 0.2).abs() < 0.01,
            "{mean} {std}"
        );
    }

    #[test]
    fn bad_values_are_named() {
        let bad = DvlConfig {
            max_range_m: 0.0,
            ..DvlConfig::default()
        };
        assert_eq!(
            bad.check().unwrap_err(),
            "dvl.max_range_m = 0 is out of range (0, 1000]"
        );
        let bad = DvlConfig {
            dropouts_s: vec![[10.0, 20.0], [15.0, 30.0]],
            ..DvlConfig::default()
        };
        assert_eq!(
            bad.check().unwrap_err(),
            "dvl.dropouts_s[1][0] = 15 is out of range [20, inf) (after the previous window)"
        );
        assert!(DvlConfig::default().check().is_ok());
    }
}
