//! Monte Carlo over random initial states: the paper's global-stability claim, measured.
//!
//! # Design
//! - Random starts (README, "Faults, Monte Carlo, currents"): |y0|, |z0| <= 200 m from a long
//!   straight leg, any heading, pitch within +-30 deg, surge u0 in [0, 2] m/s; a constant leg speed
//!   (default [`LEG_SPEED_MPS`], HUGIN 1000's nominal 4 kn) for 400 s.
//! - Run `i` draws its start from ChaCha8 stream `i` of `seed`, so a run replays on its own
//!   (`runs` and the parallel order do not change it).
//! - A run converged when |y| and |z| stay below [`CONVERGED_M`] from some time to the end
//!   (the summary's `time_below_0_5m_s` on both axes); its convergence time is the later one.
//! - Runs are independent scenarios flown in-process, in parallel with rayon.
//! - A campaign can be cut into deterministic [`Shard`]s (run `i` belongs to shard
//!   `i mod N`) run on different machines and joined again with [`campaign::merge`]: since a
//!   run depends only on `(seed, i)`, the merged report holds the same records, bit for bit, as
//!   one process running them all.

pub mod campaign;

use crate::runner::{run_in_process, RunOptions};
use crate::scenario::{InitialState, Scenario, WaypointConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Deserializer, Serialize};

pub use campaign::{merge, MergeError, Shard};

/// Convergence band on |y| and |z|, m.
pub const CONVERGED_M: f64 = 0.5;
/// Largest initial |y| and |z|, m.
pub const MAX_OFFSET_M: f64 = 200.0;
/// Largest initial |pitch|, rad (30 deg).
pub const MAX_PITCH0_RAD: f64 = std::f64::consts::PI / 6.0;
/// Largest initial surge speed, m/s.
pub const MAX_U0_MPS: f64 = 2.0;
/// Default leg speed, m/s: HUGIN 1000's nominal 4 kn, the speed its hydrodynamic
/// coefficients are given for (`reference_speed_mps` in the vehicle file). At the case
/// study's final 1.5 m/s the fins hold only ~21 deg of pitch, which bounds the climb rate
/// near 0.47 m/s (tests/tests/montecarlo.rs).
pub const LEG_SPEED_MPS: f64 = 2.058;
/// Run length of the convergence criterion, s (README, "Faults, Monte Carlo, currents").
pub const DURATION_S: f64 = 400.0;
/// Depth of the leg, m (deeper than `MAX_OFFSET_M`, so no start is above the surface).
pub const LEG_DEPTH_M: f64 = 300.0;

/// One random start, in the leg frame (the leg runs north from the origin at
/// [`LEG_DEPTH_M`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Start {
    /// Cross-track error y0 (east of the leg), m.
    pub y0_m: f64,
    /// Vertical error z0 (below the leg), m.
    pub z0_m: f64,
    /// Heading psi0, rad in (-pi, pi].
    pub yaw0_rad: f64,
    /// Pitch theta0, rad.
    pub pitch0_rad: f64,
    /// Surge speed u0, m/s.
    pub u0_mps: f64,
}

impl Start {
    /// The start of run `index` of a Monte Carlo with `seed`.
    pub fn draw(seed: u64, index: u64) -> Self {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        r.set_stream(index);
        let pi = std::f64::consts::PI;
        Self {
            y0_m: r.random_range(-MAX_OFFSET_M..=MAX_OFFSET_M),
            z0_m: r.random_range(-MAX_OFFSET_M..=MAX_OFFSET_M),
            yaw0_rad: r.random_range(-pi..pi),
            pitch0_rad: r.random_range(-MAX_PITCH0_RAD..=MAX_PITCH0_RAD),
            u0_mps: r.random_range(0.0..=MAX_U0_MPS),
        }
    }

