//! Reporting of a simulated run: the per-step record ([`Sample`]), figures of merit
//! ([`Summary`]), `trajectory.csv`, `summary.json` and PNG plots in the spirit of the paper's
//! Fig. 2.
//!
//! This module knows only [`Sample`]s and a [`RunContext`] (scenario name, desired-speed
//! profile, way-points and planned path, actuator limits); it never sees the plant or the
//! runner, so it can report on any source of samples.

pub mod angles;
pub mod context;
pub mod csv;
pub mod mcap;
pub mod plots;
pub mod sample;
pub mod summary;

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

pub use context::{ActuatorLimits, PlannedPath, RunContext};
pub use sample::{mode_code, mode_name, vertical_mode_code, LinkStep, Sample};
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
/// `path` holds the way-points (markers) and the planned path drawn in the path views.
pub fn write_all(
    dir: &Path,
    samples: &[Sample],
    summary: &Summary,
    path: &PlannedPath,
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
    written.extend(plots::write_plots(dir, samples, path)?);
    written.push(mcap::write_run_mcap(
        dir,
        samples,
        &path.planned_path_ned_m,
    )?);
    Ok(written)
}

/// Name of the probe file [`prepare_out_dir`] writes and removes.
pub const WRITE_PROBE: &str = ".host-sim-write-probe";

/// An output directory that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    /// The directory could not be created (e.g. a parent is a file).
    #[error("--out {}: cannot create the directory: {cause}", path.display())]
    Create {
        /// The directory.
        path: PathBuf,
        /// The I/O error.
        cause: std::io::Error,
    },
    /// A file could not be written in it (or removed again).
    #[error("--out {}: the directory is not writable: {cause}", path.display())]
    NotWritable {
        /// The directory.
        path: PathBuf,
        /// The I/O error.
        cause: std::io::Error,
    },
}

/// Creates `dir` (and its parents) and checks it is writable by writing and removing
/// [`WRITE_PROBE`]: run before a simulation, so a bad `--out` fails before the work.
pub fn prepare_out_dir(dir: &Path) -> Result<(), OutDirError> {
    fs::create_dir_all(dir).map_err(|cause| OutDirError::Create {
        path: dir.to_path_buf(),
        cause,
    })?;
    let probe = dir.join(WRITE_PROBE);
    fs::write(&probe, b"probe")
        .and_then(|()| fs::remove_file(&probe))
        .map_err(|cause| OutDirError::NotWritable {
            path: dir.to_path_buf(),
            cause,
        })
}
