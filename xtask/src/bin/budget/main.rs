//! `cargo budget`: the mps2-an386 board image's step cost, sizes and stack peak, checked
//! against the committed budget (`firmware/boards/mps2-an386/budget.toml`).
//!
//! # Design
//! 1. Builds the board image (`cargo build --release --locked` of the board crate; the ELF
//!    path comes from cargo's JSON messages, so `CARGO_TARGET_DIR` is honoured), or takes
//!    `--firmware ELF`.
//! 2. Reads text, data and bss from the ELF's section headers (the `object` crate) with
//!    llvm-size's Berkeley rules ([`sizes`]): text = allocated sections that are executable or
//!    read-only (`.vector_table`, `.text`, `.rodata`), data = other allocated sections with
//!    contents, bss = allocated writable `NOBITS` sections (`.bss`, `.uninit`).
//! 3. Flies the case study against the image over the pty link with QEMU in instruction
//!    counting mode ([`ICOUNT`]), uploading its tuning again every `--upload-every` (150)
//!    frames: the same gains, so the same run, but each upload is synthesised on the board
//!    between steps while it tracks: 1 ns of virtual time per guest instruction, so the board's
//!    25 MHz TIMER0 ticks once per 40 instructions (`firmware/boards/mps2-an386/src/step_cost.rs`).
//!    The board's boot calibration line must show that, or the run is refused.
//! 4. Parses the board's Shutdown lines: `stack_peak_bytes=N`, `step_instructions_mean=N
//!    step_instructions_max=N steps=N` (sensor steps that ended in Tracking, no upload
//!    pending) and `upload_steps=N upload_step_instructions_max=N` (tracking steps that began
//!    with an upload's gains pending, the swap included).
//!
//! `step_instructions` is the **max** over the tracking steps (each to +-40 instructions): a
//! loop deadline is met by the worst step, not the average; the mean is printed too.
//! `upload_step_instructions` is the max over the upload steps, gated by its budget and at
//! most [`UPLOAD_RATIO_MAX`] times `step_instructions`. Prints a report, then as its last line
//! `step_instructions=N upload_step_instructions=N text_bytes=N data_bytes=N bss_bytes=N
//! stack_peak_bytes=N verify_instructions=N` (the largest request's tag verification, from the
//! boot line `auth_verify_instructions_command=N auth_verify_instructions_mission=N`); exits
//! with status 1 if a figure exceeds its `budget_*`.
//! The `goal_*` figures are reported as met or not, never gated.

use anyhow::{ensure, Context, Result};
use clap::Parser;
use host_sim::link::pty::{PtyLink, PtyOptions};
use host_sim::runner::{run_reuploading_tuning, RunOptions};
use host_sim::scenario::Scenario;
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// QEMU's instruction counting mode: 2^0 ns per instruction, virtual time not tied to the
/// host clock, no warp while idle (the board never idles: it polls).
const ICOUNT: &str = "shift=0,align=off,sleep=off";
/// Guest instructions per TIMER0 tick under [`ICOUNT`] (25 MHz: 40 ns).
const INSTRUCTIONS_PER_TICK: u64 = 40;
/// The board crate, relative to the repository root.
const BOARD_MANIFEST: &str = "firmware/boards/mps2-an386/Cargo.toml";
/// The board's budget file, relative to the repository root.
const BUDGET_FILE: &str = "firmware/boards/mps2-an386/budget.toml";
/// Board console line prefixes (firmware/boards/mps2-an386/src/{stack,step_cost}.rs).
const CALIBRATION_PREFIX: &str = "step_cost_calibration:";
const STEP_PREFIX: &str = "step_instructions_mean=";
const OTHER_PREFIX: &str = "other_steps=";
const STACK_PREFIX: &str = "stack_peak_bytes=";
const UPLOAD_PREFIX: &str = "upload_steps=";
/// Largest allowed upload step cost as a multiple of the normal maximum.
const UPLOAD_RATIO_MAX: f64 = 1.1;
const VERIFY_PREFIX: &str = "auth_verify_instructions_command=";

