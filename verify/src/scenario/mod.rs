//! Simulation scenarios as data (TOML): duration, step, integrator, initial state,
//! references, disturbances, controllers, fixed-speed thrusters and allocation.
//!
//! # Format
//!
//! ```toml
//! name = "paper"                 # optional label
//! duration = 120.0               # s, > 0
//! step = 0.01                    # s, > 0 (and <= duration; duration/step <= MAX_STEPS)
//! integrator = "rk4"             # only "rk4" (default)
//! controller_evaluation = "zoh"  # "zoh" (default): controller evaluated once per step and
//!                                # held; "per_stage": re-evaluated at every RK4 stage
//! controlled = ["heave", "pitch"]      # DOF names (spec names) the controllers command
//! uncontrolled = "constrained"   # how the other DOFs enter the control law:
//!                                # "constrained" (default, exact partial feedback
//!                                # linearization) | "zero_acceleration" (a_F = 0)
//!
//! [initial]                      # optional; by state name, SI (rad for angles); default 0
//! z = 0.0
//!
//! [[reference.z]]                # per position state; segments sorted by `from` (s)
//! from = 0.0
//! value = 5.0                    # constant (a step at `from`) ...
//! [[reference.z]]
//! from = 40.0
//! value = 2.0
//! rate = 0.0                     # ... or a ramp value + rate·(t − from)
//! # [[reference.x]]
//! # from = 0.0
//! # table = [[0.0, 0.0], [10.0, 5.0]]   # ... or tabulated (t, value), linear interpolation
//!
//! [disturbance.heave]            # body-frame generalized force per DOF, N or N·m (Eq. 29):
//! constant = 5.0                 # d = constant + amplitude·cos(omega·t + phase)
//! amplitude = 10.0
//! omega = 0.2                    # rad/s
//! phase = 0.0                    # rad
//!
//! [thrusters]
//! fixed_speed = { p = 12.5 }     # rev/s, thrusters run at constant speed
//! allocation = "inverse"         # "inverse" (B[controlled, free] inverted) | "pseudo_inverse" | "qp"
//! priority = { pitch = 100.0 }   # "qp" only: relative slack weights per DOF (default 1);
//!                                # the DOF with the higher priority gives way last
//! weights = { vf = 2.0 }         # "pseudo_inverse" only: thrust weights w_k > 0 (default 1)
//!
//! [[controller]]                 # read by the controller its `type` names (its own keys,
//!                                # see `verify::scenario::controllers`)
//! name = "fl"                    # unique label (defaults to the type)
//! type = "fl"                    # "fl" (Eq. 15–16) | "alpha_ude" (Eq. 18–24)
//! gains.heave = { k_p = 1.0, k_d = 2.5 }   # Eq. 30, one per controlled DOF; any sign
//! gains.pitch = { k_p = 1.0, k_d = 2.0 }
//!
//! [[controller]]
//! type = "alpha_ude"
//! acceleration = "exact"         # η̈ realisation: "exact" (default) | "previous_step" |
//! # tau_f = 0.05                 # "filtered" (dirty derivative, time constant tau_f > 0)
//! gains.heave = { k_p = 1.0, k_d = 2.5 }
//! gains.pitch = { k_p = 1.0, k_d = 2.0 }
//! filter.heave = { tau_d = 2.5, alpha = 0.9 }   # Eq. 31, tau_d > 0, alpha != 0
//! filter.pitch = { tau_d = 2.5, alpha = 0.85 }
//! anti_windup = false            # true | "achieved_force": estimator driven by the achieved
//!                                # force B·T; "conditional": its integral held while
//!                                # saturated (exact accelerometer only)
//! ```
//!
//! Reference values are SI (m, rad). A controlled DOF without a reference tracks 0.
//! Derivatives of the reference are analytic (see [`Reference`]): steps' impulses
//! are ignored.
//!
//! Invalid scenarios are refused with a [`ScenarioError`] naming file, line, column, field
//! and reason: syntax errors, unknown keys, missing fields, wrong types, NaN/infinite
//! numbers, non-positive step/duration/tau_d/tau_f, unknown DOF, state or thruster names,
//! unsorted segments. Gains of either sign are accepted (stability is checked elsewhere).
//! Names that are valid in general but not modelled by a particular vehicle are refused by
//! [`Scenario::check_model`], still with their position.

