//! `run.mcap`: the run as an MCAP log that Foxglove (and PlotJuggler) open without setup.
//!
//! # Encoding
//! Every message is JSON (message encoding `json`) with a JSON Schema (schema encoding
//! `jsonschema`), so no protobuf or ROS toolchain is needed to read it. Chunks are not
//! compressed (the `mcap` crate is built without its zstd/lz4 C libraries).
//!
//! # Time
//! Log time, publish time and every `timestamp` field are the sample's simulated time
//! [`Sample::t_s`] in nanoseconds since the start of the run (so Foxglove shows the run as
//! starting at the Unix epoch).
//!
//! # Frames
//! `ned` is the local north-east-down frame of the samples, `vehicle` the body frame (x forward,
//! y starboard, z down). Foxglove's 3-D panel expects a z-up world, so a constant transform
//! `world` (east-north-up) → `ned` is written once on `/tf_static`; use `world` as the display
//! frame to see depth downwards.
//!
//! # Channels
//! `/tf_static` and `/scene` hold one message at t = 0; every other channel holds exactly one
//! message per sample (the list is [`PER_STEP_TOPICS`], the schemas are in [`schemas`]).
//! The live view (`crate::live`) serves the same channels, schemas and messages.

mod messages;
pub mod schemas;

pub use messages::step_messages;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde_json::{json, Value};

use super::sample::Sample;
use super::RUN_MCAP;
use protocol::messages::status;

/// Root frame of the 3-D scene: east-north-up, Foxglove's z-up convention.
pub const WORLD_FRAME: &str = "world";
/// Local north-east-down frame of the samples' positions.
pub const NED_FRAME: &str = "ned";
/// Body frame of the vehicle (x forward, y starboard, z down).
pub const VEHICLE_FRAME: &str = "vehicle";

/// Topics with exactly one message per sample, in the order they are written.
pub const PER_STEP_TOPICS: [&str; 8] = [
    "/tf",
    "/state",
    "/path_errors",
    "/references",
    "/sliding",
    "/actuators",
    "/mode",
    "/link",
];
/// Topics with a single message at t = 0.
pub const ONCE_TOPICS: [&str; 2] = ["/tf_static", "/scene"];

/// Names of the status flag bits of [`Sample::status`], as written in `auv.Mode`.
pub const STATUS_FLAG_NAMES: [(u8, &str); 5] = [
    (status::RPM_SATURATED, "rpm_saturated"),
    (status::DIVE_RUDDER_SATURATED, "dive_rudder_saturated"),
    (
        status::STEERING_RUDDER_SATURATED,
        "steering_rudder_saturated",
    ),
    (status::INPUT_REJECTED, "input_rejected"),
    (status::LOW_AUTHORITY, "low_authority"),
];

/// A unit quaternion `[x, y, z, w]` (Foxglove's field order).
pub type Quaternion = [f64; 4];

/// The rotation of zyx Euler angles (yaw psi about z, then pitch theta about the new y, then
/// roll phi about the new x), as the quaternion q = q_z(psi) q_y(theta) q_x(phi).
///
/// It rotates body-frame vectors into the NED frame, R = R_z(psi) R_y(theta) R_x(phi), which
/// is the orientation of `vehicle` in `ned` that a `foxglove.FrameTransform` wants.
pub fn quaternion_from_zyx_rad(roll_rad: f64, pitch_rad: f64, yaw_rad: f64) -> Quaternion {
    let (sr, cr) = (0.5 * roll_rad).sin_cos();
    let (sp, cp) = (0.5 * pitch_rad).sin_cos();
    let (sy, cy) = (0.5 * yaw_rad).sin_cos();
    [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ]
}

/// The constant rotation of `ned` in `world` (ENU): north is +y, east +x, down -z; a half
/// turn about the (1, 1, 0) axis.
pub const NED_IN_ENU: Quaternion = [
    std::f64::consts::FRAC_1_SQRT_2,
    std::f64::consts::FRAC_1_SQRT_2,
    0.0,
    0.0,
];

/// Names of the flags set in a status byte, in bit order.
pub fn status_flag_names(status_bits: u8) -> Vec<&'static str> {
    STATUS_FLAG_NAMES
        .iter()
        .filter(|(bit, _)| status_bits & bit != 0)
        .map(|&(_, name)| name)
        .collect()
}

/// Seconds of run time as nanoseconds (0 for a negative or non-finite time).
pub fn time_ns(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e9).round() as u64
    } else {
        0
    }
}

/// A channel of the log: topic, schema name and JSON Schema.
pub struct ChannelDef {
    /// Topic, e.g. `/tf`.
    pub topic: &'static str,
    /// Schema name, e.g. `foxglove.FrameTransform`.
    pub schema_name: &'static str,
    /// The JSON Schema (schema encoding `jsonschema`).
    pub schema: Value,
}