    /// The scenario of this start, `duration_s` long at `leg_speed_mps`: the case study's
    /// vehicle, plant and look-ahead on a 21 km leg (not completed within 10,000 s).
    pub fn scenario(&self, base: &Scenario, duration_s: f64, leg_speed_mps: f64) -> Scenario {
        let mut s = base.clone();
        s.name = "montecarlo".into();
        s.duration_s = duration_s;
        s.speed_profile.clear();
        s.mission.waypoints = vec![
            WaypointConfig {
                altitude_m: None,
                position_ned_m: [-1000.0, 0.0, LEG_DEPTH_M],
                speed_mps: leg_speed_mps,
            },
            WaypointConfig {
                altitude_m: None,
                position_ned_m: [20_000.0, 0.0, LEG_DEPTH_M],
                speed_mps: leg_speed_mps,
            },
        ];
        s.initial = InitialState {
            position_ned_m: [0.0, self.y0_m, LEG_DEPTH_M + self.z0_m],
            attitude_rad: [0.0, self.pitch0_rad, self.yaw0_rad],
            velocity_body_mps: [self.u0_mps, 0.0, 0.0],
        };
        s
    }
}

/// serde_json writes a NaN as `null`; read it back as NaN.
fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Run index (its RNG stream).
    pub index: u64,
    /// Initial state.
    pub start: Start,
    /// |y| and |z| below [`CONVERGED_M`] from some time to the end.
    pub converged: bool,
    /// From when, s (the later of the two axes).
    pub converged_at_s: Option<f64>,
    /// |y| at the end, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub final_abs_y_m: f64,
    /// |z| at the end, m.
    #[serde(deserialize_with = "nan_if_null")]
    pub final_abs_z_m: f64,
    /// Largest |pitch|, deg.
    #[serde(deserialize_with = "nan_if_null")]
    pub max_abs_pitch_deg: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// The run's error, if it aborted.
    pub error: Option<String>,
}

/// Totals over all runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Totals {
    /// Runs.
    pub runs: u64,
    /// Converged runs.
    pub converged: u64,
    /// converged / runs.
    pub converged_fraction: f64,
    /// Runs that aborted with an error.
    pub errors: u64,
    /// Mean convergence time of the converged runs, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub mean_converged_at_s: f64,
    /// Latest convergence time of the converged runs, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub max_converged_at_s: f64,
    /// Largest |pitch| over all runs, deg.
    #[serde(deserialize_with = "nan_if_null")]
    pub max_abs_pitch_deg: f64,
    /// Wall time, s (of a merged report: the sum over its shards).
    pub wall_s: f64,
}

/// A Monte Carlo report (`montecarlo.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Master seed.
    pub seed: u64,
    /// Runs in the whole campaign (this report holds those of `shard`).
    pub campaign_runs: u64,
    /// The slice of the campaign this report holds ([`Shard::WHOLE`] for all of it).
    pub shard: Shard,
    /// Run length, s.
    pub duration_s: f64,
    /// Leg speed, m/s.
    pub leg_speed_mps: f64,
    /// Totals.
    pub totals: Totals,
    /// Indices of the runs that did not converge.
    pub failures: Vec<u64>,
    /// Every run, by index.
    pub runs: Vec<RunResult>,
}

/// Flies run `index` of a Monte Carlo with `seed` on `base`'s vehicle for `duration_s`.
pub fn run_one(
    base: &Scenario,
    seed: u64,
    index: u64,
    duration_s: f64,
    leg_speed_mps: f64,
) -> RunResult {
    let start = Start::draw(seed, index);
    let s = start.scenario(base, duration_s, leg_speed_mps);
    // The leg is not completed within the run: a run always has the whole-run figures.
    let flown = run_in_process(&s, &RunOptions::default(), &mut |_| {}).and_then(|out| {
        match out.summary.whole_run().map(|(y, z)| (*y, *z)) {
            Some((y, z)) => Ok((out, y, z)),
            None => Err(anyhow::anyhow!(
                "the run switched legs: no whole-run figures"
            )),
        }
    });
    match flown {
        Ok((out, y, z)) => {
            let converged_at_s = match (y.time_below_0_5m_s, z.time_below_0_5m_s) {
                (Some(a), Some(b)) => Some(a.max(b)),
                _ => None,
            };
            RunResult {
                index,
                start,
                converged: converged_at_s.is_some(),
                converged_at_s,
                final_abs_y_m: y.final_abs_m,
                final_abs_z_m: z.final_abs_m,
                max_abs_pitch_deg: out.summary.max_abs_pitch_deg,
                duration_s: out.summary.duration_s,
                error: None,
            }
        }
        Err(e) => RunResult {
            index,
            start,
            converged: false,
            converged_at_s: None,
            final_abs_y_m: f64::NAN,
            final_abs_z_m: f64::NAN,
            max_abs_pitch_deg: f64::NAN,
            duration_s: 0.0,
            error: Some(format!("{e:#}")),
        },
    }
}

