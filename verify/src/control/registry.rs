//! The controller registry: scenario `type` name → the controller's `parse` function, which
//! reads and validates its own `[[controller]]` table into its typed
//! [`super::ControllerConfig`] (which then builds the controller on a model's structure).
//! Adding a controller is one file (config, `parse`, [`super::ControlLaw`]) plus one line
//! here; see ARCHITECTURE.md and docs/guide/development.md for the recipe.

use super::{fl, ude, Controller, ControllerConfig, Structure};
use crate::scenario::{
    schema_of, ControllerSchemaFn, ControllerSpec, ControllerTable, ScenarioError,
};

/// Reads one `[[controller]]` table (without `name` and `type`) into the controller's
/// configuration; errors are located (line, column, `controller[i].…` field).
pub type ParseFn = fn(&ControllerTable<'_>) -> Result<Box<dyn ControllerConfig>, ScenarioError>;

/// Every controller type a scenario can name: its `type` name, its parser, and the JSON
/// Schema of its own keys (derived from the raw table type the parser deserializes, so that
/// `fathom schema scenario` cannot drift from it).
pub const CONTROLLERS: &[(&str, ParseFn, ControllerSchemaFn)] = &[
    // Feedback linearization, Eq. 15–16.
    ("fl", fl::parse, schema_of::<fl::RawFl>),
    // α-filter UDE, Eq. 18–24.
    ("alpha_ude", ude::parse, schema_of::<ude::RawUde>),
];

/// The registered type names, for error messages.
pub fn type_names() -> Vec<&'static str> {
    CONTROLLERS.iter().map(|(n, _, _)| *n).collect()
}

/// Build the controller a scenario describes on a given structure. `None` for a type that
/// is not registered (the scenario parser refuses those with their position first).
pub fn build(spec: &ControllerSpec, structure: Structure) -> Option<Box<dyn Controller>> {
    CONTROLLERS
        .iter()
        .any(|(n, _, _)| *n == spec.kind)
        .then(|| spec.config.build(&spec.name, structure))
}
