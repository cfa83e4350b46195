//! The stability check of a scenario's controllers, as `fathom stability` runs it: the
//! analysis of each controller at one operating point (its eigenvalues, the QP's active set
//! at the trim, the saturation margins and the `--require-margin` gate), or a study of many
//! cases (an operating-point sweep or a Monte Carlo over plant parameters), each with its
//! verdict.
//!
//! Nothing here formats a report: [`PointCheck`] and [`StudyCheck`] are typed results a
//! caller renders.

use super::analysis::{Analysis, Criteria};
use super::closed_loop::ClosedLoop;
use super::design_loop::{analyse_loops, ideal_actuator_model, DesignLoopCheck, Loops};
use super::margin::{saturation_margins, SaturationMargin};
use super::operating::OperatingPoint;
use super::sweep::{grid, run_cases, sample_case, worst, Case, CaseResult, SweepVar, Worst};
use super::StabilityError;
use crate::allocation::Bound;
use crate::fmt;
use crate::model::VehicleModel;
use crate::scenario::{ControllerSpec, Scenario};
use crate::sim::monte_carlo::Sampler;
use crate::uncertainty::perturbed_plant;
use crate::verdict::Verdict;
use model_spec::Model;

/// The closed loops a check analyses: the vehicle, the scenario, its selected controllers,
/// the operating point and the criteria of the verdict.
pub struct CheckInput<'a> {
    /// The vehicle spec (the source of a Monte Carlo sample's perturbed plant).
    pub spec: &'a Model,
    /// The nominal vehicle model (the controllers' model, and the plant unless perturbed).
    pub model: &'a dyn VehicleModel,
    /// Whether perturbed plants are compiled (false: the interpreter).
    pub compiled: bool,
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The controllers analysed (in report order).
    pub controllers: &'a [ControllerSpec],
    /// The operating-point overrides of every case (see [`OperatingPoint::apply`]).
    pub at: &'a [(String, f64)],
    /// The operating point of the single-point analysis (the scenario at t = 0 with `at`).
    pub operating_point: &'a OperatingPoint,
    /// Margins (1/s) and tolerance of the verdict.
    pub criteria: Criteria,
    /// The Monte Carlo sampler (seed, uncertainty, perturbed parameters).
    pub sampler: &'a Sampler,
}

/// The QP's active set at a controller's trim.
#[derive(Clone, Debug, PartialEq)]
pub struct ActiveSetAtTrim {
    /// Each thruster (spec order) and its bound: free, at T_min or T_max; `None` for a
    /// fixed-speed thruster.
    pub thrusters: Vec<(String, Option<Bound>)>,
    /// Whether the slack is used beyond the bias.
    pub slack_used: bool,
    /// The slack s = r − B_free T per DOF, N or N·m.
    pub slack: Vec<(String, f64)>,
    /// The slack bias ε = ‖E‖₂ on the controlled rows, N or N·m.
    pub bias: f64,
    /// max |T_map − T_clarabel| over the free thrusters, N.
    pub clarabel_difference: f64,
    /// Trims solved until the active set reproduced itself.
    pub rounds: usize,
}

impl ActiveSetAtTrim {
    /// The active set of a QP closed loop at its trim (`None` without QP allocation).
    pub fn of(cl: &ClosedLoop<'_>) -> Option<Self> {
        let s = &cl.setup;
        let q = cl.qp_trim()?;
        let bounds = q.bounds(s.nt);
        Some(ActiveSetAtTrim {
            thrusters: s.thruster_names.iter().cloned().zip(bounds).collect(),
            slack_used: q.identified.slack_used,
            slack: s
                .dof_names
                .iter()
                .cloned()
                .zip(q.identified.slack.iter().copied())
                .collect(),
            bias: q.bias,
            clarabel_difference: q.identified.clarabel_difference,
            rounds: q.rounds,
        })
    }

