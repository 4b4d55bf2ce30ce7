//! Every key of a file format, read off its JSON Schema: the list the format docs must cover
//! and the Markdown table they carry.
//!
//! A key is a dotted TOML path (`mission.waypoints[].speed_mps`, `[]` for an array of
//! tables); a table is a key too. The variants of a tagged enum (`current.variation`) add
//! their fields under the enum's key, each naming the variant it belongs to.

use serde_json::Value;

/// One key of a format.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// Dotted TOML path.
    pub path: String,
    /// Its type, as the table shows it (`number`, `[number; 3]`, `table`, ...).
    pub ty: String,
    /// Whether the key must be given.
    pub required: bool,
    /// The default, as compact JSON, where the schema has one.
    pub default: Option<String>,
    /// What it is, with unit and range (the field's doc comment), and the variant of a
    /// tagged enum it belongs to.
    pub description: String,
}

/// Follows a local `$ref` (`#/definitions/X` or `#/$defs/X`) to its schema.
fn resolve<'a>(root: &'a Value, node: &'a Value) -> &'a Value {
    match node.get("$ref").and_then(Value::as_str) {
        Some(r) => r
            .strip_prefix("#/")
            .map(|p| p.split('/').fold(root, |v, k| &v[k]))
            .unwrap_or(node),
        None => match node.get("allOf").and_then(Value::as_array) {
            Some(all) if all.len() == 1 => resolve(root, &all[0]),
            _ => node,
        },
    }
}

/// The alternatives of a `oneOf`/`anyOf`, without a `null` one (an optional value).
fn alternatives<'a>(root: &'a Value, node: &'a Value) -> Vec<&'a Value> {
    let list = node
        .get("oneOf")
        .or_else(|| node.get("anyOf"))
        .and_then(Value::as_array);
    list.into_iter()
        .flatten()
        .map(|a| resolve(root, a))
        .filter(|a| a.get("type").and_then(Value::as_str) != Some("null"))
        .collect()
}

fn is_table(node: &Value) -> bool {
    node.get("properties").is_some()
}

fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The type of a leaf, e.g. `number`, `integer`, `[number; 3]`, `"a" | "b"`.
fn type_name(root: &Value, node: &Value) -> String {
    let node = resolve(root, node);
    if let Some(c) = node.get("const") {
        return c.to_string();
    }
    if let Some(e) = node.get("enum").and_then(Value::as_array) {
        return e
            .iter()
            .map(Value::to_string)
            .collect::<Vec<_>>()
            .join(" \\| ");
    }
    let alts = alternatives(root, node);
    if !alts.is_empty() {
        return alts
            .iter()
            .map(|a| type_name(root, a))
            .collect::<Vec<_>>()
            .join(" \\| ");
    }
    let ty = match node.get("type") {
        Some(Value::String(t)) => t.clone(),
        Some(Value::Array(ts)) => ts
            .iter()
            .filter_map(Value::as_str)
            .find(|t| *t != "null")
            .unwrap_or("any")
            .to_string(),
        _ => "any".to_string(),
    };
    match ty.as_str() {
        "array" => {
            let item = node
                .get("items")
                .map_or("any".into(), |i| type_name(root, i));
            match (node.get("minItems"), node.get("maxItems")) {
                (Some(a), Some(b)) if a == b => format!("[{item}; {a}]"),
                _ => format!("array of {item}"),
            }
        }
        "integer" => match node.get("minimum").and_then(Value::as_f64) {
            Some(0.0) => "integer (>= 0)".into(),
            _ => "integer".into(),
        },
        _ => ty,
    }
}

/// Every key of the schema `root`, depth first in the schema's property order.
pub fn keys(root: &Value) -> Vec<Key> {
    let mut out = Vec::new();
    table_keys(root, root, "", "", &mut out);
    out
}

fn table_keys(root: &Value, table: &Value, prefix: &str, variant: &str, out: &mut Vec<Key>) {
    let required: Vec<&str> = table
        .get("required")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
        .collect();
    let Some(props) = table.get("properties").and_then(Value::as_object) else {
        return;
    };
    for (name, prop) in props {
        let path = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        let node = resolve(root, prop);
        let mut description = one_line(
            prop.get("description")
                .or_else(|| node.get("description"))
                .and_then(Value::as_str)
                .unwrap_or(""),
        );
        if !variant.is_empty() {
            description = format!("({variant}) {description}");
        }
        let default = prop.get("default").filter(|d| !d.is_null());
        let mut key = Key {
            path: path.clone(),
            ty: type_name(root, prop),
            required: required.contains(&name.as_str()),
            default: default.map(Value::to_string),
            description,
        };
        let alts = alternatives(root, node);
        // An optional table (`Option<T>`): its one non-null alternative.
        let node = match alts.as_slice() {
            [only] if is_table(only) => only,
            _ => node,
        };
        let item = node.get("items").map(|i| resolve(root, i));
        if is_table(node) {
            key.ty = "table".into();
            key.default = None;
            out.push(key);
            table_keys(root, node, &path, "", out);
        } else if let Some(item) = item.filter(|i| is_table(i)) {
            key.ty = "array of tables".into();
            key.default = None;
            out.push(key);
            table_keys(root, item, &format!("{path}[]"), "", out);
        } else if alts.iter().any(|a| is_table(a)) {
            // A tagged enum: one table per variant, told apart by the tag's value.
            key.ty = "table (one of the variants below)".into();
            key.default = None;
            out.push(key);
            let variants: Vec<(String, &Value, &Value)> = alts
                .iter()
                .filter(|a| is_table(a))
                .filter_map(|alt| {
                    let props = alt["properties"].as_object()?;
                    let (tag, value) = props
                        .iter()
                        .find_map(|(k, v)| v.get("const").map(|c| (k.clone(), c)))?;
                    Some((tag, value, *alt))
                })
                .collect();
            let Some(tag) = variants.first().map(|v| v.0.clone()) else {
                continue;
            };
            // The tag once, naming every variant with its doc comment.
            let told: Vec<String> = variants
                .iter()
                .map(|(_, value, alt)| {
                    let d = alt.get("description").and_then(Value::as_str).unwrap_or("");
                    format!("{value}: {}", one_line(d).trim_end_matches('.'))
                })
                .collect();
            out.push(Key {
                path: format!("{path}.{tag}"),
                ty: variants
                    .iter()
                    .map(|v| v.1.to_string())
                    .collect::<Vec<_>>()
                    .join(" \\| "),
                required: true,
                default: None,
                description: format!("The variant. {}", told.join("; ")),
            });
            for (tag, value, alt) in &variants {
                let mut fields = Vec::new();
                table_keys(root, alt, &path, &format!("{tag} = {value}"), &mut fields);
                out.extend(
                    fields
                        .into_iter()
                        .filter(|k| !k.path.ends_with(&format!(".{tag}"))),
                );
            }
        } else {
            out.push(key);
        }
    }
}

/// The Markdown table of `keys`: key, type, required or default, description.
pub fn key_table(keys: &[Key]) -> String {
    let mut t = String::from("| key | type | default | description |\n| --- | --- | --- | --- |\n");
    for k in keys {
        let default = match (&k.default, k.required) {
            (_, true) => "required".to_string(),
            (Some(d), false) => format!("`{}`", d.replace('|', "\\|")),
            (None, false) => "optional".to_string(),
        };
        t.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            k.path,
            k.ty,
            default,
            k.description.replace('|', "\\|")
        ));
    }
    t
}