/// Every channel: [`ONCE_TOPICS`] then [`PER_STEP_TOPICS`], in that order.
pub fn channels() -> Vec<ChannelDef> {
    ONCE_TOPICS
        .iter()
        .chain(&PER_STEP_TOPICS)
        .filter_map(|&topic| {
            let (schema_name, schema) = schemas::for_topic(topic)?;
            Some(ChannelDef {
                topic,
                schema_name,
                schema,
            })
        })
        .collect()
}

/// The `/tf_static` message: `ned` in `world` ([`NED_IN_ENU`]), at t = 0.
pub fn static_transform() -> Value {
    frame_transform(0, WORLD_FRAME, NED_FRAME, [0.0; 3], NED_IN_ENU)
}

/// A Foxglove `time` value.
fn stamp(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn xyz(v: [f64; 3]) -> Value {
    json!({ "x": v[0], "y": v[1], "z": v[2] })
}

fn quat(q: Quaternion) -> Value {
    json!({ "x": q[0], "y": q[1], "z": q[2], "w": q[3] })
}

fn frame_transform(ns: u64, parent: &str, child: &str, t: [f64; 3], q: Quaternion) -> Value {
    json!({
        "timestamp": stamp(ns),
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": xyz(t),
        "rotation": quat(q),
    })
}

/// A `foxglove.SceneEntity` with every primitive list present (empty unless given).
fn entity(id: &str, frame: &str, frame_locked: bool, primitives: &[(&str, Value)]) -> Value {
    let mut e = json!({
        "timestamp": stamp(0),
        "frame_id": frame,
        "id": id,
        "lifetime": { "sec": 0, "nsec": 0 },
        "frame_locked": frame_locked,
        "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": [], "models": [],
    });
    for (kind, value) in primitives {
        e[*kind] = json!([value]);
    }
    e
}

/// A `foxglove.LinePrimitive` strip through `points_ned_m` (in `ned`, metres).
fn line_strip(
    points_ned_m: impl Iterator<Item = [f64; 3]>,
    thickness_px: f64,
    rgb: [f64; 3],
) -> Value {
    json!({
        "type": 0, // LINE_STRIP
        "pose": { "position": xyz([0.0; 3]), "orientation": quat([0.0, 0.0, 0.0, 1.0]) },
        "thickness": thickness_px,
        "scale_invariant": true,
        "points": points_ned_m.map(xyz).collect::<Vec<_>>(),
        "color": { "r": rgb[0], "g": rgb[1], "b": rgb[2], "a": 1.0 },
        "colors": [],
        "indices": [],
    })
}

/// The `/scene` update: the way-point polyline (`path`) and the whole run's track (`track`,
/// as `path.png` draws it) in `ned`, and an arrow along the vehicle's x axis (`vehicle`),
/// locked to `vehicle` so it moves with `/tf`.
pub fn scene(samples: &[Sample], waypoints_ned_m: &[[f64; 3]]) -> Value {
    let path = line_strip(waypoints_ned_m.iter().copied(), 3.0, [0.2, 0.8, 0.2]);
    let track = samples.iter().map(|s| [s.north_m, s.east_m, s.down_m]);
    let track = line_strip(track, 1.5, [0.3, 0.5, 1.0]);
    // About the size of a HUGIN hull (a few metres), tail at the body origin.
    let arrow = json!({
        "pose": { "position": xyz([0.0; 3]), "orientation": quat([0.0, 0.0, 0.0, 1.0]) },
        "shaft_length": 4.0,
        "shaft_diameter": 0.6,
        "head_length": 1.5,
        "head_diameter": 1.2,
        "color": { "r": 1.0, "g": 0.75, "b": 0.0, "a": 1.0 },
    });
    json!({
        "deletions": [],
        "entities": [
            entity("path", NED_FRAME, false, &[("lines", path)]),
            entity("track", NED_FRAME, false, &[("lines", track)]),
            entity("vehicle", VEHICLE_FRAME, true, &[("arrows", arrow)]),
        ],
    })
}

/// Writes [`RUN_MCAP`] into `dir` and returns its path: the channels of the module doc, one
/// message per sample on each per-step channel, the scene and the static transform at t = 0.
///
/// `waypoints_ned_m` are the mission's way-points (north, east, down) in metres, drawn as
/// the planned path. A non-finite sample value is written as JSON `null`.
pub fn write_run_mcap(
    dir: &Path,
    samples: &[Sample],
    waypoints_ned_m: &[[f64; 3]],
) -> Result<PathBuf> {
    let path = dir.join(RUN_MCAP);
    write_mcap_file(&path, samples, waypoints_ned_m)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

fn write_mcap_file(path: &Path, samples: &[Sample], waypoints_ned_m: &[[f64; 3]]) -> Result<()> {
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut out = ::mcap::WriteOptions::new()
        .compression(None)
        .library(concat!("host-sim ", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::new(file))?;
    let no_metadata = BTreeMap::new();
    let mut ids = Vec::new();
    for c in channels() {
        let schema = c.schema.to_string();
        let schema_id = out.add_schema(c.schema_name, "jsonschema", schema.as_bytes())?;
        ids.push(out.add_channel(schema_id, c.topic, "json", &no_metadata)?);
    }
    anyhow::ensure!(
        ids.len() == ONCE_TOPICS.len() + PER_STEP_TOPICS.len(),
        "a topic without a schema"
    );
    let (once, per_step) = ids.split_at(ONCE_TOPICS.len());

    let mut sequence = 0_u32;
    let mut write = |out: &mut ::mcap::Writer<_>, channel_id: u16, ns: u64, data: &[u8]| {
        sequence = sequence.wrapping_add(1);
        let header = ::mcap::records::MessageHeader {
            channel_id,
            sequence,
            log_time: ns,
            publish_time: ns,
        };
        out.write_to_known_channel(&header, data)
    };
    write(
        &mut out,
        once[0],
        0,
        &serde_json::to_vec(&static_transform())?,
    )?;
    write(
        &mut out,
        once[1],
        0,
        &serde_json::to_vec(&scene(samples, waypoints_ned_m))?,
    )?;
    for s in samples {
        let ns = time_ns(s.t_s);
        for (channel_id, data) in per_step.iter().zip(messages::step_messages(s)?) {
            write(&mut out, *channel_id, ns, &data)?;
        }
    }
    out.finish()?;
    // `finish` leaves the last bytes in the buffer: flush it here, where a failure is seen.
    out.into_inner().into_inner().map_err(|e| e.into_error())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    type Mat = [[f64; 3]; 3];

    fn mul(a: &Mat, b: &Mat) -> Mat {
        let mut c = [[0.0; 3]; 3];
        for (i, row) in c.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        c
    }

    /// R_z(yaw) R_y(pitch) R_x(roll) from the three elementary rotation matrices.
    fn matrix_zyx(roll: f64, pitch: f64, yaw: f64) -> Mat {
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
        let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
        let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
        mul(&rz, &mul(&ry, &rx))
    }

    /// q v q* by the Hamilton product, written out.
    fn rotate(q: Quaternion, v: [f64; 3]) -> [f64; 3] {
        let [x, y, z, w] = q;
        let hamilton = |a: [f64; 4], b: [f64; 4]| {
            [
                a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
                a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
                a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
                a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
            ]
        };
        let r = hamilton(hamilton(q, [v[0], v[1], v[2], 0.0]), [-x, -y, -z, w]);
        [r[0], r[1], r[2]]
    }

    #[test]
    fn quaternion_rotates_like_the_zyx_matrix() {
        let angles = [-2.9, -1.2, -0.3, 0.0, 0.4, 1.1, 3.0];
        let vectors = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.3, -2.0, 1.5],
        ];
        for &roll in &angles {
            for &pitch in &angles[1..6] {
                for &yaw in &angles {
                    let q = quaternion_from_zyx_rad(roll, pitch, yaw);
                    let norm: f64 = q.iter().map(|c| c * c).sum();
                    assert!((norm - 1.0).abs() < 1e-12, "|q|^2 = {norm}");
                    let m = matrix_zyx(roll, pitch, yaw);
                    for v in vectors {
                        let by_q = rotate(q, v);
                        for i in 0..3 {
                            let by_m: f64 = (0..3).map(|k| m[i][k] * v[k]).sum();
                            assert!(
                                (by_q[i] - by_m).abs() < 1e-12,
                                "roll {roll} pitch {pitch} yaw {yaw} v {v:?}: {by_q:?} vs {m:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn yaw_east_points_the_body_x_axis_east() {
        let q = quaternion_from_zyx_rad(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let x = rotate(q, [1.0, 0.0, 0.0]);
        assert!((x[0]).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12 && x[2].abs() < 1e-12);
    }

    #[test]
    fn ned_in_enu_maps_north_east_down() {
        let cases = [
            ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
            ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
        ];
        for (ned, enu) in cases {
            let got = rotate(NED_IN_ENU, ned);
            for i in 0..3 {
                assert!((got[i] - enu[i]).abs() < 1e-12, "{ned:?} -> {got:?}");
            }
        }
    }

    #[test]
    fn status_flags_are_named_in_bit_order() {
        assert!(status_flag_names(0).is_empty());
        assert_eq!(
            status_flag_names(status::RPM_SATURATED | status::LOW_AUTHORITY),
            ["rpm_saturated", "low_authority"]
        );
        assert_eq!(status_flag_names(0xff).len(), STATUS_FLAG_NAMES.len());
    }

    #[test]
    fn time_ns_rounds_and_clamps() {
        assert_eq!(time_ns(0.1), 100_000_000);
        assert_eq!(time_ns(150.0), 150_000_000_000);
        assert_eq!(time_ns(-1.0), 0);
        assert_eq!(time_ns(f64::NAN), 0);
    }
}