    /// max |s| over the DOFs, N or N·m.
    pub fn max_slack(&self) -> f64 {
        self.slack.iter().fold(0.0f64, |m, (_, v)| m.max(v.abs()))
    }
}

/// One controller's check at the operating point.
#[derive(Clone, Debug)]
pub struct ControllerCheck {
    /// The real loop: the trim, the eigenvalues, stability and margins, and each mode's
    /// distance from its designed pole (the design match itself when there is no separate
    /// design loop, else the shift).
    pub analysis: Analysis,
    /// The design loop, when the real loop has motor lag or a disturbance
    /// ([`super::design_loop`]).
    pub design_loop: Option<DesignLoopCheck>,
    /// Whether the design is reproduced (by the design loop when there is one); false for a
    /// Monte Carlo sample, whose design is not judged.
    pub reproduces_design: bool,
    /// The design-match tolerance used (the criteria's, widened by a QP loop's slack bias).
    pub design_tolerance: f64,
    /// The saturation margins at the trim.
    pub margins: SaturationMargin,
    /// The QP's active set at the trim (QP allocation only).
    pub active_set: Option<ActiveSetAtTrim>,
}

/// A Monte Carlo sample analysed alone (`--sample I`).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleInfo {
    /// The sample's label (`sample 17`).
    pub label: String,
    /// Its stream seed.
    pub seed: u64,
    /// Each perturbed parameter (SNAME name) and its factor on the nominal value.
    pub factors: Vec<(String, f64)>,
}

/// The single-point check of every selected controller.
#[derive(Clone, Debug)]
pub struct PointCheck {
    /// Each controller's check, in the order of [`CheckInput::controllers`].
    pub controllers: Vec<ControllerCheck>,
    /// The Monte Carlo sample whose perturbed plant was analysed, if any.
    pub sample: Option<SampleInfo>,
    /// The verdict: stability and design match (stability alone for a sample) and the
    /// required saturation margins.
    pub verdict: Verdict,
}

/// What a study covers.
#[derive(Clone, Debug, PartialEq)]
pub enum Study {
    /// The grid of these operating-point variables.
    Sweep(Vec<SweepVar>),
    /// This many Monte Carlo plants, the controller on the nominal model.
    MonteCarlo(usize),
}

/// A study: every case of a sweep or Monte Carlo for every controller.
#[derive(Clone, Debug)]
pub struct StudyCheck {
    /// The cases (grid points or Monte Carlo samples).
    pub cases: Vec<Case>,
    /// Each case's outcome per controller.
    pub results: Vec<CaseResult>,
    /// Each controller's worst case.
    pub worst: Vec<Worst>,
    /// The verdict: every case analysed and stable.
    pub verdict: Verdict,
}

/// Why a check could not be carried out (a failed verdict is not an error).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CheckError {
    /// The plant of a Monte Carlo sample could not be built.
    #[error("{0}")]
    Plant(String),
    /// A controller's closed loop could not be built or analysed.
    #[error("controller `{controller}`: {error}")]
    Analysis {
        /// The controller's scenario name.
        controller: String,
        /// Why.
        error: StabilityError,
    },
    /// A controller's saturation margins could not be computed.
    #[error("controller `{controller}`: saturation margins: {error}")]
    Margins {
        /// The controller's scenario name.
        controller: String,
        /// Why.
        error: StabilityError,
    },
    /// An analysis holds a non-finite value (it would print as NaN or become JSON `null`).
    #[error(
        "controller `{controller}`: {quantity} [{entry}] is {} (not finite): the input is \
         outside the range where the model can be evaluated in double precision",
        fmt::num(*.value)
    )]
    NotFinite {
        /// The controller's scenario name.
        controller: String,
        /// The quantity (`trim state`, `eigenvalue (re, im)`, …).
        quantity: String,
        /// The entry's name, or its index.
        entry: String,
        /// The value.
        value: f64,
    },
    /// The study's grid or its analysis failed.
    #[error("{0}")]
    Study(String),
}

