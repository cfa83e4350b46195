//! The spec as written: serde structures mirroring the TOML, every value wrapped in
//! [`Spanned`] so that validation can point at it. Unknown keys are rejected
//! (`deny_unknown_fields`); the free-form derivative tables (`[added_mass]`, `[damping]`) are
//! read as ordered lists of spanned key/value pairs and their keys are checked by hand in
//! [`crate::coefficients`].
//!
//! The same types derive the JSON Schema of the format ([`crate::schema`]): `schemars`
//! attributes give each spanned field its plain type, and the doc comments (with units)
//! become the schema's descriptions, so the schema cannot drift from the parser.

use schemars::JsonSchema;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use toml::Spanned;

pub(crate) use crate::thrust::{RawThrustModel, ThrustModelSchema};

pub use crate::raw_values::{Matrix, Numbers, RawPropeller};

#[derive(Deserialize, Debug, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(
    title = "Fathom vehicle spec",
    description = "An underwater vehicle for Fathom: SI units, body frame x forward, y starboard, z down, origin CO; angles in radians. Documented in model_spec::format."
)]
pub struct RawSpec {
    /// The vehicle's name, a Rust identifier `[a-z_][a-z0-9_]*` (not a keyword, at most 64
    /// characters): the generated module's name.
    #[schemars(
        with = "String",
        regex(pattern = r"^[a-z_][a-z0-9_]*$"),
        length(min = 1, max = 64)
    )]
    pub name: Spanned<String>,
    /// The modelled DOFs, a non-empty subset without duplicates, in any order (stored in
    /// Fossen's order surge, sway, heave, roll, pitch, yaw).
    #[schemars(with = "Vec<DofName>", length(min = 1, max = 6), extend("uniqueItems" = true))]
    pub dofs: Spanned<Vec<Spanned<String>>>,
    /// Environment constants (optional; defaults ρ = 1025 kg/m³, g = 9.81 m/s²).
    #[schemars(with = "Option<RawEnvironment>")]
    pub environment: Option<Spanned<RawEnvironment>>,
    /// Rigid-body and restoring data.
    #[schemars(with = "RawRigidBody")]
    pub rigid_body: Spanned<RawRigidBody>,
    /// Added mass (optional; missing = none): SNAME derivatives `<F>_<v>dot` = ∂F/∂v̇, or
    /// `matrix` = M_A (Fossen's sign), not both.
    #[schemars(with = "Option<RawAddedMass>")]
    pub added_mass: Option<Spanned<RawAddedMass>>,
    /// Damping derivatives (optional; missing = 0), SNAME sign: negative values damp.
    #[schemars(with = "Option<SpannedMap>")]
    pub damping: Option<Spanned<SpannedMap>>,
    /// Model options.
    #[schemars(with = "Option<RawOptions>")]
    pub options: Option<Spanned<RawOptions>>,
    /// The thrusters, one `[[thruster]]` table each, in the order of the columns of B in
    /// τ = B T (1 to 32).
    #[schemars(with = "Vec<RawThruster>", length(min = 1, max = 32))]
    pub thruster: Spanned<Vec<Spanned<RawThruster>>>,
}

/// A DOF name (schema only; the parsers read strings and report unknown names).
#[derive(JsonSchema)]
#[serde(rename_all = "lowercase")]
#[allow(dead_code)]
pub enum DofName {
    /// Translation along body x (u, X).
    Surge,
    /// Translation along body y (v, Y).
    Sway,
    /// Translation along body z, down (w, Z).
    Heave,
    /// Rotation about body x (p, K; Euler angle φ).
    Roll,
    /// Rotation about body y (q, M; Euler angle θ).
    Pitch,
    /// Rotation about body z (r, N; Euler angle ψ).
    Yaw,
}

#[derive(Deserialize, Debug, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawEnvironment {
    /// Water density ρ, kg/m³, > 0 (default 1025).
    #[schemars(with = "Option<f64>", extend("exclusiveMinimum" = 0))]
    pub water_density: Option<Spanned<f64>>,
    /// Gravitational acceleration g, m/s², > 0 (default 9.81).
    #[schemars(with = "Option<f64>", extend("exclusiveMinimum" = 0))]
    pub gravity: Option<Spanned<f64>>,
}

