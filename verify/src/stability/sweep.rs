//! Operating-point sweeps and Monte Carlo over plant-parameter uncertainty, in parallel
//! (rayon).
//!
//! A [`Case`] is an operating point (`--at`-style overrides on top of the base point) and a
//! set of plant-parameter overrides; the controller always keeps the nominal model, so under
//! uncertainty the loop has two models. Each case is trimmed, linearized and judged per
//! controller; the summary reports the worst spectral abscissa over every judged mode (all
//! but the proven free integrators, [`super::judged`]) and where it occurs.

use super::analysis::{analyse, Criteria};
use super::closed_loop::ClosedLoop;
use super::operating::OperatingPoint;
use super::params::{perturbed_plant, sample_parameters, uncertain_parameters};
use super::StabilityError;
use crate::model::VehicleModel;
use crate::scenario::{ControllerSpec, Scenario};
use crate::sim::Setup;
use model_spec::Model;
use rayon::prelude::*;

/// One operating point / parameter sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// How reports name the case (`nominal`, `z=2,theta=0.05`, `sample 17`).
    pub label: String,
    /// Operating-point overrides (see [`OperatingPoint::apply`]).
    pub at: Vec<(String, f64)>,
    /// Plant-parameter overrides (empty: the nominal model).
    pub params: Vec<(String, f64)>,
}

/// The outcome of one case for one controller.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// Index into the cases.
    pub case: usize,
    /// The controller's scenario name.
    pub controller: String,
    /// The analysis' summary, or why the case could not be analysed.
    pub outcome: Result<CaseSummary, String>,
}

/// What a case's analysis gave.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSummary {
    /// max Re λ over every judged mode.
    pub spectral_abscissa: f64,
    /// The kind and DOF of the mode at the abscissa.
    pub abscissa_mode: Option<(super::ModeKind, String)>,
    /// max Re λ over the controlled modes.
    pub controlled_abscissa: f64,
    /// max Re λ over the uncontrolled modes (−∞ if none).
    pub uncontrolled_abscissa: f64,
    /// max |λ − λ_designed| over the controlled modes.
    pub max_design_error: f64,
    /// [`Analysis::stable`](super::Analysis::stable) at this case.
    pub stable: bool,
    /// [`Analysis::pass`](super::Analysis::pass) at this case.
    pub pass: bool,
    /// All eigenvalues (re, im).
    pub poles: Vec<(f64, f64)>,
    /// The matched modes (with their kinds).
    pub modes: Vec<super::Mode>,
    /// The trim's state.
    pub trim: Vec<f64>,
}

/// Worst case of one controller over a set of cases.
#[derive(Clone, Debug, PartialEq)]
pub struct Worst {
    /// The controller's scenario name.
    pub controller: String,
    /// Largest spectral abscissa and the case where it occurs.
    pub spectral_abscissa: f64,
    /// Index of that case.
    pub case: usize,
    /// Label of that case.
    pub label: String,
    /// Largest design error and its case.
    pub max_design_error: f64,
    /// Cases analysed.
    pub n_cases: usize,
    /// Cases whose closed loop is stable.
    pub n_stable: usize,
    /// Cases without a result (trim failure, …) and the first message.
    pub n_errors: usize,
    /// The first such case's message.
    pub first_error: Option<String>,
}

/// The grid: each fixed-speed thruster at 5, 7.5, …, 20 rev/s; the first controlled rotational
/// DOF's reference at −0.1, 0, 0.1 rad; the first controlled translational DOF's at 1 and 5 m.
pub fn grid(setup: &Setup) -> Vec<Case> {
    let speeds: Vec<f64> = (0..7).map(|i| 5.0 + 2.5 * i as f64).collect();
    let fixed: Vec<String> = setup
        .thruster_names
        .iter()
        .zip(&setup.fixed_speed)
        .filter(|(_, f)| f.is_some())
        .map(|(n, _)| format!("n_{n}"))
        .collect();
    let rot = setup
        .structure
        .controlled
        .iter()
        .copied()
        .find(|&c| matches!(setup.dof_names[c].as_str(), "roll" | "pitch" | "yaw"));
    let tr = setup
        .structure
        .controlled
        .iter()
        .copied()
        .find(|&c| matches!(setup.dof_names[c].as_str(), "surge" | "sway" | "heave"));
    let speed_axis: Vec<Option<f64>> = if fixed.is_empty() {
        vec![None]
    } else {
        speeds.into_iter().map(Some).collect()
    };
    let rot_axis: Vec<Option<f64>> = if rot.is_some() {
        vec![Some(-0.1), Some(0.0), Some(0.1)]
    } else {
        vec![None]
    };
    let tr_axis: Vec<Option<f64>> = if tr.is_some() {
        vec![Some(1.0), Some(5.0)]
    } else {
        vec![None]
    };
    let mut out = Vec::new();
    for s in &speed_axis {
        for r in &rot_axis {
            for t in &tr_axis {
                let mut at = Vec::new();
                if let Some(v) = s {
                    at.extend(fixed.iter().map(|n| (n.clone(), *v)));
                }
                if let (Some(c), Some(v)) = (rot, r) {
                    at.push((setup.state_names[c].clone(), *v));
                }
                if let (Some(c), Some(v)) = (tr, t) {
                    at.push((setup.state_names[c].clone(), *v));
                }
                let label = at
                    .iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(",");
                out.push(Case {
                    label,
                    at,
                    params: Vec::new(),
                });
            }
        }
    }
    out
}