/// Refuse an analysis holding a non-finite trim or eigenvalue.
fn ensure_finite(a: &Analysis) -> Result<(), CheckError> {
    let re: Vec<f64> = a.modes.iter().flat_map(|m| [m.re, m.im]).collect();
    let checks: [(&str, &[String], &[f64]); 6] = [
        ("trim state", &a.state_names, &a.trim.state),
        ("trim speed", &a.thruster_names, &a.trim.speeds),
        ("trim thrust", &a.thruster_names, &a.trim.thrusts),
        ("trim derivative", &a.state_names, &a.trim.derivative),
        ("eigenvalue (re, im)", &[], &re),
        ("spectral abscissa", &[], &[a.spectral_abscissa]),
    ];
    for (quantity, names, values) in checks {
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(CheckError::NotFinite {
                controller: a.controller.clone(),
                quantity: quantity.into(),
                entry: names.get(i).cloned().unwrap_or_else(|| i.to_string()),
                value: values[i],
            });
        }
    }
    Ok(())
}

/// One controller's closed loops on `plant`: the real loop's analysis, margins and active set,
/// and the design loop's match (`judge_design`; `ideal`: the ideal-actuator model).
fn check_controller(
    input: &CheckInput<'_>,
    plant: &dyn VehicleModel,
    ideal: Option<&dyn VehicleModel>,
    c: &ControllerSpec,
    judge_design: bool,
) -> Result<ControllerCheck, CheckError> {
    let analysis_error = |error| CheckError::Analysis {
        controller: c.name.clone(),
        error,
    };
    let loops = analyse_loops(
        plant,
        input.model,
        ideal,
        input.scenario,
        c,
        input.operating_point,
        &input.criteria,
        judge_design,
    )
    .map_err(analysis_error)?;
    let reproduces_design = judge_design && loops.reproduces_design();
    let Loops {
        real,
        analysis,
        tolerance,
        design,
    } = loops;
    ensure_finite(&analysis)?;
    if let Some(d) = &design {
        ensure_finite(&d.analysis)?;
    }
    let margins = saturation_margins(&real).map_err(|error| CheckError::Margins {
        controller: c.name.clone(),
        error,
    })?;
    Ok(ControllerCheck {
        active_set: ActiveSetAtTrim::of(&real),
        design_tolerance: design.as_ref().map_or(tolerance, |d| d.tolerance),
        analysis,
        design_loop: design,
        reproduces_design,
        margins,
    })
}

/// What a check requires, in words: `stable, meets margin 0.3 1/s (uncontrolled 0 1/s),
/// reproduces the design`.
pub fn criteria_words(criteria: &Criteria, judge_design: bool) -> String {
    let mut w = String::from("stable");
    if criteria.margin > 0.0 || criteria.margin_uncontrolled > 0.0 {
        w += &format!(
            ", meets margin {} 1/s (uncontrolled {} 1/s)",
            fmt::num(criteria.margin),
            fmt::num(criteria.margin_uncontrolled)
        );
    }
    if criteria.discrete {
        w += ", sampled loop too";
    }
    if judge_design {
        w += ", reproduces the design";
        if let Some(b) = criteria.max_shift {
            w += &format!(", shifts within {}", fmt::num(b));
        }
    }
    w
}

/// `required`: each listed DOF's disturbance margin (both signs) ≥ its minimum (N or N·m).
fn judge_margins(check: &ControllerCheck, required: &[(String, f64)], verdict: &mut Verdict) {
    let controller = &check.analysis.controller;
    for (dof, min) in required {
        let Some(d) = check.margins.dofs.iter().find(|d| &d.dof == dof) else {
            continue;
        };
        for (sign, x) in [("+", &d.disturbance_plus), ("−", &d.disturbance_minus)] {
            let v = x.margin.unwrap_or(f64::INFINITY);
            verdict.require(v >= *min, || {
                format!(
                    "controller `{controller}`: saturation margin of {dof} ({sign}) is {} {} < required {} {}{}",
                    fmt::fixed(v, 4),
                    d.disturbance_unit,
                    fmt::num(*min),
                    d.disturbance_unit,
                    x.thruster
                        .as_ref()
                        .map(|n| format!(" (thruster `{n}` reaches its limit)"))
                        .unwrap_or_default()
                )
            });
        }
    }
}

