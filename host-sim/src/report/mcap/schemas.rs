//! The JSON Schemas of `run.mcap`'s channels (schema encoding `jsonschema`).
//!
//! `foxglove.*` names are Foxglove's well-known schemas, which its 3-D panel renders by name;
//! the schemas here describe only the fields this writer fills (a subset of Foxglove's own,
//! same field names and types). `auv.*` are this project's, one per kind of per-step record,
//! with the unit of every field in its name and description.

use serde_json::{json, Map, Value};

/// Schema name of the vehicle state messages on `/state`.
pub const VEHICLE_STATE: &str = "auv.VehicleState";
/// Schema name of `/path_errors`.
pub const PATH_ERRORS: &str = "auv.PathErrors";
/// Schema name of `/references`.
pub const REFERENCES: &str = "auv.References";
/// Schema name of `/sliding`.
pub const SLIDING_SURFACES: &str = "auv.SlidingSurfaces";
/// Schema name of `/actuators`.
pub const ACTUATORS: &str = "auv.Actuators";
/// Schema name of `/mode`.
pub const MODE: &str = "auv.Mode";
/// Schema name of `/link`.
pub const LINK: &str = "auv.Link";
/// Foxglove's transform schema, on `/tf` and `/tf_static`.
pub const FRAME_TRANSFORM: &str = "foxglove.FrameTransform";
/// Foxglove's 3-D scene schema, on `/scene`.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";

/// The schema name and JSON Schema of a topic of `run.mcap`; `None` for another topic.
pub fn for_topic(topic: &str) -> Option<(&'static str, Value)> {
    Some(match topic {
        "/tf" | "/tf_static" => (FRAME_TRANSFORM, frame_transform()),
        "/scene" => (SCENE_UPDATE, scene_update()),
        "/state" => (
            VEHICLE_STATE,
            record(
                VEHICLE_STATE,
                "Pose in the local NED frame (zyx Euler angles, NED to body) and body-frame velocities",
                &[
                    ("north_m", "North position, m"),
                    ("east_m", "East position, m"),
                    ("down_m", "Down position (depth), m, positive down"),
                    ("roll_rad", "Roll angle phi, rad"),
                    ("pitch_rad", "Pitch angle theta, rad, positive nose up"),
                    ("yaw_rad", "Yaw angle psi, rad, 0 = north, positive towards east"),
                    ("u_mps", "Surge speed over ground, m/s"),
                    ("v_mps", "Sway speed over ground, m/s"),
                    ("w_mps", "Heave speed over ground, m/s"),
                    ("p_radps", "Roll rate, rad/s"),
                    ("q_radps", "Pitch rate, rad/s"),
                    ("r_radps", "Yaw rate, rad/s"),
                ],
            ),
        ),
        "/path_errors" => (PATH_ERRORS, {
            let mut s = record(
                PATH_ERRORS,
                "Path-following errors in the active leg's frame",
                &[
                    ("cross_track_m", "Cross-track error y, m, + = starboard of the path"),
                    ("vertical_track_m", "Vertical-track error z, m, + = below the path"),
                    ("along_track_m", "Along-track distance from the leg's start, m"),
                ],
            );
            s["properties"]["active_leg"] = json!({
                "type": "integer", "minimum": 0,
                "description": "Index of the active leg (way-point k to k + 1)"
            });
            s["required"].as_array_mut()?.push(json!("active_leg"));
            s
        }),
        "/references" => (
            REFERENCES,
            record(
                REFERENCES,
                "Line-of-sight angles and the filtered references of the controllers",
                &[
                    ("theta_los_rad", "Pitch LOS angle theta_LOS, rad"),
                    ("psi_los_rad", "Yaw LOS angle psi_LOS, rad, NED"),
                    ("theta_d_rad", "Filtered pitch reference theta_d, rad"),
                    ("psi_d_rad", "Filtered yaw reference psi_d, rad, NED"),
                    ("u_d_mps", "Filtered surge-speed reference u_d, m/s"),
                ],
            ),
        ),
        "/sliding" => (
            SLIDING_SURFACES,
            record(
                SLIDING_SURFACES,
                "Sliding surfaces of the controllers (mixed units)",
                &[
                    ("sigma1", "Surge/pitch sliding surface sigma1"),
                    ("sigma2", "Yaw sliding surface sigma2"),
                ],
            ),
        ),
        "/actuators" => (
            ACTUATORS,
            record(
                ACTUATORS,
                "Actuator values applied to the plant",
                &[
                    ("rpm", "Propeller speed, rev/min, + = ahead"),
                    ("thrust_n", "Propeller thrust, N"),
                    ("delta_d_rad", "Dive rudder deflection, rad, + = trailing edge down"),
                    ("delta_s_rad", "Steering rudder deflection, rad, + = trailing edge to port"),
                ],
            ),
        ),
        "/mode" => (
            MODE,
            json!({
                "title": MODE,
                "description": "Autopilot mode after the step and the status flags of its command",
                "type": "object",
                "properties": {
                    "mode": {
                        "type": "string",
                        "enum": ["idle", "armed", "tracking", "complete", "failsafe", "unknown"],
                        "description": "Mode name"
                    },
                    "mode_code": { "type": "integer", "description": "Mode code, 0 = idle .. 4 = failsafe" },
                    "status_bits": {
                        "type": "integer",
                        "description": "Status byte: bit 0 RPM saturated, 1 dive rudder saturated, \
                                        2 steering rudder saturated, 3 input rejected, 4 low fin authority"
                    },
                    "status_flags": {
                        "type": "array",
                        "items": { "type": "string" },
                        "description": "Names of the status bits set, in bit order"
                    }
                },
                "required": ["mode", "mode_code", "status_bits", "status_flags"]
            }),
        ),
        "/link" => (LINK, link()),
        _ => return None,
    })
}

