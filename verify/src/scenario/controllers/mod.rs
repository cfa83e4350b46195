//! The controller registry: scenario `type` name → the controller's display name, its `parse`
//! function (which reads and validates its own `[[controller]]` table into its typed
//! [`ControllerConfig`], which then builds the law on a model's structure) and the JSON
//! Schema of its keys.
//!
//! A controller is its law, one file in `fathom-control` (the code a vehicle computer embeds),
//! plus here one file that reads its table and one line in [`CONTROLLERS`]; see
//! docs/guide/development.md for the recipe.

mod alpha_ude;
mod fl;
mod gains;
mod pid;
mod sliding_mode;

pub use alpha_ude::parse as parse_alpha_ude;
pub use fl::parse as parse_fl;
pub use gains::{parse_gains, RawGains, RawPerDof};

use super::raw::{schema_of, ControllerSchemaFn};
use super::{ControllerSpec, ControllerTable, ScenarioError};
use fathom_control::{Controller, Structure};

/// Reads one `[[controller]]` table (without `name` and `type`) into the controller's
/// configuration; errors are located (line, column, `controller[i].…` field).
pub type ParseFn = fn(&ControllerTable<'_>) -> Result<Box<dyn ControllerConfig>, ScenarioError>;

/// One registered controller type.
#[derive(Clone, Copy)]
pub struct Registered {
    /// The scenario's `type` name.
    pub kind: &'static str,
    /// How reports and figures name a controller whose scenario `name` is the type name or one
    /// of [`Registered::aliases`] and that has no `label`.
    pub display: &'static str,
    /// Other spellings of the name that display as [`Registered::display`].
    pub aliases: &'static [&'static str],
    /// Its table's parser.
    pub parse: ParseFn,
    /// The JSON Schema of its keys, derived from the raw table type the parser deserializes
    /// (so that `fathom schema scenario` cannot drift from it).
    pub schema: ControllerSchemaFn,
}

/// Every controller type a scenario can name.
pub const CONTROLLERS: &[Registered] = &[
    // Feedback linearization, Eq. 15–16.
    Registered {
        kind: "fl",
        display: "FL",
        aliases: &["FL"],
        parse: fl::parse,
        schema: schema_of::<fl::RawFl>,
    },
    // α-filter UDE, Eq. 18–24.
    Registered {
        kind: "alpha_ude",
        display: "α-UDE",
        aliases: &["alpha-ude", "ude"],
        parse: alpha_ude::parse,
        schema: schema_of::<alpha_ude::RawUde>,
    },
    // PID per DOF with conditional-integration anti-windup.
    Registered {
        kind: "pid",
        display: "PID",
        aliases: &["PID"],
        parse: pid::parse_pid,
        schema: schema_of::<pid::RawPid>,
    },
    // PD with restoring (gravity and buoyancy) compensation.
    Registered {
        kind: "pd_restoring",
        display: "PD+g",
        aliases: &["pd+g", "PD+g"],
        parse: pid::parse_pd_restoring,
        schema: schema_of::<pid::RawPdRestoring>,
    },
    // PID plus the model's restoring, Coriolis and damping terms.
    Registered {
        kind: "nonlinear_pid",
        display: "nonlinear PID",
        aliases: &["npid"],
        parse: pid::parse_nonlinear_pid,
        schema: schema_of::<pid::RawPid>,
    },
    // Model-based sliding mode with a boundary layer.
    Registered {
        kind: "sliding_mode",
        display: "SMC",
        aliases: &["smc", "SMC"],
        parse: sliding_mode::parse,
        schema: schema_of::<sliding_mode::RawSmc>,
    },
];

/// The registered type names, for error messages.
pub fn type_names() -> Vec<&'static str> {
    CONTROLLERS.iter().map(|c| c.kind).collect()
}

/// The registry line of a type name.
pub fn registered(kind: &str) -> Option<&'static Registered> {
    CONTROLLERS.iter().find(|c| c.kind == kind)
}

/// The display name of a controller named `name` in a scenario (without a `label`): the
/// registered display name when `name` is a type name or one of its aliases (`fl` → FL,
/// `alpha_ude` → α-UDE), else `name` itself.
pub fn display_name(name: &str) -> String {
    CONTROLLERS
        .iter()
        .find(|c| c.kind == name || c.aliases.contains(&name))
        .map_or_else(|| name.to_string(), |c| c.display.to_string())
}

/// Build the controller a scenario describes on a given structure. `None` for a type that
/// is not registered (the scenario parser refuses those with their position first).
pub fn build(spec: &ControllerSpec, structure: Structure) -> Option<Box<dyn Controller>> {
    registered(&spec.kind).map(|_| spec.config.build(&spec.name, structure))
}

/// `Any` for every type, so that a `dyn` [`ControllerConfig`] can be looked at as its own type
/// ([`ControllerSpec::config_as`]).
pub trait AsAny: std::any::Any {
    /// `self` as `dyn Any`.
    fn as_any(&self) -> &dyn std::any::Any;
}

impl<T: std::any::Any> AsAny for T {
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// A controller's typed scenario configuration, produced by its `parse` function (its
/// [`CONTROLLERS`] line) from its `[[controller]]` table.
pub trait ControllerConfig: AsAny + Send + Sync + std::fmt::Debug {
    /// The controller, labelled `name`, on a model's PFL structure.
    fn build(&self, name: &str, structure: Structure) -> Box<dyn Controller>;
}
