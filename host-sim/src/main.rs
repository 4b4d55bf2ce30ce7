//! `host-sim`: runs scenarios against the autopilot firmware.
use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use host_sim::report::{prepare_out_dir, print_table, write_all};
use host_sim::runner::{run_in_process_observed, RunOptions, StepObserver};
use host_sim::scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;

mod cli;

/// `println!` for this binary: stops printing, instead of panicking, once stdout is closed
/// (`host-sim run | head -1`); the run goes on and writes its files (`cli` module doc).
macro_rules! println {
    ($($arg:tt)*) => {
        cli::print_line(format_args!($($arg)*))
    };
}

#[derive(Parser)]
#[command(
    version,
    about = "HUGIN 6-DOF simulator that flies the autopilot firmware in lock-step"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

/// Where the firmware runs (`--link`).
#[derive(Clone, Debug)]
enum LinkChoice {
    InProcess,
    Pty,
    Serial(PathBuf),
}

fn parse_link(s: &str) -> Result<LinkChoice, String> {
    match s {
        "in-process" => Ok(LinkChoice::InProcess),
        "pty" => Ok(LinkChoice::Pty),
        _ => match s.strip_prefix("serial:") {
            Some(p) if !p.is_empty() => Ok(LinkChoice::Serial(PathBuf::from(p))),
            _ => Err(format!(
                "`{s}`: expected in-process, pty or serial:PATH (e.g. serial:/dev/ttyUSB0)"
            )),
        },
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Run one scenario (default: the paper's HUGIN case study) and write the report.
    Run {
        /// Scenario TOML file (default: the paper's case study, embedded in the binary).
        scenario: Option<PathBuf>,
        /// Output directory for trajectory.csv, summary.json and the plots.
        #[arg(long, default_value = "out/case-study")]
        out: PathBuf,
        /// Also write the raw link bytes to link-up.bin and link-down.bin.
        #[arg(long)]
        capture: bool,
        /// Where the firmware runs: `in-process`; `pty`, an emulated board (qemu-system-arm
        /// -M MACHINE, see --machine; its serial port on a pty; runs --firmware); or
        /// `serial:PATH`, a board on a serial port (e.g. serial:/dev/ttyUSB0; raw 8N1 at
        /// --baud, no flow control).
        #[arg(long, default_value = "in-process", value_parser = parse_link)]
        link: LinkChoice,
        /// Baud rate for --link serial:PATH (default 115200); must carry the scenario's loop
        /// rate. An error with any other link.
        #[arg(long)]
        baud: Option<u32>,
        /// Silence that ends a received burst on --link serial:PATH, ms (default: 32
        /// character times, at least 1 ms; raise it above a USB adapter's latency timer).
        /// An error with any other link.
        #[arg(long)]
        idle_gap_ms: Option<f64>,
        /// Reply timeout per request and per lock-step exchange, s.
        #[arg(long, default_value_t = 2.0)]
        timeout_s: f64,
        /// Key file to sign requests with on --link pty or serial:PATH (`host-sim keygen`
        /// writes one; the board image embeds the same key). Default: the public development
        /// key, if the board announces it (`cargo board` and `cargo board-l475` images). An
        /// error with --link in-process, whose vehicle draws a fresh key per run.
        #[arg(long, value_name = "FILE")]
        key: Option<PathBuf>,
        /// Board ELF for --link pty (default: the --machine's image, built by `cargo board`
        /// for mps2-an386 or `cargo board-l475` for b-l475e-iot01a).
        #[arg(long)]
        firmware: Option<PathBuf>,
        /// QEMU machine for --link pty: `mps2-an386` (default; UART0) or `b-l475e-iot01a`
        /// (STM32L475 with its vendor-HAL image, USART1; QEMU 9.1 or later). An error with any
        /// other link.
        #[arg(long)]
        machine: Option<host_sim::link::machine::Machine>,
        /// Serve the run live to Foxglove (Foxglove WebSocket protocol, the channels of
        /// run.mcap) on ADDR, default 127.0.0.1:8765; runs at --pace 1 unless --pace is given.
        /// Give SCENARIO before it, or write --live=ADDR.
        #[arg(long, value_name = "ADDR", num_args = 0..=1,
              default_missing_value = host_sim::live::DEFAULT_ADDR)]
        live: Option<std::net::SocketAddr>,
        /// Run at X times real time (0 < X <= 10000; 1 = real time, as a vehicle flies it);
        /// default: as fast as the link allows, or 1 with --live.
        #[arg(long, value_name = "X")]
        pace: Option<f64>,
    },
    /// Writes a fresh random 256-bit link key (from the operating system's generator) to
    /// FILE, mode 0600; never overwrites a file. Build a board image with
    /// AUV_KEY_FILE=FILE and run host-sim with --key FILE.
    Keygen {
        /// The key file to create.
        #[arg(long)]
        out: PathBuf,
        /// Key id, 0 to 254 (the vehicle announces it; 0 is the development key's).
        #[arg(long, default_value_t = host_sim::keys::DEFAULT_KEY_ID)]
        key_id: u8,
    },
    /// Random starts in parallel, the paper's global-stability claim measured: writes
    /// DIR/montecarlo.json. `--shard I/N` runs one deterministic slice of the campaign;
    /// `montecarlo merge DIR... --out DIR` joins the slices (deploy/ has Slurm and Kubernetes
    /// jobs for it).
    #[command(args_conflicts_with_subcommands = true)]
    Montecarlo {
        #[command(subcommand)]
        merge: Option<MonteCarloCmd>,
        /// Scenario whose vehicle, plant, sensors and look-ahead the runs use (its start,
        /// mission and duration are replaced per run); default: the embedded case study.
        scenario: Option<PathBuf>,
        /// Run only slice I of N of the campaign (runs i with i mod N = I), 0 <= I < N.
        #[arg(long)]
        shard: Option<host_sim::montecarlo::Shard>,
        /// Number of runs, 1 to 1000000.
        #[arg(long, default_value_t = 1000)]
        runs: u64,
        /// Master seed (run i uses stream i).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output directory.
        #[arg(long, default_value = "out/montecarlo")]
        out: PathBuf,
        /// Run length, s; a run converged if |y| and |z| stay below 0.5 m from some time to the
        /// end.
        #[arg(long, default_value_t = host_sim::montecarlo::DURATION_S)]
        duration_s: f64,
        /// Leg speed, m/s (default: HUGIN 1000's nominal 4 kn).
        #[arg(long, default_value_t = host_sim::montecarlo::LEG_SPEED_MPS)]
        speed_mps: f64,
    },
}