/// `auv.Link`: the link's counters after the step, cumulative since the start of the run.
fn link() -> Value {
    let count = |d: &str| json!({ "type": "integer", "minimum": 0, "description": d });
    let flag = |d: &str| json!({ "type": "boolean", "description": d });
    let counters = |title: &str, d: &str| {
        let mut c = json!({
            "title": title,
            "description": d,
            "type": "object",
            "properties": {
                "frames_ok": count("Frames decoded and accepted"),
                "crc_errors": count("Frames dropped: CRC mismatch"),
                "cobs_errors": count("Frames dropped: invalid COBS encoding"),
                "decode_errors": count("Frames dropped: CRC good, payload not a valid message"),
                "overflow_errors": count("Frames dropped: longer than the receive buffer"),
            },
        });
        c["required"] = json!([
            "frames_ok",
            "crc_errors",
            "cobs_errors",
            "decode_errors",
            "overflow_errors"
        ]);
        c
    };
    json!({
        "title": LINK,
        "description": "Link counters after the step, cumulative since the start of the run \
                        (handshake and uploads included)",
        "type": "object",
        "properties": {
            "bytes_up": count("Bytes sent by the host to the vehicle"),
            "bytes_down": count("Bytes received by the host from the vehicle"),
            "host": counters("auv.LinkCounters", "The host receiver (vehicle-to-host frames)"),
            "vehicle": counters(
                "auv.LinkCounters",
                "The vehicle receiver (host-to-vehicle frames), from its latest telemetry",
            ),
            "telemetry_received": flag("This step's telemetry arrived"),
            "reply_lost": flag("This step's actuator reply was lost; the plant held the previous command"),
            "injected_lost_up": count("Host-to-vehicle frames lost to injected faults"),
            "injected_lost_down": count("Vehicle-to-host frames lost to injected faults"),
            "injected_corrupted_up": count("Host-to-vehicle frame copies corrupted by injected faults"),
            "injected_corrupted_down": count("Vehicle-to-host frame copies corrupted by injected faults"),
        },
        "required": [
            "bytes_up", "bytes_down", "host", "vehicle", "telemetry_received", "reply_lost",
            "injected_lost_up", "injected_lost_down", "injected_corrupted_up",
            "injected_corrupted_down"
        ]
    })
}

/// An object schema of numbers, all required.
fn record(title: &str, description: &str, fields: &[(&str, &str)]) -> Value {
    let properties: Map<String, Value> = fields
        .iter()
        .map(|&(name, d)| {
            (
                name.to_string(),
                json!({ "type": "number", "description": d }),
            )
        })
        .collect();
    let required: Vec<&str> = fields.iter().map(|&(name, _)| name).collect();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

fn numbers(title: &str, names: &[&str]) -> Value {
    let properties: Map<String, Value> = names
        .iter()
        .map(|&n| (n.to_string(), json!({ "type": "number" })))
        .collect();
    json!({ "title": title, "type": "object", "properties": properties, "required": names })
}

fn time() -> Value {
    json!({
        "type": "object",
        "title": "time",
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        }
    })
}

fn vector3() -> Value {
    numbers("foxglove.Vector3", &["x", "y", "z"])
}

fn quaternion() -> Value {
    numbers("foxglove.Quaternion", &["x", "y", "z", "w"])
}

fn color() -> Value {
    numbers("foxglove.Color", &["r", "g", "b", "a"])
}

