//! Operating-point sweeps and Monte Carlo over plant-parameter uncertainty, in parallel
//! (rayon).
//!
//! **The sweep grid is data**: a list of [`SweepVar`]s (operating-point variables and their
//! values), the grid their Cartesian product, the first variable outermost. A variable is a
//! controlled DOF's position reference by state name (`z`, `theta`; m, rad), a constant
//! disturbance `d_<dof>` (N, N·m), a fixed-speed thruster's speed `n_<thruster>` (rev/s), or
//! `n_fixed`, every fixed-speed thruster at the same speed. [`default_vars`] derives the
//! default grid from the scenario; at most [`MAX_SWEEP_POINTS`] points.
//!
//! Monte Carlo samples come from the one sampler of [`crate::sim::monte_carlo`] (per-sample
//! seeds, [`crate::sim::monte_carlo::Sampler`]), so sample i of `--monte-carlo N` is
//! reproducible alone (`--sample I`).
//!
//! A [`Case`] is an operating point (`--at`-style overrides on top of the base point) and a
//! set of plant-parameter overrides; the controller always keeps the nominal model, so under
//! uncertainty the loop has two models. Each case is trimmed, linearized and judged per
//! controller; the summary reports the worst spectral abscissa over every judged mode (all
//! but the proven free integrators, [`super::judged`]) and where it occurs.

use super::analysis::Criteria;
use super::criterion::Failure;
use super::design_loop::{analyse_loops, ideal_actuator_model};
use super::operating::OperatingPoint;
use super::StabilityError;
use crate::model::VehicleModel;
use crate::scenario::{ControllerSpec, Scenario};
use crate::sim::monte_carlo::Sampler;
use crate::sim::Setup;
use crate::uncertainty::{perturbed_plant, Uncertainty};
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
    /// A Monte Carlo sample's seed and parameter factors (in the sampler's parameter order).
    pub sample: Option<(u64, Vec<f64>)>,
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
    /// max |λ − λ_designed| over the controlled modes of the design loop (the real loop
    /// when it is its own design loop).
    pub max_design_error: f64,
    /// max |λ − λ_designed| over the real loop's controlled modes when it has a separate
    /// design loop (motor lag, disturbance), else `None`.
    pub max_shift: Option<f64>,
    /// Every judged mode Re λ < 0 ([`Criterion::Stable`](super::Criterion::Stable)).
    pub stable: bool,
    /// Every judged mode below its margin ([`Criterion::Margin`](super::Criterion::Margin)).
    pub meets_margin: bool,
    /// The design reproduced, when judged (`None`: a Monte Carlo sample, not judged).
    pub reproduces_design: Option<bool>,
    /// No failure at this case.
    pub pass: bool,
    /// Each failed criterion (design-loop failures say so in their message).
    pub failures: Vec<Failure>,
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
    /// Cases whose closed loop is stable (Re λ < 0).
    pub n_stable: usize,
    /// Cases whose closed loop meets the margins.
    pub n_meets_margin: usize,
    /// Cases that reproduce the design, of those where it is judged (`None`: judged in none,
    /// the Monte Carlo).
    pub n_reproduces_design: Option<usize>,
    /// Cases with any failure.
    pub n_failed: usize,
    /// The failure furthest beyond its limit over every case ([`Failure::excess`]): the
    /// case's label and the failure line (mode, DOF, criterion).
    pub worst_failure: Option<String>,
    /// Cases without a result (trim failure, …) and the first message.
    pub n_errors: usize,
    /// The first such case's message.
    pub first_error: Option<String>,
}

/// Largest number of points of a sweep grid (each point is one trim and one
/// linearization per controller).
pub const MAX_SWEEP_POINTS: usize = 10_000;

/// One operating-point variable of a sweep and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepVar {
    /// As the user named it (`z`, `n_p`, `n_fixed`, `d_heave`).
    pub name: String,
    /// The operating-point overrides it sets ([`OperatingPoint::apply`] names; `n_fixed` is
    /// every fixed-speed thruster).
    pub targets: Vec<String>,
    /// The grid values, in the variable's unit (m, rad, rev/s, N or N·m).
    pub values: Vec<f64>,
}

/// The names a sweep variable may have on `setup` (see the module doc).
pub fn sweep_names(setup: &Setup) -> Vec<String> {
    let mut names: Vec<String> = setup
        .structure
        .controlled
        .iter()
        .map(|&c| setup.state_names[c].clone())
        .collect();
    names.extend(setup.dof_names.iter().map(|d| format!("d_{d}")));
    let fixed = fixed_targets(setup);
    if !fixed.is_empty() {
        names.push("n_fixed".into());
    }
    names.extend(fixed);
    names
}

