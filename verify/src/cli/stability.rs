//! `fathom stability SPEC SCENARIO [--controller NAME] [--at name=value,...] [--margin M]
//! [--tol T] [--json] [--discrete] [--backend B] [--sweep] [--monte-carlo N --uncertainty PCT
//! --seed S] [--plot FILE.svg] [--require-margin DOF=MIN,...]`: linearize the closed loop at
//! its trim and check the eigenvalues against the designed spectrum (see
//! [`crate::stability`]); report the QP's active set (QP scenarios) and the saturation
//! margins ([`crate::stability::margin`]).
//!
//! With QP allocation the design match tolerance is T widened by the slack bias
//! ([`crate::stability::qp::design_tolerance`]). `--require-margin heave=20,pitch=5` fails the
//! verdict (exit 1) when a listed DOF's disturbance margin (the smaller of the two signs) is
//! below its minimum (N or N·m).
//!
//! Exit 0 when every analysed controller passes: every eigenvalue except the proven free
//! integrators is judged ([`crate::stability::judged`]); every controlled mode has Re λ < −M
//! and is within T·(1 + |λ_d|) of its designed pole (a repeated root as a cluster: its mean
//! within the tolerance, its spread within the m-th-root bound of
//! [`crate::stability::cluster`]); every other mode has Re λ < −M_u (`--margin-uncontrolled`,
//! default 0); with `--discrete` also |z| < exp(−M dt), exp(−M_u dt) for the sampled loop.
//! 1 otherwise (the failing modes are named); 2 on bad input or when the trim or
//! linearization cannot be computed.
//!
//! `--sweep` / `--monte-carlo`: the grid of [`crate::stability::sweep::grid`] or N samples of
//! plant parameters perturbed by ±PCT % (controller on the nominal model); exit 0 when every
//! case is stable (Re λ < −M on the controlled modes, Re λ < −M_u on every other judged mode;
//! the design match is reported, not required, since a perturbed plant moves the poles), 1
//! otherwise. The two cannot be
//! combined (bad input, exit 2): run them as two commands. N is at most [`MAX_MONTE_CARLO`].
//!
//! JSON (`--json`): one controller as `{"trim", "modes", "spectral_abscissa", "stable", …}`
//! ([`crate::stability::report`]); several as an object keyed by controller name. Sweeps:
//! `{"cases": n, "controllers": {name: {"worst_spectral_abscissa", "worst_case",
//! "worst_mode": {"kind", "dof"}, "worst_modes": [mode of the worst case, with its kind],
//! "max_design_error", "n_stable", "n_errors", "first_error", "samples": [{"case",
//! "spectral_abscissa", "controlled_abscissa", "stable"} or {"case", "error"}]}},
//! "stable"}` (the spectral abscissae over every judged mode). Every form also
//! carries `"verdict"` ([`crate::verdict::Verdict::to_json`]), so a controller may not be
//! named `verdict` when several are analysed.

