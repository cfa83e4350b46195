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
    scenario_fingerprint, study_key, summarize, ControllerSummary, Outcome, SampleRecord, Sampler,
    Shard, Stats, Study, StudyKey, Worst, MAX_SAMPLES,
};
pub use run::{run_indices, run_on_plant, run_on_plant_every, Plant, RunIndices};
pub use setup::Setup;
pub use step::StepError;

use crate::model::VehicleModel;
use crate::scenario::{ControllerSpec, Scenario, ScenarioError};
use fathom_control::ControlError;
use fathom_control::InversionError;
use fathom_control::{Controller, Structure};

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
