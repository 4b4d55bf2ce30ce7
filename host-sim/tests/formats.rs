//! The scenario and vehicle formats as a user meets them: the committed JSON Schemas under
//! `docs/schema/` equal the ones generated from the Rust types, the reference docs
//! (`docs/scenario-format.md`, `docs/vehicle-format.md`) name every key of the schemas and
//! carry their generated key tables, every shipped TOML names its schema in a `#:schema`
//! line, and every key a shipped file uses is a key of its schema.
//!
//! After changing a format type: `UPDATE_FORMATS=1 cargo test -p host-sim --test formats`
//! rewrites the schemas and the key tables (the prose around them is hand-written), then
//! review the diff.

use std::path::{Path, PathBuf};

use anyhow::{ensure, Context, Result};
use host_sim::formats::{self, Key};
use host_sim::scenario::{scenarios_dir, Scenario};
use serde_json::Value;

const BEGIN: &str = "<!-- keys: generated from the schema by host-sim/tests/formats.rs -->\n";
const END: &str = "<!-- keys: end -->\n";

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

fn updating() -> bool {
    std::env::var_os("UPDATE_FORMATS").is_some_and(|v| v == "1")
}

/// The two formats: schema file, generated schema, reference doc.
fn formats() -> [(&'static str, Value, &'static str); 2] {
    [
        (
            formats::SCENARIO_SCHEMA,
            formats::scenario_schema(),
            "docs/scenario-format.md",
        ),
        (
            formats::VEHICLE_SCHEMA,
            formats::vehicle_schema(),
            "docs/vehicle-format.md",
        ),
    ]
}

#[test]
fn committed_schemas_equal_the_types() -> Result<()> {
    for (file, schema, _) in formats() {
        let path = repo().join("docs/schema").join(file);
        let want = formats::schema_text(&schema);
        if updating() {
            std::fs::create_dir_all(repo().join("docs/schema"))?;
            std::fs::write(&path, &want)?;
        }
        let got = std::fs::read_to_string(&path).with_context(|| format!("{}", path.display()))?;
        ensure!(
            got == want,
            "{} differs from the schema of the Rust types; regenerate with \
             UPDATE_FORMATS=1 cargo test -p host-sim --test formats",
            path.display()
        );
    }
    Ok(())
}

/// The generated part of a doc, between the markers.
fn generated_part(doc: &str) -> Option<(usize, usize)> {
    let start = doc.find(BEGIN)? + BEGIN.len();
    let end = start + doc[start..].find(END)?;
    Some((start, end))
}

#[test]
fn format_docs_name_every_key_and_carry_the_generated_tables() -> Result<()> {
    for (_, schema, doc_path) in formats() {
        let path = repo().join(doc_path);
        let mut doc = std::fs::read_to_string(&path).context(doc_path)?;
        let keys: Vec<Key> = formats::keys(&schema);
        let table = formats::key_table(&keys);
        let (start, end) = generated_part(&doc).with_context(|| {
            format!("{doc_path}: no generated key table (markers {BEGIN:?} ... {END:?})")
        })?;
        if updating() {
            doc.replace_range(start..end, &table);
            std::fs::write(&path, &doc)?;
        }
        // Completeness, from the schema's own key list: every key is in the doc.
        let missing: Vec<&str> = keys
            .iter()
            .map(|k| k.path.as_str())
            .filter(|p| !doc.contains(&format!("`{p}`")))
            .collect();
        ensure!(missing.is_empty(), "{doc_path} does not name {missing:?}");
        let (start, end) = generated_part(&doc).context("markers")?;
        ensure!(
            doc[start..end] == table,
            "{doc_path}: the key table differs from the schema; regenerate with \
             UPDATE_FORMATS=1 cargo test -p host-sim --test formats"
        );
        // Every key has a description (unit and range live there).
        for k in &keys {
            ensure!(
                !k.description.trim().is_empty(),
                "{}: no description",
                k.path
            );
        }
    }
    Ok(())
}

/// The shipped TOML files of each format: scenarios in a `scenarios` folder, vehicles in a
/// `vehicles` folder, anywhere in the repository but `target`.
fn shipped(dir: &Path, out: &mut Vec<(PathBuf, &'static str)>) -> Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            if !name.starts_with('.') && name != "target" {
                shipped(&path, out)?;
            }
        } else if name.ends_with(".toml") {
            let folder = path
                .parent()
                .and_then(Path::file_name)
                .and_then(|n| n.to_str());
            match folder {
                Some("scenarios") => out.push((path, formats::SCENARIO_SCHEMA)),
                Some("vehicles") => out.push((path, formats::VEHICLE_SCHEMA)),
                _ => {}
            }
        }
    }
    Ok(())
}

