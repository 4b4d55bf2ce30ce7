//! The built `host-sim` binary on invalid input: non-zero exit, the exact message once on
//! stderr, and nothing simulated or written (the `--out` directory is not even created).

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh, empty temporary directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("host-sim-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The case study with 40 way-points (a zig-zag, 100 m north and 50 m east apart; the speed
/// of way-point 37 is 0) written to `dir/forty.toml`, its vehicle given as an absolute path.
fn forty_waypoints(dir: &Path) -> PathBuf {
    let text = host_sim::scenario::CASE_STUDY_TOML;
    let vehicle = Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/hugin-1000.toml");
    let list: Vec<String> = (0..40)
        .map(|i| {
            let east = if i % 2 == 0 { 0 } else { 50 };
            let speed = if i == 37 { "0.0" } else { "1.25" };
            format!(
                "  {{ position_ned_m = [{}.0, {east}.0, 100.0], speed_mps = {speed} }}",
                100 * i
            )
        })
        .collect();
    let start = text.find("waypoints = [").unwrap();
    let end = start + text[start..].find("]\n\n").unwrap();
    let text = format!(
        "{}waypoints = [\n{}\n{}",
        &text[..start],
        list.join(",\n"),
        &text[end..]
    )
    .replace(
        "vehicle = \"../../vehicles/hugin-1000.toml\"",
        &format!("vehicle = {:?}", vehicle.display().to_string()),
    );
    let path = dir.join("forty.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn host_sim(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn invalid_scenario_is_refused_before_anything_is_simulated_or_written() {
    let dir = temp_dir("forty");
    let scenario = forty_waypoints(&dir);
    let out = dir.join("out");
    let o = host_sim(&[
        "run".as_ref(),
        scenario.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(!o.status.success(), "{o:?}");
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!(
            "error: scenario {}: mission.waypoints[37].speed_mps = 0 is out of range (0, 3]\n",
            scenario.display()
        )
    );
    // No run: nothing on stdout (the summary table), no output directory.
    assert_eq!(String::from_utf8_lossy(&o.stdout), "");
    assert!(!out.exists(), "{} was created", out.display());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn out_under_a_file_is_refused_before_the_run() {
    let dir = temp_dir("outfile");
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let out = file.join("case-study");
    let o = host_sim(&["run".as_ref(), "--out".as_ref(), out.as_os_str()]);
    assert!(!o.status.success(), "{o:?}");
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!(
            "error: --out {}: cannot create the directory: Not a directory (os error 20)\n",
            out.display()
        )
    );
    assert_eq!(String::from_utf8_lossy(&o.stdout), "");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn parse_error_prints_the_parser_message_once() {
    let dir = temp_dir("parse");
    let path = dir.join("typo.toml");
    let text =
        host_sim::scenario::CASE_STUDY_TOML.replace("duration_s = 150.0", "duraton_s = 150.0");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let o = host_sim(&[
        "run".as_ref(),
        path.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with(&format!(
            "error: scenario {}: TOML parse error",
            path.display()
        )),
        "{err}"
    );
    assert_eq!(err.matches("unknown field `duraton_s`").count(), 1, "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