/// Rigid-body and restoring data. Exactly one of `inertia` / `inertia_matrix`.
#[derive(Deserialize, Debug, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRigidBody {
    /// Mass m, kg, > 0.
    #[schemars(with = "f64", extend("exclusiveMinimum" = 0))]
    pub mass: Spanned<f64>,
    /// Moments and products of inertia about CO, kg·m² (missing = 0; the moments of the
    /// modelled rotational DOFs are required and > 0). Products are Fossen's I_xy = ∫ x y dm
    /// and enter the tensor with a minus sign.
    #[schemars(with = "Option<RawInertia>")]
    pub inertia: Option<Spanned<RawInertia>>,
    /// The full inertia tensor I_o about CO, 3 rows of 3, kg·m², symmetric positive definite.
    #[schemars(with = "Option<[[f64; 3]; 3]>")]
    pub inertia_matrix: Option<Matrix>,
    /// Centre of gravity r_g = [x_g, y_g, z_g], m, body frame.
    #[schemars(with = "[f64; 3]")]
    pub center_of_gravity: Numbers,
    /// Centre of buoyancy r_b = [x_b, y_b, z_b], m, body frame.
    #[schemars(with = "[f64; 3]")]
    pub center_of_buoyancy: Numbers,
    /// Weight W, N, > 0 (a warning if it differs from m g by more than 1 %).
    #[schemars(with = "f64", extend("exclusiveMinimum" = 0))]
    pub weight: Spanned<f64>,
    /// Buoyancy B = ρ g ∇, N, > 0.
    #[schemars(with = "f64", extend("exclusiveMinimum" = 0))]
    pub buoyancy: Spanned<f64>,
}

/// Moments and products of inertia about the body origin (missing = 0), kg·m².
#[derive(Deserialize, Debug, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawInertia {
    /// Moment of inertia about body x, kg·m² (required and > 0 if roll is modelled).
    #[serde(rename = "I_xx")]
    #[schemars(with = "Option<f64>")]
    pub i_xx: Option<Spanned<f64>>,
    /// Moment of inertia about body y, kg·m² (required and > 0 if pitch is modelled).
    #[serde(rename = "I_yy")]
    #[schemars(with = "Option<f64>")]
    pub i_yy: Option<Spanned<f64>>,
    /// Moment of inertia about body z, kg·m² (required and > 0 if yaw is modelled).
    #[serde(rename = "I_zz")]
    #[schemars(with = "Option<f64>")]
    pub i_zz: Option<Spanned<f64>>,
    /// Product of inertia I_xy = ∫ x y dm, kg·m² (enters I_o as −I_xy).
    #[serde(rename = "I_xy")]
    #[schemars(with = "Option<f64>")]
    pub i_xy: Option<Spanned<f64>>,
    /// Product of inertia I_xz = ∫ x z dm, kg·m² (enters I_o as −I_xz).
    #[serde(rename = "I_xz")]
    #[schemars(with = "Option<f64>")]
    pub i_xz: Option<Spanned<f64>>,
    /// Product of inertia I_yz = ∫ y z dm, kg·m² (enters I_o as −I_yz).
    #[serde(rename = "I_yz")]
    #[schemars(with = "Option<f64>")]
    pub i_yz: Option<Spanned<f64>>,
}

/// `[added_mass]`: SNAME derivatives as keys, or a `matrix` key (checked later: not both).
#[derive(Debug, Default)]
pub struct RawAddedMass {
    pub derivatives: Vec<(Spanned<String>, Spanned<f64>)>,
    pub matrix: Option<(Spanned<String>, Matrix)>,
}

impl<'de> Deserialize<'de> for RawAddedMass {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawAddedMass;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of added-mass derivatives such as `X_udot = -4.0`, or `matrix = [[...], ...]`")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawAddedMass, A::Error> {
                let mut out = RawAddedMass::default();
                while let Some(key) = map.next_key::<Spanned<String>>()? {
                    if key.get_ref() == "matrix" {
                        out.matrix = Some((key, map.next_value()?));
                    } else {
                        out.derivatives.push((key, map.next_value()?));
                    }
                }
                Ok(out)
            }
        }
        d.deserialize_map(V)
    }
}