use super::{args, backend_name, bad, ensure_finite, CliError, Report};
use crate::backend::Backend;
use crate::output::fmt;
use crate::stability::analysis::{analyse, Criteria};
use crate::stability::operating::OperatingPoint;
use crate::stability::report;
use crate::stability::sweep::{self, Case};
use crate::stability::ClosedLoop;
use crate::verdict::Verdict;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `fathom stability`.
#[derive(clap::Args, Debug)]
pub struct StabilityArgs {
    /// Vehicle spec (TOML).
    pub spec: PathBuf,
    /// Scenario (TOML, see `verify::scenario`).
    pub scenario: PathBuf,
    /// Analyse only this controller (default: every controller of the scenario).
    #[arg(long)]
    pub controller: Option<String>,
    /// Operating point overrides: position references (`z=2,theta=0.05`, m/rad), disturbances
    /// (`d_heave=5`, N or N·m), fixed speeds (`n_p=15`, rev/s). Default: the scenario at t = 0.
    #[arg(long)]
    pub at: Option<String>,
    /// Stability margin M: controlled modes need Re λ < −M (1/s).
    #[arg(long, default_value_t = 0.0)]
    pub margin: f64,
    /// Margin M_u of every other judged mode (uncontrolled): Re λ < −M_u (1/s). Default 0
    /// (asymptotically stable); only proven free integrators are exempt.
    #[arg(long, default_value_t = 0.0, value_name = "M_U")]
    pub margin_uncontrolled: f64,
    /// Relative+absolute tolerance of the designed-pole match.
    #[arg(long, default_value_t = 1e-6)]
    pub tol: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Show the sampled loop's eigenvalues and require |z| < exp(−M dt).
    #[arg(long)]
    pub discrete: bool,
    /// `compiled` (default for a compiled-in spec) or `interpreter`.
    #[arg(long)]
    pub backend: Option<Backend>,
    /// Sweep the operating-point grid (fixed speeds 5–20 rev/s, pitch ±0.1 rad, depth 1/5 m).
    #[arg(long, conflicts_with = "monte_carlo")]
    pub sweep: bool,
    /// Monte Carlo over plant-parameter uncertainty with N samples.
    #[arg(long, value_name = "N")]
    pub monte_carlo: Option<usize>,
    /// Uncertainty of the Monte Carlo, ± percent (uniform).
    #[arg(long, value_name = "PCT", default_value_t = 10.0)]
    pub uncertainty: f64,
    /// Seed of the Monte Carlo.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write a pole map (SVG).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Require saturation margins: `heave=20,pitch=5` (per controlled DOF, N or N·m of extra
    /// constant disturbance in both directions before a thruster reaches its limit).
    #[arg(long, value_name = "DOF=MIN,...")]
    pub require_margin: Option<String>,
}

/// Largest `--monte-carlo N` accepted.
pub const MAX_MONTE_CARLO: usize = 100_000;

/// Refuse an analysis holding a non-finite trim or eigenvalue (it would print as NaN or become
/// JSON `null`).
fn ensure_finite_analysis(a: &crate::stability::analysis::Analysis) -> Result<(), CliError> {
    let q = |what: &str| format!("controller `{}`: {what}", a.controller);
    ensure_finite(&q("trim state"), &a.state_names, &a.trim.state)?;
    ensure_finite(&q("trim speed"), &a.thruster_names, &a.trim.speeds)?;
    ensure_finite(&q("trim thrust"), &a.thruster_names, &a.trim.thrusts)?;
    ensure_finite(&q("trim derivative"), &a.state_names, &a.trim.derivative)?;
    let re: Vec<f64> = a.modes.iter().flat_map(|m| [m.re, m.im]).collect();
    ensure_finite(&q("eigenvalue (re, im)"), &[], &re)?;
    ensure_finite(&q("spectral abscissa"), &[], &[a.spectral_abscissa])
}

/// The summary of a controller's worst case.
fn worst_summary<'r>(
    results: &'r [sweep::CaseResult],
    w: &sweep::Worst,
) -> Option<&'r sweep::CaseSummary> {
    results
        .iter()
        .find(|r| r.case == w.case && r.controller == w.controller)
        .and_then(|r| r.outcome.as_ref().ok())
}

/// " (uncontrolled surge)": the kind and DOF of the worst case's abscissa mode.
fn worst_mode_text(results: &[sweep::CaseResult], w: &sweep::Worst) -> String {
    worst_summary(results, w)
        .and_then(|s| s.abscissa_mode.as_ref())
        .map(|(k, d)| format!(" ({} {d})", k.as_str()))
        .unwrap_or_default()
}

