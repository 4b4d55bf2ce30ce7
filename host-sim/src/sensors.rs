//! Sensor model: plant state to `protocol::SensorFrame`, ideal by default, with optional
//! per-channel white noise, constant bias and latency from a seeded RNG.
//!
//! # Design
//! - Channels: position (NED, m), attitude (roll, pitch, yaw, rad), velocity (body u, v, w
//!   over ground, m/s, what a DVL bottom-lock gives), rates (body p, q, r, rad/s) and the
//!   water-track velocity (body u, v, w relative to the water, `nu - R^T v_c` with the current
//!   at the sample time, what a DVL water track gives). `water_track = false` leaves the
//!   frame's water-track field `None` (a navigation system without it).
//! - Latency `k` (control periods): the frame sent at step j carries the true value of step
//!   j - k (the first sample until k samples exist) and the current `time_ms`, as a delayed
//!   sensor that the autopilot cannot detect. Noise and bias are added to the delayed value.
//! - Each channel draws from its own ChaCha8 stream (`seed`, stream = channel index), so
//!   enabling noise on one channel does not change another channel's realisation.
//! - Attitude is wrapped to (-pi, pi] after noise; the plant integrates unwrapped angles.
//! - f64 internally, rounded to the wire's f32 at the end; `time_ms` is the rounded
//!   simulated time, saturating at `u32::MAX` (49.7 days).
#![warn(missing_docs)]

use std::collections::VecDeque;

use nalgebra::Vector3;
use protocol::{valid, SensorFrame};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::environment::standard_normal;
use crate::plant::dynamics::relative_velocity;
use crate::plant::kinematics::{wrap_angle, EulerTrig};
use crate::plant::State;

/// Largest accepted latency, control periods.
pub const MAX_LATENCY_PERIODS: u32 = 1000;

/// Error model of one 3-axis channel (serde; all fields default to zero = ideal).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ChannelConfig {
    /// White-noise standard deviation per axis, channel units (>= 0).
    pub noise_std: [f64; 3],
    /// Constant bias per axis, channel units (finite).
    pub bias: [f64; 3],
    /// Latency in control periods (0..=1000).
    pub latency_periods: u32,
}

/// Sensor error configuration (serde; a scenario embeds it as `[sensors]`).
///
/// ```toml
/// [sensors]
/// seed = 42
/// position = { noise_std = [0.5, 0.5, 0.1], latency_periods = 2 }
/// attitude = { bias = [0.0, 0.005, 0.0] }
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// RNG seed (ChaCha8).
    pub seed: u64,
    /// Position (north, east, down), m.
    pub position: ChannelConfig,
    /// Attitude (roll, pitch, yaw), rad.
    pub attitude: ChannelConfig,
    /// Body velocity over ground (u, v, w), m/s.
    pub velocity: ChannelConfig,
    /// Body rates (p, q, r), rad/s.
    pub rates: ChannelConfig,
    /// Body velocity through the water (u, v, w), m/s.
    pub water_velocity: ChannelConfig,
    /// Whether the frames carry the water-track velocity (default true).
    pub water_track: bool,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            position: ChannelConfig::default(),
            attitude: ChannelConfig::default(),
            velocity: ChannelConfig::default(),
            rates: ChannelConfig::default(),
            water_velocity: ChannelConfig::default(),
            water_track: true,
        }
    }
}

/// A sensor configuration value is invalid.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SensorError {
    /// The named field is NaN, infinite or outside its range.
    #[error(
        "sensor parameter `{field}{}` = {value} is out of range ({expected})",
        crate::environment::index_suffix(*index)
    )]
    OutOfRange {
        /// Dotted field name, e.g. `position.noise_std`.
        field: &'static str,
        /// Axis index into the field's array (`None` for a scalar).
        index: Option<usize>,
        /// Its value.
        value: f64,
        /// The documented range.
        expected: &'static str,
    },
}

const CHANNELS: [&str; 5] = [
    "position",
    "attitude",
    "velocity",
    "rates",
    "water_velocity",
];

/// The sensor model's state: RNG streams and the latency histories.
#[derive(Debug, Clone)]
pub struct SensorModel {
    config: SensorConfig,
    rngs: [ChaCha8Rng; 5],
    history: [VecDeque<[f64; 3]>; 5],
}

