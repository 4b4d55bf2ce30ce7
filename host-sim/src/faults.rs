//! Fault injection, set in a scenario's `[faults]` section: a [`Link`] wrapper that loses,
//! corrupts, duplicates and delays frames and silences the link during outages, and sensor
//! faults (NaN, infinity, spikes, frozen values, time going backwards) applied to a
//! `SensorFrame` before it is sent.
//!
//! ```toml
//! [faults]
//! seed = 7
//! up = { drop_rate = 0.05, byte_corruption_rate = 1e-3 }
//! down = { drop_rate = 0.05, byte_corruption_rate = 1e-3, duplicate_rate = 0.01 }
//! outages_s = [[60.0, 62.0]]
//! sensor = { nan_rate = 0.01, time_back_rate = 0.01 }
//! ```
//!
//! # Design
//! - Faults act on whole frames (split at the `0x00` delimiter), so every injected fault is
//!   countable and the receivers' counters can be checked against [`DirectionStats`].
//! - Byte corruption replaces a byte inside a frame by a different non-zero byte and never
//!   touches the delimiter, so one corrupted frame is exactly one damaged frame for the
//!   decoder (a lost delimiter is a frame drop, modelled by `drop_rate`).
//! - Delay is counted in host frames: a delayed frame is released after `delay_frames` more
//!   frames have been sent to the vehicle (one per control step in the loop).
//! - Outages `[t0, t1)` use the board time the runner passes to [`Link::board_time`]: every
//!   frame in either direction is lost while `t0 <= t < t1`. `board_time` itself is always
//!   forwarded, so the firmware's board-time watchdog sees time advance.
//! - Faults start when the runner calls [`FaultLink::activate`] (after the handshake and the
//!   uploads, which have no retry logic); before that the wrapper is transparent.
//! - Each fault class draws from its own ChaCha8 stream (`seed`; stream 0 up, 1 down,
//!   2 sensor), and a zero rate draws nothing, so a scenario without faults runs exactly as
//!   without the wrapper and a failing case replays from its seed.

use crate::link::{Link, LinkError};
use protocol::framing::DELIMITER;
use protocol::SensorFrame;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::time::Duration;

/// Link faults of one direction (serde; all fields default to zero = no fault).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DirectionFaults {
    /// Probability that a frame is lost, [0, 1].
    pub drop_rate: f64,
    /// Probability that a byte of a frame (delimiter excluded) is corrupted, [0, 1].
    pub byte_corruption_rate: f64,
    /// Probability that a frame is delivered twice, [0, 1].
    pub duplicate_rate: f64,
    /// Probability that a frame is delayed by `delay_frames`, [0, 1].
    pub delay_rate: f64,
    /// Delay of a delayed frame, host frames (0..=1000; default 0).
    pub delay_frames: u32,
}

impl DirectionFaults {
    fn enabled(&self) -> bool {
        self.drop_rate > 0.0
            || self.byte_corruption_rate > 0.0
            || self.duplicate_rate > 0.0
            || (self.delay_rate > 0.0 && self.delay_frames > 0)
    }
}

/// Sensor faults applied to each frame before it is sent (serde; default none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SensorFaultConfig {
    /// Probability per frame that one random value becomes NaN, [0, 1].
    pub nan_rate: f64,
    /// Probability per frame that one random value becomes +-infinity, [0, 1].
    pub inf_rate: f64,
    /// Probability per frame that `spike_magnitude` is added to one random value, [0, 1].
    pub spike_rate: f64,
    /// Spike size, channel units (finite; default 1e7, far outside every valid range).
    pub spike_magnitude: f64,
    /// Probability per frame that the navigation values freeze (repeat the last frame's
    /// values with a fresh `seq` and `time_ms`) for `freeze_frames` frames, [0, 1].
    pub freeze_rate: f64,
    /// Length of a freeze, frames (default 10).
    pub freeze_frames: u32,
    /// Probability per frame that `time_ms` goes back by `time_back_ms`, [0, 1].
    pub time_back_rate: f64,
    /// How far time goes back, ms (default 300).
    pub time_back_ms: u32,
}

