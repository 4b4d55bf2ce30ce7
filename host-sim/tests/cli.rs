//! The `host-sim` binary as a user meets it: a closed stdout, error messages, option
//! combinations that are refused, and a binary moved away from its source tree. Each test
//! runs the built binary (`CARGO_BIN_EXE_host-sim`) and checks exit codes and exact stderr.
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_host-sim");

/// A fresh empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("host-sim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary in `cwd` with `args`; RUST_BACKTRACE=1 so a stray backtrace would show.
fn host_sim(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts a failed run: exit code 1, nothing on stdout, exactly `expected` on stderr.
fn assert_error(o: &Output, expected: &str) {
    assert_eq!(o.status.code(), Some(1), "stderr: {}", stderr(o));
    assert_eq!(stderr(o), expected);
    assert!(o.stdout.is_empty(), "stdout: {:?}", o.stdout);
}

#[test]
fn a_closed_stdout_ends_printing_quietly_and_the_run_still_writes_its_report() {
    let dir = scratch("pipe");
    let mut child = Command::new(BIN)
        .args(["run", "--out", "out"])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the binary prints anything (as `| head -0` would).
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(
        stderr(&o).is_empty(),
        "a broken pipe is silent: {}",
        stderr(&o)
    );
    for f in ["summary.json", "trajectory.csv", "path.png", "run.mcap"] {
        assert!(dir.join("out").join(f).is_file(), "{f} not written");
    }
}

#[test]
fn a_failing_stdout_other_than_a_closed_pipe_is_reported_once_and_exits_1() {
    let dir = scratch("full");
    let o = Command::new(BIN)
        .args(["run", "--out", "out"])
        .current_dir(&dir)
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "stderr: {}", stderr(&o));
    assert_eq!(
        stderr(&o),
        "host-sim: stdout: No space left on device (os error 28); no further output there\n"
    );
    assert!(
        dir.join("out/summary.json").is_file(),
        "the report is still written"
    );
}

#[test]
fn an_error_prints_each_cause_once_and_no_backtrace() {
    let dir = scratch("cause");
    let o = host_sim(&dir, &["run", "missing.toml"]);
    assert_error(
        &o,
        "error: cannot read scenario missing.toml: No such file or directory (os error 2)\n",
    );
    // A missing vehicle file is found while the scenario loads: one line naming both files
    // (error_report's "caused by" lines are unit-tested in src/cli.rs).
    let scenario = host_sim::scenario::CASE_STUDY_TOML.replace(
        "vehicle = \"../../vehicles/hugin-1000.toml\"",
        "vehicle = \"nope.toml\"",
    );
    std::fs::write(dir.join("s.toml"), scenario).unwrap();
    let o = host_sim(&dir, &["run", "s.toml"]);
    assert_error(
        &o,
        "error: scenario s.toml: cannot read vehicle file nope.toml: No such file or directory \
         (os error 2)\n",
    );
}

#[test]
fn the_pty_link_without_a_board_image_names_the_image_and_cargo_board() {
    let dir = scratch("pty");
    let o = host_sim(&dir, &["run", "--link", "pty", "--firmware", "board.elf"]);
    assert_error(
        &o,
        "error: --link pty --machine mps2-an386 needs the board image board.elf (--firmware), \
         which does not exist (relative to the current directory): build it with `cargo board` \
         from the repository root, or pass --firmware PATH\n",
    );
}

#[test]
fn the_l475_machine_defaults_to_its_own_image_and_names_cargo_board_l475() {
    let dir = scratch("l475");
    let o = host_sim(
        &dir,
        &["run", "--link", "pty", "--machine", "b-l475e-iot01a"],
    );
    assert_error(
        &o,
        "error: --link pty --machine b-l475e-iot01a needs the board image \
         firmware/boards/stm32/target/thumbv7em-none-eabihf/release/stm32l475 (--firmware), \
         which does not exist (relative to the current directory): build it with `cargo \
         board-l475` from the repository root, or pass --firmware PATH\n",
    );
}

#[test]
fn machine_and_firmware_are_refused_without_the_pty_link_and_unknown_machines_named() {
    let dir = scratch("machine");
    let o = host_sim(&dir, &["run", "--machine", "b-l475e-iot01a"]);
    assert_error(
        &o,
        "error: --machine b-l475e-iot01a applies to --link pty only; this run uses --link \
         in-process (no QEMU)\n",
    );
    let o = host_sim(&dir, &["run", "--firmware", "x.elf"]);
    assert_error(
        &o,
        "error: --firmware x.elf applies to --link pty only; this run uses --link in-process \
         (no QEMU)\n",
    );
    let o = host_sim(
        &dir,
        &["run", "--link", "pty", "--machine", "netduinoplus2"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("netduinoplus2") && err.contains("mps2-an386, b-l475e-iot01a"),
        "{err}"
    );
    assert!(!dir.join("out").exists(), "a refused run writes nothing");
}

#[test]
fn serial_only_options_are_refused_on_the_in_process_and_pty_links() {
    let dir = scratch("baud");
    let o = host_sim(&dir, &["run", "--baud", "9600"]);
    assert_error(
        &o,
        "error: --baud 9600 applies to --link serial:PATH only; this run uses --link \
         in-process (no serial port)\n",
    );
    let o = host_sim(&dir, &["run", "--link", "pty", "--idle-gap-ms", "20"]);
    assert_error(
        &o,
        "error: --idle-gap-ms 20 applies to --link serial:PATH only; this run uses --link pty \
         (no serial port)\n",
    );
    assert!(!dir.join("out").exists(), "a refused run writes nothing");
}

#[test]
fn montecarlo_with_zero_runs_is_an_error_naming_the_range() {
    let dir = scratch("runs");
    let o = host_sim(&dir, &["montecarlo", "--runs", "0", "--out", "mc"]);
    assert_error(&o, "error: --runs 0 is out of range [1, 1000000]\n");
    assert!(!dir.join("mc").exists(), "no empty report");
}

#[test]
fn the_default_scenario_needs_no_path_of_the_build_machine() {
    // The binary holds no path into this crate's source tree (the default scenario's
    // vehicle used to be `CARGO_MANIFEST_DIR/scenarios/../../vehicles/hugin-1000.toml`).
    let manifest_dir = env!("CARGO_MANIFEST_DIR").as_bytes();
    let image = std::fs::read(BIN).unwrap();
    assert!(
        !image.windows(manifest_dir.len()).any(|w| w == manifest_dir),
        "the binary embeds {}",
        env!("CARGO_MANIFEST_DIR")
    );
    // A copy elsewhere, run from elsewhere, flies the case study.
    let dir = scratch("moved");
    let moved = dir.join("host-sim");
    std::fs::copy(BIN, &moved).unwrap();
    let o = Command::new(&moved)
        .args(["run", "--out", "out"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
    let summary = std::fs::read_to_string(dir.join("out/summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let y_settled_s = summary["cross_track"]["time_below_0_5m_s"]
        .as_f64()
        .unwrap();
    assert!(
        (78.3..78.5).contains(&y_settled_s),
        "case study |y| < 0.5 m from {y_settled_s} s"
    );
}
