//! `report::write_all` on a synthetic run: every file is written, the CSV and JSON read back
//! to the samples and summary, and every PNG has the documented size (`run.mcap` is read back
//! in `mcap_log.rs`).
//!
//! The run comes from a kinematic stand-in for the vehicle (first-order speed, pitch and yaw
//! responses to LOS references), enough to give the plots the case study's shapes without
//! the plant. The files stay in `CARGO_TARGET_TMPDIR/report_write_all/` for a look.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{ensure, Context, Result};
use host_sim::report::{self, plots, ActuatorLimits, PlannedPath, RunContext, Sample};
use protocol::messages::{status, Mode};

const DT_S: f64 = 0.1;
const DURATION_S: f64 = 150.0;
const LOOKAHEAD_M: f64 = 20.0;
const SPEED_STEPS: [(f64, f64); 3] = [(0.0, 1.25), (70.0, 1.75), (110.0, 1.5)];
/// Path north at 10 m depth; the vehicle starts 50 m east of it and 30 m below.
const WAYPOINTS: [[f64; 3]; 2] = [[0.0, 0.0, 10.0], [400.0, 0.0, 10.0]];

fn desired_speed(t_s: f64) -> f64 {
    SPEED_STEPS
        .iter()
        .rev()
        .find(|(t, _)| t_s >= *t)
        .map_or(0.0, |&(_, u)| u)
}

/// A kinematic vehicle flying LOS guidance towards the north-going path.
fn synthetic_run() -> Vec<Sample> {
    let rudder_limit = 20.0_f64.to_radians();
    let (mut n, mut e, mut d) = (0.0, 50.0, 40.0);
    let (mut psi, mut theta, mut u, mut u_d) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let (mut psi_d, mut theta_d) = (0.0_f64, 0.0_f64);
    let steps = (DURATION_S / DT_S).round() as usize;
    (0..=steps)
        .map(|i| {
            let t_s = i as f64 * DT_S;
            let (y, z) = (e - WAYPOINTS[0][1], d - WAYPOINTS[0][2]);
            let psi_los = -(y / LOOKAHEAD_M).atan();
            let theta_los = (z / LOOKAHEAD_M).atan();
            psi_d += DT_S / 3.0 * (psi_los - psi_d);
            // Pitch reference limited as the firmware's `pitch_reference_limit_rad` would.
            theta_d += DT_S / 3.0 * (theta_los.clamp(-0.44, 0.44) - theta_d);
            u_d += DT_S / 2.0 * (desired_speed(t_s) - u_d);
            let delta_s_raw = 1.5 * (psi_d - psi);
            let delta_d_raw = -1.5 * (theta_d - theta);
            let delta_s = delta_s_raw.clamp(-rudder_limit, rudder_limit);
            let delta_d = delta_d_raw.clamp(-rudder_limit, rudder_limit);
            let rpm_raw = 140.0 * u_d + 60.0 * (u_d - u);
            let rpm = rpm_raw.clamp(-230.0, 230.0);
            let r = 0.5 * u * delta_s;
            let q = -0.4 * u * delta_d;
            let mut flags = 0;
            if rpm != rpm_raw {
                flags |= status::RPM_SATURATED;
            }
            if delta_d != delta_d_raw {
                flags |= status::DIVE_RUDDER_SATURATED;
            }
            if delta_s != delta_s_raw {
                flags |= status::STEERING_RUDDER_SATURATED;
            }
            if u < 0.5 {
                flags |= status::LOW_AUTHORITY;
            }
            let sample = Sample {
                t_s,
                north_m: n,
                east_m: e,
                down_m: d,
                roll_rad: -0.2 * r * u,
                pitch_rad: theta,
                yaw_rad: psi,
                u_mps: u,
                v_mps: -0.3 * r,
                w_mps: 0.2 * q,
                p_radps: 0.0,
                q_radps: q,
                r_radps: r,
                rpm,
                thrust_n: 60.0 * u * u,
                delta_d_rad: delta_d,
                delta_s_rad: delta_s,
                cross_track_m: y,
                vertical_track_m: z,
                along_track_m: n,
                theta_los_rad: theta_los,
                psi_los_rad: psi_los,
                theta_d_rad: theta_d,
                psi_d_rad: psi_d,
                u_d_mps: u_d,
                sigma1: theta - theta_d,
                sigma2: psi - psi_d,
                mode: report::mode_code(Mode::Tracking),
                status: flags,
                active_leg: 0,
                ..Sample::default()
            };
            u += DT_S / 5.0 * (rpm / 140.0 - u);
            psi += DT_S * r;
            theta += DT_S * q;
            n += DT_S * u * psi.cos() * theta.cos();
            e += DT_S * u * psi.sin() * theta.cos();
            d -= DT_S * u * theta.sin();
            sample
        })
        .collect()
}