#[derive(Parser)]
#[command(about = "Board image step cost, sizes and stack peak against budget.toml")]
struct Cli {
    /// Board ELF to measure instead of building it.
    #[arg(long)]
    firmware: Option<PathBuf>,
    /// Budget file (default: firmware/boards/mps2-an386/budget.toml).
    #[arg(long)]
    budget: Option<PathBuf>,
    /// QEMU executable (e.g. a wrapper script adding `-d exec,in_asm` for a profile).
    #[arg(long, default_value = "qemu-system-arm")]
    qemu: OsString,
    /// Scenario to fly instead of the case study (for profiling: the budget is defined on the
    /// case study).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Upload the scenario's tuning again before every N-th sensor frame (the upload figure).
    #[arg(long, default_value_t = 150, value_parser = clap::value_parser!(u64).range(1..))]
    upload_every: u64,
}

mod sizes;

use sizes::berkeley_sizes;

/// `key=N` pairs of a console line (tokens split on white space; others ignored).
fn fields(line: &str) -> BTreeMap<&str, u64> {
    line.split_whitespace()
        .filter_map(|t| {
            let (k, v) = t.split_once('=')?;
            Some((k, v.parse().ok()?))
        })
        .collect()
}

/// The last console line starting with `prefix`.
fn line_with<'a>(console: &'a str, prefix: &str) -> Option<&'a str> {
    console
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with(prefix))
}

/// One integer field of a console line.
fn field(line: &str, key: &str) -> Result<u64> {
    fields(line)
        .get(key)
        .copied()
        .with_context(|| format!("board console line `{line}` has no `{key}=N`"))
}

/// The board's figures from its console.
#[derive(Debug, PartialEq, Eq)]
struct BoardFigures {
    calibration_instructions: u64,
    calibration_ticks: u64,
    step_mean: u64,
    step_max: u64,
    steps: u64,
    other_steps: u64,
    other_max: u64,
    upload_steps: u64,
    upload_max: u64,
    stack_peak: u64,
    verify_command: u64,
    verify_mission: u64,
}

fn board_figures(console: &str) -> Result<BoardFigures> {
    let missing = |what: &str| format!("no `{what}` line on the board's console");
    let cal =
        line_with(console, CALIBRATION_PREFIX).with_context(|| missing(CALIBRATION_PREFIX))?;
    let step = line_with(console, STEP_PREFIX).with_context(|| missing(STEP_PREFIX))?;
    let other = line_with(console, OTHER_PREFIX).with_context(|| missing(OTHER_PREFIX))?;
    let stack = line_with(console, STACK_PREFIX).with_context(|| missing(STACK_PREFIX))?;
    let upload = line_with(console, UPLOAD_PREFIX).with_context(|| missing(UPLOAD_PREFIX))?;
    let verify = line_with(console, VERIFY_PREFIX).with_context(|| missing(VERIFY_PREFIX))?;
    ensure!(
        stack[STACK_PREFIX.len()..]
            .chars()
            .all(|c| c.is_ascii_digit()),
        "the board's stack paint window overflowed: `{stack}`"
    );
    Ok(BoardFigures {
        calibration_instructions: field(cal, "instructions")?,
        calibration_ticks: field(cal, "ticks")?,
        step_mean: field(step, "step_instructions_mean")?,
        step_max: field(step, "step_instructions_max")?,
        steps: field(step, "steps")?,
        other_steps: field(other, "other_steps")?,
        other_max: field(other, "other_step_instructions_max")?,
        upload_steps: field(upload, "upload_steps")?,
        upload_max: field(upload, "upload_step_instructions_max")?,
        stack_peak: field(stack, "stack_peak_bytes")?,
        verify_command: field(verify, "auth_verify_instructions_command")?,
        verify_mission: field(verify, "auth_verify_instructions_mission")?,
    })
}

/// Integer `key = N` entries of the budget file.
fn read_budget(path: &Path) -> Result<BTreeMap<String, u64>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let table: toml::Table =
        toml::from_str(&text).with_context(|| format!("{}", path.display()))?;
    table
        .into_iter()
        .map(|(k, v)| {
            let n = v
                .as_integer()
                .and_then(|n| u64::try_from(n).ok())
                .with_context(|| {
                    format!("{}: `{k}` is not a non-negative integer", path.display())
                })?;
            Ok((k, n))
        })
        .collect()
}