pub(crate) mod error;
mod parse;
mod raw;
mod schema;
pub(crate) mod signal;
mod table;

pub use raw::{schema_of, ControllerSchemaFn, PerDof, Positive};
pub use schema::{scenario_schema, scenario_schema_json};

pub use error::{Pos, ScenarioError};
pub use parse::{load, parse_str};
pub use signal::{Disturbance, Reference, Segment};
pub use table::ControllerTable;

pub mod controllers;

pub use controllers::{ControllerConfig, CONTROLLERS};
use model_spec::Dof;
use std::path::PathBuf;
use std::sync::Arc;

/// A value with the position and field path it was read from.
#[derive(Clone, Debug, PartialEq)]
pub struct Located<T> {
    /// The value read.
    pub value: T,
    /// Where it was read (1-based line and column).
    pub pos: Pos,
    /// Its dotted field path, e.g. `disturbance.heave.amplitude`.
    pub field: String,
}

/// Integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical 4th-order Runge–Kutta, fixed step.
    #[default]
    Rk4,
}

/// When the controller is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Evaluation {
    /// Once per step at its start, held over the step (zero-order hold, a sampled controller).
    #[default]
    Zoh,
    /// At every RK4 stage (a continuous-time controller).
    PerStage,
}

pub use fathom_control::Uncontrolled;

/// Allocation of the controlled generalized forces to the free thrusters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Allocation {
    /// Eq. 8 inverted: B restricted to controlled rows × free thrusters (square, invertible).
    #[default]
    Inverse,
    /// The QP allocator (`verify::allocation`).
    Qp,
    /// The weighted pseudo-inverse on the controlled rows, P = W⁻¹ B_Cᵀ (B_C W⁻¹ B_Cᵀ)⁻¹
    /// (B_C = B[controlled, free]; the least Σ w_k T_k² that produces τ_C), each thrust then
    /// clipped at its limit: the field's allocator.
    PseudoInverse,
}

/// Longest accepted controller name.
pub const MAX_CONTROLLER_NAME: usize = 64;

/// Is `s` a valid controller name: `[A-Za-z_][A-Za-z0-9_]*`, at most
/// [`MAX_CONTROLLER_NAME`] characters?
pub fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(f) if f.is_ascii_alphabetic() || f == '_')
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
        && s.len() <= MAX_CONTROLLER_NAME
}

/// One controller of a scenario: its label and type, and the configuration its own
/// `parse` function (its line in [`controllers::CONTROLLERS`]) read from the
/// `[[controller]]` table. The controller is built from it once the scenario is bound to a
/// model (the PFL structure depends on the model): [`controllers::build`].
#[derive(Clone, Debug)]
pub struct ControllerSpec {
    /// Unique label, an identifier (`[A-Za-z_][A-Za-z0-9_]*`, at most
    /// [`MAX_CONTROLLER_NAME`] characters: it names output files).
    pub name: String,
    /// Display name in figures and legends (`label = "α-UDE (anti-windup)"`), if the scenario
    /// gives one ([`ControllerSpec::display_name`]).
    pub label: Option<String>,
    /// The `type`: a name registered in [`controllers::CONTROLLERS`].
    pub kind: String,
    /// The controller's own typed configuration (e.g. [`fathom_control::FlConfig`]).
    pub config: Arc<dyn ControllerConfig>,
    /// Where the controller table starts.
    pub pos: Pos,
}