/// " (uncontrolled surge)": the kind and DOF of the abscissa mode, or nothing.
pub fn abscissa_mode_text(mode: Option<&(super::ModeKind, String)>) -> String {
    mode.map(|(k, d)| format!(" ({} {d})", k.as_str()))
        .unwrap_or_default()
}

/// The verdict of a single-point check: every real loop stable and meeting its margin (a
/// Monte Carlo sample: only that), every design reproduced, every required margin held.
fn point_verdict(
    checks: &[ControllerCheck],
    sample: Option<&SampleInfo>,
    uncertainty: &str,
    criteria: &Criteria,
    required: &[(String, f64)],
) -> Verdict {
    let names: Vec<String> = checks
        .iter()
        .map(|c| format!("`{}`", c.analysis.controller))
        .collect();
    let required_words = if required.is_empty() {
        String::new()
    } else {
        let list: Vec<String> = required
            .iter()
            .map(|(dof, min)| format!("{dof} {}", fmt::num(*min)))
            .collect();
        format!(", saturation margins at least {}", list.join(", "))
    };
    let mut verdict = Verdict::new(format!(
        "{}: {}{required_words}",
        names.join(", "),
        criteria_words(criteria, sample.is_none())
    ));
    if let Some(s) = sample {
        verdict.note(format!(
            "Monte Carlo {} (seed {}, {uncertainty} parameters): the perturbed plant differs \
             from the controller's nominal model, so the design is not judged",
            s.label, s.seed
        ));
    }
    for c in checks {
        let a = &c.analysis;
        for f in &a.failures {
            verdict.fail(format!("controller `{}`: {f}", a.controller));
        }
        if let Some(d) = &c.design_loop {
            for f in &d.analysis.failures {
                verdict.fail(format!("controller `{}`: {}: {f}", a.controller, d.label()));
            }
        }
        for w in &a.warnings {
            verdict.note(format!("controller `{}`: {w}", a.controller));
        }
        // An analysis that does not pass must give a reason.
        if !a.pass && a.failures.is_empty() {
            verdict.fail(format!("controller `{}` fails", a.controller));
        }
    }
    for c in checks {
        judge_margins(c, required, &mut verdict);
    }
    verdict
}

/// Check every controller at the operating point: on the nominal plant, or with
/// `sample = Some(i)` on Monte Carlo sample i's perturbed plant (the controller nominal).
/// `required`: the minimum disturbance margin per controlled DOF, N or N·m.
pub fn check_point(
    input: &CheckInput<'_>,
    sample: Option<usize>,
    required: &[(String, f64)],
) -> Result<PointCheck, CheckError> {
    let case = sample.map(|i| sample_case(input.sampler, i));
    let owned_plant = match &case {
        Some(case) => Some(
            perturbed_plant(input.spec, input.compiled, &case.params)
                .map_err(|e| CheckError::Plant(e.to_string()))?,
        ),
        None => None,
    };
    let plant: &dyn VehicleModel = owned_plant.as_deref().unwrap_or(input.model);
    // The design is judged on the nominal plant only (a sample's plant is not the model the
    // law was designed on).
    let judge_design = case.is_none();
    let ideal = if judge_design {
        ideal_actuator_model(input.spec, input.compiled).map_err(|error| CheckError::Analysis {
            controller: input
                .controllers
                .first()
                .map_or(String::new(), |c| c.name.clone()),
            error,
        })?
    } else {
        None
    };
    let controllers = input
        .controllers
        .iter()
        .map(|c| check_controller(input, plant, ideal.as_deref(), c, judge_design))
        .collect::<Result<Vec<_>, _>>()?;
    let sample = case.and_then(|case| {
        let (seed, factors) = case.sample.as_ref()?;
        Some(SampleInfo {
            label: case.label.clone(),
            seed: *seed,
            factors: input.sampler.named_factors(factors),
        })
    });
    let uncertainty = input.sampler.uncertainty.describe();
    let verdict = point_verdict(
        &controllers,
        sample.as_ref(),
        &uncertainty,
        &input.criteria,
        required,
    );
    Ok(PointCheck {
        controllers,
        sample,
        verdict,
    })
}

