//! The JSON Schema (draft-07) of the scenario format, derived with `schemars` from the
//! parser's own types (`raw::RawScenario` and the schema-only types of [`super::raw`]), plus one entry per
//! registered controller type, derived from that controller's own raw table type (the third
//! element of its [`crate::scenario::controllers::CONTROLLERS`] line). So the schema cannot drift from what
//! the parser accepts: a new key in a raw type is a new property here.
//!
//! `fathom schema scenario` prints [`scenario_schema_json`]; the committed copy is
//! `docs/schema/scenario.schema.json`, referenced from the shipped scenarios with taplo's
//! `#:schema ../docs/schema/scenario.schema.json` first line so that editors with TOML
//! support validate and complete them.
//!
//! The schema checks structure (keys, types, enumerations, signs); what depends on the
//! vehicle (which DOFs it models, its thruster names) is checked by the parser against the
//! spec ([`super::Scenario::check_model`]).

use super::raw::RawScenario;
use schemars::json_schema;
use serde_json::Value;

/// The scenario format's JSON Schema (draft-07): the derived schema of the top-level keys
/// plus `controller`, an array of tables each of which is one of the registered controller
/// types (`type` selects it; `name` is an identifier that labels it and its output files).
pub fn scenario_schema() -> Value {
    let mut generator = schemars::generate::SchemaSettings::draft07().into_generator();
    let mut variants = Vec::new();
    for crate::scenario::controllers::Registered { kind, schema, .. } in
        crate::scenario::controllers::CONTROLLERS
    {
        let mut own = schema(&mut generator).to_value();
        let name = json_schema!({
            "type": "string",
            "description": "Label of this controller in reports and output file names, an identifier [A-Za-z_][A-Za-z0-9_]* (default: the type). Unique within the scenario.",
            "pattern": "^[A-Za-z_][A-Za-z0-9_]*$",
            "maxLength": super::MAX_CONTROLLER_NAME,
        });
        let label = json_schema!({
            "type": "string",
            "description": "Display name of this controller in figures and legends, e.g. \"α-UDE (anti-windup)\" (default: FL for `fl`, α-UDE for `alpha_ude`, else the name). 1 to 64 characters, no control characters.",
            "minLength": 1,
            "maxLength": super::MAX_CONTROLLER_NAME,
        });
        let ty = json_schema!({
            "description": "The controller type, which reads the rest of this table.",
            "const": kind,
        });
        if let Some(o) = own.as_object_mut() {
            let props = o
                .entry("properties")
                .or_insert_with(|| Value::Object(Default::default()));
            if let Some(p) = props.as_object_mut() {
                p.insert("type".into(), ty.to_value());
                p.insert("name".into(), name.to_value());
                p.insert("label".into(), label.to_value());
            }
            let required = o
                .entry("required")
                .or_insert_with(|| Value::Array(Vec::new()));
            if let Some(r) = required.as_array_mut() {
                r.insert(0, "type".into());
            }
            o.insert(
                "title".into(),
                format!("[[controller]] of type \"{kind}\"").into(),
            );
        }
        variants.push(own);
    }
    let controller = json_schema!({
        "description": "The controllers to verify, one [[controller]] table each, run on the same scenario (at least one). `type` selects the controller, which reads the other keys.",
        "type": "array",
        "minItems": 1,
        "items": { "oneOf": variants },
    });
    let mut root = generator.into_root_schema_for::<RawScenario>().to_value();
    if let Some(o) = root.as_object_mut() {
        if let Some(p) = o.get_mut("properties").and_then(Value::as_object_mut) {
            p.insert("controller".into(), controller.to_value());
        }
        if let Some(r) = o.get_mut("required").and_then(Value::as_array_mut) {
            r.push("controller".into());
        }
    }
    root
}

/// [`scenario_schema`] as pretty-printed JSON with a final newline: the bytes of
/// `docs/schema/scenario.schema.json`.
pub fn scenario_schema_json() -> String {
    let mut s = serde_json::to_string_pretty(&scenario_schema()).unwrap_or_default();
    s.push('\n');
    s
}