/// What `montecarlo` does besides running.
#[derive(Subcommand)]
enum MonteCarloCmd {
    /// Joins the montecarlo.json of every shard of one campaign into DIR/montecarlo.json,
    /// equal to a single-process run of the same campaign (every run's record).
    Merge {
        /// Directories holding one shard's montecarlo.json each.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    match run_cli() {
        Ok(()) if cli::stdout_failed() => ExitCode::FAILURE,
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}", cli::error_report(&e));
            ExitCode::FAILURE
        }
    }
}

fn run_cli() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Montecarlo {
            merge: Some(MonteCarloCmd::Merge { dirs, out }),
            ..
        } => {
            let mut reports = Vec::with_capacity(dirs.len());
            for d in &dirs {
                let path = d.join("montecarlo.json");
                let text = std::fs::read_to_string(&path)
                    .with_context(|| format!("reading {}", path.display()))?;
                let r: host_sim::montecarlo::Report = serde_json::from_str(&text)
                    .with_context(|| format!("{} is not a montecarlo report", path.display()))?;
                reports.push(r);
            }
            let report = host_sim::montecarlo::merge(reports)?;
            let t = &report.totals;
            println!(
                "merged {} reports: {} of {} converged ({:.1} %), {} errors",
                dirs.len(),
                t.converged,
                t.runs,
                100.0 * t.converged_fraction,
                t.errors
            );
            prepare_out_dir(&out)?;
            let path = out.join("montecarlo.json");
            std::fs::write(&path, serde_json::to_string_pretty(&report)?)?;
            println!("wrote {}", path.display());
        }
        Cmd::Montecarlo {
            merge: None,
            scenario,
            shard,
            runs,
            seed,
            out,
            duration_s,
            speed_mps,
        } => {
            cli::check_runs(runs)?;
            anyhow::ensure!(
                duration_s > 0.0 && duration_s <= 10_000.0,
                "--duration-s {duration_s} is out of range (0, 10000]"
            );
            anyhow::ensure!(
                speed_mps > 0.0 && speed_mps <= 3.0,
                "--speed-mps {speed_mps} is out of range (0, 3] (the gain schedule's span)"
            );
            let shard = shard.unwrap_or(host_sim::montecarlo::Shard::WHOLE);
            let base = match scenario {
                Some(p) => Scenario::load(&p)?,
                None => Scenario::case_study()?,
            };
            prepare_out_dir(&out)?;
            let bar = ProgressBar::new(shard.indices(runs).count() as u64);
            bar.set_style(
                ProgressStyle::with_template("montecarlo [{bar:40}] {pos}/{len} {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            let report = host_sim::montecarlo::run_shard(
                &base,
                runs,
                shard,
                seed,
                duration_s,
                speed_mps,
                &|| bar.inc(1),
            );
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
            let path = out.join("montecarlo.json");
            std::fs::write(&path, serde_json::to_string_pretty(&report)?)?;
            println!("wrote {}", path.display());
        }
        Cmd::Keygen { out, key_id } => {
            let k = host_sim::keys::keygen(&out, key_id)?;
            println!("wrote {} (key id {}, mode 0600)", out.display(), k.id);
        }
        Cmd::Run {
            scenario,
            out,
            capture,
            link,
            baud,
            idle_gap_ms,
            timeout_s,
            key,
            firmware,
            machine,
            live,
            pace,
        } => {
            anyhow::ensure!(
                timeout_s.is_finite() && timeout_s > 0.0 && timeout_s <= 3600.0,
                "--timeout-s {timeout_s} is out of range (0, 3600]"
            );
            let kind = match &link {
                LinkChoice::InProcess => cli::LinkKind::InProcess,
                LinkChoice::Pty => cli::LinkKind::Pty,
                LinkChoice::Serial(_) => cli::LinkKind::Serial,
            };
            cli::check_serial_only_options(kind, baud, idle_gap_ms)?;
            anyhow::ensure!(
                key.is_none() || kind != cli::LinkKind::InProcess,
                "--key applies to --link pty and serial:PATH; the in-process vehicle draws a \
                 fresh key per run"
            );
            let key = key
                .map(|p| host_sim::keys::KeyMaterial::read(&p))
                .transpose()?;
            let (machine, firmware) = cli::pty_board(kind, machine, firmware)?;
            let s = match scenario {
                Some(p) => Scenario::load(&p)?,
                None => Scenario::case_study()?,
            };
            let pace = pace.or(live.map(|_| host_sim::live::DEFAULT_PACE));
            let pacer = pace.map(host_sim::live::Pacer::new).transpose()?;
            // Everything in the scenario is checked by now; the output directory next, so
            // that nothing is simulated for a run whose results could not be written.
            prepare_out_dir(&out)?;
            let view = match live {
                Some(addr) => {
                    let view = host_sim::live::LiveView::bind(addr, &s.name)?;
                    eprintln!(
                        "live view on ws://{} ({}): in Foxglove, Open connection, Foxglove \
                         WebSocket",
                        view.local_addr(),
                        host_sim::live::SUBPROTOCOL
                    );
                    Some(view)
                }
                None => None,
            };
            // Paced first, so that each step is published when its time has come.
            let mut observer = (pacer, view);
            let bar = ProgressBar::new(1000);
            bar.set_style(
                ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar.set_message(s.name.clone());
            let opts = RunOptions {
                capture,
                timeout: std::time::Duration::from_secs_f64(timeout_s),
                key,
            };
            let started = std::time::Instant::now();
            let mut progress = |f: f64| bar.set_position((f * 1000.0) as u64);
            let outp = match &link {
                LinkChoice::Pty => {
                    let qemu = host_sim::link::pty::PtyOptions {
                        machine,
                        ..Default::default()
                    };
                    let board = host_sim::link::pty::PtyLink::spawn_with(&firmware, &qemu)?;
                    bar.println(format!(
                        "firmware on QEMU {}, {} on {}; ready {:.0} ms after QEMU started",
                        machine.name(),
                        machine.port(),
                        board.pty_path().display(),
                        board.ready_after().as_secs_f64() * 1e3
                    ));
                    host_sim::runner::run_observed(&s, board, &opts, &mut progress, &mut observer)?
                }
                LinkChoice::Serial(path) => {
                    let baud = baud.unwrap_or(host_sim::link::serial::DEFAULT_BAUD);
                    let serial = (path.as_path(), baud, idle_gap_ms);
                    run_serial(&s, serial, &opts, &bar, &mut observer)?
                }
                LinkChoice::InProcess => {
                    run_in_process_observed(&s, &opts, &mut progress, &mut observer)?
                }
            };
            drop(observer);
            bar.finish();
            let wall = started.elapsed().as_secs_f64();
            println!("{}", print_table(&outp.summary));
            let steps = outp.samples.len().max(1) as f64;
            let (up, down) = outp.bytes_up_down;
            println!(
                "link: {:.1} B/step up, {:.1} B/step down (incl. setup)",
                up as f64 / steps,
                down as f64 / steps
            );
            let sim = outp.samples.last().map_or(0.0, |x| x.t_s);
            println!(
                "simulated {sim:.1} s in {wall:.3} s wall ({:.0}x real time)",
                sim / wall.max(1e-9)
            );
            let files = write_all(&out, &outp.samples, &outp.summary, &outp.context.path)?;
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

/// The serial port, its baud rate and `--idle-gap-ms`.
type SerialChoice<'a> = (&'a std::path::Path, u32, Option<f64>);

#[cfg(unix)]
fn run_serial(
    s: &Scenario,
    (path, baud, idle_gap_ms): SerialChoice<'_>,
    opts: &RunOptions,
    bar: &ProgressBar,
    observer: &mut dyn StepObserver,
) -> Result<host_sim::runner::RunOutput> {
    use host_sim::link::serial::{SerialLink, SerialOptions};
    let idle_gap = match idle_gap_ms {
        Some(ms) if ms.is_finite() && ms > 0.0 && ms <= 1000.0 => {
            Some(std::time::Duration::from_secs_f64(ms / 1000.0))
        }
        Some(ms) => anyhow::bail!("--idle-gap-ms {ms} is out of range (0, 1000]"),
        None => None,
    };
    let serial = SerialOptions { baud, idle_gap };
    let (port, budget) = SerialLink::open_for_rate(path, &serial, s.control_rate_hz)?;
    // On stderr even when the progress bar is hidden (no terminal).
    bar.suspend(|| {
        eprintln!(
            "board on {} at {baud} baud 8N1: the busier direction uses {:.0} % of it at {} Hz, \
             a lock-step round trip {:.0} % of the period",
            path.display(),
            100.0 * budget.busier_share,
            s.control_rate_hz,
            100.0 * budget.round_trip_share
        );
        if let Some(w) = budget.warning() {
            eprintln!("{w}");
        }
    });
    let mut progress = |f: f64| bar.set_position((f * 1000.0) as u64);
    host_sim::runner::run_observed(s, port, opts, &mut progress, observer)
}

#[cfg(not(unix))]
fn run_serial(
    _: &Scenario,
    _: SerialChoice<'_>,
    _: &RunOptions,
    _: &ProgressBar,
    _: &mut dyn StepObserver,
) -> Result<host_sim::runner::RunOutput> {
    anyhow::bail!("--link serial:PATH needs a Unix host (termios)")
}