/// A table of numbers with free-form keys, in file order (`[damping]`).
#[derive(Debug, Default)]
pub struct SpannedMap(pub Vec<(Spanned<String>, Spanned<f64>)>);

impl<'de> Deserialize<'de> for SpannedMap {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = SpannedMap;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a table of damping derivatives such as `X_u = -0.23` or `X_uu = -8.07`",
                )
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<SpannedMap, A::Error> {
                let mut out = Vec::new();
                while let Some(key) = map.next_key::<Spanned<String>>()? {
                    out.push((key, map.next_value()?));
                }
                Ok(SpannedMap(out))
            }
        }
        d.deserialize_map(V)
    }
}

#[derive(Deserialize, Debug, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawOptions {
    /// How the added-mass Coriolis–centripetal matrix C_A(ν) is formed.
    #[schemars(with = "Option<RawCoriolis>")]
    pub coriolis: Option<Spanned<RawCoriolis>>,
    /// Accept diagonal damping derivatives that inject energy (X_u > 0, X_uu > 0, … in SNAME
    /// signs, a negative damping): the reason, e.g. "identified from a towing test at 2 m/s".
    /// Without it such a value is an error (usually a sign or convention slip).
    #[schemars(with = "Option<String>", length(min = 1))]
    pub allow_negative_damping: Option<Spanned<String>>,
}

/// How C_A(ν) is formed.
#[derive(Deserialize, Debug, Clone, Copy, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawCoriolis {
    /// Fossen's C_A(ν) from the whole M_A (default).
    Full,
    /// C_A(ν) from the diagonal of M_A only: the paper's Eq. 5.
    PaperEq5,
}

/// One thruster. Its thrust model is `model = { type = …, … }`, or (the four-quadrant
/// propeller, as before thrust models were selectable) exactly one of `propeller_file` /
/// `propeller`.
#[derive(Deserialize, Debug, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawThruster {
    /// Unique name, a Rust identifier `[a-z_][a-z0-9_]*` of at most 64 characters.
    #[schemars(
        with = "String",
        regex(pattern = r"^[a-z_][a-z0-9_]*$"),
        length(min = 1, max = 64)
    )]
    pub name: Spanned<String>,
    /// Position r of the propeller, m, body frame.
    #[schemars(with = "[f64; 3]")]
    pub position: Numbers,
    /// Unit vector e (norm 1 ± 1e-6), body frame: the direction of the force on the vehicle
    /// for positive thrust. The thruster's column of B is [e; r × e].
    #[schemars(with = "[f64; 3]")]
    pub direction: Numbers,
    /// Propeller diameter D, m, > 0: required by the `four_quadrant` and `open_water` models
    /// (β and J contain it); the `quadratic` and `table` models do not use it (a warning).
    #[schemars(with = "Option<f64>", extend("exclusiveMinimum" = 0))]
    pub diameter: Option<Spanned<f64>>,
    /// Path of a propeller file (TOML with `name`, `AT`, `BT`, `AQ`, `BQ`), relative to the
    /// spec's directory: the four-quadrant model (same as `model = { type = "four_quadrant",
    /// propeller_file = … }`).
    #[schemars(with = "Option<String>", length(min = 1))]
    pub propeller_file: Option<Spanned<String>>,
    /// The propeller's Fourier coefficients inline: the four-quadrant model.
    #[schemars(with = "Option<RawPropeller>")]
    pub propeller: Option<Spanned<RawPropeller>>,
    /// The thrust model (instead of `propeller_file` / `propeller`).
    #[schemars(with = "Option<ThrustModelSchema>")]
    pub model: Option<Spanned<RawThrustModel>>,
    /// Limit on the propeller speed magnitude |n|, rev/s, > 0 (optional; a `table` model
    /// defaults to the larger end of its speeds).
    #[schemars(with = "Option<f64>", extend("exclusiveMinimum" = 0))]
    pub max_speed: Option<Spanned<f64>>,
    /// Optional first-order motor lag ṅ = (n_cmd − n)/T_m: the time constant T_m, s, > 0.
    /// With it the propeller speed is a state of the model (`n_<name>`) and the model's input
    /// is the commanded speed n_cmd.
    #[schemars(with = "Option<f64>", extend("exclusiveMinimum" = 0))]
    pub motor_time_constant: Option<Spanned<f64>>,
}
