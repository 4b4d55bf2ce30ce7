//! The file formats a user writes: JSON Schemas of the scenario and the vehicle files,
//! generated from the Rust types that read them, and the key tables of their reference docs.
//!
//! # Design
//! - **One source.** The schemas come from `schemars` derives on the types serde reads the
//!   files with (`crate::scenario::Scenario` and what it holds); the firmware's vehicle
//!   parameters and the protocol's tuning, which live in `no_std` crates, through checked
//!   mirrors ([`remote`]). Descriptions are the types' doc comments, with unit and range.
//! - **Committed.** `docs/schema/scenario.schema.json` and `docs/schema/vehicle.schema.json`
//!   are these schemas, and the key tables in `docs/scenario-format.md` and
//!   `docs/vehicle-format.md` are [`key_table`] of them; `host-sim/tests/formats.rs` fails when
//!   either differs from the types and rewrites them when run with `UPDATE_FORMATS=1`.
//! - **Editors.** Every shipped TOML starts with a `#:schema` line naming its schema, which
//!   taplo (Even Better TOML) uses to complete and validate the file.
//! - **Draft 7**, the JSON Schema draft the editors' validators all read.

pub mod reference;
pub mod remote;

use schemars::generate::SchemaSettings;
use serde_json::Value;

pub use reference::{key_table, keys, Key};

/// File name of the scenario schema under `docs/schema/`.
pub const SCENARIO_SCHEMA: &str = "scenario.schema.json";
/// File name of the vehicle schema under `docs/schema/`.
pub const VEHICLE_SCHEMA: &str = "vehicle.schema.json";

fn schema_of<T: schemars::JsonSchema>() -> Value {
    let schema = SchemaSettings::draft07()
        .into_generator()
        .into_root_schema_for::<T>();
    schema.to_value()
}

/// The JSON Schema of a scenario file.
pub fn scenario_schema() -> Value {
    schema_of::<crate::scenario::Scenario>()
}

/// The JSON Schema of a vehicle file.
pub fn vehicle_schema() -> Value {
    schema_of::<remote::VehicleDef>()
}

/// A schema as committed: pretty-printed JSON with a final newline.
pub fn schema_text(schema: &Value) -> String {
    let mut text = serde_json::to_string_pretty(schema).unwrap_or_default();
    text.push('\n');
    text
}
