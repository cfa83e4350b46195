//! The design loop: where a law's designed poles are judged.
//!
//! A law's designed poles are properties of the law on its design model (the controller's
//! model with ideal actuators, and no disturbance: no design model has one). The real loop
//! differs from that loop in two ways the design leaves out on purpose:
//!
//! - **motor lag**: a thruster with `motor_time_constant` T_m adds the actuator mode −1/T_m
//!   and moves the designed poles by an amount that grows with T_m times the loop's bandwidth
//!   (docs/guide/thrust-models.md, "Motor dynamics");
//! - **a constant disturbance**: it moves the trim, and a body-frame force at a non-zero
//!   attitude enters the earth-frame dynamics as J(η)d₀, whose derivative in η moves the poles.
//!
//! So the check runs two loops (docs/guide/verdicts.md): the **real loop** (the scenario's
//! plant and operating point), judged on stability and margins, its shift from every designed
//! pole reported per mode and judged only against `--max-shift`; and the **design loop** (the
//! same controller, allocation and references on the plant with every motor lag taken to 0,
//! without the disturbance), judged on reproducing the design. A real loop without lag that
//! reproduces the design (no disturbance, or one that does not move the poles: an
//! earth-fixed push at zero attitude) is its own design loop, and is analysed once.

use super::analysis::{analyse, Analysis, Criteria};
use super::closed_loop::ClosedLoop;
use super::criterion::Criterion;
use super::operating::OperatingPoint;
use super::qp::design_tolerance;
use super::StabilityError;
use crate::model::{PlantExt, VehicleModel};
use crate::scenario::{ControllerSpec, Scenario};
use fathom_control::{Controller, Structure};
use model_spec::Model;

/// The spec with every thruster's motor lag taken to 0 (`None` when it has none).
pub fn without_motor_lag(spec: &Model) -> Option<Model> {
    if spec
        .thrusters
        .iter()
        .all(|t| t.motor_time_constant.is_none())
    {
        return None;
    }
    let mut ideal = spec.clone();
    for t in &mut ideal.thrusters {
        t.motor_time_constant = None;
    }
    Some(ideal)
}

/// The model of the design loop's plant and law for `spec` (`None` without motor lag: the
/// nominal model serves): compiled when that spec is compiled in and `compiled`, else the
/// JIT, else the interpreter.
pub fn ideal_actuator_model(
    spec: &Model,
    compiled: bool,
) -> Result<Option<Box<dyn VehicleModel>>, StabilityError> {
    let Some(ideal) = without_motor_lag(spec) else {
        return Ok(None);
    };
    let backend = (!compiled).then_some(crate::Backend::Interpreter);
    crate::backend::model_on(&ideal, backend)
        .map(Some)
        .map_err(|e| StabilityError::Input(format!("the ideal-actuator model: {e}")))
}

/// What the design loop changes from the real loop, in words (empty: they are one loop).
pub fn idealized(cl: &ClosedLoop<'_>) -> Vec<String> {
    let s = &cl.setup;
    let mut out = Vec::new();
    let lagged: Vec<&str> = (0..cl.plant.n_thrusters())
        .filter(|&k| cl.plant.motor_time_constant(k).is_some())
        .map(|k| cl.plant.thruster_name(k))
        .collect();
    if lagged.len() > 1 && lagged.len() == cl.plant.n_thrusters() {
        out.push(format!(
            "motor lag of all {} thrusters taken to 0",
            lagged.len()
        ));
    } else if !lagged.is_empty() {
        out.push(format!(
            "motor lag of {} taken to 0",
            lagged
                .iter()
                .map(|t| format!("`{t}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let pushed: Vec<String> = (0..s.nd)
        .filter(|&i| cl.op.d0[i] != 0.0)
        .map(|i| format!("d_{}", s.dof_names[i]))
        .collect();
    if !pushed.is_empty() {
        out.push(format!("disturbance {} removed", pushed.join(", ")));
    }
    out
}

/// The design loop's analysis.
#[derive(Clone, Debug)]
pub struct DesignLoopCheck {
    /// What it changes from the real loop ([`idealized`]).
    pub idealized: Vec<String>,
    /// Its design-match tolerance (the criteria's, widened by a QP loop's slack bias).
    pub tolerance: f64,
    /// Its analysis; only its [`Criterion::Design`] failures are judged.
    pub analysis: Analysis,
}

/// One controller's real loop and, where it differs, its design loop.
pub struct Loops<'a> {
    /// The real loop.
    pub real: ClosedLoop<'a>,
    /// Its analysis: stability and margins; the design match as well when `design` is
    /// `None`, else its shifts judged only against `Criteria::max_shift`.
    pub analysis: Analysis,
    /// The real loop's design-match tolerance (`None` judged nothing).
    pub tolerance: f64,
    /// The design loop, when it differs from the real loop and the design is judged.
    pub design: Option<DesignLoopCheck>,
}

/// How a loop is built on (plant, law model) at an operating point: the scenario's
/// controller ([`ClosedLoop::new`]) or a law of your own ([`ClosedLoop::for_law`]).
type Build<'b, 'a> = &'b dyn Fn(
    &'a dyn VehicleModel,
    &'a dyn VehicleModel,
    &Scenario,
    OperatingPoint,
) -> Result<ClosedLoop<'a>, StabilityError>;

/// Build and analyse the loops of controller `c`: the real loop on `plant` at `op`; when
/// `judge_design` and the plant has motor lag, or the disturbance moves the real loop's
/// poles off the design, the design loop on `ideal` (the ideal-actuator model, `None` when
/// the plant has no lag) at `op` without its disturbance.
#[allow(clippy::too_many_arguments)]
pub fn analyse_loops<'a>(
    plant: &'a dyn VehicleModel,
    law_model: &'a dyn VehicleModel,
    ideal: Option<&'a dyn VehicleModel>,
    scenario: &Scenario,
    c: &ControllerSpec,
    op: &OperatingPoint,
    criteria: &Criteria,
    judge_design: bool,
) -> Result<Loops<'a>, StabilityError> {
    let build = |p, m, sc: &Scenario, o| ClosedLoop::new(p, m, sc, c, o);
    analyse_loops_with(
        plant,
        law_model,
        ideal,
        scenario,
        op,
        criteria,
        judge_design,
        &build,
    )
}

/// [`analyse_loops`] for a law of your own (as [`ClosedLoop::for_law`]: `make_law` builds it
/// on the scenario's PFL structure), the design judged on the design loop when the plant has
/// motor lag or the disturbance moves the poles. `ideal`: [`ideal_actuator_model`] of the
/// spec.
pub fn analyse_law_loops<'a>(
    plant: &'a dyn VehicleModel,
    law_model: &'a dyn VehicleModel,
    ideal: Option<&'a dyn VehicleModel>,
    scenario: &Scenario,
    op: &OperatingPoint,
    criteria: &Criteria,
    make_law: &dyn Fn(Structure) -> Box<dyn Controller>,
) -> Result<Loops<'a>, StabilityError> {
    let build = |p, m, sc: &Scenario, o| ClosedLoop::for_law(p, m, sc, o, make_law);
    analyse_loops_with(
        plant, law_model, ideal, scenario, op, criteria, true, &build,
    )
}