/// The context of the synthetic run: its speed steps, way-points and HUGIN's limits.
fn context() -> RunContext {
    RunContext {
        scenario_name: "synthetic".to_string(),
        scenario_path: Some("scenarios/synthetic.toml".to_string()),
        speed_steps: SPEED_STEPS.to_vec(),
        path: PlannedPath::straight(WAYPOINTS.to_vec()),
        actuator_limits: ActuatorLimits {
            rpm_max: 230.0,
            rudder_max_rad: 20.0_f64.to_radians(),
        },
    }
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> Result<(u32, u32)> {
    let bytes = fs::read(path)?;
    ensure!(
        bytes.len() > 24,
        "{} is too short for a PNG",
        path.display()
    );
    ensure!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n") && &bytes[12..16] == b"IHDR",
        "{} is not a PNG",
        path.display()
    );
    let be =
        |at: usize| u32::from_be_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
    Ok((be(16), be(20)))
}

#[test]
fn write_all_writes_readable_csv_json_and_pngs() -> Result<()> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report_write_all");
    let samples = synthetic_run();
    let ctx = context();
    let summary = report::summarize(&samples, &ctx);
    println!("{}", report::print_table(&summary));
    let written = report::write_all(&dir, &samples, &summary, &ctx.path)?;

    let names: Vec<&str> = written
        .iter()
        .filter_map(|p| p.file_name().and_then(|n| n.to_str()))
        .collect();
    assert_eq!(
        names,
        [
            report::TRAJECTORY_CSV,
            report::SUMMARY_JSON,
            plots::ERRORS_PNG,
            plots::SPEEDS_PNG,
            plots::ANGLES_PNG,
            plots::ACTUATORS_PNG,
            plots::PATH_PNG,
            report::RUN_MCAP,
        ]
    );
    assert!(written.iter().all(|p| p.parent() == Some(dir.as_path())));

    // CSV: the required columns first, one row per sample, positions read back exactly.
    let csv = fs::read_to_string(dir.join(report::TRAJECTORY_CSV))?;
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().context("empty CSV")?.split(',').collect();
    let required = [
        "t_s",
        "north_m",
        "east_m",
        "down_m",
        "roll_rad",
        "pitch_rad",
        "yaw_rad",
        "u_mps",
        "v_mps",
        "w_mps",
        "p_radps",
        "q_radps",
        "r_radps",
        "rpm",
        "delta_d_rad",
        "delta_s_rad",
        "cross_track_m",
        "vertical_track_m",
        "mode",
    ];
    assert_eq!(header[..required.len()], required);
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), samples.len());
    let last: Vec<f64> = rows[rows.len() - 1]
        .split(',')
        .take(required.len())
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let end = samples[samples.len() - 1];
    assert_eq!(last[..4], [end.t_s, end.north_m, end.east_m, end.down_m]);
    assert_eq!(last[18], 2.0, "mode column holds the tracking code");

    // JSON: the figures of the summary, `None` as null.
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join(report::SUMMARY_JSON))?)?;
    assert_eq!(json["samples"], samples.len());
    let (y, z) = (
        summary.cross_track.context("one leg: whole-run y")?,
        summary.vertical_track.context("one leg: whole-run z")?,
    );
    assert_eq!(
        json["cross_track"]["time_below_0_5m_s"].as_f64(),
        y.time_below_0_5m_s
    );
    assert_eq!(
        json["vertical_track"]["overshoot_m"].as_f64(),
        Some(z.overshoot_m)
    );
    assert_eq!(
        json["speed_settling"].as_array().map(Vec::len),
        Some(SPEED_STEPS.len())
    );
    assert_eq!(
        json["status_fractions"]["low_authority"].as_f64(),
        Some(summary.status_fractions.low_authority)
    );
    assert_eq!(json["scenario_name"], "synthetic");
    assert_eq!(json["scenario_path"], "scenarios/synthetic.toml");
    assert_eq!(json["host_sim_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(json["legs"].as_array().map(Vec::len), Some(1));
    assert_eq!(
        json["legs"][0]["cross_track"]["time_below_0_5m_s"].as_f64(),
        summary.legs[0].cross_track.time_below_0_5m_s
    );
    assert_eq!(
        json["actuators"]["dive_rudder_deg"]["reversals"].as_u64(),
        Some(summary.actuators.dive_rudder_deg.reversals as u64)
    );

    // The stand-in converges: the summary must say so (a sanity check of the pipeline, the
    // metric values themselves are tested by hand-made signals in `report::summary`).
    assert!(y.time_below_0_5m_s.is_some_and(|t| t < 100.0));
    assert!(z.time_below_0_5m_s.is_some_and(|t| t < 100.0));
    assert!(summary.status_fractions.low_authority > 0.0);
    // The one leg starts with the run: its convergence time is the whole run's.
    assert_eq!(
        summary.legs[0].cross_track.time_below_0_5m_s,
        y.time_below_0_5m_s
    );

    for png in &written[2..written.len() - 1] {
        assert_eq!(
            png_size(png)?,
            (plots::WIDTH_PX, plots::HEIGHT_PX),
            "{}",
            png.display()
        );
        // A 1200x800 PNG of white alone compresses to a few kB; plots with text and lines are
        // much larger.
        assert!(
            fs::metadata(png)?.len() > 20_000,
            "{} looks empty",
            png.display()
        );
    }
    Ok(())
}

#[test]
fn write_all_handles_an_empty_run() -> Result<()> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report_write_all_empty");
    let summary = report::summarize(&[], &context());
    let written = report::write_all(&dir, &[], &summary, &PlannedPath::default())?;
    assert_eq!(written.len(), 8);
    let csv = fs::read_to_string(&written[0])?;
    assert_eq!(csv.lines().count(), 1, "header only");
    Ok(())
}

