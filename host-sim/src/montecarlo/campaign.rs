//! Campaigns across machines: deterministic shards of a Monte Carlo and their merge.
//!
//! # Design
//! Shard `I/N` holds the runs `i` with `i mod N = I` (strided, so every shard gets a fair mix
//! of the run indices and all finish at about the same time). A run depends only on the seed
//! and its index, so shards can run anywhere (Slurm array tasks, Kubernetes indexed jobs:
//! `deploy/`) and [`merge`] rebuilds exactly the report of one process: the same run records in
//! index order, the same failures and totals; only `wall_s` is the sum of the shards'.

use super::{failures, totals, Report};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Slice `index` of `count` of a campaign.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This slice, `0 .. count`.
    pub index: u64,
    /// Number of slices (>= 1).
    pub count: u64,
}

impl Shard {
    /// The whole campaign as one slice.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// The run indices of this slice of a campaign of `runs` runs, in order.
    pub fn indices(self, runs: u64) -> impl Iterator<Item = u64> {
        (self.index..runs).step_by(usize::try_from(self.count).unwrap_or(usize::MAX))
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `I/N` with `N >= 1` and `0 <= I < N` (Slurm's `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`,
    /// Kubernetes' `$JOB_COMPLETION_INDEX/N`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("--shard {s:?} is not I/N with N >= 1 and 0 <= I < N");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// Why shard reports could not be merged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    /// Nothing to merge.
    #[error("no shard reports to merge")]
    Empty,
    /// The reports come from different campaigns.
    #[error("shard {shard} differs from shard {first} in {field} ({value} vs {expected}): not the same campaign")]
    Mismatch {
        /// The first report's shard.
        first: Shard,
        /// The mismatching report's shard.
        shard: Shard,
        /// Which setting differs.
        field: &'static str,
        /// Its value in the mismatching report.
        value: String,
        /// Its value in the first report.
        expected: String,
    },
    /// A run is missing from every shard, or a shard is missing.
    #[error("run {index} of {runs} is in none of the reports (missing shards of {count}?)")]
    Missing {
        /// The missing run.
        index: u64,
        /// Runs in the campaign.
        runs: u64,
        /// Shards of the campaign.
        count: u64,
    },
    /// The same run is in two reports (a shard given twice).
    #[error("run {index} is in more than one report (shard {shard} given twice?)")]
    Duplicate {
        /// The run.
        index: u64,
        /// The second report holding it.
        shard: Shard,
    },
}

/// Joins the shard reports of one campaign into the report one process would have written.
pub fn merge(reports: Vec<Report>) -> Result<Report, MergeError> {
    let first = reports.first().ok_or(MergeError::Empty)?;
    let (f_shard, seed, runs, count) = (
        first.shard,
        first.seed,
        first.campaign_runs,
        first.shard.count,
    );
    let (duration_s, leg_speed_mps) = (first.duration_s, first.leg_speed_mps);
    for r in &reports {
        let mismatch = |field, value: String, expected: String| MergeError::Mismatch {
            first: f_shard,
            shard: r.shard,
            field,
            value,
            expected,
        };
        if r.seed != seed {
            return Err(mismatch("seed", r.seed.to_string(), seed.to_string()));
        }
        if r.campaign_runs != runs {
            return Err(mismatch(
                "campaign_runs",
                r.campaign_runs.to_string(),
                runs.to_string(),
            ));
        }
        if r.shard.count != count {
            return Err(mismatch(
                "shard count",
                r.shard.count.to_string(),
                count.to_string(),
            ));
        }
        if r.duration_s.to_bits() != duration_s.to_bits() {
            return Err(mismatch(
                "duration_s",
                r.duration_s.to_string(),
                duration_s.to_string(),
            ));
        }
        if r.leg_speed_mps.to_bits() != leg_speed_mps.to_bits() {
            let (v, e) = (r.leg_speed_mps.to_string(), leg_speed_mps.to_string());
            return Err(mismatch("leg_speed_mps", v, e));
        }
    }
    let mut slots = vec![None; usize::try_from(runs).unwrap_or(usize::MAX)];
    let mut wall_s = 0.0;
    for r in reports {
        wall_s += r.totals.wall_s;
        let shard = r.shard;
        for run in r.runs {
            let index = run.index;
            match slots.get_mut(usize::try_from(index).unwrap_or(usize::MAX)) {
                Some(slot @ None) => *slot = Some(run),
                Some(Some(_)) => return Err(MergeError::Duplicate { index, shard }),
                // An index past the campaign: its report lied about `campaign_runs`.
                None => return Err(MergeError::Duplicate { index, shard }),
            }
        }
    }
    let mut all = Vec::with_capacity(slots.len());
    for (index, slot) in slots.into_iter().enumerate() {
        let index = index as u64;
        all.push(slot.ok_or(MergeError::Missing { index, runs, count })?);
    }
    Ok(Report {
        seed,
        campaign_runs: runs,
        shard: Shard::WHOLE,
        duration_s,
        leg_speed_mps,
        failures: failures(&all),
        totals: totals(&all, wall_s),
        runs: all,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition_the_indices() {
        assert_eq!("2/5".parse(), Ok(Shard { index: 2, count: 5 }));
        for bad in ["5/5", "1/0", "x/3", "3", "-1/3", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!(
            "5/5".parse::<Shard>().unwrap_err(),
            "--shard \"5/5\" is not I/N with N >= 1 and 0 <= I < N"
        );
        for count in [1, 3, 4, 7] {
            let mut all: Vec<u64> = (0..count)
                .flat_map(|index| Shard { index, count }.indices(20))
                .collect();
            all.sort_unstable();
            assert_eq!(all, (0..20).collect::<Vec<_>>(), "count {count}");
        }
        assert_eq!(
            Shard { index: 1, count: 3 }.indices(8).collect::<Vec<_>>(),
            [1, 4, 7]
        );
        assert_eq!(Shard::WHOLE.indices(3).collect::<Vec<_>>(), [0, 1, 2]);
    }
}