fn pose() -> Value {
    json!({
        "title": "foxglove.Pose",
        "type": "object",
        "properties": { "position": vector3(), "orientation": quaternion() },
        "required": ["position", "orientation"]
    })
}

fn frame_transform() -> Value {
    json!({
        "title": FRAME_TRANSFORM,
        "description": "A transform between two reference frames in 3D space",
        "type": "object",
        "properties": {
            "timestamp": time(),
            "parent_frame_id": { "type": "string" },
            "child_frame_id": { "type": "string" },
            "translation": vector3(),
            "rotation": quaternion()
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"]
    })
}

fn array_of(items: Value) -> Value {
    json!({ "type": "array", "items": items })
}

fn scene_update() -> Value {
    let line = json!({
        "title": "foxglove.LinePrimitive",
        "type": "object",
        "properties": {
            "type": { "type": "integer", "description": "0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST" },
            "pose": pose(),
            "thickness": { "type": "number" },
            "scale_invariant": { "type": "boolean" },
            "points": array_of(numbers("foxglove.Point3", &["x", "y", "z"])),
            "color": color(),
            "colors": array_of(color()),
            "indices": array_of(json!({ "type": "integer", "minimum": 0 }))
        }
    });
    let arrow = json!({
        "title": "foxglove.ArrowPrimitive",
        "type": "object",
        "properties": {
            "pose": pose(),
            "shaft_length": { "type": "number" },
            "shaft_diameter": { "type": "number" },
            "head_length": { "type": "number" },
            "head_diameter": { "type": "number" },
            "color": color()
        }
    });
    // Primitive kinds this writer leaves empty: objects of no declared field, so the schema
    // stays short (Foxglove's JSON Schema parser needs `properties` on every object).
    let unused = array_of(json!({ "type": "object", "properties": {} }));
    let entity = json!({
        "title": "foxglove.SceneEntity",
        "type": "object",
        "properties": {
            "timestamp": time(),
            "frame_id": { "type": "string" },
            "id": { "type": "string" },
            "lifetime": time(),
            "frame_locked": { "type": "boolean" },
            "metadata": array_of(json!({
                "title": "foxglove.KeyValuePair",
                "type": "object",
                "properties": { "key": { "type": "string" }, "value": { "type": "string" } }
            })),
            "arrows": array_of(arrow),
            "cubes": unused, "spheres": unused, "cylinders": unused,
            "lines": array_of(line),
            "triangles": unused, "texts": unused, "models": unused
        }
    });
    json!({
        "title": SCENE_UPDATE,
        "description": "An update to the entities displayed in a 3D scene",
        "type": "object",
        "properties": {
            "deletions": array_of(json!({
                "title": "foxglove.SceneEntityDeletion",
                "type": "object",
                "properties": {
                    "timestamp": time(),
                    "type": { "type": "integer", "description": "0 MATCHING_ID, 1 ALL" },
                    "id": { "type": "string" }
                }
            })),
            "entities": array_of(entity)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What Foxglove's JSON Schema parser (`parseJsonSchema` of `@mcap/support`) accepts: an
    /// object has a `properties` map; a field is a boolean, string, number, integer, object or
    /// an array of those.
    fn check_foxglove_parsable(schema: &Value, at: &str) {
        assert_eq!(schema["type"], "object", "{at}");
        let properties = schema["properties"].as_object();
        let properties = properties.unwrap_or_else(|| panic!("{at}: object without properties"));
        for (name, field) in properties {
            let at = format!("{at}.{name}");
            let field = if field["type"] == "array" {
                &field["items"]
            } else {
                field
            };
            match field["type"].as_str() {
                Some("object") => check_foxglove_parsable(field, &at),
                Some("boolean" | "string" | "number" | "integer") => {}
                other => panic!("{at}: type {other:?} is not parsed by Foxglove"),
            }
        }
    }

    #[test]
    fn every_schema_parses_as_foxglove_parses_json_schemas() {
        for topic in super::super::PER_STEP_TOPICS
            .iter()
            .chain(&super::super::ONCE_TOPICS)
        {
            let (name, schema) = for_topic(topic).expect(topic);
            check_foxglove_parsable(&schema, name);
        }
    }

    #[test]
    fn every_topic_has_a_titled_object_schema() {
        for topic in super::super::PER_STEP_TOPICS
            .iter()
            .chain(&super::super::ONCE_TOPICS)
        {
            let (name, schema) = for_topic(topic).expect(topic);
            assert_eq!(schema["title"], name, "{topic}");
            assert_eq!(schema["type"], "object", "{topic}");
            assert!(schema["properties"]
                .as_object()
                .is_some_and(|p| !p.is_empty()));
        }
        assert!(for_topic("/nope").is_none());
    }
}