impl SensorModel {
    /// Validates `config` and seeds the RNG streams.
    pub fn new(config: &SensorConfig) -> Result<Self, SensorError> {
        let channels = config.channels();
        for (name, ch) in CHANNELS.iter().zip(&channels) {
            let err = |field: &'static str, index, value: f64, expected: &'static str| {
                Err(SensorError::OutOfRange {
                    field,
                    index,
                    value,
                    expected,
                })
            };
            // `&'static` field names per channel for the error.
            let (noise_name, bias_name, lat_name) = field_names(name);
            for (k, v) in ch.noise_std.into_iter().enumerate() {
                if !(v.is_finite() && v >= 0.0) {
                    return err(noise_name, Some(k), v, "finite, >= 0");
                }
            }
            for (k, v) in ch.bias.into_iter().enumerate() {
                if !v.is_finite() {
                    return err(bias_name, Some(k), v, "finite");
                }
            }
            if ch.latency_periods > MAX_LATENCY_PERIODS {
                let lat = f64::from(ch.latency_periods);
                return err(lat_name, None, lat, "0..=1000");
            }
        }
        let rng = |stream: u64| {
            let mut r = ChaCha8Rng::seed_from_u64(config.seed);
            r.set_stream(stream);
            r
        };
        Ok(Self {
            config: *config,
            rngs: [rng(0), rng(1), rng(2), rng(3), rng(4)],
            history: Default::default(),
        })
    }