impl Default for SensorFaultConfig {
    fn default() -> Self {
        Self {
            nan_rate: 0.0,
            inf_rate: 0.0,
            spike_rate: 0.0,
            spike_magnitude: 1e7,
            freeze_rate: 0.0,
            freeze_frames: 10,
            time_back_rate: 0.0,
            time_back_ms: 300,
        }
    }
}

/// The `[faults]` section of a scenario (serde; default: no faults).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FaultConfig {
    /// RNG seed (ChaCha8).
    pub seed: u64,
    /// Host to vehicle (sensor frames, requests).
    pub up: DirectionFaults,
    /// Vehicle to host (actuator commands, telemetry, acks).
    pub down: DirectionFaults,
    /// Outages `[t0, t1)`, s of simulated (board) time: both directions silent.
    pub outages_s: Vec<[f64; 2]>,
    /// Sensor faults.
    pub sensor: SensorFaultConfig,
}

/// A fault configuration value is invalid.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FaultError {
    /// The named field is NaN, infinite or outside its range.
    #[error("fault parameter `{field}` = {value} is out of range ({expected})")]
    OutOfRange {
        /// Field name, e.g. `up.drop_rate`.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The documented range.
        expected: &'static str,
    },
}

fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), FaultError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(FaultError::OutOfRange {
            field,
            value,
            expected,
        })
    }
}

fn check_rate(field: &'static str, p: f64) -> Result<(), FaultError> {
    check(field, p, (0.0..=1.0).contains(&p), "[0, 1]")
}

impl FaultConfig {
    /// True if any link fault (loss, corruption, duplication, delay, outage) is configured:
    /// then the runner tolerates missing replies.
    pub fn link_faults_enabled(&self) -> bool {
        self.up.enabled() || self.down.enabled() || !self.outages_s.is_empty()
    }

    /// Checks every rate, delay and outage.
    pub fn validate(&self) -> Result<(), FaultError> {
        let dirs = [
            (
                &self.up,
                [
                    "up.drop_rate",
                    "up.byte_corruption_rate",
                    "up.duplicate_rate",
                    "up.delay_rate",
                    "up.delay_frames",
                ],
            ),
            (
                &self.down,
                [
                    "down.drop_rate",
                    "down.byte_corruption_rate",
                    "down.duplicate_rate",
                    "down.delay_rate",
                    "down.delay_frames",
                ],
            ),
        ];
        for (d, [f0, f1, f2, f3, f4]) in dirs {
            check_rate(f0, d.drop_rate)?;
            check_rate(f1, d.byte_corruption_rate)?;
            check_rate(f2, d.duplicate_rate)?;
            check_rate(f3, d.delay_rate)?;
            let df = f64::from(d.delay_frames);
            check(f4, df, d.delay_frames <= 1000, "0..=1000")?;
        }
        for o in &self.outages_s {
            check("outages_s.t0", o[0], o[0] >= 0.0, ">= 0")?;
            check("outages_s.t1", o[1], o[1] > o[0], "> t0")?;
        }
        let s = &self.sensor;
        check_rate("sensor.nan_rate", s.nan_rate)?;
        check_rate("sensor.inf_rate", s.inf_rate)?;
        check_rate("sensor.spike_rate", s.spike_rate)?;
        check_rate("sensor.freeze_rate", s.freeze_rate)?;
        check_rate("sensor.time_back_rate", s.time_back_rate)?;
        check("sensor.spike_magnitude", s.spike_magnitude, true, "finite")?;
        Ok(())
    }
}

/// What the wrapper did to one direction. Every frame offered is delivered, dropped or lost
/// to an outage (or still held back by a delay); `delivered` counts copies.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct DirectionStats {
    /// Frames passed through untouched before [`FaultLink::activate`] (handshake, uploads).
    pub before_faults: u64,
    /// Frames offered by the sender while faults were active.
    pub frames_in: u64,
    /// Frames lost to `drop_rate`.
    pub dropped: u64,
    /// Frames lost to an outage.
    pub outage_lost: u64,
    /// Extra copies delivered by `duplicate_rate`.
    pub duplicated: u64,
    /// Frames held back by a delay.
    pub delayed: u64,
    /// Frame copies delivered to the receiver.
    pub delivered: u64,
    /// Delivered copies with at least one corrupted byte.
    pub corrupted: u64,
    /// Corrupted bytes in delivered copies.
    pub corrupted_bytes: u64,
    /// Per delivered copy, in delivery order: true if it was corrupted.
    pub delivery_log: Vec<bool>,
}