/// Each case's abscissa over every judged mode for one controller, in case order.
fn samples_json(
    results: &[sweep::CaseResult],
    cases: &[Case],
    controller: &str,
) -> serde_json::Value {
    results
        .iter()
        .filter(|r| r.controller == controller)
        .map(|r| match &r.outcome {
            Ok(s) => serde_json::json!({
                "case": cases[r.case].label,
                "spectral_abscissa": s.spectral_abscissa,
                "controlled_abscissa": s.controlled_abscissa,
                "stable": s.stable,
            }),
            Err(e) => serde_json::json!({ "case": cases[r.case].label, "error": e }),
        })
        .collect()
}

/// Run `fathom stability`.
pub fn run(args: StabilityArgs) -> Result<Report, CliError> {
    if !args.margin.is_finite()
        || !args.margin_uncontrolled.is_finite()
        || !args.tol.is_finite()
        || args.tol < 0.0
    {
        return Err(
            "--margin, --margin-uncontrolled and --tol must be finite (and --tol >= 0)".into(),
        );
    }
    args::uncertainty(args.uncertainty)?;
    let t0 = std::time::Instant::now();
    let spec_model = model_spec::load(&args.spec).map_err(bad)?;
    let model = crate::backend::model_on(&spec_model, args.backend).map_err(bad)?;
    let compiled = args.backend != Some(Backend::Interpreter);
    let scenario = crate::scenario::load(&args.scenario).map_err(bad)?;
    let controllers: Vec<_> = match &args.controller {
        Some(name) => match scenario.controllers.iter().find(|c| &c.name == name) {
            Some(c) => vec![c.clone()],
            None => {
                let names: Vec<&str> = scenario
                    .controllers
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect();
                return Err(CliError(format!(
                    "--controller: no controller `{}` in the scenario (controllers: {})",
                    args::echo(name),
                    names.join(", ")
                )));
            }
        },
        None => scenario.controllers.clone(),
    };
    if controllers.is_empty() {
        return Err("the scenario defines no controller".into());
    }
    if controllers.len() > 1 && controllers.iter().any(|c| c.name == "verdict") {
        return Err(
            "a controller named `verdict` clashes with the `verdict` key of the JSON report; \
             rename it or pick one with --controller"
                .into(),
        );
    }
    let at = match &args.at {
        Some(s) => args::assignments("--at", s)?,
        None => Vec::new(),
    };
    let criteria = Criteria {
        margin: args.margin,
        margin_uncontrolled: args.margin_uncontrolled,
        tol: args.tol,
        discrete: args.discrete,
    };
    let setup = crate::sim::Setup::new(model.as_ref(), &scenario).map_err(bad)?;
    let mut op = OperatingPoint::at_start(&setup);
    op.apply(&setup, &at).map_err(|e| {
        let m = e.to_string();
        CliError(if m.contains("--at") {
            m
        } else {
            format!("--at: {m}")
        })
    })?;
    let backend = backend_name(&spec_model, args.backend);
    let info_backend = format!("backend: {backend}");

    if args.sweep || args.monte_carlo.is_some() {
        let cases: Vec<Case> = if let Some(n) = args.monte_carlo {
            if n == 0 || n > MAX_MONTE_CARLO {
                return Err(CliError(format!(
                    "--monte-carlo: N = {n} is outside 1..={MAX_MONTE_CARLO}"
                )));
            }
            sweep::monte_carlo(&spec_model, args.uncertainty, n, args.seed)
        } else {
            sweep::grid(&setup)
        };
        let results = sweep::run_cases(
            &spec_model,
            model.as_ref(),
            compiled,
            &scenario,
            &controllers,
            &at,
            &cases,
            &criteria,
        )
        .map_err(bad)?;
        let worst = sweep::worst(&results, &cases, &controllers);
        let pct = fmt::num(args.uncertainty);
        let what = if let Some(n) = args.monte_carlo {
            format!("Monte Carlo: {n} plants with ±{pct}% parameters (seed {}), controller on the nominal model", args.seed)
        } else {
            format!("operating-point sweep: {} points", cases.len())
        };
        if let Some(path) = &args.plot {
            // A title that fits the figure's width (the full description is printed above).
            let title = match args.monte_carlo {
                Some(n) => format!(
                    "Closed-loop poles: {n} plants, ±{pct}% parameters (seed {})",
                    args.seed
                ),
                None => format!("Closed-loop poles: {} operating points", cases.len()),
            };
            let sets: Vec<(String, Vec<(f64, f64)>)> = controllers
                .iter()
                .map(|c| {
                    let pts = results
                        .iter()
                        .filter(|r| r.controller == c.name)
                        .filter_map(|r| r.outcome.as_ref().ok())
                        .flat_map(|s| s.poles.iter().copied())
                        .collect();
                    (c.name.clone(), pts)
                })
                .collect();
            let refs: Vec<(&str, &[(f64, f64)])> = sets
                .iter()
                .map(|(n, p)| (n.as_str(), p.as_slice()))
                .collect();
            crate::plots::pole_map(path, &title, &refs).map_err(bad)?;
        }
        let mut verdict = Verdict::new(if args.monte_carlo.is_some() {
            "every Monte Carlo plant stable"
        } else {
            "every operating point stable"
        });
        for w in &worst {
            verdict.require(w.n_errors == 0, || {
                format!(
                    "controller `{}`: {} of {} cases could not be analysed (first: {})",
                    w.controller,
                    w.n_errors,
                    w.n_cases,
                    w.first_error.as_deref().unwrap_or("-")
                )
            });
            verdict.require(w.n_stable == w.n_cases, || {
                format!(
                    "controller `{}`: stable in {} of {} cases; worst spectral abscissa {} 1/s{} at {}",
                    w.controller,
                    w.n_stable,
                    w.n_cases,
                    fmt::fixed(w.spectral_abscissa, 6),
                    worst_mode_text(&results, w),
                    w.label
                )
            });
        }
        let ok = verdict.pass();
        let report = Report::either(
            args.json,
            || {
                let mut out = String::new();
                let _ = writeln!(out, "{what}");
                for w in &worst {
                    let _ = writeln!(
                        out,
                        "  {}: worst spectral abscissa (every judged mode) {} 1/s{} at {}; max |λ − λ_designed| {:.3e} 1/s; stable {}/{}; errors {}",
                        w.controller, fmt::fixed(w.spectral_abscissa, 6), worst_mode_text(&results, w), w.label, w.max_design_error, w.n_stable, w.n_cases, w.n_errors
                    );
                    let case = &cases[w.case];
                    if !case.params.is_empty() {
                        let nominal = crate::stability::params::uncertain_parameters(&spec_model);
                        let f: Vec<String> = case
                            .params
                            .iter()
                            .zip(&nominal)
                            .map(|((n, v), (_, v0))| format!("{n} ×{:.4}", v / v0))
                            .collect();
                        let _ = writeln!(out, "    {} plant: {}", case.label, f.join(", "));
                    }
                    if let Some(e) = &w.first_error {
                        let _ = writeln!(out, "    first error: {e}");
                    }
                }
                out
            },
            || {
                let m: serde_json::Map<String, serde_json::Value> = worst
                    .iter()
                    .map(|w| {
                        (
                            w.controller.clone(),
                            serde_json::json!({
                                "worst_spectral_abscissa": w.spectral_abscissa,
                                "worst_case": w.label,
                                "worst_mode": worst_summary(&results, w).and_then(|s| s.abscissa_mode.as_ref()).map(|(k, d)| serde_json::json!({"kind": k, "dof": d})),
                                "worst_modes": worst_summary(&results, w).map(|s| s.modes.clone()).unwrap_or_default(),
                                "samples": samples_json(&results, &cases, &w.controller),
                                "max_design_error": w.max_design_error,
                                "n_cases": w.n_cases,
                                "n_stable": w.n_stable,
                                "n_errors": w.n_errors,
                                "first_error": w.first_error,
                            }),
                        )
                    })
                    .collect();
                serde_json::json!({ "backend": backend, "cases": cases.len(), "controllers": m, "stable": ok, "verdict": verdict.to_json() })
            },
        );
        return Ok(report
            .with_verdict(verdict)
            .info(info_backend)
            .info(format!("analysis: {:.3} s", t0.elapsed().as_secs_f64())));
    }

    let controlled: Vec<String> = setup
        .structure
        .controlled
        .iter()
        .map(|&c| setup.dof_names[c].clone())
        .collect();
    let required = match &args.require_margin {
        Some(s) => {
            let v = args::assignments_in("--require-margin", s, "controlled DOF", &controlled)?;
            if let Some((n, m)) = v.iter().find(|(_, m)| *m < 0.0) {
                return Err(CliError(format!(
                    "--require-margin: `{n}={}` is negative",
                    fmt::num(*m)
                )));
            }
            v
        }
        None => Vec::new(),
    };
    let mut all = Vec::new();
    let mut extras = Vec::new();
    for c in &controllers {
        let cl = ClosedLoop::new(model.as_ref(), model.as_ref(), &scenario, c, op.clone())
            .map_err(|e| CliError(format!("controller `{}`: {e}", c.name)))?;
        // A QP loop's designed poles are judged within the slack bias (stability::qp).
        let crit = Criteria {
            tol: crate::stability::qp::design_tolerance(&cl, criteria.tol),
            ..criteria
        };
        let a =
            analyse(&cl, &crit).map_err(|e| CliError(format!("controller `{}`: {e}", c.name)))?;
        ensure_finite_analysis(&a)?;
        let margin = crate::stability::margin::saturation_margins(&cl, &scenario, c)
            .map_err(|e| CliError(format!("controller `{}`: saturation margins: {e}", c.name)))?;
        extras.push(super::stability_extra::Extra::new(&cl, crit.tol, margin));
        all.push(a);
    }
    if let Some(path) = &args.plot {
        let sets: Vec<(String, Vec<(f64, f64)>)> = all
            .iter()
            .map(|a| (a.controller.clone(), a.eigenvalues.clone()))
            .collect();
        let refs: Vec<(&str, &[(f64, f64)])> = sets
            .iter()
            .map(|(n, p)| (n.as_str(), p.as_slice()))
            .collect();
        crate::plots::pole_map(path, "closed-loop poles at the trim", &refs).map_err(bad)?;
    }
    let names: Vec<String> = all.iter().map(|a| format!("`{}`", a.controller)).collect();
    let mut verdict = Verdict::new(format!(
        "closed-loop stability and design match of {}",
        names.join(", ")
    ));
    for a in &all {
        for f in &a.failures {
            verdict.fail(format!("controller `{}`: {f}", a.controller));
        }
        for w in &a.warnings {
            verdict.note(format!("controller `{}`: {w}", a.controller));
        }
        // An analysis that does not pass must give a reason.
        if !a.pass && a.failures.is_empty() {
            verdict.fail(format!("controller `{}` fails", a.controller));
        }
    }
    for (a, e) in all.iter().zip(&extras) {
        e.judge(&a.controller, &required, &mut verdict);
    }
    let report = Report::either(
        args.json,
        || {
            all.iter()
                .zip(&extras)
                .map(|(a, e)| report::to_text(a, args.discrete) + &e.to_text())
                .collect()
        },
        || {
            let mut v = report::to_json_all(&all);
            super::stability_extra::insert_json(&mut v, &all, &extras);
            if let Some(o) = v.as_object_mut() {
                o.insert("verdict".into(), verdict.to_json());
                o.insert("backend".into(), backend.into());
            }
            v
        },
    );
    Ok(report
        .with_verdict(verdict)
        .info(info_backend)
        .info(format!("analysis: {:.3} s", t0.elapsed().as_secs_f64())))
}