/// Runs `runs` random starts of `duration_s` (default [`DURATION_S`]) in parallel;
/// `progress` is called once per finished run.
pub fn run_many(
    base: &Scenario,
    runs: u64,
    seed: u64,
    duration_s: f64,
    leg_speed_mps: f64,
    progress: &(dyn Fn() + Sync),
) -> Report {
    run_shard(
        base,
        runs,
        Shard::WHOLE,
        seed,
        duration_s,
        leg_speed_mps,
        progress,
    )
}

/// Runs the runs of `shard` of a campaign of `runs` random starts (as [`run_many`]).
pub fn run_shard(
    base: &Scenario,
    runs: u64,
    shard: Shard,
    seed: u64,
    duration_s: f64,
    leg_speed_mps: f64,
    progress: &(dyn Fn() + Sync),
) -> Report {
    let started = std::time::Instant::now();
    let indices: Vec<u64> = shard.indices(runs).collect();
    let results: Vec<RunResult> = indices
        .into_par_iter()
        .map(|i| {
            let r = run_one(base, seed, i, duration_s, leg_speed_mps);
            progress();
            r
        })
        .collect();
    Report {
        seed,
        campaign_runs: runs,
        shard,
        duration_s,
        leg_speed_mps,
        failures: failures(&results),
        totals: totals(&results, started.elapsed().as_secs_f64()),
        runs: results,
    }
}

/// Indices of the runs that did not converge.
fn failures(results: &[RunResult]) -> Vec<u64> {
    results
        .iter()
        .filter(|r| !r.converged)
        .map(|r| r.index)
        .collect()
}

/// Totals over `results`, with `wall_s` as given.
fn totals(results: &[RunResult], wall_s: f64) -> Totals {
    let runs = results.len() as u64;
    let conv: Vec<f64> = results.iter().filter_map(|r| r.converged_at_s).collect();
    let converged = conv.len() as u64;
    Totals {
        runs,
        converged,
        converged_fraction: if runs > 0 {
            converged as f64 / runs as f64
        } else {
            0.0
        },
        errors: results.iter().filter(|r| r.error.is_some()).count() as u64,
        mean_converged_at_s: if conv.is_empty() {
            f64::NAN
        } else {
            conv.iter().sum::<f64>() / conv.len() as f64
        },
        max_converged_at_s: conv.iter().copied().fold(f64::NAN, f64::max),
        max_abs_pitch_deg: results
            .iter()
            .map(|r| r.max_abs_pitch_deg)
            .fold(f64::NAN, f64::max),
        wall_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_are_in_range_and_replay_by_index() {
        for i in 0..500 {
            let s = Start::draw(9, i);
            assert!(s.y0_m.abs() <= MAX_OFFSET_M && s.z0_m.abs() <= MAX_OFFSET_M);
            assert!(s.pitch0_rad.abs() <= MAX_PITCH0_RAD);
            assert!((0.0..=MAX_U0_MPS).contains(&s.u0_mps));
            assert!(s.yaw0_rad.abs() <= std::f64::consts::PI);
            assert_eq!(s, Start::draw(9, i));
        }
        assert_ne!(Start::draw(9, 1), Start::draw(9, 2));
        assert_ne!(Start::draw(9, 1), Start::draw(10, 1));
    }
}