    /// An ideal sensor model (no noise, bias or latency).
    pub fn ideal() -> Self {
        Self {
            config: SensorConfig::default(),
            rngs: std::array::from_fn(|i| ChaCha8Rng::seed_from_u64(i as u64)),
            history: Default::default(),
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Builds the frame for control step `seq` at simulated time `time_s` from the plant
    /// state and the current at that time, NED m/s (call once per control period, in order).
    pub fn measure(
        &mut self,
        seq: u32,
        time_s: f64,
        state: &State,
        current_ned_mps: &Vector3<f64>,
    ) -> SensorFrame {
        let truth = truth_channels(state, current_ned_mps);
        let cfgs = self.config.channels();
        let mut out = [[0.0f64; 3]; 5];
        for (i, cfg) in cfgs.iter().enumerate() {
            let hist = &mut self.history[i];
            let keep = cfg.latency_periods as usize + 1;
            hist.push_back(truth[i]);
            while hist.len() > keep {
                hist.pop_front();
            }
            // Oldest retained sample: exactly `latency` periods old once the buffer is full.
            let delayed = hist.front().copied().unwrap_or(truth[i]);
            for (k, o) in out[i].iter_mut().enumerate() {
                let noise = if cfg.noise_std[k] > 0.0 {
                    cfg.noise_std[k] * standard_normal(&mut self.rngs[i])
                } else {
                    0.0
                };
                *o = delayed[k] + cfg.bias[k] + noise;
            }
        }
        for a in &mut out[1] {
            *a = wrap_angle(*a);
        }
        frame(seq, time_s, &out, self.config.water_track)
    }
}

impl SensorConfig {
    fn channels(&self) -> [ChannelConfig; 5] {
        [
            self.position,
            self.attitude,
            self.velocity,
            self.rates,
            self.water_velocity,
        ]
    }
}

fn field_names(channel: &str) -> (&'static str, &'static str, &'static str) {
    match channel {
        "position" => (
            "position.noise_std",
            "position.bias",
            "position.latency_periods",
        ),
        "attitude" => (
            "attitude.noise_std",
            "attitude.bias",
            "attitude.latency_periods",
        ),
        "velocity" => (
            "velocity.noise_std",
            "velocity.bias",
            "velocity.latency_periods",
        ),
        "rates" => ("rates.noise_std", "rates.bias", "rates.latency_periods"),
        _ => (
            "water_velocity.noise_std",
            "water_velocity.bias",
            "water_velocity.latency_periods",
        ),
    }
}

/// True channel values `[position, attitude, velocity, rates, water velocity]` of a state
/// under the current `current_ned_mps`.
fn truth_channels(s: &State, current_ned_mps: &Vector3<f64>) -> [[f64; 3]; 5] {
    let e = &s.eta;
    let n = &s.nu;
    let rot = EulerTrig::from_eta(e).rotation();
    let nr = relative_velocity(&rot, n, current_ned_mps);
    [
        [e[0], e[1], e[2]],
        [e[3], e[4], e[5]],
        [n[0], n[1], n[2]],
        [n[3], n[4], n[5]],
        [nr[0], nr[1], nr[2]],
    ]
}

#[allow(clippy::cast_possible_truncation)] // f64 -> f32 is the wire format's precision
fn to_f32(v: &[f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// Simulated time in s to the wire's milliseconds (rounded, saturating, 0 for t < 0 or NaN).
pub fn time_ms(time_s: f64) -> u32 {
    let ms = (time_s * 1000.0).round();
    if ms.is_nan() || ms <= 0.0 {
        0
    } else if ms >= f64::from(u32::MAX) {
        u32::MAX
    } else {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // range checked
        let v = ms as u32;
        v
    }
}

fn frame(seq: u32, time_s: f64, ch: &[[f64; 3]; 5], water_track: bool) -> SensorFrame {
    SensorFrame {
        altitude_m: None,
        seq,
        time_ms: time_ms(time_s),
        position_ned_m: to_f32(&ch[0]),
        attitude_rad: to_f32(&ch[1]),
        velocity_body_mps: to_f32(&ch[2]),
        water_velocity_body_mps: water_track.then(|| to_f32(&ch[4])),
        rates_body_radps: to_f32(&ch[3]),
        valid: valid::ALL,
    }
}

/// The ideal frame of a state under the current `current_ned_mps` (no errors; attitude
/// wrapped to (-pi, pi]; with the water track).
pub fn ideal_frame(
    seq: u32,
    time_s: f64,
    state: &State,
    current_ned_mps: &Vector3<f64>,
) -> SensorFrame {
    let mut ch = truth_channels(state, current_ned_mps);
    for a in &mut ch[1] {
        *a = wrap_angle(*a);
    }
    frame(seq, time_s, &ch, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(k: f64) -> State {
        State::from_arrays(
            [10.0 + k, -5.0, 30.0, 0.01, -0.02, 3.0 + 0.2 * k],
            [1.5, 0.1, -0.05, 0.001, 0.002, 0.003 * k],
        )
    }

    #[test]
    fn ideal_frame_copies_the_state_and_wraps_yaw() {
        let s = state(2.0); // yaw 3.4 rad > pi
        let f = ideal_frame(7, 12.3456, &s, &Vector3::zeros());
        assert_eq!((f.seq, f.time_ms, f.valid), (7, 12346, valid::ALL));
        assert_eq!(f.position_ned_m, [12.0, -5.0, 30.0]);
        assert!((f64::from(f.attitude_rad[2]) - (3.4 - std::f64::consts::TAU)).abs() < 1e-6);
        assert_eq!(f.velocity_body_mps, [1.5, 0.1, -0.05]);
        let mut ideal = SensorModel::ideal();
        assert_eq!(ideal.measure(7, 12.3456, &s, &Vector3::zeros()), f);
    }

    #[test]
    fn latency_delays_by_whole_periods_and_bias_adds() {
        let cfg = SensorConfig {
            position: ChannelConfig {
                latency_periods: 3,
                bias: [1.0, 0.0, -0.5],
                ..Default::default()
            },
            ..Default::default()
        };
        let mut m = SensorModel::new(&cfg).unwrap();
        for k in 0..10 {
            let f = m.measure(
                k,
                f64::from(k) * 0.1,
                &state(f64::from(k)),
                &Vector3::zeros(),
            );
            let src = f64::from(k.saturating_sub(3));
            assert_eq!(f64::from(f.position_ned_m[0]), 10.0 + src + 1.0);
            assert_eq!(f.position_ned_m[2], 29.5);
            // Undelayed channels are current; the timestamp is current.
            assert_eq!(f.attitude_rad[0], 0.01);
            assert_eq!(f.time_ms, k * 100);
        }
    }

    #[test]
    fn noise_has_its_standard_deviation_is_reproducible_and_channels_are_independent() {
        let mut cfg = SensorConfig {
            seed: 9,
            velocity: ChannelConfig {
                noise_std: [0.02, 0.0, 0.05],
                ..Default::default()
            },
            ..Default::default()
        };
        let s = state(0.0);
        let run = |cfg: &SensorConfig| {
            let mut m = SensorModel::new(cfg).unwrap();
            (0..20_000)
                .map(|k| m.measure(k, 0.0, &s, &Vector3::zeros()))
                .collect::<Vec<_>>()
        };
        let a = run(&cfg);
        let n = a.len() as f64;
        let std = |i: usize, mean: f64| {
            (a.iter()
                .map(|f| (f64::from(f.velocity_body_mps[i]) - mean).powi(2))
                .sum::<f64>()
                / n)
                .sqrt()
        };
        assert!((std(0, 1.5) - 0.02).abs() < 0.001);
        assert!((std(2, -0.05) - 0.05).abs() < 0.0025);
        assert!(a.iter().all(|f| f.velocity_body_mps[1] == 0.1));
        assert_eq!(run(&cfg), a);
        // Turning on position noise leaves the velocity realisation unchanged.
        cfg.position.noise_std = [1.0; 3];
        let b = run(&cfg);
        assert!(a
            .iter()
            .zip(&b)
            .all(|(x, y)| x.velocity_body_mps == y.velocity_body_mps));
        assert!(a
            .iter()
            .zip(&b)
            .any(|(x, y)| x.position_ned_m != y.position_ned_m));
    }

    #[test]
    fn bad_config_names_the_field() {
        let mut cfg = SensorConfig::default();
        cfg.rates.noise_std[1] = -1.0;
        let e = SensorModel::new(&cfg).unwrap_err();
        assert!(
            e.to_string().contains("rates.noise_std") && e.to_string().contains("-1"),
            "{e}"
        );
        let parsed: SensorConfig = toml::from_str(
            "seed = 42\nposition = { noise_std = [0.5, 0.5, 0.1], latency_periods = 2 }\n",
        )
        .unwrap();
        assert_eq!(parsed.position.latency_periods, 2);
        assert!(toml::from_str::<SensorConfig>("gps = {}").is_err());
        assert_eq!(time_ms(-1.0), 0);
        assert_eq!(time_ms(1e12), u32::MAX);
    }
}
