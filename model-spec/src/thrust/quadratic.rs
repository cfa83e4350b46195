//! The quadratic thruster: `model = { type = "quadratic", k_forward, k_reverse, kq_forward,
//! kq_reverse, k_inflow?, kq_inflow? }`.

use super::context::{non_negative, Cx};
use super::{ThrustKind, ThrustSpec, ThrustSummary};
use crate::error::SpecError;
use crate::fields::{finite, positive};
use schemars::JsonSchema;
use toml::Spanned;

/// This model's row of the table of thrust models in [`mod@crate::format`].
macro_rules! format_row {
    () => {
        r#" | `quadratic` | `k_forward`, `k_reverse` (N/(rev/s)², > 0), `kq_forward`, `kq_reverse` (N·m/(rev/s)², ≥ 0), optional `k_inflow` (N/((rev/s)·(m/s))), `kq_inflow` (N·m/((rev/s)·(m/s))), default 0 | T = k n\|n\| − k_inflow \|n\| V_a with k = k_forward for n > 0 and k_reverse for n ≤ 0 (reverse thrust −k_reverse n²); Q = kq n\|n\| − kq_inflow \|n\| V_a likewise |"#
    };
}
pub(crate) use format_row;

/// T = k n|n| − k_inflow |n| V_a with k = `k_forward` for n > 0 and `k_reverse` for n ≤ 0
/// (so T(n < 0) = −k_reverse n² at bollard pull); Q = kq n|n| − kq_inflow |n| V_a likewise.
/// The inflow term is Blanke's T_{|n|V_a} (thrust falls as the propeller advances).
#[derive(Clone, Debug, PartialEq)]
pub struct Quadratic {
    /// N/(rev/s)², > 0.
    pub k_forward: f64,
    /// N/(rev/s)², > 0 (magnitude: reverse thrust is −k_reverse n²).
    pub k_reverse: f64,
    /// N·m/(rev/s)², ≥ 0.
    pub kq_forward: f64,
    /// N·m/(rev/s)², ≥ 0.
    pub kq_reverse: f64,
    /// N/((rev/s)·(m/s)), default 0.
    pub k_inflow: f64,
    /// N·m/((rev/s)·(m/s)), default 0.
    pub kq_inflow: f64,
}

raw_keys! {
    /// The keys of `type = "quadratic"`.
    pub(crate) struct Raw {
        k_forward: Spanned<f64>,
        k_reverse: Spanned<f64>,
        kq_forward: Spanned<f64>,
        kq_reverse: Spanned<f64>,
        k_inflow: Spanned<f64>,
        kq_inflow: Spanned<f64>,
    }
}

/// T = k n|n| − k_inflow |n| V_a (k = k_forward for n > 0, k_reverse for n ≤ 0), Q =
/// kq n|n| − kq_inflow |n| V_a likewise.
#[derive(JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
pub(crate) struct Schema {
    /// Forward thrust coefficient, N/(rev/s)², > 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    k_forward: f64,
    /// Reverse thrust coefficient (magnitude: T = −k_reverse n² for n < 0), N/(rev/s)², > 0.
    #[schemars(extend("exclusiveMinimum" = 0))]
    k_reverse: f64,
    /// Forward torque coefficient, N·m/(rev/s)², ≥ 0.
    #[schemars(range(min = 0))]
    kq_forward: f64,
    /// Reverse torque coefficient (magnitude), N·m/(rev/s)², ≥ 0.
    #[schemars(range(min = 0))]
    kq_reverse: f64,
    /// Inflow term of the thrust, N/((rev/s)·(m/s)) (default 0).
    k_inflow: Option<f64>,
    /// Inflow term of the torque, N·m/((rev/s)·(m/s)) (default 0).
    kq_inflow: Option<f64>,
}

impl ThrustSpec for Quadratic {
    const NAME: &'static str = "quadratic";
    type Raw = Raw;
    type Schema = Schema;

    fn validate(cx: &Cx<'_>, raw: &Raw) -> Result<Self, SpecError> {
        let src = cx.src;
        let k_forward = positive(
            src,
            cx.required(&raw.k_forward, "k_forward", "T = k_forward n² for n > 0, N/(rev/s)²")?,
            &cx.field("k_forward"),
            "the forward thrust coefficient k_forward (N/(rev/s)²)",
        )?;
        let k_reverse = positive(
            src,
            cx.required(&raw.k_reverse, "k_reverse", "T = −k_reverse n² for n < 0, N/(rev/s)² (a magnitude)")?,
            &cx.field("k_reverse"),
            "the reverse thrust coefficient k_reverse (N/(rev/s)², a magnitude: T = −k_reverse n² for n < 0)",
        )?;
        let kq_forward = non_negative(
            src,
            cx.required(&raw.kq_forward, "kq_forward", "Q = kq_forward n² for n > 0, N·m/(rev/s)²")?,
            &cx.field("kq_forward"),
            "the forward torque coefficient kq_forward (N·m/(rev/s)²)",
        )?;
        let kq_reverse = non_negative(
            src,
            cx.required(&raw.kq_reverse, "kq_reverse", "Q = −kq_reverse n² for n < 0, N·m/(rev/s)²")?,
            &cx.field("kq_reverse"),
            "the reverse torque coefficient kq_reverse (N·m/(rev/s)², a magnitude)",
        )?;
        let opt = |v: &Option<Spanned<f64>>, key: &str| match v {
            Some(x) => finite(src, x, &cx.field(key)),
            None => Ok(0.0),
        };
        Ok(Quadratic {
            k_forward,
            k_reverse,
            kq_forward,
            kq_reverse,
            k_inflow: opt(&raw.k_inflow, "k_inflow")?,
            kq_inflow: opt(&raw.kq_inflow, "kq_inflow")?,
        })
    }
}

impl ThrustKind for Quadratic {
    fn bollard_thrust(&self, n: f64, _rho: f64) -> f64 {
        let k = if n > 0.0 { self.k_forward } else { self.k_reverse };
        k * n * n.abs()
    }

    fn overflow_checks(&self, _thruster: &str) -> (Vec<(&'static str, f64)>, String) {
        (vec![], String::new())
    }

    fn summary(&self, num: &dyn Fn(f64) -> String) -> ThrustSummary {
        ThrustSummary {
            description: format!(
                "T = k n|n|, k = {} / {} N/(rev/s)² forward / reverse",
                num(self.k_forward),
                num(self.k_reverse)
            ),
            source: None,
            kt0: None,
            kq0: None,
        }
    }
}
