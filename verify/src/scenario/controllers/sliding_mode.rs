//! The sliding-mode controller's `[[controller]]` table (`type = "sliding_mode"`):
//! `gains.<dof> = { lambda, k, phi }` per controlled DOF, each > 0 (surface slope 1/s,
//! switching gain m/s² or rad/s², boundary-layer half width m/s or rad/s). The law is
//! [`fathom_control::SlidingMode`].

use super::gains::RawPerDof;
use super::ControllerConfig;
use crate::scenario::{ControllerTable, PerDof, Positive, ScenarioError};
use fathom_control::{Controller, SlidingGains, SmcConfig, Structure};
use schemars::JsonSchema;
use serde::Deserialize;
use toml::Spanned;

/// The `[[controller]]` table of a sliding-mode controller as written.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(
    description = "Model-based sliding-mode control with a boundary layer: s = η̃̇ + λ η̃, a_C = η̈_d + λ η̃̇ + k sat(s/φ), τ = Λ + M_θ a; designed poles (inside the layer) −λ and −k/φ per DOF."
)]
pub(crate) struct RawSmc {
    /// Surface, switching gain and boundary layer per controlled DOF, one entry for each DOF
    /// in `controlled`.
    #[schemars(with = "PerDof<RawSliding>")]
    gains: RawPerDof<RawSliding>,
}

/// One DOF's sliding surface as written.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "SlidingGains")]
struct RawSliding {
    /// Slope λ of the surface s = η̃̇ + λ η̃, 1/s, > 0.
    #[schemars(with = "Positive")]
    lambda: Spanned<f64>,
    /// Switching gain k, m/s² or rad/s², > 0.
    #[schemars(with = "Positive")]
    k: Spanned<f64>,
    /// Boundary-layer half width φ, m/s or rad/s, > 0.
    #[schemars(with = "Positive")]
    phi: Spanned<f64>,
}

/// The registry's parser.
pub fn parse(t: &ControllerTable<'_>) -> Result<Box<dyn ControllerConfig>, ScenarioError> {
    let raw: RawSmc = t.deserialize()?;
    let gains = t.per_dof(&raw.gains, "gains", |g, f| {
        Ok(SlidingGains {
            lambda: t.positive(&g.lambda, &format!("{f}.lambda"))?,
            k: t.positive(&g.k, &format!("{f}.k"))?,
            phi: t.positive(&g.phi, &format!("{f}.phi"))?,
        })
    })?;
    Ok(Box::new(SmcConfig { gains }))
}

impl ControllerConfig for SmcConfig {
    fn build(&self, name: &str, structure: Structure) -> Box<dyn Controller> {
        Box::new(SmcConfig::build(self, name, structure))
    }
}