#[test]
fn write_all_reports_a_multi_leg_run_per_leg() -> Result<()> {
    // The synthetic run with a switch onto a second leg at 100 s (the errors stay those of
    // the first line: this checks the pipeline, not the metrics).
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report_write_all_legs");
    let mut samples = synthetic_run();
    for s in samples.iter_mut().filter(|s| s.t_s >= 100.0 - 1e-9) {
        s.active_leg = 1;
    }
    let mut ctx = context();
    ctx.path = PlannedPath::straight(vec![
        [0.0, 0.0, 10.0],
        [200.0, 0.0, 10.0],
        [200.0, 200.0, 10.0],
    ]);
    let summary = report::summarize(&samples, &ctx);
    let table = report::print_table(&summary);
    println!("{table}");
    let written = report::write_all(&dir, &samples, &summary, &ctx.path)?;
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join(report::SUMMARY_JSON))?)?;
    // No whole-run figures on a run that switched legs: the keys are absent.
    for key in ["cross_track", "vertical_track", "speed_settling"] {
        assert!(json.get(key).is_none(), "{key} in {json}");
    }
    let legs = json["legs"].as_array().context("legs")?;
    assert_eq!(legs.len(), 2);
    assert_eq!(legs[0]["switch_s"].as_f64(), Some(100.0));
    assert_eq!(legs[1]["start_s"].as_f64(), Some(100.0));
    assert_eq!(legs[1]["switch_s"], serde_json::Value::Null);
    assert!(legs[1]["course_change_deg"]
        .as_f64()
        .is_some_and(|d| (d - 90.0).abs() < 1e-9));
    assert!(table.contains("y<0.5 after [s]") && !table.contains("path error"));
    for png in written[2..]
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
    {
        assert_eq!(png_size(png)?, (plots::WIDTH_PX, plots::HEIGHT_PX));
    }
    Ok(())
}