/// `n_<thruster>` of every fixed-speed thruster.
fn fixed_targets(setup: &Setup) -> Vec<String> {
    setup
        .thruster_names
        .iter()
        .zip(&setup.fixed_speed)
        .filter(|(_, f)| f.is_some())
        .map(|(n, _)| format!("n_{n}"))
        .collect()
}

/// The sweep variable `name` with `values` on `setup`, or why not (an unknown name is refused
/// with the valid ones; a driven thruster's speed is not an operating-point variable).
pub fn sweep_var(setup: &Setup, name: &str, values: Vec<f64>) -> Result<SweepVar, String> {
    let targets = if name == "n_fixed" {
        fixed_targets(setup)
    } else {
        vec![name.to_string()]
    };
    let valid = sweep_names(setup);
    if targets.is_empty() || !valid.iter().any(|n| n == name) {
        let driven = name
            .strip_prefix("n_")
            .is_some_and(|t| setup.thruster_names.iter().any(|n| n == t));
        let uncontrolled = setup.state_names[..setup.nd].iter().any(|n| n == name);
        let why = if driven {
            "a thruster the controller drives has no fixed speed to sweep"
        } else if uncontrolled {
            "the reference of an uncontrolled DOF does not enter the loop"
        } else {
            "unknown name"
        };
        return Err(format!(
            "--sweep-var: `{}`: {why} (sweep variables: {})",
            crate::fmt::echo(name),
            if valid.is_empty() {
                "none".to_string()
            } else {
                valid.join(", ")
            }
        ));
    }
    Ok(SweepVar {
        name: name.to_string(),
        targets,
        values,
    })
}

/// The default grid of `setup`: every fixed-speed thruster at 5, 7.5, …, 20 rev/s (together,
/// `n_fixed`); the first controlled rotational DOF's reference at −0.1, 0, 0.1 rad; the first
/// controlled translational DOF's at 1 and 5 m.
pub fn default_vars(setup: &Setup) -> Vec<SweepVar> {
    let mut out = Vec::new();
    let fixed = fixed_targets(setup);
    if !fixed.is_empty() {
        out.push(SweepVar {
            name: "n_fixed".into(),
            targets: fixed,
            values: (0..7).map(|i| 5.0 + 2.5 * i as f64).collect(),
        });
    }
    let first = |names: [&str; 3]| {
        setup
            .structure
            .controlled
            .iter()
            .copied()
            .find(|&c| names.contains(&setup.dof_names[c].as_str()))
    };
    if let Some(c) = first(["roll", "pitch", "yaw"]) {
        out.push(SweepVar {
            name: setup.state_names[c].clone(),
            targets: vec![setup.state_names[c].clone()],
            values: vec![-0.1, 0.0, 0.1],
        });
    }
    if let Some(c) = first(["surge", "sway", "heave"]) {
        out.push(SweepVar {
            name: setup.state_names[c].clone(),
            targets: vec![setup.state_names[c].clone()],
            values: vec![1.0, 5.0],
        });
    }
    out
}

