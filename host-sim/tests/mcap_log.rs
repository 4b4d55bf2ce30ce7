//! `run.mcap` read back by an independent reader: the Python `mcap` package (PyPI), with
//! CRC validation, through the summary section's index. The test fails, saying what to
//! install, when `python3` or its `mcap` module is missing (`.ci/run` installs it).
//!
//! The samples are made up so that every field of the first one differs from the others and
//! from zero; the file stays in `CARGO_TARGET_TMPDIR/mcap_log/` for a look.

use std::path::PathBuf;
use std::process::Command;

use anyhow::{bail, ensure, Context, Result};
use host_sim::report::mcap::{self, quaternion_from_zyx_rad, schemas, time_ns};
use host_sim::report::{self, LinkStep, Sample};
use protocol::messages::{status, LinkCounters, Mode};
use serde_json::Value;

const STEPS: usize = 25;
const DT_S: f64 = 0.1;
const WAYPOINTS: [[f64; 3]; 3] = [[0.0, 0.0, 10.0], [400.0, 0.0, 10.0], [400.0, 300.0, 25.0]];

fn samples() -> Vec<Sample> {
    (0..STEPS)
        .map(|i| {
            let k = i as f64;
            Sample {
                t_s: k * DT_S,
                north_m: 1.5 + 2.0 * k,
                east_m: 50.25 - 0.5 * k,
                down_m: 40.125 - 0.1 * k,
                roll_rad: 0.05 + 0.001 * k,
                pitch_rad: -0.2 + 0.01 * k,
                yaw_rad: 2.5 - 0.02 * k,
                u_mps: 1.25 + 0.01 * k,
                v_mps: -0.03,
                w_mps: 0.02,
                p_radps: 0.001,
                q_radps: -0.004,
                r_radps: 0.006,
                rpm: 180.5 + k,
                thrust_n: 95.0 + k,
                delta_d_rad: -0.1,
                delta_s_rad: 0.2,
                cross_track_m: 50.25 - 0.5 * k,
                vertical_track_m: 30.125 - 0.1 * k,
                along_track_m: 1.5 + 2.0 * k,
                theta_los_rad: 0.98,
                psi_los_rad: -1.19,
                theta_d_rad: 0.3,
                psi_d_rad: -0.7,
                u_d_mps: 1.2,
                sigma1: 0.0125,
                sigma2: -0.5,
                mode: report::mode_code(if i == 0 { Mode::Armed } else { Mode::Tracking }),
                status: if i == 0 {
                    status::RPM_SATURATED
                        | status::STEERING_RUDDER_SATURATED
                        | status::LOW_AUTHORITY
                } else {
                    0
                },
                active_leg: if i < 10 { 0 } else { 1 },
                link: LinkStep {
                    bytes_up: 120 + 30 * i as u64,
                    bytes_down: 200 + 70 * i as u64,
                    host: LinkCounters {
                        frames_ok: 3 + i as u32,
                        crc_errors: 1,
                        cobs_errors: 2,
                        decode_errors: 4,
                        overflow_errors: 5,
                    },
                    vehicle: LinkCounters {
                        frames_ok: 6 + i as u32,
                        crc_errors: 7,
                        cobs_errors: 8,
                        decode_errors: 9,
                        overflow_errors: 10,
                    },
                    telemetry_received: i != 0,
                    reply_lost: i == 0,
                    injected_lost_up: 11,
                    injected_lost_down: 12,
                    injected_corrupted_up: 13,
                    injected_corrupted_down: 14,
                },
                ..no_seabed()
            }
        })
        .collect()
}

/// Reads the file with Python's `mcap` and prints, as JSON: the header profile, every
/// channel with its schema and message count, the log times per topic and each topic's
/// first message decoded.
const READER_PY: &str = r#"
import json, sys
from mcap.reader import make_reader
out = {"channels": {}, "log_times": {}, "first": {}}
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, validate_crcs=True)
    summary = reader.get_summary()
    if summary is None or summary.statistics is None:
        sys.exit("no summary section with statistics")
    out["message_count"] = summary.statistics.message_count
    for cid, ch in summary.channels.items():
        sc = summary.schemas[ch.schema_id]
        json.loads(sc.data)
        out["channels"][ch.topic] = {
            "message_encoding": ch.message_encoding,
            "schema_name": sc.name,
            "schema_encoding": sc.encoding,
            "count": summary.statistics.channel_message_counts.get(cid, 0),
        }
    for schema, ch, msg in reader.iter_messages(log_time_order=True):
        out["log_times"].setdefault(ch.topic, []).append(msg.log_time)
        if ch.topic not in out["first"]:
            out["first"][ch.topic] = json.loads(msg.data)
print(json.dumps(out))
"#;

