//! The raw values every part of a spec is read from, below the spec's own raw types and the
//! thrust models' (which both use them): spanned numbers, matrices and a propeller's
//! coefficients as written.

use schemars::JsonSchema;
use serde::Deserialize;
use toml::Spanned;

/// A spanned array of spanned numbers.
pub type Numbers = Spanned<Vec<Spanned<f64>>>;
/// A spanned array of rows.
pub type Matrix = Spanned<Vec<Numbers>>;

/// A propeller's Fourier coefficients, inline or as the whole content of a propeller file:
/// C_T*(β) = Σ_k `AT[k]` cos kβ + `BT[k]` sin kβ and C_Q*(β) = Σ_k `AQ[k]` cos kβ + `BQ[k]` sin kβ
/// in the advance angle β = atan2(V_a, 0.7 π n D), rad; four arrays of equal length (1 to 64),
/// dimensionless.
#[derive(Deserialize, Debug, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPropeller {
    /// A human-readable label (at most 256 characters).
    #[schemars(with = "String", length(min = 1, max = 256))]
    pub name: Spanned<String>,
    /// Cosine coefficients of the thrust characteristic C_T*(β), k = 0 … N−1.
    #[serde(rename = "AT")]
    #[schemars(with = "Vec<f64>", length(min = 1, max = 64))]
    pub at: Numbers,
    /// Sine coefficients of the thrust characteristic C_T*(β), k = 0 … N−1.
    #[serde(rename = "BT")]
    #[schemars(with = "Vec<f64>", length(min = 1, max = 64))]
    pub bt: Numbers,
    /// Cosine coefficients of the torque characteristic C_Q*(β), k = 0 … N−1.
    #[serde(rename = "AQ")]
    #[schemars(with = "Vec<f64>", length(min = 1, max = 64))]
    pub aq: Numbers,
    /// Sine coefficients of the torque characteristic C_Q*(β), k = 0 … N−1.
    #[serde(rename = "BQ")]
    #[schemars(with = "Vec<f64>", length(min = 1, max = 64))]
    pub bq: Numbers,
}
