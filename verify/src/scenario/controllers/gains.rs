//! PD gains per controlled DOF as the PD-based controllers read them from their
//! `[[controller]]` table: `gains.<dof> = { k_p = …, k_d = … }`, one entry per controlled DOF,
//! finite, of either sign (stability is checked elsewhere).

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
    /// Proportional gain k_p, 1/s² (any sign; stability is checked by `fathom stability`).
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
        Ok(Gains {
            k_p: t.finite(&g.k_p, &format!("{f}.k_p"))?,
            k_d: t.finite(&g.k_d, &format!("{f}.k_d"))?,
        })
    })
}
