//! The controller registry: scenario `type` name → constructor. Adding a controller is one
//! file implementing [`super::ControlLaw`] plus one line here.

use super::{AlphaUde, Controller, FeedbackLinearization, Structure};
use crate::scenario::ControllerSpec;

/// Builds a controller from its validated scenario table on the scenario's PFL structure.
pub type BuildFn = fn(&ControllerSpec, Structure) -> Box<dyn Controller>;

/// Every controller type a scenario can name, with its constructor.
pub const CONTROLLERS: &[(&str, BuildFn)] = &[
    // Feedback linearization, Eq. 15–16.
    ("fl", FeedbackLinearization::from_spec),
    // α-filter UDE, Eq. 18–24.
    ("alpha_ude", AlphaUde::from_spec),
];

/// The registered type names, for error messages.
pub fn type_names() -> Vec<&'static str> {
    CONTROLLERS.iter().map(|(n, _)| *n).collect()
}

/// Build the controller a scenario describes on a given structure. `None` for a type that
/// is not registered (the scenario parser refuses those with their position first).
pub fn build(spec: &ControllerSpec, structure: Structure) -> Option<Box<dyn Controller>> {
    CONTROLLERS
        .iter()
        .find(|(n, _)| *n == spec.kind)
        .map(|(_, f)| f(spec, structure))
}
