//! Thrust models: how a thruster's thrust T(n, V_a) (N) and torque Q(n, V_a) (N·m), or its
//! electrical power P(n) (W), follow from its propeller speed n (rev/s, signed: n > 0 is
//! forward thrust) and the axial inflow V_a (m/s, along the thrust direction e).
//!
//! [`ThrustModel`] is the one extension point: the validated model holds one per thruster,
//! `codegen`'s `vehicle::thrust` builds T and Q symbolically from it (one file per model, so
//! ∂T/∂n, ∂T/∂V_a, the Jacobians and the emitted code follow), and verification uses only
//! the generated functions, except for the energy of a power table ([`ThrustModel::electric_power`]).
//!
//! | model | T | Q |
//! |---|---|---|
//! | [`FourQuadrant`] | C_T*(β) π/8 ρ (V_a² + (0.7πnD)²) D², β = atan2(V_a, 0.7πnD) | C_Q*(β) π/8 ρ (…) D³ |
//! | [`Quadratic`] | k n\|n\| − k_inflow \|n\| V_a, k = k_forward (n > 0) or k_reverse (n ≤ 0) | kq n\|n\| − kq_inflow \|n\| V_a |
//! | [`OpenWater`] | ρ D⁴ K_T(J) n\|n\|, J = V_a/(nD) | ρ D⁵ K_Q(J) n\|n\| |
//! | [`ThrustTable`] | PCHIP of the tabulated T(n) (bollard, no V_a) | PCHIP of Q(n), or none with a power row |
//!
//! # Adding a model
//!
//! One file `thrust/<model>.rs` holds all of a model: its keys as written (`raw_keys!`), its
//! schema type, its resolved type, its validation ([`ThrustSpec`]), its behaviour
//! ([`ThrustKind`]: reference values, overflow checks, warnings, the `fathom check` line) and
//! its row of the format's documentation (`format_row!`).
//! The one line naming it in `registry!` below declares the module and makes it a variant
//! of [`ThrustModel`], of the `model` table's keys, of the `type` names and of the schema.
//! Keys are unique across models (a test checks): the parser files each key under the model
//! that declares it before it knows the `type`.

mod context;
mod pchip;
mod validate;

pub use crate::propeller::Propeller;
pub use open_water::{extended, poly};
pub use pchip::{Pchip, SegmentedPchip};
pub use table::TableShaft;
pub(crate) use validate::thrust_model;

use crate::error::SpecError;
use context::Cx;
use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::borrow::Cow;
use std::ops::Range;
use std::sync::LazyLock;
use toml::Spanned;

/// What `fathom check` reports of a thruster's model ([`ThrustModel::summary`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ThrustSummary {
    /// The propeller's name, or a one-line description of the model.
    pub description: String,
    /// The file the model's data were read from (`None` when given inline or not a file).
    pub source: Option<String>,
    /// The bollard-pull thrust coefficient K_T0 where the model has one.
    pub kt0: Option<f64>,
    /// The bollard-pull torque coefficient K_Q0 where the model has one.
    pub kq0: Option<f64>,
}

