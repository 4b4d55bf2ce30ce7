//! Reporting of a simulated run: the per-step record ([`Sample`]), figures of merit
//! ([`Summary`]), `trajectory.csv`, `summary.json` and PNG plots in the spirit of the paper's
//! Fig. 2.
//!
//! This module knows only [`Sample`]s, the desired-speed profile and the way-points; it never
//! sees the plant or the runner, so it can report on any source of samples.

pub mod csv;
pub mod mcap;
pub mod plots;
pub mod sample;
pub mod summary;

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

pub use sample::{mode_code, mode_name, Sample};
pub use summary::{print_table, summarize, Summary};

/// File name of the per-step record.
pub const TRAJECTORY_CSV: &str = "trajectory.csv";
/// File name of the summary.
pub const SUMMARY_JSON: &str = "summary.json";
/// File name of the MCAP log (see [`mcap`]).
pub const RUN_MCAP: &str = "run.mcap";

/// Writes `trajectory.csv`, `summary.json`, the plots (see [`plots::write_plots`]) and
/// `run.mcap` (see [`mcap`]) into `dir`, creating it if needed, and returns the paths written
/// in that order.
///
/// `waypoints_ned_m` are the mission's way-points (north, east, down) in metres, drawn in the
/// path views.
pub fn write_all(
    dir: &Path,
    samples: &[Sample],
    summary: &Summary,
    waypoints_ned_m: &[[f64; 3]],
) -> Result<Vec<PathBuf>> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;

    let csv_path = dir.join(TRAJECTORY_CSV);
    csv::write_csv_file(&csv_path, samples)
        .with_context(|| format!("writing {}", csv_path.display()))?;

    let json_path = dir.join(SUMMARY_JSON);
    let file =
        File::create(&json_path).with_context(|| format!("creating {}", json_path.display()))?;
    let mut writer = BufWriter::new(file);
    serde_json::to_writer_pretty(&mut writer, summary)
        .map_err(anyhow::Error::from)
        .and_then(|()| Ok(writer.flush()?))
        .with_context(|| format!("writing {}", json_path.display()))?;

    let mut written = vec![csv_path, json_path];
    written.extend(plots::write_plots(dir, samples, waypoints_ned_m)?);
    written.push(mcap::write_run_mcap(dir, samples, waypoints_ned_m)?);
    Ok(written)
}
