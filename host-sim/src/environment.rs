//! Ocean current: a uniform 3-D NED current, constant or slowly varying.
//!
//! The plant sees the current only through the water-relative velocity
//! `nu_r = nu - (R^T v_c, 0)` (Fossen (2011) section 8.3; Fossen, "How to incorporate wind,
//! waves and ocean currents in the marine craft equations of motion", MCMC 2012), see
//! `plant::dynamics`.
//!
//! # Design
//! - Variations are sampled at every RK4 stage with an analytic (sinusoid) or piecewise-linear
//!   (Gauss-Markov) time history, so the current and its time derivative are defined at every
//!   stage time and the integrator sees a continuous current.
//! - The Gauss-Markov process is the exact discretisation of a first-order Gauss-Markov
//!   (Ornstein-Uhlenbeck) process `x_dot = -x / T + w` (the current-speed model of Fossen
//!   (2011) section 8.3, `V_c_dot + mu V_c = w`, with mu = 1/T), on its own knot grid
//!   (`knot_interval_s`), linearly interpolated between knots. The realisation
//!   therefore depends on the seed and the knot grid only, not on the control rate or the
//!   number of plant sub-steps. It starts at zero deviation (the current starts at its mean).
//! - Samples must be requested at non-decreasing times (the plant's RK4 stage times are);
//!   an earlier time is evaluated on the current knot interval (linear extrapolation). The
//!   plant uses [`OceanCurrent::step_samples`], which keeps all stages of one RK4 step on
//!   one linear segment.
#![warn(missing_docs)]

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Scenario configuration of the ocean current (serde; embed as a `[current]` table).
///
/// ```toml
/// [current]
/// velocity_ned_mps = [0.2, -0.1, 0.0]
/// [current.variation]
/// model = "gauss_markov"
/// sigma_ned_mps = [0.05, 0.05, 0.0]
/// time_constant_s = 300.0
/// seed = 7
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CurrentConfig {
    /// Mean current velocity over ground (north, east, down), m/s; default zero.
    #[serde(default)]
    pub velocity_ned_mps: [f64; 3],
    /// Time variation about the mean; default none.
    #[serde(default)]
    pub variation: CurrentVariation,
}

/// Time variation of the current about its mean.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum CurrentVariation {
    /// Constant current.
    #[default]
    Constant,
    /// `v_c(t) = mean + amplitude sin(2 pi t / period + phase)` per axis.
    Sinusoid {
        /// Amplitude per NED axis, m/s (finite).
        amplitude_ned_mps: [f64; 3],
        /// Period, s (> 0).
        period_s: f64,
        /// Phase at t = 0, rad (finite; default 0).
        #[serde(default)]
        phase_rad: f64,
    },
    /// First-order Gauss-Markov deviation per axis with stationary standard deviation
    /// `sigma_ned_mps` and correlation time `time_constant_s`.
    GaussMarkov {
        /// Stationary standard deviation per NED axis, m/s (>= 0).
        sigma_ned_mps: [f64; 3],
        /// Correlation time constant, s (> 0).
        time_constant_s: f64,
        /// Knot spacing of the piecewise-linear realisation, s (> 0; default 1 s, keep it well
        /// below `time_constant_s`).
        #[serde(default = "default_knot_interval")]
        knot_interval_s: f64,
        /// RNG seed (ChaCha8).
        seed: u64,
    },
}

fn default_knot_interval() -> f64 {
    1.0
}

/// A current configuration value is invalid.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CurrentError {
    /// The named field is NaN, infinite or outside its documented range.
    #[error(
        "current parameter `{field}{}` = {value} is out of range ({expected})",
        index_suffix(*index)
    )]
    OutOfRange {
        /// Field name, e.g. `variation.period_s`.
        field: &'static str,
        /// Index into an array field (north 0, east 1, down 2).
        index: Option<usize>,
        /// Its value.
        value: f64,
        /// The documented range.
        expected: &'static str,
    },
}

/// The current and its time derivative at one instant, NED frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurrentSample {
    /// Current velocity over ground, m/s, NED.
    pub velocity_ned_mps: Vector3<f64>,
    /// Its time derivative, m/s^2, NED.
    pub acceleration_ned_mps2: Vector3<f64>,
}

