//! Closed-loop simulation: fixed-step RK4 over any [`crate::model::VehicleModel`], one run per
//! controller of a [`Scenario`] (the timing: [`crate::scenario::Evaluation`]; under zero-order hold the controller runs once per step and the propeller speeds are held over it).

pub(crate) mod actuator;
pub(crate) mod log;
pub(crate) mod monte_carlo;
pub mod rk4;
pub(crate) mod run;
pub(crate) mod setup;
pub(crate) mod step;
pub(crate) mod work_pool;

pub use crate::indices::{Integrals, INTEGRANDS};
pub use actuator::{check_step, shaft_speeds, speed_states, RK4_REAL_LIMIT};
pub use log::{decimation, RowIter, Rows, Saturation, SimLog, MAX_LOG_ROWS};
pub use monte_carlo::{
    merge, metric_names, run_study, run_study_law, sample_factors, sample_plant, sample_seed,
    scenario_fingerprint, study_key, summarize, ControllerSummary, FailedSample, Outcome,
    SampleRecord, Sampler, Shard, Stats, Study, StudyKey, Worst, MAX_SAMPLES,
};
pub use run::{
    run_indices, run_on_plant, run_on_plant_every, run_on_plant_until_failure, Plant, RunIndices,
    Stopped,
};
pub use setup::Setup;
pub use step::StepError;

use crate::model::VehicleModel;
use crate::scenario::{ControllerSpec, Scenario, ScenarioError};
use fathom_control::ControlError;
use fathom_control::InversionError;
use fathom_control::{Controller, Structure};
use serde::{Deserialize, Serialize};

/// Why a simulation could not be run or completed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The scenario does not fit the model (unknown names, allocation not square, …).
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// Unsupported set-up.
    #[error("simulation set-up: {0}")]
    Setup(String),
    /// A state became NaN or infinite.
    #[error("state `{state}` became non-finite ({value}) at t = {t} s")]
    NonFinite {
        /// Time, s.
        t: f64,
        /// The state's name.
        state: String,
        /// Its value (NaN or ±∞).
        value: f64,
    },
    /// A demanded thrust could not be inverted.
    #[error("at t = {t} s, thruster `{thruster}`: {source}")]
    Inversion {
        /// Time, s.
        t: f64,
        /// The thruster's name (the source names it by index).
        thruster: String,
        /// Why the inversion failed.
        source: InversionError,
    },
    /// The control law could not be evaluated.
    #[error("at t = {t} s: {source}")]
    Control {
        /// Time, s.
        t: f64,
        /// Why the law failed.
        source: ControlError,
    },
    /// The attitude left the range of the model's kinematics: with roll or yaw modelled
    /// alongside pitch, the zyx-Euler kinematics T(Θ) divide by cos θ, so the model
    /// describes the vehicle only for |θ| < 90°, and the run stops at the first state with
    /// cos θ ≤ 0.
    #[error(
        "attitude beyond the model's range at t = {} s: pitch {state} = {} rad ({} deg); the \
         zyx-Euler kinematics of a model with roll or yaw are singular at |theta| = 90 deg",
        time(*t),
        crate::fmt::num(*value),
        crate::fmt::fixed(value.to_degrees(), 2)
    )]
    Attitude {
        /// Time, s.
        t: f64,
        /// The pitch state's name.
        state: String,
        /// θ, rad.
        value: f64,
    },
    /// The QP allocation found no thrusts for a demand beyond what the thrusters can give
    /// (the allocator's QP is feasible for every demand through its slack, so its solver
    /// fails only on demands far outside the attainable set).
    #[error("{}", saturated_message(*t, demand, reach, thrusters, solver))]
    Saturated {
        /// Time, s.
        t: f64,
        /// (DOF, demanded force τ_d, N or N·m), every DOF.
        demand: Vec<(String, f64)>,
        /// (DOF, lo, hi): the DOFs whose demand lies outside the bounding box of the
        /// attainable set, with that box (empty when the demand is beyond reach in
        /// combination only).
        reach: Vec<(String, f64, f64)>,
        /// (thruster, least-squares thrust T°, T_min, T_max), N: the thrusters the demand
        /// drives past their limits.
        thrusters: Vec<(String, f64, f64, f64)>,
        /// The solver's failure.
        solver: String,
    },
    /// The allocation failed on a demand the thrusters can give (or could not be decided):
    /// the solver's failure, not the vehicle's.
    #[error("QP allocation failed at t = {} s ({reason}): {message}", time(*t))]
    Allocation {
        /// Time, s.
        t: f64,
        /// Why this is not a saturation (the demand is attainable, or undecided).
        reason: String,
        /// The solver's failure.
        message: String,
    },
}