fn python_read(path: &std::path::Path) -> Result<Value> {
    let probe = Command::new("python3").args(["-c", "import mcap"]).output();
    match probe {
        Ok(o) if o.status.success() => {}
        Ok(o) => bail!(
            "the Python `mcap` package is missing, this test reads run.mcap with it: \
             run `python3 -m pip install mcap` ({})",
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Err(e) => bail!("python3 not found ({e}); install Python 3 and `pip install mcap`"),
    }
    let out = Command::new("python3")
        .args(["-c", READER_PY])
        .arg(path)
        .output()
        .context("running python3")?;
    ensure!(
        out.status.success(),
        "Python's mcap reader failed on {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(serde_json::from_slice(&out.stdout)?)
}

#[test]
fn run_mcap_reads_back_with_python_mcap() -> Result<()> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mcap_log");
    std::fs::create_dir_all(&dir)?;
    let samples = samples();
    let path = mcap::write_run_mcap(&dir, &samples, &WAYPOINTS)?;
    assert_eq!(
        path.file_name().and_then(|n| n.to_str()),
        Some(report::RUN_MCAP)
    );
    let bytes = std::fs::read(&path)?;
    let magic = b"\x89MCAP0\r\n";
    assert!(
        bytes.starts_with(magic) && bytes.ends_with(magic),
        "MCAP magic at both ends"
    );

    let got = python_read(&path)?;
    let channels = got["channels"].as_object().context("channels")?;
    let expected_schema = [
        ("/tf_static", schemas::FRAME_TRANSFORM, 1),
        ("/scene", schemas::SCENE_UPDATE, 1),
        ("/tf", schemas::FRAME_TRANSFORM, STEPS),
        ("/state", schemas::VEHICLE_STATE, STEPS),
        ("/path_errors", schemas::PATH_ERRORS, STEPS),
        ("/references", schemas::REFERENCES, STEPS),
        ("/sliding", schemas::SLIDING_SURFACES, STEPS),
        ("/actuators", schemas::ACTUATORS, STEPS),
        ("/mode", schemas::MODE, STEPS),
        ("/link", schemas::LINK, STEPS),
    ];
    assert_eq!(channels.len(), expected_schema.len(), "{channels:?}");
    for (topic, name, count) in expected_schema {
        let ch = &channels[topic];
        assert_eq!(ch["schema_name"], name, "{topic}");
        assert_eq!(ch["schema_encoding"], "jsonschema", "{topic}");
        assert_eq!(ch["message_encoding"], "json", "{topic}");
        assert_eq!(ch["count"], count, "{topic}");
    }
    assert_eq!(got["message_count"], 2 + 8 * STEPS);

    // One message per step on each per-step channel, at the sample's time.
    let times: Vec<u64> = samples.iter().map(|s| time_ns(s.t_s)).collect();
    for topic in mcap::PER_STEP_TOPICS {
        let logged: Vec<u64> = serde_json::from_value(got["log_times"][topic].clone())?;
        assert_eq!(logged, times, "{topic}");
    }
    assert_eq!(times[3], 300_000_000, "log time is run time in ns");

    let s = samples[0];
    let first = &got["first"];
    let tf = &first["/tf"];
    assert_eq!(tf["parent_frame_id"], mcap::NED_FRAME);
    assert_eq!(tf["child_frame_id"], mcap::VEHICLE_FRAME);
    assert_eq!(tf["translation"]["x"], s.north_m);
    assert_eq!(tf["translation"]["y"], s.east_m);
    assert_eq!(tf["translation"]["z"], s.down_m);
    let [qx, qy, qz, qw] = quaternion_from_zyx_rad(s.roll_rad, s.pitch_rad, s.yaw_rad);
    assert_eq!(
        [
            &tf["rotation"]["x"],
            &tf["rotation"]["y"],
            &tf["rotation"]["z"],
            &tf["rotation"]["w"]
        ],
        [qx, qy, qz, qw]
    );
    assert_eq!(tf["timestamp"]["sec"], 0);

    let state = &first["/state"];
    assert_eq!(state["north_m"], s.north_m);
    assert_eq!(state["yaw_rad"], s.yaw_rad);
    assert_eq!(state["u_mps"], s.u_mps);
    assert_eq!(state["r_radps"], s.r_radps);
    let errors = &first["/path_errors"];
    assert_eq!(errors["cross_track_m"], s.cross_track_m);
    assert_eq!(errors["vertical_track_m"], s.vertical_track_m);
    assert_eq!(errors["along_track_m"], s.along_track_m);
    assert_eq!(errors["active_leg"], s.active_leg);
    let refs = &first["/references"];
    assert_eq!(refs["theta_los_rad"], s.theta_los_rad);
    assert_eq!(refs["psi_d_rad"], s.psi_d_rad);
    assert_eq!(refs["u_d_mps"], s.u_d_mps);
    assert_eq!(first["/sliding"]["sigma1"], s.sigma1);
    assert_eq!(first["/sliding"]["sigma2"], s.sigma2);
    let act = &first["/actuators"];
    assert_eq!(act["rpm"], s.rpm);
    assert_eq!(act["thrust_n"], s.thrust_n);
    assert_eq!(act["delta_d_rad"], s.delta_d_rad);
    assert_eq!(act["delta_s_rad"], s.delta_s_rad);
    let mode = &first["/mode"];
    assert_eq!(mode["mode"], "armed");
    assert_eq!(mode["mode_code"], s.mode);
    assert_eq!(mode["status_bits"], s.status);
    assert_eq!(
        mode["status_flags"],
        serde_json::json!([
            "rpm_saturated",
            "steering_rudder_saturated",
            "low_authority"
        ])
    );

    let link = &first["/link"];
    assert_eq!(link["bytes_up"], s.link.bytes_up);
    assert_eq!(link["bytes_down"], s.link.bytes_down);
    assert_eq!(link["host"]["frames_ok"], s.link.host.frames_ok);
    assert_eq!(link["host"]["overflow_errors"], s.link.host.overflow_errors);
    assert_eq!(link["vehicle"]["crc_errors"], s.link.vehicle.crc_errors);
    assert_eq!(
        link["vehicle"]["decode_errors"],
        s.link.vehicle.decode_errors
    );
    assert_eq!(link["telemetry_received"], false);
    assert_eq!(link["reply_lost"], true);
    assert_eq!(link["injected_lost_up"], s.link.injected_lost_up);
    assert_eq!(
        link["injected_corrupted_down"],
        s.link.injected_corrupted_down
    );

    let world = &first["/tf_static"];
    assert_eq!(world["parent_frame_id"], mcap::WORLD_FRAME);
    assert_eq!(world["child_frame_id"], mcap::NED_FRAME);
    let entities = first["/scene"]["entities"].as_array().context("entities")?;
    let path_entity = entities
        .iter()
        .find(|e| e["id"] == "path")
        .context("path")?;
    assert_eq!(path_entity["frame_id"], mcap::NED_FRAME);
    let points = path_entity["lines"][0]["points"]
        .as_array()
        .context("points")?;
    assert_eq!(points.len(), WAYPOINTS.len());
    assert_eq!(points[2]["y"], WAYPOINTS[2][1]);
    assert_eq!(points[2]["z"], WAYPOINTS[2][2]);
    let vehicle = entities
        .iter()
        .find(|e| e["id"] == "vehicle")
        .context("vehicle")?;
    assert_eq!(vehicle["frame_id"], mcap::VEHICLE_FRAME);
    assert_eq!(vehicle["frame_locked"], true);
    assert_eq!(vehicle["arrows"].as_array().map(Vec::len), Some(1));
    Ok(())
}

#[test]
fn an_empty_run_still_has_the_scene_and_every_channel() -> Result<()> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("mcap_log_empty");
    std::fs::create_dir_all(&dir)?;
    let path = mcap::write_run_mcap(&dir, &[], &[])?;
    let got = python_read(&path)?;
    assert_eq!(got["message_count"], 2);
    assert_eq!(got["channels"].as_object().map(|c| c.len()), Some(10));
    assert_eq!(got["channels"]["/mode"]["count"], 0);
    Ok(())
}