/// What the sensor-fault injector did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct SensorFaultStats {
    /// Frames with a NaN value.
    pub nan: u64,
    /// Frames with an infinite value.
    pub inf: u64,
    /// Frames with a spike.
    pub spikes: u64,
    /// Frames sent with frozen values.
    pub frozen: u64,
    /// Frames whose time went backwards.
    pub time_back: u64,
}

/// Everything injected in a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FaultStats {
    /// Host to vehicle.
    pub up: DirectionStats,
    /// Vehicle to host.
    pub down: DirectionStats,
    /// Sensor faults.
    pub sensor: SensorFaultStats,
}

/// One direction's fault state: RNG, delayed frames.
#[derive(Debug)]
struct Channel {
    cfg: DirectionFaults,
    rng: ChaCha8Rng,
    /// (release at host-frame count, frame bytes, corrupted).
    delayed: VecDeque<(u64, Vec<u8>, bool)>,
    stats: DirectionStats,
}

fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(stream);
    r
}

fn chance(rng: &mut ChaCha8Rng, p: f64) -> bool {
    p > 0.0 && rng.random::<f64>() < p
}

impl Channel {
    fn new(cfg: DirectionFaults, seed: u64, stream: u64) -> Self {
        Self {
            cfg,
            rng: rng(seed, stream),
            delayed: VecDeque::new(),
            stats: DirectionStats::default(),
        }
    }

    fn deliver(&mut self, frame: &[u8], corrupted: bool, out: &mut Vec<u8>) {
        out.extend_from_slice(frame);
        self.stats.delivered += 1;
        self.stats.corrupted += u64::from(corrupted);
        self.stats.delivery_log.push(corrupted);
    }

    /// Applies the faults to one complete frame (delimiter included); delivered bytes are
    /// appended to `out`. `now_frames` is the host-frame count.
    fn process(&mut self, frame: &[u8], in_outage: bool, now_frames: u64, out: &mut Vec<u8>) {
        self.stats.frames_in += 1;
        if in_outage {
            self.stats.outage_lost += 1;
            return;
        }
        if chance(&mut self.rng, self.cfg.drop_rate) {
            self.stats.dropped += 1;
            return;
        }
        let mut bytes = frame.to_vec();
        let mut bad = 0u64;
        if self.cfg.byte_corruption_rate > 0.0 {
            let body = bytes.len().saturating_sub(1);
            for b in bytes.iter_mut().take(body) {
                if chance(&mut self.rng, self.cfg.byte_corruption_rate) {
                    // A different non-zero byte: uniform over 1..=255 without the original.
                    let v: u8 = self.rng.random_range(1..=254);
                    *b = if v >= *b { v + 1 } else { v };
                    bad += 1;
                }
            }
        }
        self.stats.corrupted_bytes += bad;
        let copies = if chance(&mut self.rng, self.cfg.duplicate_rate) {
            self.stats.duplicated += 1;
            2
        } else {
            1
        };
        let delay = self.cfg.delay_frames > 0 && chance(&mut self.rng, self.cfg.delay_rate);
        for _ in 0..copies {
            if delay {
                self.stats.delayed += 1;
                let at = now_frames + u64::from(self.cfg.delay_frames);
                self.delayed.push_back((at, bytes.clone(), bad > 0));
            } else {
                // Copies of a corrupted frame count once each.
                self.deliver(&bytes, bad > 0, out);
            }
        }
    }

    /// Releases delayed frames that are due; during an outage they are lost.
    fn release(&mut self, in_outage: bool, now_frames: u64, out: &mut Vec<u8>) {
        while self.delayed.front().is_some_and(|d| d.0 <= now_frames) {
            if let Some((_, bytes, bad)) = self.delayed.pop_front() {
                if in_outage {
                    self.stats.outage_lost += 1;
                } else {
                    self.deliver(&bytes, bad, out);
                }
            }
        }
    }
}