/// The summary of a controller's worst case, if it was analysed.
pub fn worst_summary<'r>(
    results: &'r [CaseResult],
    w: &Worst,
) -> Option<&'r super::sweep::CaseSummary> {
    results
        .iter()
        .find(|r| r.case == w.case && r.controller == w.controller)
        .and_then(|r| r.outcome.as_ref().ok())
}

/// The verdict of a study: every case of every controller analysed, stable and meeting the
/// margins; in a sweep also reproducing the design (a Monte Carlo's perturbed plants are not
/// the design model, so its design is not judged).
fn study_verdict(study: &Study, criteria: &Criteria, worst: &[Worst]) -> Verdict {
    let judge_design = matches!(study, Study::Sweep(_));
    let words = criteria_words(criteria, judge_design);
    let mut verdict = Verdict::new(match study {
        Study::MonteCarlo(_) => format!(
            "every Monte Carlo plant: {words}; the design is not judged on a perturbed plant"
        ),
        Study::Sweep(_) => format!("every operating point: {words}"),
    });
    for w in worst {
        verdict.require(w.n_errors == 0, || {
            format!(
                "controller `{}`: {} of {} cases could not be analysed (first: {})",
                w.controller,
                w.n_errors,
                w.n_cases,
                w.first_error.as_deref().unwrap_or("-")
            )
        });
        verdict.require(w.n_failed == 0, || {
            let analysed = w.n_cases - w.n_errors;
            let design = w
                .n_reproduces_design
                .map(|n| format!(", reproduces the design in {n}"))
                .unwrap_or_default();
            format!(
                "controller `{}`: {} of {analysed} cases fail (stable in {}, meets the margin in \
                 {}{design}); worst: {}",
                w.controller,
                w.n_failed,
                w.n_stable,
                w.n_meets_margin,
                w.worst_failure.as_deref().unwrap_or("-")
            )
        });
    }
    verdict
}

/// Run a study: every case for every controller, each controller's worst case and the
/// verdict.
pub fn check_study(input: &CheckInput<'_>, study: &Study) -> Result<StudyCheck, CheckError> {
    let cases: Vec<Case> = match study {
        Study::MonteCarlo(n) => (0..*n).map(|k| sample_case(input.sampler, k)).collect(),
        Study::Sweep(vars) => grid(vars).map_err(CheckError::Study)?,
    };
    let results = run_cases(
        input.spec,
        input.model,
        input.compiled,
        input.scenario,
        input.controllers,
        input.operating_point,
        &cases,
        &input.criteria,
    )
    .map_err(|e| CheckError::Study(e.to_string()))?;
    let worst = worst(&results, &cases, input.controllers);
    // A study of which no case could be analysed has no result to judge (its "worst" case
    // would be the best possible): the same error as the nominal check, not a verdict.
    if let Some(w) = worst
        .iter()
        .find(|w| w.n_cases > 0 && w.n_errors == w.n_cases)
    {
        return Err(CheckError::Study(format!(
            "controller `{}`: none of the {} cases could be analysed (first: {})",
            w.controller,
            w.n_cases,
            w.first_error.as_deref().unwrap_or("-")
        )));
    }
    let verdict = study_verdict(study, &input.criteria, &worst);
    Ok(StudyCheck {
        cases,
        results,
        worst,
        verdict,
    })
}