impl ControllerSpec {
    /// The name figures and legends show: the scenario's `label`, else the paper's spelling
    /// of the known names ([`controllers::display_name`]: `fl` → FL, `alpha_ude` → α-UDE),
    /// else the name.
    pub fn display_name(&self) -> String {
        self.label
            .clone()
            .unwrap_or_else(|| controllers::display_name(&self.name))
    }

    /// The configuration as the controller's own type, if it is one.
    pub fn config_as<T: ControllerConfig>(&self) -> Option<&T> {
        self.config.as_any().downcast_ref::<T>()
    }
}

/// The largest number of integration steps a scenario may ask for (duration / step). The
/// simulation log keeps one row per step (state, references, thrusts, speeds, torques, forces
/// and estimates: ≈ 0.6 kB for the 3-DOF testbed, ≈ 2 kB for a 6-DOF vehicle with 32
/// thrusters), so 10⁶ steps bound the log to about 2 GB; a longer mission is a larger step.
pub const MAX_STEPS: usize = 1_000_000;

/// The largest |x|, |y|, |z| of an initial position, m: 10⁷ m (10 000 km, beyond the Earth's
/// radius), past which a local flat-Earth NED frame describes no vehicle; a larger value is a
/// mistake (1e308 overflowed the figures' axes).
pub const MAX_POSITION: f64 = 1e7;

/// A parsed, validated scenario (model-independent checks done; see
/// [`Scenario::check_model`] for the model-dependent ones).
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The file it was read from (for text given to [`parse_str`], the path given with it).
    pub file: PathBuf,
    /// The scenario's `name`.
    pub name: String,
    /// s.
    pub duration: f64,
    /// s.
    pub step: f64,
    /// The time (s) whose references, disturbance and fixed speeds define the operating
    /// point `fathom stability` linearizes at, when the scenario gives one (`trim_at`).
    pub trim_at: Option<f64>,
    /// The integrator (`rk4`).
    pub integrator: Integrator,
    /// When the controller is evaluated (zero-order hold per step, or per RK4 stage).
    pub evaluation: Evaluation,
    /// Initial state values by state name (others 0).
    pub initial: Vec<Located<(String, f64)>>,
    /// References by position state name.
    pub references: Vec<Located<(String, Reference)>>,
    /// Disturbances by DOF.
    pub disturbances: Vec<Located<(Dof, Disturbance)>>,
    /// Controlled DOFs, in the order given.
    pub controlled: Vec<Located<Dof>>,
    /// What the uncontrolled DOFs do in the partial feedback linearization.
    pub uncontrolled: Uncontrolled,
    /// Fixed-speed thrusters by name, rev/s.
    pub fixed_speed: Vec<Located<(String, f64)>>,
    /// QP allocation: relative priority of each DOF's demand (slack weight Q_i ∝ priority;
    /// DOFs not listed 1). A DOF with a higher priority gives way last when the demand is not
    /// attainable.
    pub priority: Vec<Located<(Dof, f64)>>,
    /// Pseudo-inverse allocation: each free thruster's weight w_k (thrusters not listed 1).
    pub weights: Vec<Located<(String, f64)>>,
    /// The allocation method (`inverse`, `pseudo_inverse` or `qp`).
    pub allocation: Located<Allocation>,
    /// The `[[controller]]` tables, in file order.
    pub controllers: Vec<ControllerSpec>,
}

