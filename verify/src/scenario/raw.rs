//! The scenario file as written: the span-carrying raw types serde reads (`parse` validates
//! them, `schema` derives the JSON Schema from them), and the schema-only types their
//! `schemars` attributes name (the parser reads those fields as strings and reports unknown
//! names with their position).

pub use model_spec::DofName;
use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

pub(super) type S<T> = Spanned<T>;
/// `table = [[t, value], …]` with spans on every number.
pub(super) type Table = Vec<S<Vec<S<f64>>>>;

/// The scenario file as written (without `[[controller]]`, which each controller reads
/// itself). The doc comments and `schemars` attributes are the JSON Schema's
/// (`fathom schema scenario`, [`super::schema`]): the schema is derived from these types.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(
    title = "Fathom scenario",
    description = "A closed-loop scenario for Fathom: duration, step, initial state, references, disturbances, thrusters and controllers. SI units (m, rad, s, N, N·m, rev/s). Documented in docs/guide/scenario-format.md."
)]
pub(super) struct RawScenario {
    /// Label of the scenario in reports (default "scenario").
    #[schemars(with = "Option<String>")]
    pub(super) name: Option<S<String>>,
    /// Simulated time, s, > 0.
    #[schemars(with = "f64", extend("exclusiveMinimum" = 0))]
    pub(super) duration: S<f64>,
    /// Integration (and controller sample) step, s, > 0 and ≤ duration; duration/step at
    /// most 10⁶ steps.
    #[schemars(with = "f64", extend("exclusiveMinimum" = 0))]
    pub(super) step: S<f64>,
    /// The time, s, in [0, duration], whose references, disturbance and fixed speeds define
    /// the operating point `fathom stability` trims and linearizes at (default 0;
    /// `--trim-at` overrides it).
    #[schemars(with = "Option<f64>", extend("minimum" = 0))]
    pub(super) trim_at: Option<S<f64>>,
    /// The integrator: only "rk4" (default).
    #[schemars(with = "Option<IntegratorName>")]
    pub(super) integrator: Option<S<String>>,
    /// "zoh" (default): the controller is evaluated once per step and its thrust held;
    /// "per_stage": re-evaluated at every RK4 stage.
    #[schemars(with = "Option<EvaluationName>")]
    pub(super) controller_evaluation: Option<S<String>>,
    /// The DOFs the controllers command (spec DOF names, each at most once, at least one).
    #[schemars(with = "Vec<DofName>", length(min = 1, max = 6), extend("uniqueItems" = true))]
    pub(super) controlled: S<Vec<S<String>>>,
    /// How the DOFs that are not controlled enter the control law: "constrained" (default,
    /// exact partial feedback linearization) or "zero_acceleration" (a_F = 0).
    #[schemars(with = "Option<UncontrolledName>")]
    pub(super) uncontrolled: Option<S<String>>,
    /// Initial state by state name (positions x, y, z, phi, theta, psi in m and rad;
    /// velocities u, v, w, p, q, r in m/s and rad/s); missing states start at 0. Positions
    /// x, y, z within ±1e7 m (a local NED frame).
    #[serde(default)]
    #[schemars(with = "StateValues")]
    pub(super) initial: BTreeMap<S<String>, S<f64>>,
    /// References per position state (x, y, z, phi, theta, psi; m or rad): segments in
    /// increasing `from`. A controlled DOF without a reference tracks 0.
    #[serde(default)]
    #[schemars(with = "PositionSegments")]
    pub(super) reference: BTreeMap<S<String>, S<Vec<S<RawSegment>>>>,
    /// Body-frame generalized disturbance force per DOF (Eq. 29), N or N·m:
    /// d = constant + amplitude·cos(omega·t + phase).
    #[serde(default)]
    #[schemars(with = "PerDof<RawDisturbance>")]
    pub(super) disturbance: BTreeMap<S<String>, S<RawDisturbance>>,
    /// Fixed-speed thrusters and the allocation of the others.
    #[schemars(with = "Option<RawThrusters>")]
    pub(super) thrusters: Option<S<RawThrusters>>,
    // `controller` is taken out of the document before this is deserialized: each
    // `[[controller]]` table is read by its own controller (see `super::table`); its schema
    // is added from the controller registry (`super::schema`).
}

/// One segment of a reference: from `from` on, a constant or ramp `value` (+ `rate`·(t −
/// from)), or a `table` of (t, value) pairs interpolated linearly.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "ReferenceSegment")]
pub(super) struct RawSegment {
    /// Start time of the segment, s (strictly increasing from segment to segment).
    #[schemars(with = "f64")]
    pub(super) from: S<f64>,
    /// Value at `from`, m or rad (give `value` or `table`, not both).
    #[schemars(with = "Option<f64>")]
    pub(super) value: Option<S<f64>>,
    /// Ramp rate of a `value` segment, m/s or rad/s (default 0).
    #[schemars(with = "Option<f64>")]
    pub(super) rate: Option<S<f64>>,
    /// Tabulated [t, value] pairs, s and m or rad, times strictly increasing.
    #[schemars(with = "Option<Vec<[f64; 2]>>", length(min = 1))]
    pub(super) table: Option<S<Table>>,
}

/// A disturbance d = constant + amplitude·cos(omega·t + phase) in one DOF (missing terms 0).
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Disturbance")]
pub(super) struct RawDisturbance {
    /// Constant part, N or N·m.
    #[schemars(with = "Option<f64>")]
    pub(super) constant: Option<S<f64>>,
    /// Amplitude of the harmonic part, N or N·m.
    #[schemars(with = "Option<f64>")]
    pub(super) amplitude: Option<S<f64>>,
    /// Angular frequency of the harmonic part, rad/s.
    #[schemars(with = "Option<f64>")]
    pub(super) omega: Option<S<f64>>,
    /// Phase of the harmonic part, rad.
    #[schemars(with = "Option<f64>")]
    pub(super) phase: Option<S<f64>>,
}

/// `[thrusters]`: speeds held constant, and how the other thrusters are allocated.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Thrusters")]
pub(super) struct RawThrusters {
    /// Thrusters that run at a constant speed, by thruster name, rev/s.
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, f64>")]
    pub(super) fixed_speed: BTreeMap<S<String>, S<f64>>,
    /// "inverse" (default; B restricted to the controlled DOFs and free thrusters, inverted),
    /// "pseudo_inverse" (its weighted minimum-norm right inverse, each thrust clipped at its
    /// limit) or "qp" (weighted least-squares QP with thrust limits and slack, clarabel).
    #[schemars(with = "Option<AllocationName>")]
    pub(super) allocation: Option<S<String>>,
    /// "qp" only: relative slack weight per DOF (> 0, default 1); the DOF with the higher
    /// priority gives way last.
    #[serde(default)]
    #[schemars(with = "PerDof<Positive>")]
    pub(super) priority: BTreeMap<S<String>, S<f64>>,
    /// "pseudo_inverse" only: weight w_k > 0 of each free thruster's thrust in Σ w_k T_k²
    /// (1/N², default 1), by thruster name.
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, Positive>")]
    pub(super) weights: BTreeMap<S<String>, S<f64>>,
}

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
    /// The weighted minimum-norm right inverse of B[controlled, free], each thrust clipped at
    /// its limit.
    PseudoInverse,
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