impl CurrentSample {
    /// A constant current (zero acceleration).
    pub fn constant(velocity_ned_mps: [f64; 3]) -> Self {
        Self {
            velocity_ned_mps: Vector3::from(velocity_ned_mps),
            acceleration_ned_mps2: Vector3::zeros(),
        }
    }
}

#[derive(Debug, Clone)]
struct GaussMarkov {
    rng: ChaCha8Rng,
    /// Knot spacing, s.
    dt: f64,
    /// One-knot decay exp(-dt / T).
    phi: f64,
    /// Innovation standard deviation per axis, sigma sqrt(1 - phi^2).
    q: Vector3<f64>,
    /// Index of the knot at the start of the current interval.
    k: u64,
    x0: Vector3<f64>,
    x1: Vector3<f64>,
}

impl GaussMarkov {
    fn draw(&mut self) -> Vector3<f64> {
        // Exact discretisation of x_dot = -x/T + w: x_{k+1} = phi x_k + q xi, xi ~ N(0, 1).
        let xi = Vector3::new(
            standard_normal(&mut self.rng),
            standard_normal(&mut self.rng),
            standard_normal(&mut self.rng),
        );
        self.x1 * self.phi + self.q.component_mul(&xi)
    }
}

/// The ocean current as a function of time (one realisation).
#[derive(Debug, Clone)]
pub struct OceanCurrent {
    mean: Vector3<f64>,
    variation: CurrentVariation,
    gm: Option<GaussMarkov>,
}

/// `[i]` for an array element, nothing for a scalar.
pub fn index_suffix(index: Option<usize>) -> String {
    index.map_or_else(String::new, |i| format!("[{i}]"))
}

fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), CurrentError> {
    check_at(field, None, value, ok, expected)
}

fn check_at(
    field: &'static str,
    index: Option<usize>,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), CurrentError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(CurrentError::OutOfRange {
            field,
            index,
            value,
            expected,
        })
    }
}

impl OceanCurrent {
    /// Validates `config` and builds the current (seeding the Gauss-Markov RNG).
    pub fn new(config: &CurrentConfig) -> Result<Self, CurrentError> {
        for (k, v) in config.velocity_ned_mps.into_iter().enumerate() {
            let ok = v.abs() <= 10.0;
            check_at("velocity_ned_mps", Some(k), v, ok, "finite, |v| <= 10 m/s")?;
        }
        let mean = Vector3::from(config.velocity_ned_mps);
        let gm = match config.variation {
            CurrentVariation::Constant => None,
            CurrentVariation::Sinusoid {
                amplitude_ned_mps,
                period_s,
                phase_rad,
            } => {
                for (k, v) in amplitude_ned_mps.into_iter().enumerate() {
                    check_at(
                        "variation.amplitude_ned_mps",
                        Some(k),
                        v,
                        v.abs() <= 10.0,
                        "|a| <= 10 m/s",
                    )?;
                }
                check("variation.period_s", period_s, period_s > 0.0, "> 0 s")?;
                check("variation.phase_rad", phase_rad, true, "finite")?;
                None
            }
            CurrentVariation::GaussMarkov {
                sigma_ned_mps,
                time_constant_s,
                knot_interval_s,
                seed,
            } => {
                for (k, v) in sigma_ned_mps.into_iter().enumerate() {
                    check_at(
                        "variation.sigma_ned_mps",
                        Some(k),
                        v,
                        (0.0..=10.0).contains(&v),
                        "0..=10 m/s",
                    )?;
                }
                check(
                    "variation.time_constant_s",
                    time_constant_s,
                    time_constant_s > 0.0,
                    "> 0 s",
                )?;
                check(
                    "variation.knot_interval_s",
                    knot_interval_s,
                    knot_interval_s > 0.0,
                    "> 0 s",
                )?;
                let phi = (-knot_interval_s / time_constant_s).exp();
                let mut g = GaussMarkov {
                    rng: ChaCha8Rng::seed_from_u64(seed),
                    dt: knot_interval_s,
                    phi,
                    q: Vector3::from(sigma_ned_mps) * (1.0 - phi * phi).sqrt(),
                    k: 0,
                    x0: Vector3::zeros(),
                    x1: Vector3::zeros(),
                };
                g.x1 = g.draw();
                Some(g)
            }
        };
        Ok(Self {
            mean,
            variation: config.variation.clone(),
            gm,
        })
    }