/// A model's behaviour, once validated (object safe: [`ThrustModel`] dispatches to it).
pub(crate) trait ThrustKind {
    /// Propeller diameter D, m, for the models that have one.
    fn diameter(&self) -> Option<f64> {
        None
    }
    /// Bollard-pull thrust T(n, 0), N, at water density `rho` (kg/m³).
    fn bollard_thrust(&self, n: f64, rho: f64) -> f64;
    /// Electrical power P(n), W, for a model given by its power.
    fn electric_power(&self, _n: f64) -> Option<f64> {
        None
    }
    /// The tabulated speed range [n_min, n_max], rev/s, of a tabulated model.
    fn speed_range(&self) -> Option<(f64, f64)> {
        None
    }
    /// The speed limit when the spec gives none.
    fn default_max_speed(&self) -> Option<f64> {
        None
    }
    /// Derived quantities that must be finite (what, value), and whose they are (for the
    /// message), for thruster `thruster`.
    fn overflow_checks(&self, thruster: &str) -> (Vec<(&'static str, f64)>, String);
    /// Non-fatal findings about thruster `thruster`'s model.
    fn warnings(&self, _thruster: &str, _out: &mut Vec<String>) {}
    /// What `fathom check` prints; `num` formats a number.
    fn summary(&self, num: &dyn Fn(f64) -> String) -> ThrustSummary;
}

/// A model's spec format: its `type` name, keys, schema and validation.
pub(crate) trait ThrustSpec: ThrustKind + Sized {
    /// The spec's `type` name.
    const NAME: &'static str;
    /// The keys as written (`raw_keys!`).
    type Raw: RawKeys;
    /// The JSON Schema of the keys (schema only): a struct whose doc is the model's
    /// description; the `type` property is added.
    type Schema: JsonSchema;
    /// The validated model from its keys (all of this model's: others were refused).
    fn validate(cx: &Cx<'_>, raw: &Self::Raw) -> Result<Self, SpecError>;
}

/// A model's keys as written (`raw_keys!` implements it).
pub(crate) trait RawKeys: Default + std::fmt::Debug {
    /// The keys besides `type`, in the order of the format's documentation.
    const KEYS: &'static [&'static str];
    /// Read the value of `key` (one of [`Self::KEYS`]).
    fn read<'de, A: MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<(), A::Error>;
    /// The keys given, with their spans.
    fn present(&self) -> Vec<(&'static str, Range<usize>)>;
}

/// `struct Raw { key: Spanned<T>, … }` → the struct with `Option` fields named as the keys,
/// and its [`RawKeys`].
macro_rules! raw_keys {
    ($(#[$m:meta])* $vis:vis struct $raw:ident { $($key:ident: $ty:ty),* $(,)? }) => {
        $(#[$m])*
        #[derive(Debug, Default)]
        $vis struct $raw {
            $(pub(crate) $key: Option<$ty>,)*
        }
        impl $crate::thrust::RawKeys for $raw {
            const KEYS: &'static [&'static str] = &[$(stringify!($key)),*];
            fn read<'de, A: serde::de::MapAccess<'de>>(
                &mut self,
                key: &str,
                map: &mut A,
            ) -> Result<(), A::Error> {
                match key {
                    $(stringify!($key) => self.$key = Some(map.next_value()?),)*
                    _ => {}
                }
                Ok(())
            }
            fn present(&self) -> Vec<(&'static str, std::ops::Range<usize>)> {
                let mut out = Vec::new();
                $(if let Some(v) = &self.$key {
                    out.push((stringify!($key), v.span()));
                })*
                out
            }
        }
    };
}

/// The models: each line `Variant(module::Type)` declares `thrust/<module>.rs` and makes
/// `Type` (a [`ThrustSpec`]) the variant `Variant` of [`ThrustModel`].
macro_rules! registry {
    ($($(#[$doc:meta])* $variant:ident($module:ident::$ty:ident),)*) => {
        $(pub(crate) mod $module; pub use $module::$ty;)*

        /// A thruster's thrust model (see the module doc for the formulas).
        #[derive(Clone, Debug, PartialEq)]
        pub enum ThrustModel {
            $($(#[$doc])* $variant($ty),)*
        }

        impl ThrustModel {
            fn kind(&self) -> &dyn ThrustKind {
                match self {
                    $(ThrustModel::$variant(m) => m,)*
                }
            }

            /// The spec's `type` name.
            pub fn type_name(&self) -> &'static str {
                match self {
                    $(ThrustModel::$variant(_) => <$ty as ThrustSpec>::NAME,)*
                }
            }
        }

        /// The rows of the table of thrust models in [`mod@crate::format`], one per model.
        macro_rules! format_rows {
            () => {
                concat!($($crate::thrust::$module::format_row!(), "\n",)* "")
            };
        }
        pub(crate) use format_rows;

        /// The `type` names, in registry order.
        const NAMES: &[&str] = &[$(<$ty as ThrustSpec>::NAME),*];

        /// The keys of model `kind` (besides `type`).
        fn keys_of(kind: &str) -> Option<&'static [&'static str]> {
            $(if kind == <$ty as ThrustSpec>::NAME {
                return Some(<<$ty as ThrustSpec>::Raw as RawKeys>::KEYS);
            })*
            None
        }

        /// `model = { type = …, … }` as written: every key of every model, filed under the
        /// model that declares it, checked against `type` in validation (so that a key of
        /// another model is a located error naming the model).
        #[derive(Debug)]
        pub(crate) struct RawThrustModel {
            pub(crate) kind: Spanned<String>,
            $(pub(crate) $module: <$ty as ThrustSpec>::Raw,)*
        }

        impl RawThrustModel {
            /// The keys given (besides `type`), with their spans, in file order.
            fn present_keys(&self) -> Vec<(&'static str, Range<usize>)> {
                let mut out = Vec::new();
                $(out.extend(self.$module.present());)*
                out.sort_by_key(|(_, s)| s.start);
                out
            }

            /// The validated model of `type` = `kind` (a registered name).
            fn validate(&self, cx: &Cx<'_>, kind: &str) -> Result<ThrustModel, SpecError> {
                $(if kind == <$ty as ThrustSpec>::NAME {
                    return <$ty as ThrustSpec>::validate(cx, &self.$module)
                        .map(ThrustModel::$variant);
                })*
                unreachable!("validate is called with a registered type name")
            }
        }

        /// Every key of the `model` table, `type` first (serde's list for unknown keys).
        static FIELDS: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
            let mut v = vec!["type"];
            $(v.extend_from_slice(<<$ty as ThrustSpec>::Raw as RawKeys>::KEYS);)*
            v
        });

        /// Read `key`'s value into the model that declares it.
        fn read_key<'de, A: MapAccess<'de>>(
            $($module: &mut <$ty as ThrustSpec>::Raw,)*
            key: &str,
            map: &mut A,
        ) -> Result<(), A::Error> {
            $(if <<$ty as ThrustSpec>::Raw as RawKeys>::KEYS.contains(&key) {
                return $module.read(key, map);
            })*
            Ok(())
        }

        impl<'de> Visitor<'de> for RawThrustModelVisitor {
            type Value = RawThrustModel;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("struct RawThrustModel")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawThrustModel, A::Error> {
                let mut kind = None;
                $(let mut $module = <<$ty as ThrustSpec>::Raw>::default();)*
                while let Some(Key(key)) = map.next_key::<Key>()? {
                    if key == "type" {
                        kind = Some(map.next_value()?);
                    } else {
                        read_key($(&mut $module,)* key, &mut map)?;
                    }
                }
                let kind = kind.ok_or_else(|| serde::de::Error::missing_field("type"))?;
                Ok(RawThrustModel { kind, $($module,)* })
            }
        }

        /// The thrust model of a thruster, selected by `type` (schema only; the parser reads
        /// [`RawThrustModel`]). Speeds n in rev/s (signed, n > 0 gives thrust along `direction`),
        /// inflow V_a in m/s along `direction`.
        pub(crate) struct ThrustModelSchema;

        impl JsonSchema for ThrustModelSchema {
            fn schema_name() -> Cow<'static, str> {
                "ThrustModelSchema".into()
            }
            fn json_schema(generator: &mut SchemaGenerator) -> Schema {
                let variants = vec![
                    $(tagged::<<$ty as ThrustSpec>::Schema>(generator, <$ty as ThrustSpec>::NAME),)*
                ];
                schemars::json_schema!({
                    "description": SCHEMA_DESCRIPTION,
                    "oneOf": variants,
                })
            }
        }
    };
}

registry! {
    /// The four-quadrant Fourier propeller (Eqs. 9–12): `model = { type = "four_quadrant",
    /// … }` or the thruster's own `propeller_file` / `propeller`.
    FourQuadrant(four_quadrant::FourQuadrant),
    /// T = k n|n| with separate forward and reverse coefficients.
    Quadratic(quadratic::Quadratic),
    /// Open-water K_T(J), K_Q(J) polynomials.
    OpenWater(open_water::OpenWater),
    /// A bollard table interpolated by PCHIP.
    Table(table::ThrustTable),
}

impl ThrustModel {
    /// Propeller diameter D, m, for the models that have one.
    pub fn diameter(&self) -> Option<f64> {
        self.kind().diameter()
    }

    /// Bollard-pull thrust T(n, 0), N, at water density `rho` (kg/m³): the reference value
    /// `fathom check` prints (the generated code is the implementation used everywhere else).
    pub fn bollard_thrust(&self, n: f64, rho: f64) -> f64 {
        self.kind().bollard_thrust(n, rho)
    }

    /// Electrical power P(n), W, of a power table; `None` for a model with a torque (its
    /// power is the shaft power 2π n Q).
    pub fn electric_power(&self, n: f64) -> Option<f64> {
        self.kind().electric_power(n)
    }

    /// The tabulated speed range [n_min, n_max] of a table, rev/s.
    pub fn table_range(&self) -> Option<(f64, f64)> {
        self.kind().speed_range()
    }

    /// What `fathom check` reports of the model: the propeller's name or a one-line
    /// description (numbers written by `num`), the file it came from, and K_T0, K_Q0 where
    /// the model has them.
    pub fn summary(&self, num: &dyn Fn(f64) -> String) -> ThrustSummary {
        self.kind().summary(num)
    }

    /// The speed limit of a thruster whose spec gives none.
    pub(crate) fn default_max_speed(&self) -> Option<f64> {
        self.kind().default_max_speed()
    }

    /// See [`ThrustKind::overflow_checks`].
    pub(crate) fn overflow_checks(&self, thruster: &str) -> (Vec<(&'static str, f64)>, String) {
        self.kind().overflow_checks(thruster)
    }

    /// See [`ThrustKind::warnings`].
    pub(crate) fn warnings(&self, thruster: &str, out: &mut Vec<String>) {
        self.kind().warnings(thruster, out)
    }
}

const SCHEMA_DESCRIPTION: &str = "The thrust model of a thruster, selected by `type` (schema only; the parser reads\n[`RawThrustModel`]). Speeds n in rev/s (signed, n > 0 gives thrust along `direction`),\ninflow V_a in m/s along `direction`.";

/// `S`'s schema with the property `type = name` added, first among the required ones.
fn tagged<S: JsonSchema>(generator: &mut SchemaGenerator, name: &str) -> Schema {
    let mut s = S::json_schema(generator);
    let o = s.ensure_object();
    if let Some(serde_json::Value::Object(p)) = o.get_mut("properties") {
        p.insert(
            "type".into(),
            serde_json::json!({ "type": "string", "const": name }),
        );
    }
    let mut required = vec![serde_json::Value::from("type")];
    if let Some(serde_json::Value::Array(r)) = o.get("required") {
        required.extend(r.iter().cloned());
    }
    o.insert("required".into(), required.into());
    s
}

struct RawThrustModelVisitor;

impl<'de> Deserialize<'de> for RawThrustModel {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_struct("RawThrustModel", &FIELDS, RawThrustModelVisitor)
    }
}

/// A key of the `model` table: one of [`FIELDS`], else serde's unknown-field error (raised
/// while reading the key, so that it points at the key).
struct Key(&'static str);

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Key;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("field identifier")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Key, E> {
                match FIELDS.iter().find(|k| **k == v) {
                    Some(k) => Ok(Key(k)),
                    None => Err(E::unknown_field(v, &FIELDS)),
                }
            }
        }
        d.deserialize_identifier(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_across_models() {
        let mut seen = std::collections::HashSet::new();
        for k in FIELDS.iter() {
            assert!(
                seen.insert(*k),
                "key `{k}` is declared by two thrust models"
            );
        }
        for name in NAMES {
            assert!(keys_of(name).is_some(), "{name}");
        }
    }
}