/// A simulated time for a message: at most 6 decimals (a step's multiple without the
/// rounding of `k · dt`), trailing zeros dropped.
fn time(t: f64) -> String {
    let s = format!("{t:.6}");
    match s.contains('.') {
        true => s.trim_end_matches('0').trim_end_matches('.').to_string(),
        false => s,
    }
}

/// The text of [`SimError::Saturated`].
fn saturated_message(
    t: f64,
    demand: &[(String, f64)],
    reach: &[(String, f64, f64)],
    thrusters: &[(String, f64, f64, f64)],
    solver: &str,
) -> String {
    let f = |v: f64| crate::fmt::fixed(v, 3);
    let demand: Vec<String> = demand
        .iter()
        .map(|(d, v)| format!("{d} {}", f(*v)))
        .collect();
    let mut out = format!(
        "thrusters saturated at t = {} s: the demanded force (N, N·m) [{}] is beyond what the \
         thrusters can give",
        time(t),
        demand.join(", ")
    );
    if !reach.is_empty() {
        let r: Vec<String> = reach
            .iter()
            .map(|(d, lo, hi)| format!("{d} can reach at most {} … {}", f(*lo), f(*hi)))
            .collect();
        out += &format!(" ({})", r.join("; "));
    }
    if !thrusters.is_empty() {
        let k: Vec<String> = thrusters
            .iter()
            .map(|(n, t, lo, hi)| format!("`{n}` {} N (limits {} … {})", f(*t), f(*lo), f(*hi)))
            .collect();
        out += &format!(
            "; thrusters at their limits (least-squares thrust beyond them): {}",
            k.join(", ")
        );
    }
    out + &format!("; the QP solver stopped: {solver}")
}

/// What made a run fail, one word per category: the failure categories of a Monte Carlo
/// study ([`SimError::kind`]). Serialized as the lower-case word.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// The run could not be set up (before t = 0): the scenario does not fit the model, a
    /// perturbed plant cannot be built, the allocator cannot be constructed.
    Setup,
    /// The attitude left the model's range (pitch through ±90° with roll or yaw modelled:
    /// [`SimError::Attitude`]).
    Attitude,
    /// A state or an index became non-finite: the run diverged.
    Diverged,
    /// The demand exceeded what the thrusters can give: the QP allocation had no solution
    /// for it ([`SimError::Saturated`]).
    Saturated,
    /// A demanded thrust could not be inverted to a propeller speed.
    Inversion,
    /// The control law could not be evaluated (e.g. a singular inertia matrix at the state).
    Control,
    /// The allocation solver failed on a demand within reach (or undecided).
    Allocation,
}

impl FailureKind {
    /// Every category, in the order reports list them.
    pub const ALL: [FailureKind; 7] = [
        FailureKind::Setup,
        FailureKind::Attitude,
        FailureKind::Diverged,
        FailureKind::Saturated,
        FailureKind::Inversion,
        FailureKind::Control,
        FailureKind::Allocation,
    ];

    /// The category's word, as in the JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            FailureKind::Setup => "setup",
            FailureKind::Attitude => "attitude",
            FailureKind::Diverged => "diverged",
            FailureKind::Saturated => "saturated",
            FailureKind::Inversion => "inversion",
            FailureKind::Control => "control",
            FailureKind::Allocation => "allocation",
        }
    }
}

impl std::fmt::Display for FailureKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl SimError {
    /// The failure's category.
    pub fn kind(&self) -> FailureKind {
        match self {
            SimError::Scenario(_) | SimError::Setup(_) => FailureKind::Setup,
            SimError::NonFinite { .. } => FailureKind::Diverged,
            SimError::Inversion { .. } => FailureKind::Inversion,
            SimError::Control { .. } => FailureKind::Control,
            SimError::Attitude { .. } => FailureKind::Attitude,
            SimError::Saturated { .. } => FailureKind::Saturated,
            SimError::Allocation { .. } => FailureKind::Allocation,
        }
    }

    /// The simulated time of the failure, s (`None` for a set-up failure: before the run).
    pub fn time(&self) -> Option<f64> {
        match self {
            SimError::Scenario(_) | SimError::Setup(_) => None,
            SimError::NonFinite { t, .. }
            | SimError::Inversion { t, .. }
            | SimError::Control { t, .. }
            | SimError::Attitude { t, .. }
            | SimError::Saturated { t, .. }
            | SimError::Allocation { t, .. } => Some(*t),
        }
    }
}