/// Builds the board image and returns its path (module docs).
fn build_board(root: &Path) -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    eprintln!("budget: building the board image ({BOARD_MANIFEST})");
    let out = Command::new(&cargo)
        .current_dir(root)
        .args([
            "build",
            "--release",
            "--locked",
            "--manifest-path",
            BOARD_MANIFEST,
            // The public development key, as `cargo board` builds it: the figures do not
            // depend on the key.
            "--features",
            "dev-key",
        ])
        .args(["--target", "thumbv7em-none-eabihf"])
        .args(["--message-format", "json-render-diagnostics"])
        .stderr(Stdio::inherit())
        .output()
        .with_context(|| format!("running {}", cargo.to_string_lossy()))?;
    ensure!(out.status.success(), "board build failed ({})", out.status);
    let stdout = String::from_utf8_lossy(&out.stdout);
    stdout
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == "mps2-an386")
        .find_map(|m| m["executable"].as_str().map(PathBuf::from))
        .context("cargo reported no mps2-an386 executable")
}

/// Waits briefly for the board's last console lines (QEMU's console threads may lag the end
/// of the run) and parses them.
fn wait_for_figures(console: &Mutex<String>) -> Result<BoardFigures> {
    let deadline = Instant::now() + Duration::from_secs(5);
    loop {
        let text = console.lock().map(|c| c.clone()).unwrap_or_default();
        match board_figures(&text) {
            Ok(f) => return Ok(f),
            Err(e) if Instant::now() >= deadline => {
                return Err(e.context(format!("board console output: {}", text.trim())))
            }
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    }
}

/// One gated figure of the report; returns true if it is within budget.
fn check(name: &str, value: u64, budget: u64, goal: Option<u64>, note: &str) -> bool {
    let ok = value <= budget;
    let goal = goal.map_or(String::new(), |g| {
        let met = if value <= g { "met" } else { "NOT MET" };
        format!("  goal {g}: {met}")
    });
    let verdict = if ok { "ok" } else { "OVER BUDGET" };
    println!("  {name:<18} {value:>7}  budget {budget:>7}: {verdict}{goal}{note}");
    ok
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .context("xtask has no parent directory")?
        .to_path_buf();
    let budget_path = cli.budget.unwrap_or_else(|| root.join(BUDGET_FILE));
    let budget = read_budget(&budget_path)?;
    let key = |k: &str| {
        budget
            .get(k)
            .copied()
            .with_context(|| format!("{} has no `{k} = N`", budget_path.display()))
    };
    let elf = match cli.firmware {
        Some(p) => p,
        None => build_board(&root)?,
    };
    let image = std::fs::read(&elf).with_context(|| format!("reading {}", elf.display()))?;
    let sizes = berkeley_sizes(&image).with_context(|| format!("{}", elf.display()))?;

    let scenario = match &cli.scenario {
        Some(p) => Scenario::load(p)?,
        None => Scenario::case_study()?,
    };
    let opts = PtyOptions {
        qemu: cli.qemu,
        extra_args: vec!["-icount".into(), ICOUNT.into()],
        exit_grace: Duration::from_secs(30),
        ..PtyOptions::default()
    };
    eprintln!(
        "budget: case study on {} in QEMU -icount {ICOUNT}",
        elf.display()
    );
    let started = Instant::now();
    let link = PtyLink::spawn_with(&elf, &opts)?;
    let console = link.console_handle();
    run_reuploading_tuning(
        &scenario,
        link,
        &RunOptions::default(),
        cli.upload_every,
        &mut |_| {},
    )
    .context("case study over the pty (QEMU -icount)")?;
    eprintln!(
        "budget: case study done after {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let b = wait_for_figures(&console)?;
    let wall_s = started.elapsed().as_secs_f64();

    let expected_ticks = b.calibration_instructions as f64 / INSTRUCTIONS_PER_TICK as f64;
    ensure!(
        (b.calibration_ticks as f64 - expected_ticks).abs() <= 1.0,
        "calibration: {} instructions took {} timer ticks, expected {expected_ticks:.1} \
         (one per {INSTRUCTIONS_PER_TICK}): QEMU did not count instructions (-icount {ICOUNT})",
        b.calibration_instructions,
        b.calibration_ticks
    );
    ensure!(b.steps > 0, "the board recorded no tracking steps");
    ensure!(
        b.upload_steps > 0,
        "the board recorded no tracking step with an upload's gains pending (uploads every {} \
         frames)",
        cli.upload_every
    );

    println!("budget: {} ({wall_s:.1} s wall)", elf.display());
    println!(
        "  calibration: {} instructions = {} ticks x {INSTRUCTIONS_PER_TICK} = {}",
        b.calibration_instructions,
        b.calibration_ticks,
        b.calibration_ticks * INSTRUCTIONS_PER_TICK
    );
    let mut ok = true;
    let step_note = format!(
        "  (max of {} tracking steps, +-{INSTRUCTIONS_PER_TICK}; mean {}; {} other steps, \
         max {})",
        b.steps, b.step_mean, b.other_steps, b.other_max
    );
    ok &= check(
        "step_instructions",
        b.step_max,
        key("budget_step_instructions")?,
        Some(key("goal_step_instructions")?),
        &step_note,
    );
    ok &= check(
        "text_bytes",
        sizes.text,
        key("budget_text_bytes")?,
        Some(key("goal_text_bytes")?),
        "",
    );
    let ram_goal = key("goal_static_ram_bytes")?;
    let ram = sizes.data + sizes.bss;
    let ram_note = format!(
        "  (static RAM data + bss = {ram}: goal {ram_goal} {})",
        if ram <= ram_goal { "met" } else { "NOT MET" }
    );
    ok &= check(
        "data_bytes",
        sizes.data,
        key("budget_data_bytes")?,
        None,
        "",
    );
    ok &= check(
        "bss_bytes",
        sizes.bss,
        key("budget_bss_bytes")?,
        None,
        &ram_note,
    );
    ok &= check(
        "stack_peak_bytes",
        b.stack_peak,
        key("budget_stack_peak_bytes")?,
        Some(key("goal_stack_peak_bytes")?),
        "",
    );
    let ratio = b.upload_max as f64 / b.step_max.max(1) as f64;
    let upload_note = format!(
        "  ({} steps with an upload's gains pending, tuning re-uploaded every {} frames; \
         {ratio:.3} x the normal max, at most {UPLOAD_RATIO_MAX})",
        b.upload_steps, cli.upload_every
    );
    ok &= check(
        "upload_step_instr",
        b.upload_max,
        key("budget_upload_step_instructions")?,
        None,
        &upload_note,
    );
    if ratio > UPLOAD_RATIO_MAX {
        println!("  upload steps cost {ratio:.3} x the normal max: OVER {UPLOAD_RATIO_MAX}");
        ok = false;
    }
    let verify_note = format!(
        "  (largest request, a 16-way-point mission; a SetSpeed command {}; +-{INSTRUCTIONS_PER_TICK})",
        b.verify_command
    );
    ok &= check(
        "verify_instructions",
        b.verify_mission,
        key("budget_verify_instructions")?,
        None,
        &verify_note,
    );
    if !ok {
        println!(
            "budget: over budget ({}): raise a budget only on purpose",
            budget_path.display()
        );
    }
    println!(
        "step_instructions={} upload_step_instructions={} text_bytes={} data_bytes={} \
         bss_bytes={} stack_peak_bytes={} verify_instructions={}",
        b.step_max, b.upload_max, sizes.text, sizes.data, sizes.bss, b.stack_peak, b.verify_mission
    );
    if !ok {
        std::process::exit(1);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn board_figures_parse_the_console() {
        let console = "mps2-an386: step_cost_calibration: junk\n\
            step_cost_calibration: instructions=100001 ticks=2500\n\
            auth_verify_instructions_command=8000 auth_verify_instructions_mission=30000\n\
            mps2-an386: ready (boot took 3 ms)\n\
            mps2-an386: shutdown at 9 ms; frames ok 5\n\
            stack_peak_bytes=16512\n\
            step_instructions_mean=2100 step_instructions_max=2400 steps=1400\n\
            other_steps=100 other_step_instructions_mean=900 other_step_instructions_max=1000\n\
            upload_steps=12 upload_step_instructions_max=2440\n";
        assert_eq!(
            board_figures(console).unwrap(),
            BoardFigures {
                calibration_instructions: 100_001,
                calibration_ticks: 2500,
                step_mean: 2100,
                step_max: 2400,
                steps: 1400,
                other_steps: 100,
                other_max: 1000,
                upload_steps: 12,
                upload_max: 2440,
                stack_peak: 16512,
                verify_command: 8000,
                verify_mission: 30000,
            }
        );
        let overflowed = console.replace("=16512", "=65536 (the painted window overflowed)");
        assert!(board_figures(&overflowed).is_err());
        assert!(board_figures("stack_peak_bytes=1\n").is_err());
    }
}
