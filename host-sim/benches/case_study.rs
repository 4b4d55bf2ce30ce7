//! `cargo bench -p host-sim`: lock-step throughput of the 150 s case study, in-process
//! (firmware + protocol + 6-DOF plant), as simulated seconds per wall second.
//!
//! Reports the median and the best of a fixed number of runs; the machine is shared and
//! noisy, so the ratio is the figure, not a single timing.
use host_sim::runner::{run_in_process, RunOptions};
use host_sim::scenario::Scenario;
use std::time::Instant;

fn main() {
    let s = Scenario::case_study().expect("case study loads");
    let runs = 30;
    let mut ratios = Vec::with_capacity(runs);
    let mut bytes = (0, 0);
    let mut steps = 0;
    for _ in 0..runs {
        let t0 = Instant::now();
        let out = run_in_process(&s, &RunOptions::default(), &mut |_| {}).expect("runs");
        let wall = t0.elapsed().as_secs_f64();
        let sim = out.samples.len() as f64 * s.period_s();
        ratios.push(sim / wall);
        bytes = out.bytes_up_down;
        steps = out.samples.len();
    }
    ratios.sort_by(f64::total_cmp);
    let median = ratios[runs / 2];
    let best = ratios[runs - 1];
    println!(
        "case study ({} steps at {} Hz, {} plant sub-steps):",
        steps, s.control_rate_hz, s.integrator.substeps
    );
    println!("  median {median:.0}x real time, best {best:.0}x ({runs} runs)");
    let (up, down) = bytes;
    let per_up = up as f64 / steps as f64;
    let per_down = down as f64 / steps as f64;
    println!(
        "  link: {per_up:.1} B/step up, {per_down:.1} B/step down (incl. setup and telemetry)"
    );
    let bps = per_up.max(per_down) * s.control_rate_hz * 10.0;
    println!(
        "  minimum baud rate at {} Hz (8N1, busier direction): {bps:.0} baud",
        s.control_rate_hz
    );
}
