//! The JSON Schema (draft-07) of the spec format, derived with `schemars` from the parser's
//! own types in [`crate::raw`]. The free-form derivative tables (`[added_mass]`, `[damping]`)
//! are read by hand there, so their schemas are written here from the same key grammar
//! ([`crate::coefficients`]): every SNAME key the parser accepts is listed with its meaning
//! and unit, and no other key is allowed.
//!
//! `fathom schema spec` prints [`spec_schema_json`], `fathom schema propeller`
//! [`propeller_schema_json`] (a propeller file); the committed copies are
//! `docs/schema/spec.schema.json` and `docs/schema/propeller.schema.json`.

use crate::model::{added_mass_name, linear_damping_name, quadratic_damping_name};
use crate::model::{FORCE_LETTERS, VELOCITY_LETTERS};
use crate::raw::{RawAddedMass, RawPropeller, RawSpec, SpannedMap};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde_json::{Map, Value};
use std::borrow::Cow;

/// The spec format's JSON Schema (draft-07).
pub fn spec_schema() -> Value {
    let generator = schemars::generate::SchemaSettings::draft07().into_generator();
    generator.into_root_schema_for::<RawSpec>().to_value()
}

/// [`spec_schema`] as pretty-printed JSON with a final newline: the bytes of
/// `docs/schema/spec.schema.json`.
pub fn spec_schema_json() -> String {
    pretty(&spec_schema())
}

/// The JSON Schema (draft-07) of a propeller file: exactly `name`, `AT`, `BT`, `AQ`, `BQ`.
pub fn propeller_schema() -> Value {
    let generator = schemars::generate::SchemaSettings::draft07().into_generator();
    let mut v = generator.into_root_schema_for::<RawPropeller>().to_value();
    if let Some(o) = v.as_object_mut() {
        o.insert("title".into(), "Fathom propeller file".into());
    }
    v
}

/// [`propeller_schema`] as pretty-printed JSON with a final newline: the bytes of
/// `docs/schema/propeller.schema.json`.
pub fn propeller_schema_json() -> String {
    pretty(&propeller_schema())
}

fn pretty(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(v).unwrap_or_default();
    s.push('\n');
    s
}

const FORCES: [&str; 6] = [
    "surge force X",
    "sway force Y",
    "heave force Z",
    "roll moment K",
    "pitch moment M",
    "yaw moment N",
];
const VELOCITIES: [&str; 6] = [
    "surge velocity u",
    "sway velocity v",
    "heave velocity w",
    "roll rate p",
    "pitch rate q",
    "yaw rate r",
];

/// Unit of ∂F/∂v̇ (added mass), ∂F/∂v (linear) or ∂F/∂(|v|v) (quadratic) for force or
/// moment `f` and velocity `v` (indices in Fossen's order; ≥ 3 is rotational).
fn unit(f: usize, v: usize, kind: Kind) -> &'static str {
    // Each rotational index adds one power of metres (N·m for a moment, rad for a rate).
    let power = usize::from(f >= 3) + usize::from(v >= 3);
    match (kind, power) {
        (Kind::AddedMass, 0) => "kg",
        (Kind::AddedMass, 1) => "kg·m",
        (Kind::AddedMass, _) => "kg·m²",
        (Kind::Linear, 0) => "kg/s",
        (Kind::Linear, 1) => "kg·m/s",
        (Kind::Linear, _) => "kg·m²/s",
        // |v|v: the quadratic velocity removes one more metre for a translational velocity.
        (Kind::Quadratic, _) => match (f >= 3, v >= 3) {
            (false, false) => "kg/m",
            (true, true) => "kg·m²",
            (false, true) => "kg·m",
            (true, false) => "kg",
        },
    }
}

#[derive(Clone, Copy)]
enum Kind {
    AddedMass,
    Linear,
    Quadratic,
}

fn number(description: String) -> Value {
    let mut m = Map::new();
    m.insert("type".into(), "number".into());
    m.insert("description".into(), description.into());
    Value::Object(m)
}

impl JsonSchema for RawAddedMass {
    fn schema_name() -> Cow<'static, str> {
        "AddedMass".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        let mut props = Map::new();
        for f in 0..6 {
            for v in 0..6 {
                props.insert(
                    added_mass_name(f, v),
                    number(format!(
                        "Added-mass derivative ∂{}/∂{}̇ of the {} with respect to the acceleration of the {}, {} \
                         (SNAME sign: negative on the diagonal adds mass; missing = 0).",
                        FORCE_LETTERS[f],
                        VELOCITY_LETTERS[v],
                        FORCES[f],
                        VELOCITIES[v],
                        unit(f, v, Kind::AddedMass)
                    )),
                );
            }
        }
        props.insert(
            "matrix".into(),
            json_schema!({
                "description": "Alternatively the 6×6 added-mass matrix M_A in Fossen's sign (M_A = −derivatives), \
                                rows and columns in Fossen's order surge, sway, heave, roll, pitch, yaw; not together with derivatives.",
                "type": "array",
                "minItems": 6,
                "maxItems": 6,
                "items": {
                    "type": "array",
                    "minItems": 6,
                    "maxItems": 6,
                    "items": { "type": "number" }
                }
            })
            .to_value(),
        );
        json_schema!({
            "description": "Added mass: SNAME derivatives `<F>_<v>dot` = ∂F/∂v̇ with F in X Y Z K M N and v in u v w p q r, or `matrix`, not both.",
            "type": "object",
            "properties": props,
            "additionalProperties": false
        })
    }
}

