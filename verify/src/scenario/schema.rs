//! The JSON Schema (draft-07) of the scenario format, derived with `schemars` from the
//! parser's own types (`parse::RawScenario` and the types below), plus one entry per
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

use super::parse::{RawScenario, RawSegment};
pub use model_spec::DofName;
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde_json::Value;

/// The schema of one controller type's own keys (everything in its `[[controller]]` table
/// except `type` and `name`), as [`schema_of`] derives it from the controller's raw type.
pub type ControllerSchemaFn = fn(&mut SchemaGenerator) -> Schema;

/// The inline schema of a controller's raw table type `T` (a registry line's third element:
/// `schema_of::<RawFl>`).
pub fn schema_of<T: JsonSchema>(generator: &mut SchemaGenerator) -> Schema {
    T::json_schema(generator)
}

// Schema-only types: the parser reads strings and reports unknown names with their position.
/// `integrator`: one of these names.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)]
pub enum IntegratorName {
    /// Classical fourth-order Runge–Kutta with a fixed step.
    Rk4,
}

/// `controller_evaluation`: one of these names.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)]
pub enum EvaluationName {
    /// Evaluated once per step and held (a sampled controller, zero-order hold).
    Zoh,
    /// Re-evaluated at every RK4 stage (a continuous-time controller).
    PerStage,
}

/// `uncontrolled`: one of these names.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)]
pub enum UncontrolledName {
    /// Exact partial feedback linearization: the uncontrolled DOFs' accelerations are the
    /// model's, the fixed thrusters' force is a constraint.
    Constrained,
    /// The control law assumes zero acceleration in the uncontrolled DOFs (a_F = 0).
    ZeroAcceleration,
}

/// `thrusters.allocation`: one of these names.
#[derive(JsonSchema)]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)]
pub enum AllocationName {
    /// B restricted to the controlled DOFs and the free thrusters, inverted (square and
    /// invertible).
    Inverse,
    /// Weighted least-squares QP with thrust limits and slack (clarabel).
    Qp,
}

/// A number > 0.
#[derive(JsonSchema)]
#[schemars(extend("exclusiveMinimum" = 0))]
#[allow(dead_code)]
pub struct Positive(f64);

/// One optional value of type `R` per DOF name, no other key.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "PerDof_{R}")]
#[allow(dead_code)]
pub struct PerDof<R> {
    /// Surge (body x).
    surge: Option<R>,
    /// Sway (body y).
    sway: Option<R>,
    /// Heave (body z, down).
    heave: Option<R>,
    /// Roll (about body x).
    roll: Option<R>,
    /// Pitch (about body y).
    pitch: Option<R>,
    /// Yaw (about body z).
    yaw: Option<R>,
}

/// Initial values by state name: η in the NED frame, ν in the body frame, and the shaft speed
/// `n_<thruster>` (rev/s) of a thruster with a motor lag.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(extend("patternProperties" = {
    "^n_[A-Za-z_][A-Za-z0-9_]*$": {
        "type": "number",
        "description": "Initial shaft speed of a thruster with a motor lag (motor_time_constant), rev/s."
    }
}))]
#[allow(dead_code)]
pub struct StateValues {
    /// North position x, m.
    x: Option<f64>,
    /// East position y, m.
    y: Option<f64>,
    /// Depth z, m (positive down).
    z: Option<f64>,
    /// Roll angle φ, rad.
    phi: Option<f64>,
    /// Pitch angle θ, rad.
    theta: Option<f64>,
    /// Yaw angle ψ, rad.
    psi: Option<f64>,
    /// Surge velocity u, m/s.
    u: Option<f64>,
    /// Sway velocity v, m/s.
    v: Option<f64>,
    /// Heave velocity w, m/s.
    w: Option<f64>,
    /// Roll rate p, rad/s.
    p: Option<f64>,
    /// Pitch rate q, rad/s.
    q: Option<f64>,
    /// Yaw rate r, rad/s.
    r: Option<f64>,
}

/// Reference segments by position state, each an array of `[[reference.<s>]]`
/// tables.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub struct PositionSegments {
    /// North position x, m.
    #[schemars(length(min = 1))]
    x: Option<Vec<RawSegment>>,
    /// East position y, m.
    #[schemars(length(min = 1))]
    y: Option<Vec<RawSegment>>,
    /// Depth z, m (positive down).
    #[schemars(length(min = 1))]
    z: Option<Vec<RawSegment>>,
    /// Roll angle φ, rad.
    #[schemars(length(min = 1))]
    phi: Option<Vec<RawSegment>>,
    /// Pitch angle θ, rad.
    #[schemars(length(min = 1))]
    theta: Option<Vec<RawSegment>>,
    /// Yaw angle ψ, rad.
    #[schemars(length(min = 1))]
    psi: Option<Vec<RawSegment>>,
}

/// The scenario format's JSON Schema (draft-07): the derived schema of the top-level keys
/// plus `controller`, an array of tables each of which is one of the registered controller
/// types (`type` selects it; `name` is an identifier that labels it and its output files).
pub fn scenario_schema() -> Value {
    let mut generator = schemars::generate::SchemaSettings::draft07().into_generator();
    let mut variants = Vec::new();
    for crate::scenario::controllers::Registered { kind, schema, .. } in crate::scenario::controllers::CONTROLLERS {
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