impl Scenario {
    fn error(&self, pos: Pos, field: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.clone(),
            line: pos.line,
            column: pos.column,
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// Check the names against a model's DOFs, states and thrusters.
    pub fn check_model(
        &self,
        dofs: &[Dof],
        state_names: &[String],
        thruster_names: &[String],
    ) -> Result<(), ScenarioError> {
        let modelled: Vec<&str> = dofs.iter().map(|d| d.name()).collect();
        for c in &self.controlled {
            if !dofs.contains(&c.value) {
                return Err(self.error(
                    c.pos,
                    &c.field,
                    format!(
                        "DOF `{}` is not modelled by this vehicle (modelled: {})",
                        c.value.name(),
                        modelled.join(", ")
                    ),
                ));
            }
        }
        for d in &self.disturbances {
            if !dofs.contains(&d.value.0) {
                return Err(self.error(
                    d.pos,
                    &d.field,
                    format!(
                        "DOF `{}` is not modelled by this vehicle (modelled: {})",
                        d.value.0.name(),
                        modelled.join(", ")
                    ),
                ));
            }
        }
        let positions = &state_names[..dofs.len()];
        for r in &self.references {
            if !positions.contains(&r.value.0) {
                return Err(self.error(
                    r.pos,
                    &r.field,
                    format!(
                        "`{}` is not a position state of this vehicle (positions: {})",
                        r.value.0,
                        positions.join(", ")
                    ),
                ));
            }
        }
        for i in &self.initial {
            if !state_names.contains(&i.value.0) {
                return Err(self.error(
                    i.pos,
                    &i.field,
                    format!(
                        "`{}` is not a state of this vehicle (states: {})",
                        i.value.0,
                        state_names.join(", ")
                    ),
                ));
            }
        }
        for f in &self.fixed_speed {
            if !thruster_names.contains(&f.value.0) {
                return Err(self.error(
                    f.pos,
                    &f.field,
                    format!(
                        "no thruster `{}` (thrusters: {})",
                        f.value.0,
                        thruster_names.join(", ")
                    ),
                ));
            }
        }
        for w in &self.weights {
            if !thruster_names.contains(&w.value.0) {
                return Err(self.error(
                    w.pos,
                    &w.field,
                    format!(
                        "no thruster `{}` (thrusters: {})",
                        w.value.0,
                        thruster_names.join(", ")
                    ),
                ));
            }
            if self.fixed_speed_of(&w.value.0).is_some() {
                return Err(self.error(
                    w.pos,
                    &w.field,
                    format!(
                        "thruster `{}` runs at a fixed speed: only free thrusters are weighted",
                        w.value.0
                    ),
                ));
            }
        }
        let n_free = thruster_names.len() - self.fixed_speed.len();
        if self.allocation.value == Allocation::PseudoInverse && n_free < self.controlled.len() {
            return Err(self.error(
                self.allocation.pos,
                &self.allocation.field,
                format!(
                    "pseudo-inverse allocation needs at least as many free thrusters as controlled DOFs: {} free, {} controlled",
                    n_free,
                    self.controlled.len()
                ),
            ));
        }
        if self.allocation.value == Allocation::Inverse && n_free != self.controlled.len() {
            return Err(self.error(
                self.allocation.pos,
                &self.allocation.field,
                format!(
                    "inverse allocation needs as many free thrusters as controlled DOFs: {} free, {} controlled",
                    n_free,
                    self.controlled.len()
                ),
            ));
        }
        Ok(())
    }

    /// Initial state x(0) for the given state names (unlisted states 0).
    pub fn initial_state(&self, state_names: &[String]) -> Vec<f64> {
        state_names
            .iter()
            .map(|s| {
                self.initial
                    .iter()
                    .find(|i| i.value.0 == *s)
                    .map_or(0.0, |i| i.value.1)
            })
            .collect()
    }

    /// The reference of position state `name`, if any.
    pub fn reference(&self, name: &str) -> Option<&Reference> {
        self.references
            .iter()
            .find(|r| r.value.0 == name)
            .map(|r| &r.value.1)
    }

    /// The disturbance on `dof`, if any.
    pub fn disturbance(&self, dof: Dof) -> Option<&Disturbance> {
        self.disturbances
            .iter()
            .find(|d| d.value.0 == dof)
            .map(|d| &d.value.1)
    }

    /// The fixed speed of thruster `name`, if it is fixed.
    pub fn fixed_speed_of(&self, name: &str) -> Option<f64> {
        self.fixed_speed
            .iter()
            .find(|f| f.value.0 == name)
            .map(|f| f.value.1)
    }
}