impl JsonSchema for SpannedMap {
    fn schema_name() -> Cow<'static, str> {
        "Damping".into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        let mut props = Map::new();
        for f in 0..6 {
            for v in 0..6 {
                props.insert(
                    linear_damping_name(f, v),
                    number(format!(
                        "Linear damping derivative ∂{}/∂{} of the {} with respect to the {}, {} \
                         (SNAME sign: the force is the derivative × velocity, negative damps; missing = 0).",
                        FORCE_LETTERS[f],
                        VELOCITY_LETTERS[v],
                        FORCES[f],
                        VELOCITIES[v],
                        unit(f, v, Kind::Linear)
                    )),
                );
            }
        }
        for f in 0..6 {
            for (v, vl) in VELOCITY_LETTERS.iter().enumerate() {
                let fl = FORCE_LETTERS[f];
                let description = format!(
                    "Quadratic damping derivative {fl}_|{vl}|{vl}, the coefficient of |{vl}| {vl} in the {}, {} \
                     (SNAME sign: negative damps; missing = 0).",
                    FORCES[f],
                    unit(f, v, Kind::Quadratic)
                );
                props.insert(quadratic_damping_name(f, v), number(description.clone()));
                props.insert(
                    format!("{fl}_|{vl}|{vl}"),
                    number(format!(
                        "{description} Same as `{}`.",
                        quadratic_damping_name(f, v)
                    )),
                );
            }
        }
        json_schema!({
            "description": "Damping: linear `<F>_<v>` = ∂F/∂v and quadratic `<F>_<v><v>` = F_|v|v (coefficient of |v| v), \
                            F in X Y Z K M N, v in u v w p q r; the same key twice is an error.",
            "type": "object",
            "properties": props,
            "additionalProperties": false
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coefficients::{parse_added_mass_key, parse_damping_key};

    #[test]
    fn committed_schemas_have_these_bytes() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/schema/");
        for (file, now) in [
            ("spec.schema.json", spec_schema_json()),
            ("propeller.schema.json", propeller_schema_json()),
        ] {
            let committed = std::fs::read_to_string(format!("{dir}{file}")).unwrap();
            assert!(
                committed == now,
                "docs/schema/{file} differs from the schema"
            );
        }
    }

    #[test]
    fn derivative_keys_are_exactly_the_parsers() {
        let s = spec_schema();
        let defs = &s["definitions"];
        let am = defs["AddedMass"]["properties"].as_object().unwrap();
        assert_eq!(am.len(), 37);
        for k in am.keys().filter(|k| *k != "matrix") {
            assert!(parse_added_mass_key(k).is_ok(), "{k}");
        }
        let d = defs["Damping"]["properties"].as_object().unwrap();
        assert_eq!(d.len(), 36 * 3);
        for k in d.keys() {
            assert!(parse_damping_key(k).is_ok(), "{k}");
        }
        assert!(am["X_udot"]["description"]
            .as_str()
            .unwrap()
            .contains(", kg "));
        assert!(am["M_qdot"]["description"]
            .as_str()
            .unwrap()
            .contains("kg·m²"));
        assert!(d["X_uu"]["description"].as_str().unwrap().contains("kg/m"));
        assert!(d["N_r"]["description"]
            .as_str()
            .unwrap()
            .contains("kg·m²/s"));
    }

    #[test]
    fn limits_in_the_schema_are_the_validators() {
        use crate::limits::*;
        let s = spec_schema();
        let defs = &s["definitions"];
        assert_eq!(s["properties"]["name"]["maxLength"], MAX_NAME_LEN);
        assert_eq!(s["properties"]["thruster"]["maxItems"], MAX_THRUSTERS);
        assert_eq!(
            defs["RawThruster"]["properties"]["name"]["maxLength"],
            MAX_NAME_LEN
        );
        for k in ["AT", "BT", "AQ", "BQ"] {
            assert_eq!(
                defs["RawPropeller"]["properties"][k]["maxItems"],
                MAX_FOURIER_COEFFICIENTS
            );
        }
        assert_eq!(
            defs["RawPropeller"]["properties"]["name"]["maxLength"],
            MAX_LABEL_LEN
        );
    }
}
