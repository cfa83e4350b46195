//! The FL controller's `[[controller]]` table (`type = "fl"`): `gains.<dof> = { k_p, k_d }`
//! per controlled DOF, nothing else. The law is [`fathom_control::FeedbackLinearization`].

use super::gains::{parse_gains, RawGains, RawPerDof};
use super::ControllerConfig;
use crate::scenario::{ControllerTable, PerDof, ScenarioError};
use fathom_control::{Controller, FlConfig, Structure};
use schemars::JsonSchema;
use serde::Deserialize;

/// The `[[controller]]` table of an FL controller as written.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(
    description = "Feedback linearization (Eq. 15–16): τ = Λ + M_θ a, designed error dynamics η̃̈ + k_d η̃̇ + k_p η̃ = 0."
)]
pub(crate) struct RawFl {
    /// PD gains per controlled DOF (Eq. 30), one entry for each DOF in `controlled`.
    #[schemars(with = "PerDof<RawGains>")]
    gains: RawPerDof<RawGains>,
}

/// The registry's parser: `gains` per controlled DOF.
pub fn parse(t: &ControllerTable<'_>) -> Result<Box<dyn ControllerConfig>, ScenarioError> {
    let raw: RawFl = t.deserialize()?;
    Ok(Box::new(FlConfig {
        gains: parse_gains(t, &raw.gains)?,
    }))
}

impl ControllerConfig for FlConfig {
    fn build(&self, name: &str, structure: Structure) -> Box<dyn Controller> {
        Box::new(FlConfig::build(self, name, structure))
    }
}