/// A [`Link`] with injected faults (see the module documentation).
#[derive(Debug)]
pub struct FaultLink<L: Link> {
    inner: L,
    active: bool,
    outages_ms: Vec<[f64; 2]>,
    now_ms: u32,
    frames_sent: u64,
    up: Channel,
    down: Channel,
    /// Received bytes of a frame whose delimiter has not arrived yet.
    partial: Vec<u8>,
    scratch: Vec<u8>,
}

impl<L: Link> FaultLink<L> {
    /// Wraps `inner`; faults stay off until [`FaultLink::activate`].
    pub fn new(inner: L, cfg: &FaultConfig) -> Result<Self, FaultError> {
        cfg.validate()?;
        Ok(Self {
            inner,
            active: false,
            outages_ms: cfg
                .outages_s
                .iter()
                .map(|o| [o[0] * 1000.0, o[1] * 1000.0])
                .collect(),
            now_ms: 0,
            frames_sent: 0,
            up: Channel::new(cfg.up, cfg.seed, 0),
            down: Channel::new(cfg.down, cfg.seed, 1),
            partial: Vec::new(),
            scratch: Vec::new(),
        })
    }

    /// Starts injecting faults.
    pub fn activate(&mut self) {
        self.active = true;
    }

    /// The wrapped link.
    pub fn inner(&self) -> &L {
        &self.inner
    }

    /// What was injected so far, per direction (sensor statistics are kept by
    /// [`SensorFaults`]).
    pub fn stats(&self) -> (DirectionStats, DirectionStats) {
        (self.up.stats.clone(), self.down.stats.clone())
    }

    fn in_outage(&self) -> bool {
        let t = f64::from(self.now_ms);
        self.outages_ms.iter().any(|o| o[0] <= t && t < o[1])
    }
}

impl<L: Link> Link for FaultLink<L> {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        if !self.active {
            self.up.stats.before_faults += count_frames(bytes);
            return self.inner.send(bytes);
        }
        self.frames_sent += 1;
        let outage = self.in_outage();
        let mut out = std::mem::take(&mut self.scratch);
        out.clear();
        self.up.release(outage, self.frames_sent, &mut out);
        // The session sends whole frames; split anyway in case a caller batches them.
        for frame in bytes.split_inclusive(|&b| b == DELIMITER) {
            self.up.process(frame, outage, self.frames_sent, &mut out);
        }
        let r = if out.is_empty() {
            Ok(())
        } else {
            self.inner.send(&out)
        };
        self.scratch = out;
        r
    }

    fn recv(&mut self, out: &mut Vec<u8>, timeout: Duration) -> Result<usize, LinkError> {
        if !self.active {
            let before = out.len();
            let n = self.inner.recv(out, timeout)?;
            self.down.stats.before_faults += count_frames(out.get(before..).unwrap_or(&[]));
            return Ok(n);
        }
        let mut raw = Vec::new();
        self.inner.recv(&mut raw, timeout)?;
        let outage = self.in_outage();
        let before = out.len();
        self.down.release(outage, self.frames_sent, out);
        self.partial.extend_from_slice(&raw);
        while let Some(end) = self.partial.iter().position(|&b| b == DELIMITER) {
            let frame: Vec<u8> = self.partial.drain(..=end).collect();
            self.down.process(&frame, outage, self.frames_sent, out);
        }
        Ok(out.len() - before)
    }

    fn board_time(&mut self, now_ms: u32) -> Result<(), LinkError> {
        self.now_ms = now_ms;
        self.inner.board_time(now_ms)
    }

    fn vehicle_key(&self) -> Option<crate::keys::KeyMaterial> {
        self.inner.vehicle_key()
    }
}

fn count_frames(bytes: &[u8]) -> u64 {
    bytes.iter().filter(|&&b| b == DELIMITER).count() as u64
}