fn shipped_files() -> Result<Vec<(PathBuf, &'static str)>> {
    let mut files = Vec::new();
    shipped(&repo(), &mut files)?;
    files.sort();
    ensure!(
        files.iter().any(|f| f.1 == formats::SCENARIO_SCHEMA)
            && files.iter().any(|f| f.1 == formats::VEHICLE_SCHEMA),
        "found no shipped scenario or vehicle: {files:?}"
    );
    Ok(files)
}

#[test]
fn every_shipped_toml_names_its_schema() -> Result<()> {
    for (file, schema) in shipped_files()? {
        let text = std::fs::read_to_string(&file)?;
        let first = text.lines().next().unwrap_or("");
        let target = first
            .strip_prefix("#:schema ")
            .with_context(|| format!("{}: first line is not `#:schema PATH`", file.display()))?;
        ensure!(
            target.ends_with(&format!("docs/schema/{schema}")),
            "{}: names {target}, not {schema}",
            file.display()
        );
        let resolved = file.parent().context("parent")?.join(target);
        let same = resolved.canonicalize().ok()
            == repo().join("docs/schema").join(schema).canonicalize().ok();
        ensure!(
            same,
            "{}: {target} does not resolve to docs/schema/{schema}",
            file.display()
        );
    }
    Ok(())
}

/// Every key path of a TOML value, with `[]` for arrays of tables.
fn toml_paths(v: &toml::Value, prefix: &str, out: &mut Vec<String>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                out.push(join(k));
                toml_paths(v, &join(k), out);
            }
        }
        toml::Value::Array(a) if a.iter().any(toml::Value::is_table) => {
            for item in a {
                toml_paths(item, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

#[test]
fn every_key_a_shipped_file_uses_is_in_its_schema() -> Result<()> {
    for (file, schema_file) in shipped_files()? {
        let schema = match schema_file {
            formats::SCENARIO_SCHEMA => formats::scenario_schema(),
            _ => formats::vehicle_schema(),
        };
        let known: Vec<String> = formats::keys(&schema).into_iter().map(|k| k.path).collect();
        let value: toml::Value = toml::from_str(&std::fs::read_to_string(&file)?)?;
        let mut used = Vec::new();
        toml_paths(&value, "", &mut used);
        ensure!(!used.is_empty(), "{}: no keys", file.display());
        for path in used {
            ensure!(
                known.contains(&path),
                "{}: key {path} is not in {schema_file}",
                file.display()
            );
        }
    }
    Ok(())
}

#[test]
fn the_vehicle_mirror_reads_the_shipped_vehicle_as_the_firmware_does() -> Result<()> {
    let text = host_sim::vehicle::HUGIN_1000_TOML;
    let direct: firmware::model::VehicleParams = toml::from_str(text)?;
    let mirrored = formats::remote::VehicleDef::deserialize(toml::Deserializer::parse(text)?)?;
    assert_eq!(mirrored, direct);
    // Unknown keys are refused through the mirror too.
    let extra = format!("{text}\n[extra]\nx = 1\n");
    assert!(formats::remote::VehicleDef::deserialize(toml::Deserializer::parse(&extra)?).is_err());
    let tuning = firmware::DEFAULT_TUNING;
    let as_toml = toml::to_string(&tuning)?;
    let back = formats::remote::TuningDef::deserialize(toml::Deserializer::parse(&as_toml)?)?;
    assert_eq!(back, tuning);
    Ok(())
}

#[test]
fn an_unknown_tuning_key_is_refused_like_any_other() -> Result<()> {
    let path = scenarios_dir().join("current-cross-track-ilos.toml");
    let text = std::fs::read_to_string(&path)?;
    let ok = Scenario::parse(&text, &path, scenarios_dir())?;
    assert!(ok.tuning.is_some_and(|t| t.integral_los_gain == 0.2));
    let typo = text.replace(
        "integral_los_gain = 0.2",
        "integral_los_gain = 0.2\nintegral_gain = 0.2",
    );
    assert_ne!(typo, text);
    let e = Scenario::parse(&typo, &path, scenarios_dir()).expect_err("a typo in [tuning]");
    let msg = e.to_string();
    assert!(
        msg.contains("integral_gain") && msg.contains("current-cross-track-ilos.toml"),
        "{msg}"
    );
    Ok(())
}