/// Simulate `scenario` on `model` with one of its controllers.
pub fn simulate(
    model: &dyn VehicleModel,
    scenario: &Scenario,
    controller: &ControllerSpec,
) -> Result<SimLog, SimError> {
    let setup = Setup::new(model, scenario)?;
    let ctrl = build_controller(controller, &setup)?;
    run::run(model, &setup, ctrl.as_ref(), scenario.evaluation)
}

/// Simulate `scenario` on `model` with a law of your own: `make_law` builds it on the
/// scenario's PFL structure on `model` (controlled and free DOFs, coupling K; see
/// [`fathom_control::ControlLaw`]). The same step loop, log and errors as [`simulate`]; the
/// scenario's `[[controller]]` tables are not used.
pub fn simulate_law(
    model: &dyn VehicleModel,
    scenario: &Scenario,
    make_law: impl FnOnce(Structure) -> Box<dyn Controller>,
) -> Result<SimLog, SimError> {
    let setup = Setup::new(model, scenario)?;
    let ctrl = make_law(setup.structure.clone());
    check_law(ctrl.as_ref(), &setup)?;
    run::run(model, &setup, ctrl.as_ref(), scenario.evaluation)
}

/// Does `law` fit `setup`: built on its structure (DOFs, controlled and free DOFs, coupling),
/// with at most 2·[`fathom_control::MAX_DOF`] continuous states and finite memory sizes?
pub fn check_law(law: &dyn Controller, setup: &Setup) -> Result<(), SimError> {
    let (st, want) = (law.structure(), &setup.structure);
    if st.nd != want.nd
        || st.controlled != want.controlled
        || st.free != want.free
        || st.coupling.len() != want.coupling.len()
    {
        return Err(SimError::Setup(format!(
            "controller `{}` is built on another structure than the scenario's ({} DOFs,              controlled {:?}; the scenario: {} DOFs, controlled {:?}): build it on the              structure it is given",
            law.name(),
            st.nd,
            st.controlled,
            want.nd,
            want.controlled
        )));
    }
    let max = 2 * fathom_control::MAX_DOF;
    if law.n_states() > max {
        return Err(SimError::Setup(format!(
            "controller `{}` has {} states: at most {max}",
            law.name(),
            law.n_states()
        )));
    }
    if law.n_memory() > max {
        return Err(SimError::Setup(format!(
            "controller `{}` has {} memory entries: at most {max}",
            law.name(),
            law.n_memory()
        )));
    }
    Ok(())
}

/// Simulate `scenario` on `model` with every controller: the runs are independent, so they
/// run in parallel (rayon, one per core), and the logs come back in scenario order. Each
/// run is the same arithmetic as on its own ([`simulate`]), so the logs are equal bit for
/// bit to a sequential run's; on failure the error is that of the first failing controller
/// in scenario order.
pub fn simulate_all(
    model: &dyn VehicleModel,
    scenario: &Scenario,
) -> Result<Vec<SimLog>, SimError> {
    use rayon::prelude::*;
    let setup = Setup::new(model, scenario)?;
    let runs: Vec<Result<SimLog, SimError>> = scenario
        .controllers
        .par_iter()
        .map(|c| {
            let ctrl = build_controller(c, &setup)?;
            run::run(model, &setup, ctrl.as_ref(), scenario.evaluation)
        })
        .collect();
    runs.into_iter().collect()
}

/// The indices of `scenario` on `model` with one of its controllers, integrated in the step
/// loop without keeping a log ([`run_indices`]; the power of each thruster from `energy`).
pub fn simulate_indices(
    model: &dyn VehicleModel,
    scenario: &Scenario,
    controller: &ControllerSpec,
    energy: &crate::indices::EnergySource,
) -> Result<RunIndices, SimError> {
    let setup = Setup::new(model, scenario)?;
    let ctrl = build_controller(controller, &setup)?;
    let plant = Plant {
        model,
        setup: &setup,
    };
    run_indices(
        model,
        &setup,
        plant,
        ctrl.as_ref(),
        scenario.evaluation,
        energy,
    )
}

/// The registered controller `spec` names, on the scenario's structure.
pub fn build_controller(
    spec: &ControllerSpec,
    setup: &Setup,
) -> Result<Box<dyn fathom_control::Controller>, SimError> {
    crate::scenario::controllers::build(spec, setup.structure.clone()).ok_or_else(|| {
        SimError::Setup(format!(
            "controller `{}`: type `{}` is not registered",
            spec.name, spec.kind
        ))
    })
}
