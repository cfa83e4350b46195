//! PD gains per controlled DOF as the PD-based controllers read them from their
//! `[[controller]]` table: `gains.<dof> = { k_p = …, k_d = … }`, one entry per controlled DOF,
//! finite, of either sign (stability is checked elsewhere), and resolvable at the step: the
//! error dynamics η̃̈ + k_d η̃̇ + k_p η̃ = 0 have a pole of magnitude at least
//! L = max(|k_d|/2, √|k_p|) (the roots' sum is −k_d, their product k_p), and step · L must not
//! exceed the integrator's stability limit ([`ControllerTable::step_resolution`]): a loop
//! faster than the step cannot be simulated, and gains of 1e300 would overflow the law.

use crate::scenario::{ControllerTable, ScenarioError};
use fathom_control::Gains;
use schemars::JsonSchema;
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

/// A `{dof = {...}}` table as it is deserialized (spans kept for located errors).
pub type RawPerDof<R> = Spanned<BTreeMap<Spanned<String>, Spanned<R>>>;

/// `gains.<dof>` as written: the error dynamics η̃̈ + k_d η̃̇ + k_p η̃ = 0 (Eq. 17).
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Gains")]
pub struct RawGains {
    /// Proportional gain k_p, 1/s² (any sign; stability is checked by `fathom stability`);
    /// with k_d, step · max(|k_d|/2, √|k_p|) must be below 2 under zero-order hold (at most
    /// 2.785 per RK4 stage): the error dynamics' fastest pole resolvable at the step.
    #[schemars(with = "f64")]
    k_p: Spanned<f64>,
    /// Derivative gain k_d, 1/s (any sign).
    #[schemars(with = "f64")]
    k_d: Spanned<f64>,
}

/// The gains per controlled DOF (scenario order) from `gains` (relative field `gains`).
pub fn parse_gains(
    t: &ControllerTable<'_>,
    raw: &RawPerDof<RawGains>,
) -> Result<Vec<Gains>, ScenarioError> {
    t.per_dof(raw, "gains", |g, f| {
        let k_p = t.finite(&g.k_p, &format!("{f}.k_p"))?;
        let k_d = t.finite(&g.k_d, &format!("{f}.k_d"))?;
        // A lower bound of the fastest pole's magnitude (no overflow for any finite gains).
        let pole = (k_d.abs() / 2.0).max(k_p.abs().sqrt());
        let (limit, why) = t.step_resolution();
        let ratio = t.step * pole;
        let ok = match t.evaluation {
            crate::scenario::Evaluation::Zoh => ratio < limit,
            crate::scenario::Evaluation::PerStage => ratio <= limit,
        };
        if !ok {
            let at = if k_p.abs().sqrt() >= k_d.abs() / 2.0 {
                &g.k_p
            } else {
                &g.k_d
            };
            let rel = if std::ptr::eq(at, &g.k_p) {
                "k_p"
            } else {
                "k_d"
            };
            return Err(t.err(
                at,
                &format!("{f}.{rel}"),
                format!(
                    "gains k_p = {}, k_d = {} give the error dynamics a pole of magnitude at \
                     least {} 1/s (max(|k_d|/2, √|k_p|)), too fast for the step {} s (step · \
                     |pole| = {}; the same limit as a time constant τ = 1/|pole|: {why}): lower \
                     the gains or shorten `step`",
                    crate::fmt::num(k_p),
                    crate::fmt::num(k_d),
                    crate::fmt::num(pole),
                    crate::fmt::num(t.step),
                    crate::fmt::num(ratio),
                ),
            ));
        }
        Ok(Gains { k_p, k_d })
    })
}