/// Sensor-fault injector: RNG, freeze state and statistics.
#[derive(Debug, Clone)]
pub struct SensorFaults {
    cfg: SensorFaultConfig,
    rng: ChaCha8Rng,
    frozen: Option<(SensorFrame, u32)>,
    last: Option<SensorFrame>,
    stats: SensorFaultStats,
}

fn value_mut(f: &mut SensorFrame, i: usize) -> Option<&mut f32> {
    let group = match i / 3 {
        0 => &mut f.position_ned_m,
        1 => &mut f.attitude_rad,
        2 => &mut f.velocity_body_mps,
        _ => &mut f.rates_body_radps,
    };
    group.get_mut(i % 3)
}

impl SensorFaults {
    /// Validated sensor faults with their own RNG stream of `seed`.
    pub fn new(cfg: &FaultConfig) -> Result<Self, FaultError> {
        cfg.validate()?;
        Ok(Self {
            cfg: cfg.sensor,
            rng: rng(cfg.seed, 2),
            frozen: None,
            last: None,
            stats: SensorFaultStats::default(),
        })
    }

    /// What was injected so far.
    pub fn stats(&self) -> SensorFaultStats {
        self.stats
    }

    /// Applies the configured faults to `frame` (in place).
    pub fn apply(&mut self, frame: &mut SensorFrame) {
        let c = self.cfg;
        let (seq, time_ms) = (frame.seq, frame.time_ms);
        if let Some((held, left)) = self.frozen.take() {
            *frame = SensorFrame {
                seq,
                time_ms,
                ..held
            };
            self.stats.frozen += 1;
            if left > 1 {
                self.frozen = Some((held, left - 1));
            }
        } else if c.freeze_frames > 0 && chance(&mut self.rng, c.freeze_rate) {
            if let Some(last) = self.last {
                *frame = SensorFrame {
                    seq,
                    time_ms,
                    ..last
                };
                self.stats.frozen += 1;
                if c.freeze_frames > 1 {
                    self.frozen = Some((last, c.freeze_frames - 1));
                }
            }
        }
        self.last = Some(*frame);
        let corrupt = |rng: &mut ChaCha8Rng, f: &mut SensorFrame, g: &dyn Fn(f32) -> f32| {
            let i = rng.random_range(0..12usize);
            if let Some(v) = value_mut(f, i) {
                *v = g(*v);
            }
        };
        if chance(&mut self.rng, c.nan_rate) {
            corrupt(&mut self.rng, frame, &|_| f32::NAN);
            self.stats.nan += 1;
        }
        if chance(&mut self.rng, c.inf_rate) {
            let sign = if self.rng.random::<bool>() { 1.0 } else { -1.0 };
            corrupt(&mut self.rng, frame, &|_| sign * f32::INFINITY);
            self.stats.inf += 1;
        }
        if chance(&mut self.rng, c.spike_rate) {
            let m = c.spike_magnitude as f32;
            corrupt(&mut self.rng, frame, &|v| v + m);
            self.stats.spikes += 1;
        }
        if c.time_back_ms > 0 && chance(&mut self.rng, c.time_back_rate) {
            frame.time_ms = frame.time_ms.saturating_sub(c.time_back_ms);
            self.stats.time_back += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A loop-back link: what is sent comes back.
    #[derive(Default)]
    struct Echo(Vec<u8>);

    impl Link for Echo {
        fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
            self.0.extend_from_slice(bytes);
            Ok(())
        }
        fn recv(&mut self, out: &mut Vec<u8>, _t: Duration) -> Result<usize, LinkError> {
            let n = self.0.len();
            out.append(&mut self.0);
            Ok(n)
        }
    }

    fn frame(k: u8) -> Vec<u8> {
        vec![k.max(1), 7, 9, 11, DELIMITER]
    }

    #[test]
    fn corruption_keeps_frame_boundaries_and_counts_match() {
        let cfg = FaultConfig {
            seed: 3,
            up: DirectionFaults {
                byte_corruption_rate: 0.2,
                drop_rate: 0.1,
                duplicate_rate: 0.1,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut l = FaultLink::new(Echo::default(), &cfg).unwrap();
        l.activate();
        let mut got = Vec::new();
        for k in 0..2000u32 {
            l.send(&frame((k % 200) as u8)).unwrap();
            l.inner.recv(&mut got, Duration::ZERO).unwrap();
        }
        let (up, _) = l.stats();
        let delimiters = got.iter().filter(|&&b| b == DELIMITER).count() as u64;
        assert_eq!(delimiters, up.delivered);
        assert_eq!(up.frames_in, 2000);
        assert_eq!(up.delivered, 2000 - up.dropped + up.duplicated);
        // Expected ~ 2000 * 0.1 each; binomial 5-sigma bounds.
        assert!((130..=270).contains(&up.dropped), "{}", up.dropped);
        let bad = got
            .split_inclusive(|&b| b == DELIMITER)
            .zip(&up.delivery_log)
            .filter(|(f, &c)| {
                let differs = f.get(1..4) != Some(&[7, 9, 11][..]);
                assert!(c || !differs, "an uncorrupted copy changed");
                differs || c
            })
            .count() as u64;
        assert_eq!(bad, up.corrupted);
        assert!(up.corrupted > 0);
    }

    #[test]
    fn outage_and_delay_follow_board_time_and_frame_count() {
        let cfg = FaultConfig {
            up: DirectionFaults {
                delay_rate: 1.0,
                delay_frames: 2,
                ..Default::default()
            },
            outages_s: vec![[1.0, 2.0]],
            ..Default::default()
        };
        let mut l = FaultLink::new(Echo::default(), &cfg).unwrap();
        l.activate();
        let mut got = Vec::new();
        for k in 0..4u8 {
            l.board_time(u32::from(k) * 100).unwrap();
            l.send(&frame(k + 1)).unwrap();
            l.inner.recv(&mut got, Duration::ZERO).unwrap();
            // Frame k is released with frame k + 2.
            let expect: Vec<u8> = (0..k.saturating_sub(1))
                .flat_map(|j| frame(j + 1))
                .collect();
            assert_eq!(got, expect, "after frame {k}");
        }
        l.board_time(1500).unwrap();
        l.send(&frame(9)).unwrap();
        let (up, _) = l.stats();
        assert_eq!((up.outage_lost, up.delayed, up.delivered), (2, 4, 2));
    }

    #[test]
    fn sensor_faults_inject_what_they_count() {
        let cfg = FaultConfig {
            sensor: SensorFaultConfig {
                nan_rate: 0.1,
                time_back_rate: 0.1,
                freeze_rate: 0.02,
                freeze_frames: 3,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut s = SensorFaults::new(&cfg).unwrap();
        let (mut nan, mut back) = (0, 0);
        for k in 1..=5000u32 {
            let mut f = SensorFrame {
                altitude_m: None,
                seq: k,
                time_ms: k * 100,
                position_ned_m: [k as f32; 3],
                attitude_rad: [0.0; 3],
                velocity_body_mps: [1.0; 3],
                water_velocity_body_mps: None,
                rates_body_radps: [0.0; 3],
                valid: protocol::valid::ALL,
            };
            s.apply(&mut f);
            assert_eq!(f.seq, k);
            let vals = [
                f.position_ned_m,
                f.attitude_rad,
                f.velocity_body_mps,
                f.rates_body_radps,
            ];
            nan += u64::from(vals.iter().flatten().any(|v| v.is_nan()));
            back += u64::from(f.time_ms < k * 100);
        }
        let st = s.stats();
        assert_eq!((st.nan, st.time_back), (nan, back));
        // 5000 frames x 0.02 x 3 frames: ~300 frozen frames.
        assert!((150..=450).contains(&st.frozen), "{st:?}");
    }

    #[test]
    fn bad_rates_are_named() {
        let cfg = FaultConfig {
            down: DirectionFaults {
                drop_rate: 1.5,
                ..Default::default()
            },
            ..Default::default()
        };
        assert_eq!(
            cfg.validate(),
            Err(FaultError::OutOfRange {
                field: "down.drop_rate",
                value: 1.5,
                expected: "[0, 1]"
            })
        );
        assert!(!FaultConfig::default().link_faults_enabled());
    }
}
