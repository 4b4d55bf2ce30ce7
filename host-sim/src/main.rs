//! `host-sim`: runs scenarios against the autopilot firmware.
use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use host_sim::report::{print_table, write_all};
use host_sim::runner::{run_in_process, RunOptions};
use host_sim::scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    version,
    about = "HUGIN 6-DOF simulator that flies the autopilot firmware in lock-step"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run one scenario (default: the paper's HUGIN case study) and write the report.
    Run {
        /// Scenario TOML file (default: host-sim/scenarios/hugin-case-study.toml).
        scenario: Option<PathBuf>,
        /// Output directory for trajectory.csv, summary.json and the plots.
        #[arg(long, default_value = "out/case-study")]
        out: PathBuf,
        /// Also write the raw link bytes to link-up.bin and link-down.bin.
        #[arg(long)]
        capture: bool,
        /// Where the firmware runs: in this process, or on the emulated board
        /// (qemu-system-arm -M mps2-an386, UART0 on a pty; needs --firmware).
        #[arg(long, default_value = "in-process", value_parser = ["in-process", "pty"])]
        link: String,
        /// Board ELF for --link pty (built by `cargo board`).
        #[arg(
            long,
            default_value = "firmware/boards/mps2-an386/target/thumbv7em-none-eabihf/release/mps2-an386"
        )]
        firmware: PathBuf,
    },
    /// Random starts in parallel (issue 6): writes DIR/montecarlo.json.
    Montecarlo {
        /// Number of runs.
        #[arg(long, default_value_t = 1000)]
        runs: u64,
        /// Master seed (run i uses stream i).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output directory.
        #[arg(long, default_value = "out/montecarlo")]
        out: PathBuf,
        /// Run length, s (the criterion: 400).
        #[arg(long, default_value_t = host_sim::montecarlo::DURATION_S)]
        duration_s: f64,
        /// Leg speed, m/s (default: HUGIN 1000's nominal 4 kn).
        #[arg(long, default_value_t = host_sim::montecarlo::LEG_SPEED_MPS)]
        speed_mps: f64,
    },
}

fn main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Montecarlo {
            runs,
            seed,
            out,
            duration_s,
            speed_mps,
        } => {
            anyhow::ensure!(
                duration_s > 0.0 && duration_s <= 10_000.0,
                "--duration-s {duration_s} is out of range (0, 10000]"
            );
            anyhow::ensure!(
                speed_mps > 0.0 && speed_mps <= 3.0,
                "--speed-mps {speed_mps} is out of range (0, 3] (the gain schedule's span)"
            );
            let bar = ProgressBar::new(runs);
            bar.set_style(
                ProgressStyle::with_template("montecarlo [{bar:40}] {pos}/{len} {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            let base = Scenario::case_study()?;
            let report =
                host_sim::montecarlo::run_many(&base, runs, seed, duration_s, speed_mps, &|| {
                    bar.inc(1)
                });
            bar.finish();
            let t = &report.totals;
            println!(
                "{} of {} converged ({:.1} %), {} errors, wall {:.1} s",
                t.converged,
                t.runs,
                100.0 * t.converged_fraction,
                t.errors,
                t.wall_s
            );
            for r in report.runs.iter().filter(|r| !r.converged) {
                println!("  not converged: {r:?}");
            }
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            let path = out.join("montecarlo.json");
            std::fs::write(&path, serde_json::to_string_pretty(&report)?)?;
            println!("wrote {}", path.display());
        }
        Cmd::Run {
            scenario,
            out,
            capture,
            link,
            firmware,
        } => {
            let s = match scenario {
                Some(p) => Scenario::load(&p)?,
                None => Scenario::case_study()?,
            };
            let bar = ProgressBar::new(1000);
            bar.set_style(
                ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar.set_message(s.name.clone());
            let opts = RunOptions {
                capture,
                ..RunOptions::default()
            };
            let started = std::time::Instant::now();
            let mut progress = |f: f64| bar.set_position((f * 1000.0) as u64);
            let outp = if link == "pty" {
                let board = host_sim::link_pty::PtyLink::spawn(&firmware)?;
                bar.println(format!(
                    "firmware on QEMU mps2-an386, UART0 on {}",
                    board.pty_path().display()
                ));
                host_sim::runner::run(&s, board, &opts, &mut progress)?
            } else {
                run_in_process(&s, &opts, &mut progress)?
            };
            bar.finish();
            let wall = started.elapsed().as_secs_f64();
            println!("{}", print_table(&outp.summary));
            let sim = outp.samples.last().map_or(0.0, |x| x.t_s);
            println!(
                "simulated {sim:.1} s in {wall:.3} s wall ({:.0}x real time)",
                sim / wall.max(1e-9)
            );
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            let files = write_all(&out, &outp.samples, &outp.summary, &outp.waypoints_ned_m)?;
            if let Some(c) = outp.capture {
                std::fs::write(out.join("link-up.bin"), &c.up)?;
                std::fs::write(out.join("link-down.bin"), &c.down)?;
            }
            println!("wrote:");
            for f in files {
                println!("  {}", f.display());
            }
        }
    }
    Ok(())
}