    /// A constant current, m/s NED (not validated; for tests and simple set-ups).
    pub fn constant(velocity_ned_mps: [f64; 3]) -> Self {
        Self {
            mean: Vector3::from(velocity_ned_mps),
            variation: CurrentVariation::Constant,
            gm: None,
        }
    }

    /// The mean current, m/s NED.
    pub fn mean_ned_mps(&self) -> Vector3<f64> {
        self.mean
    }

    /// The current and its derivative at time `t_s` (call with non-decreasing times, see the
    /// module doc).
    pub fn sample(&mut self, t_s: f64) -> CurrentSample {
        self.sample_on_segment_of(t_s, t_s)
    }

    /// Samples at the RK4 stage times `t0`, `t0 + h/2`, `t0 + h` of one integration step.
    /// A Gauss-Markov current is evaluated on the one linear segment that contains the
    /// step's midpoint, so a step that ends exactly on a knot does not pick up the next
    /// segment's slope at its last stage (RK4 then integrates the linear current exactly).
    pub fn step_samples(&mut self, t0: f64, h: f64) -> [CurrentSample; 3] {
        let mid = t0 + 0.5 * h;
        [
            self.sample_on_segment_of(mid, t0),
            self.sample_on_segment_of(mid, mid),
            self.sample_on_segment_of(mid, t0 + h),
        ]
    }

    /// The current at `t_s`, on the Gauss-Markov segment that contains `t_segment`.
    fn sample_on_segment_of(&mut self, t_segment: f64, t_s: f64) -> CurrentSample {
        match (&self.variation, self.gm.as_mut()) {
            (
                CurrentVariation::Sinusoid {
                    amplitude_ned_mps,
                    period_s,
                    phase_rad,
                },
                _,
            ) => {
                let w = std::f64::consts::TAU / period_s;
                let (s, c) = (w * t_s + phase_rad).sin_cos();
                let a = Vector3::from(*amplitude_ned_mps);
                CurrentSample {
                    velocity_ned_mps: self.mean + a * s,
                    acceleration_ned_mps2: a * (w * c),
                }
            }
            (CurrentVariation::GaussMarkov { .. }, Some(g)) => {
                // Advance the knot interval until it contains t_segment.
                while t_segment >= (g.k + 1) as f64 * g.dt {
                    g.x0 = g.x1;
                    g.x1 = g.draw();
                    g.k += 1;
                }
                let t0 = g.k as f64 * g.dt;
                let slope = (g.x1 - g.x0) / g.dt;
                CurrentSample {
                    velocity_ned_mps: self.mean + g.x0 + slope * (t_s - t0),
                    acceleration_ned_mps2: slope,
                }
            }
            _ => CurrentSample {
                velocity_ned_mps: self.mean,
                acceleration_ned_mps2: Vector3::zeros(),
            },
        }
    }
}