/// The Cartesian product of `vars` (the first outermost), each case labelled by its
/// overrides (`n_p=5,theta=-0.1,z=1`). Refused: a variable set twice (also through
/// `n_fixed`), more than [`MAX_SWEEP_POINTS`] points.
pub fn grid(vars: &[SweepVar]) -> Result<Vec<Case>, String> {
    let mut seen: Vec<(&str, &str)> = Vec::new();
    for v in vars {
        for t in &v.targets {
            if let Some((_, by)) = seen.iter().find(|(s, _)| s == t) {
                return Err(format!(
                    "--sweep-var: `{t}` is swept twice (by `{by}` and `{}`)",
                    v.name
                ));
            }
            seen.push((t, &v.name));
        }
    }
    let mut n: usize = 1;
    for v in vars {
        n = n
            .checked_mul(v.values.len())
            .filter(|&n| n <= MAX_SWEEP_POINTS)
            .ok_or_else(|| {
                format!(
                    "--sweep-var: the grid has more than {MAX_SWEEP_POINTS} points ({})",
                    vars.iter()
                        .map(|v| format!("{} × {}", v.name, v.values.len()))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?;
    }
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        // Mixed radix, the last variable fastest.
        let mut rest = k;
        let mut idx = vec![0; vars.len()];
        for (j, v) in vars.iter().enumerate().rev() {
            idx[j] = rest % v.values.len();
            rest /= v.values.len();
        }
        let at: Vec<(String, f64)> = vars
            .iter()
            .zip(&idx)
            .flat_map(|(v, &i)| v.targets.iter().map(move |t| (t.clone(), v.values[i])))
            .collect();
        let label = at
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(",");
        out.push(Case {
            label,
            at,
            params: Vec::new(),
            sample: None,
        });
    }
    Ok(out)
}

/// `n` Monte Carlo samples of `uncertainty` (`seed`) at the base operating point, from the
/// one sampler of [`crate::sim::monte_carlo`] (sample k's seed and factors in its case).
pub fn monte_carlo(model: &Model, uncertainty: &Uncertainty, n: usize, seed: u64) -> Vec<Case> {
    let sampler = Sampler::new(model, uncertainty, seed);
    (0..n).map(|k| sample_case(&sampler, k)).collect()
}

/// Sample `k` of `sampler` as a case.
pub fn sample_case(sampler: &Sampler, k: usize) -> Case {
    let (s, factors) = sampler.sample(k);
    Case {
        label: format!("sample {k}"),
        at: Vec::new(),
        params: sampler.overrides(&factors),
        sample: Some((s, factors)),
    }
}

/// Analyse every case with every controller, in parallel, each at `base` with the case's
/// overrides. `law_model`: the controller's (nominal) model; `compiled`: build perturbed
/// plants from the compiled testbed when possible.
#[allow(clippy::too_many_arguments)]
pub fn run_cases(
    model: &Model,
    law_model: &dyn VehicleModel,
    compiled: bool,
    scenario: &Scenario,
    controllers: &[ControllerSpec],
    base: &OperatingPoint,
    cases: &[Case],
    criteria: &Criteria,
) -> Result<Vec<CaseResult>, StabilityError> {
    let setup =
        Setup::new(law_model, scenario).map_err(|e| StabilityError::Input(e.to_string()))?;
    super::closed_loop::refuse_unlinearized(&setup)?;
    // The design is judged at the nominal plant's cases (the sweep), on the design loop.
    let ideal = if cases.iter().any(|c| c.params.is_empty()) {
        ideal_actuator_model(model, compiled)?
    } else {
        None
    };
    let ideal = ideal.as_deref();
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
            let mut op = base.clone();
            if let Err(e) = op.apply(&setup, &case.at) {
                return err(e.to_string());
            }
            let judge_design = case.params.is_empty();
            controllers
                .iter()
                .map(|c| {
                    let outcome = analyse_loops(
                        plant,
                        law_model,
                        ideal,
                        scenario,
                        c,
                        &op,
                        criteria,
                        judge_design,
                    )
                    .map(|l| summary(&l, judge_design))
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

/// The summary of one case's loops.
fn summary(l: &super::design_loop::Loops<'_>, judge_design: bool) -> CaseSummary {
    let a = &l.analysis;
    let mut failures = a.failures.clone();
    if let Some(d) = &l.design {
        failures.extend(d.analysis.failures.iter().map(|f| Failure {
            message: format!("{}: {}", d.label(), f.message),
            ..f.clone()
        }));
    }
    CaseSummary {
        spectral_abscissa: a.spectral_abscissa,
        abscissa_mode: a.abscissa_mode.clone(),
        controlled_abscissa: a.controlled_abscissa,
        uncontrolled_abscissa: a.uncontrolled_abscissa,
        max_design_error: l
            .design
            .as_ref()
            .map_or(a.max_design_error(), |d| d.analysis.max_design_error()),
        max_shift: l.design.as_ref().map(|_| a.max_design_error()),
        stable: a.stable,
        meets_margin: a.meets_margin,
        reproduces_design: judge_design.then(|| l.reproduces_design()),
        pass: failures.is_empty(),
        failures,
        poles: a.eigenvalues.clone(),
        modes: a.modes.clone(),
        trim: a.trim.state.clone(),
    }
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
                n_meets_margin: 0,
                n_reproduces_design: None,
                n_failed: 0,
                worst_failure: None,
                n_errors: 0,
                first_error: None,
            };
            let mut worst_excess = f64::NEG_INFINITY;
            for r in mine {
                match &r.outcome {
                    Ok(s) => {
                        w.n_stable += s.stable as usize;
                        w.n_meets_margin += s.meets_margin as usize;
                        if let Some(r) = s.reproduces_design {
                            *w.n_reproduces_design.get_or_insert(0) += r as usize;
                        }
                        // The failure furthest beyond its limit, over every case.
                        let worst = s
                            .failures
                            .iter()
                            .max_by(|a, b| a.excess.total_cmp(&b.excess));
                        if let Some(f) = worst {
                            w.n_failed += 1;
                            if w.worst_failure.is_none() || f.excess > worst_excess {
                                worst_excess = f.excess;
                                w.worst_failure = Some(format!("{}: {f}", cases[r.case].label));
                            }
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