#[allow(clippy::too_many_arguments)]
fn analyse_loops_with<'a>(
    plant: &'a dyn VehicleModel,
    law_model: &'a dyn VehicleModel,
    ideal: Option<&'a dyn VehicleModel>,
    scenario: &Scenario,
    op: &OperatingPoint,
    criteria: &Criteria,
    judge_design: bool,
    build: Build<'_, 'a>,
) -> Result<Loops<'a>, StabilityError> {
    let real = build(plant, law_model, scenario, op.clone())?;
    let changes = idealized(&real);
    let lagged = (0..plant.n_thrusters()).any(|k| plant.motor_time_constant(k).is_some());
    let own = Criteria {
        tol: design_tolerance(&real, criteria.tol),
        judge_design: judge_design.then_some(Criterion::Design),
        ..*criteria
    };
    let shift = Criteria {
        tol: criteria.max_shift.unwrap_or(criteria.tol),
        judge_design: criteria.max_shift.map(|_| Criterion::Shift),
        ..*criteria
    };
    // With motor lag the real loop cannot reproduce the design (it has more modes); with a
    // disturbance alone it may: then it is its own design loop.
    let (separate, real_criteria, analysis) = if !judge_design || changes.is_empty() {
        (false, own, analyse(&real, &own)?)
    } else if lagged {
        (true, shift, analyse(&real, &shift)?)
    } else {
        let a = analyse(&real, &own)?;
        if a.matches_design {
            (false, own, a)
        } else {
            (true, shift, analyse(&real, &shift)?)
        }
    };
    let design = if separate {
        let ideal_model = ideal.unwrap_or(law_model);
        let mut ideal_op = op.clone();
        ideal_op.d0.iter_mut().for_each(|d| *d = 0.0);
        // The lagged speeds' initial values are not states of the ideal-actuator model.
        let states = ideal_model.state_names();
        let mut ideal_scenario = scenario.clone();
        ideal_scenario
            .initial
            .retain(|i| states.contains(&i.value.0));
        let dcl = build(ideal_model, ideal_model, &ideal_scenario, ideal_op)
            .map_err(|e| design_loop_error(e, &changes))?;
        let tolerance = design_tolerance(&dcl, criteria.tol);
        let dcrit = Criteria {
            tol: tolerance,
            margin: 0.0,
            margin_uncontrolled: 0.0,
            discrete: false,
            judge_design: Some(Criterion::Design),
            max_shift: None,
        };
        let mut a = analyse(&dcl, &dcrit).map_err(|e| design_loop_error(e, &changes))?;
        a.failures.retain(|f| f.criterion == Criterion::Design);
        a.pass = a.failures.is_empty();
        Some(DesignLoopCheck {
            idealized: changes,
            tolerance,
            analysis: a,
        })
    } else {
        None
    };
    Ok(Loops {
        real,
        analysis,
        tolerance: real_criteria.tol,
        design,
    })
}

/// `design loop (<what it changes>)`: how reports name the design loop.
fn label(changes: &[String]) -> String {
    format!("design loop ({})", changes.join("; "))
}

impl DesignLoopCheck {
    /// `design loop (<what it changes>)`: how reports name this loop before its failures.
    pub fn label(&self) -> String {
        label(&self.idealized)
    }
}

/// An error of the design loop, saying it is the design loop's.
fn design_loop_error(e: StabilityError, changes: &[String]) -> StabilityError {
    let what = format!("{}: ", label(changes));
    match e {
        StabilityError::Input(m) => StabilityError::Input(format!("{what}{m}")),
        StabilityError::Trim(m) => StabilityError::Trim(format!("{what}{m}")),
        StabilityError::Evaluation(m) => StabilityError::Evaluation(format!("{what}{m}")),
        StabilityError::Eigen(m) => StabilityError::Eigen(format!("{what}{m}")),
        StabilityError::Step(s) => StabilityError::Evaluation(format!("{what}{s}")),
    }
}

impl Loops<'_> {
    /// Whether the design is reproduced: by the design loop when there is one, else by the
    /// real loop.
    pub fn reproduces_design(&self) -> bool {
        self.design
            .as_ref()
            .map_or(self.analysis.matches_design, |d| d.analysis.matches_design)
    }
}