/// One standard normal draw by the Box-Muller transform (rand 0.9 has no normal distribution
/// without `rand_distr`; this keeps the dependency list as it is).
pub(crate) fn standard_normal<R: Rng>(rng: &mut R) -> f64 {
    // u1 in (0, 1] so ln(u1) is finite.
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_markov_has_its_stationary_variance_and_correlation() {
        // Independent check: sample variance and lag-T autocorrelation of a long run against
        // sigma^2 and exp(-1).
        let cfg = CurrentConfig {
            velocity_ned_mps: [0.3, 0.0, 0.0],
            variation: CurrentVariation::GaussMarkov {
                sigma_ned_mps: [0.1, 0.0, 0.0],
                time_constant_s: 20.0,
                knot_interval_s: 1.0,
                seed: 3,
            },
        };
        let mut c = OceanCurrent::new(&cfg).unwrap();
        let n = 200_000usize;
        let xs: Vec<f64> = (0..n)
            .map(|k| c.sample(k as f64).velocity_ned_mps[0] - 0.3)
            .collect();
        let var = xs.iter().map(|x| x * x).sum::<f64>() / n as f64;
        let lag = 20usize;
        let cov = xs.iter().zip(&xs[lag..]).map(|(a, b)| a * b).sum::<f64>() / (n - lag) as f64;
        assert!((var.sqrt() - 0.1).abs() < 0.01, "std {}", var.sqrt());
        assert!(
            (cov / var - (-1.0f64).exp()).abs() < 0.05,
            "rho {}",
            cov / var
        );
        // Axes with sigma 0 do not move.
        assert_eq!(c.sample(n as f64 + 0.5).velocity_ned_mps[1], 0.0);
    }

    #[test]
    fn interpolated_current_is_continuous_and_its_slope_is_its_derivative() {
        let cfg = CurrentConfig {
            velocity_ned_mps: [0.0; 3],
            variation: CurrentVariation::GaussMarkov {
                sigma_ned_mps: [0.1, 0.1, 0.02],
                time_constant_s: 50.0,
                knot_interval_s: 2.0,
                seed: 1,
            },
        };
        let mut c = OceanCurrent::new(&cfg).unwrap();
        let h = 1e-3;
        let first = c.sample(0.0);
        let (mut prev, mut prev_slope) = (first.velocity_ned_mps, first.acceleration_ned_mps2);
        for k in 1..20_000 {
            let s = c.sample(k as f64 * h);
            // Continuity across knots: a step of h moves by at most max slope * h (a jump at a
            // knot would be of order sigma, four orders larger).
            let bound = prev_slope.norm().max(s.acceleration_ned_mps2.norm()) * h;
            assert!(
                (s.velocity_ned_mps - prev).norm() <= bound * 1.0001 + 1e-12,
                "t = {}",
                k as f64 * h
            );
            prev = s.velocity_ned_mps;
            prev_slope = s.acceleration_ned_mps2;
        }
    }

    #[test]
    fn sinusoid_derivative_matches_finite_difference_and_bad_config_is_named() {
        let cfg = CurrentConfig {
            velocity_ned_mps: [0.1, 0.2, 0.0],
            variation: CurrentVariation::Sinusoid {
                amplitude_ned_mps: [0.05, 0.0, 0.01],
                period_s: 60.0,
                phase_rad: 0.3,
            },
        };
        let mut c = OceanCurrent::new(&cfg).unwrap();
        let (t, h) = (17.0, 1e-4);
        let fd = (c.sample(t + h).velocity_ned_mps - c.sample(t - h).velocity_ned_mps) / (2.0 * h);
        assert!((fd - c.sample(t).acceleration_ned_mps2).norm() < 1e-9);
        let bad = CurrentConfig {
            variation: CurrentVariation::Sinusoid {
                amplitude_ned_mps: [0.0; 3],
                period_s: 0.0,
                phase_rad: 0.0,
            },
            ..cfg
        };
        let e = OceanCurrent::new(&bad).unwrap_err();
        assert!(e.to_string().contains("variation.period_s"), "{e}");
    }

    #[test]
    fn config_parses_from_toml() {
        let cfg: CurrentConfig = toml::from_str(
            "velocity_ned_mps = [0.2, -0.1, 0.0]\n[variation]\nmodel = \"gauss_markov\"\n\
             sigma_ned_mps = [0.05, 0.05, 0.0]\ntime_constant_s = 300.0\nseed = 7\n",
        )
        .unwrap();
        assert_eq!(
            cfg.variation,
            CurrentVariation::GaussMarkov {
                sigma_ned_mps: [0.05, 0.05, 0.0],
                time_constant_s: 300.0,
                knot_interval_s: 1.0,
                seed: 7
            }
        );
        assert!(toml::from_str::<CurrentConfig>("velocity_ned = [0.0, 0.0, 0.0]").is_err());
        let empty: CurrentConfig = toml::from_str("").unwrap();
        assert_eq!(empty, CurrentConfig::default());
    }
}