/// Panel ids of a layout tree (`first`/`second` splits with panel-id leaves).
fn layout_panels(node: &Value, out: &mut Vec<String>) {
    match node {
        Value::String(id) => out.push(id.clone()),
        Value::Object(split) => {
            for side in ["first", "second"] {
                layout_panels(&split[side], out);
            }
        }
        _ => {}
    }
}

/// `docs/foxglove-layout.json` opens only panels it configures, and every plotted message
/// path names a field of a channel's schema (so the layout cannot drift from the writer).
#[test]
fn the_foxglove_layout_plots_fields_that_run_mcap_has() -> Result<()> {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/foxglove-layout.json");
    let layout: Value = serde_json::from_str(&std::fs::read_to_string(file)?)?;
    let configs = layout["configById"].as_object().context("configById")?;
    let mut panels = Vec::new();
    layout_panels(&layout["layout"], &mut panels);
    let mut configured: Vec<&String> = configs.keys().collect();
    configured.sort();
    let mut shown: Vec<&String> = panels.iter().collect();
    shown.sort();
    assert_eq!(shown, configured, "panels in the tree vs configured");

    let mut plotted = 0;
    for (id, config) in configs {
        if id.starts_with("3D!") {
            assert_eq!(config["followTf"], mcap::VEHICLE_FRAME);
            assert_eq!(config["topics"]["/scene"]["visible"], true);
            continue;
        }
        for p in config["paths"].as_array().context("paths")? {
            let value = p["value"].as_str().context("path value")?;
            let (topic, rest) = value.split_once('.').context("topic.field")?;
            let field = rest.split(".@").next().unwrap_or(rest);
            let (_, schema) = schemas::for_topic(topic).with_context(|| value.to_string())?;
            // A nested field (`host.crc_errors`) through the nested objects' properties.
            let found = field
                .split('.')
                .try_fold(&schema, |s, name| s["properties"].get(name));
            assert!(found.is_some(), "{id}: {value} is not a field of {topic}");
            plotted += 1;
        }
    }
    assert!(plotted >= 15, "only {plotted} series");
    Ok(())
}

/// The seabed fields of a run without a seabed (the rest is set by the caller).
fn no_seabed() -> Sample {
    Sample {
        altitude_m: f64::NAN,
        altitude_measured_m: f64::NAN,
        seabed_down_m: f64::NAN,
        vertical_mode: host_sim::report::vertical_mode_code(Some(protocol::VerticalMode::Depth)),
        ..Sample::default()
    }
}
