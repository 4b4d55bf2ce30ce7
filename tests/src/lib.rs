//! Cross-crate integration tests (closed loop, faults, protocol) live in `tests/tests/`;
//! this library holds their shared helpers.

pub mod images;
#[cfg(target_os = "linux")]
pub mod pty_board;

use host_sim::runner::{run_in_process, RunOptions, RunOutput};
use host_sim::scenario::Scenario;

/// Runs a scenario in-process with link capture on.
pub fn run_captured(s: &Scenario) -> anyhow::Result<RunOutput> {
    let opts = RunOptions {
        capture: true,
        ..RunOptions::default()
    };
    run_in_process(s, &opts, &mut |_| {})
}

/// The shipped case study with the plant integrator set to `substeps` per control period.
pub fn case_study_with_substeps(substeps: u32) -> anyhow::Result<Scenario> {
    let mut s = Scenario::case_study()?;
    s.integrator.substeps = substeps;
    Ok(s)
}