/// `n` Monte Carlo samples (±`pct` %, `seed`) at the base operating point.
pub fn monte_carlo(model: &Model, pct: f64, n: usize, seed: u64) -> Vec<Case> {
    let params = uncertain_parameters(model);
    sample_parameters(&params, pct, n, seed)
        .into_iter()
        .enumerate()
        .map(|(k, p)| Case {
            label: format!("sample {k}"),
            at: Vec::new(),
            params: p,
        })
        .collect()
}

/// Analyse every case with every controller, in parallel. `law_model`: the controller's
/// (nominal) model; `compiled`: build perturbed plants from the compiled testbed when
/// possible.
#[allow(clippy::too_many_arguments)]
pub fn run_cases(
    model: &Model,
    law_model: &dyn VehicleModel,
    compiled: bool,
    scenario: &Scenario,
    controllers: &[ControllerSpec],
    base_at: &[(String, f64)],
    cases: &[Case],
    criteria: &Criteria,
) -> Result<Vec<CaseResult>, StabilityError> {
    let setup =
        Setup::new(law_model, scenario).map_err(|e| StabilityError::Input(e.to_string()))?;
    super::closed_loop::refuse_unlinearized(&setup)?;
    let results: Vec<Vec<CaseResult>> = cases
        .par_iter()
        .enumerate()
        .map(|(i, case)| {
            let err = |e: String| {
                controllers
                    .iter()
                    .map(|c| CaseResult {
                        case: i,
                        controller: c.name.clone(),
                        outcome: Err(e.clone()),
                    })
                    .collect()
            };
            let owned;
            let plant: &dyn VehicleModel = if case.params.is_empty() {
                law_model
            } else {
                match perturbed_plant(model, compiled, &case.params) {
                    Ok(p) => {
                        owned = p;
                        owned.as_ref()
                    }
                    Err(e) => return err(e.to_string()),
                }
            };
            let mut op = OperatingPoint::at_start(&setup);
            if let Err(e) = op
                .apply(&setup, base_at)
                .and_then(|_| op.apply(&setup, &case.at))
            {
                return err(e.to_string());
            }
            controllers
                .iter()
                .map(|c| {
                    let outcome = ClosedLoop::new(plant, law_model, scenario, c, op.clone())
                        .and_then(|cl| analyse(&cl, criteria))
                        .map(|a| CaseSummary {
                            spectral_abscissa: a.spectral_abscissa,
                            abscissa_mode: a.abscissa_mode.clone(),
                            controlled_abscissa: a.controlled_abscissa,
                            uncontrolled_abscissa: a.uncontrolled_abscissa,
                            max_design_error: a
                                .modes
                                .iter()
                                .filter(|m| m.kind.is_controlled())
                                .map(|m| m.error)
                                .fold(0.0, f64::max),
                            stable: a.stable,
                            pass: a.pass,
                            poles: a.eigenvalues.clone(),
                            modes: a.modes.clone(),
                            trim: a.trim.state.clone(),
                        })
                        .map_err(|e| e.to_string());
                    CaseResult {
                        case: i,
                        controller: c.name.clone(),
                        outcome,
                    }
                })
                .collect()
        })
        .collect();
    Ok(results.into_iter().flatten().collect())
}

/// The worst case per controller (in the order of `controllers`).
pub fn worst(results: &[CaseResult], cases: &[Case], controllers: &[ControllerSpec]) -> Vec<Worst> {
    controllers
        .iter()
        .map(|c| {
            let mine: Vec<&CaseResult> =
                results.iter().filter(|r| r.controller == c.name).collect();
            let mut w = Worst {
                controller: c.name.clone(),
                spectral_abscissa: f64::NEG_INFINITY,
                case: 0,
                label: String::new(),
                max_design_error: 0.0,
                n_cases: mine.len(),
                n_stable: 0,
                n_errors: 0,
                first_error: None,
            };
            for r in mine {
                match &r.outcome {
                    Ok(s) => {
                        if s.stable {
                            w.n_stable += 1;
                        }
                        if s.spectral_abscissa > w.spectral_abscissa
                            || s.spectral_abscissa.is_nan()
                            || w.label.is_empty()
                        {
                            w.spectral_abscissa = s.spectral_abscissa;
                            w.case = r.case;
                            w.label = cases[r.case].label.clone();
                        }
                        w.max_design_error = w.max_design_error.max(s.max_design_error);
                    }
                    Err(e) => {
                        w.n_errors += 1;
                        if w.first_error.is_none() {
                            w.first_error = Some(format!("{}: {e}", cases[r.case].label));
                        }
                    }
                }
            }
            w
        })
        .collect()
}
