//! `fathom stability SPEC SCENARIO [--controller NAME] [--at name=value,...] [--margin M]
//! [--tol T] [--json] [--discrete] [--backend B] [--sweep [--sweep-var NAME=LO:HI:N]...]
//! [--monte-carlo N --uncertainty PCT [--uncertainty-group GROUP=PCT,...]
//! [--correlate-weight-buoyancy] --seed S [--sample I]] [--plot FILE.svg]
//! [--require-margin DOF=MIN,...]`: linearize the closed loop at
//! its trim and check the eigenvalues against the designed spectrum (see
//! [`verify::stability`]); report the QP's active set (QP scenarios) and the saturation
//! margins ([`verify::stability::margin`]).
//!
//! With QP allocation the design match tolerance is T widened by the slack bias
//! ([`verify::stability::design_tolerance`]). `--require-margin heave=20,pitch=5` fails the
//! verdict (exit 1) when a listed DOF's disturbance margin (the smaller of the two signs) is
//! below its minimum (N or N·m).
//!
//! Exit 0 when every analysed controller passes: every eigenvalue except the proven free
//! integrators is judged ([`verify::stability::judged`]); every controlled mode has Re λ < −M
//! and is within T·(1 + |λ_d|) of its designed pole (a repeated root as a cluster: its mean
//! within the tolerance, its spread within the m-th-root bound of
//! [`verify::stability::cluster`]); every other mode has Re λ < −M_u (`--margin-uncontrolled`,
//! default 0); with `--discrete` also |z| < exp(−M dt), exp(−M_u dt) for the sampled loop.
//! 1 otherwise (the failing modes are named); 2 on bad input or when the trim or
//! linearization cannot be computed.
//!
//! `--sweep` / `--monte-carlo`: the grid of [`verify::stability::sweep::grid`] (the variables of
//! `--sweep-var`, repeatable, which implies `--sweep`; default
//! [`verify::stability::sweep::default_vars`]) or N samples of plant parameters perturbed by
//! ±PCT % (per group with `--uncertainty-group`, W and B sharing one factor with
//! `--correlate-weight-buoyancy`; [`verify::uncertainty`]), controller on the nominal
//! model. `--sample I` analyses Monte Carlo sample I alone, as the single-point analysis (its
//! seed and factors are the study's). Exit 0 when every
//! case is stable (Re λ < −M on the controlled modes, Re λ < −M_u on every other judged mode;
//! the design match is reported, not required, since a perturbed plant moves the poles), 1
//! otherwise. The two cannot be
//! combined (bad input, exit 2): run them as two commands. N is at most [`MAX_MONTE_CARLO`].
//!
//! JSON (`--json`): one controller as `{"trim", "modes", "spectral_abscissa", "stable", …}`
//! ([`verify::stability::report`]); several as an object keyed by controller name. Sweeps:
//! `{"cases": n, "controllers": {name: {"worst_spectral_abscissa", "worst_case",
//! "worst_mode": {"kind", "dof"}, "worst_modes": [mode of the worst case, with its kind],
//! "max_design_error", "n_stable", "n_errors", "first_error", "samples": [{"case",
//! "spectral_abscissa", "controlled_abscissa", "stable"} or {"case", "error"}, with "seed"
//! for a Monte Carlo sample]}}, "stable"}` (the spectral abscissae over every judged mode),
//! plus `"sweep": [{"name", "values"}]` or `"monte_carlo": {"seed", "uncertainty",
//! "parameters"}`. Every form also
//! carries `"verdict"` ([`verify::Verdict::to_json`]), so a controller may not be
//! named `verdict` when several are analysed.

use super::{args, backend_name, bad, ensure_finite, CliError, Report};
use crate::stability_report as report;
use std::fmt::Write as _;
use std::path::PathBuf;
use verify::fmt;
use verify::stability::ClosedLoop;
use verify::stability::OperatingPoint;
use verify::stability::{self as sweep, Case};
use verify::stability::{analyse, Criteria};
use verify::Backend;
use verify::Verdict;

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
    /// `compiled` (default for a compiled-in spec), `jit` (default otherwise) or `interpreter`.
    #[arg(long)]
    pub backend: Option<Backend>,
    /// Sweep the operating-point grid (default: fixed speeds 5–20 rev/s, the first controlled
    /// rotation's reference at −0.1/0/0.1 rad, the first controlled translation's at 1/5 m).
    #[arg(long, conflicts_with = "monte_carlo")]
    pub sweep: bool,
    /// A sweep variable and its range (repeatable; implies --sweep; replaces the default
    /// grid): a controlled position (`z`, `theta`), `d_<dof>`, `n_<thruster>` or `n_fixed`.
    #[arg(long, value_name = "NAME=LO:HI:N", conflicts_with = "monte_carlo")]
    pub sweep_var: Vec<String>,
    /// Monte Carlo over plant-parameter uncertainty with N samples.
    #[arg(long, value_name = "N")]
    pub monte_carlo: Option<usize>,
    /// Uncertainty of the Monte Carlo, ± percent (uniform): added mass, damping, restoring.
    #[arg(long, value_name = "PCT", default_value_t = 10.0)]
    pub uncertainty: f64,
    /// Per-group ranges, ± percent: `added_mass=20,damping=30,restoring=5,mass_inertia=2`
    /// (mass and inertia are kept unless listed).
    #[arg(long, value_name = "GROUP=PCT,...")]
    pub uncertainty_group: Option<String>,
    /// W and B share one factor (the net buoyancy scales with them).
    #[arg(long)]
    pub correlate_weight_buoyancy: bool,
    /// Seed of the Monte Carlo.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Analyse only sample I of the Monte Carlo, as a single-point analysis.
    #[arg(long, value_name = "I", requires = "monte_carlo")]
    pub sample: Option<usize>,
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
fn ensure_finite_analysis(a: &verify::stability::Analysis) -> Result<(), CliError> {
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
        .map(|r| {
            let mut v = match &r.outcome {
                Ok(s) => serde_json::json!({
                    "case": cases[r.case].label,
                    "spectral_abscissa": s.spectral_abscissa,
                    "controlled_abscissa": s.controlled_abscissa,
                    "stable": s.stable,
                }),
                Err(e) => serde_json::json!({ "case": cases[r.case].label, "error": e }),
            };
            if let (Some((seed, _)), Some(o)) = (&cases[r.case].sample, v.as_object_mut()) {
                o.insert("seed".into(), (*seed).into());
            }
            v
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
    let uncertainty = args::uncertainty(
        args.uncertainty,
        args.uncertainty_group.as_deref(),
        args.correlate_weight_buoyancy,
    )?;
    if let Some(n) = args.monte_carlo {
        if n == 0 || n > MAX_MONTE_CARLO {
            return Err(CliError(format!(
                "--monte-carlo: N = {n} is outside 1..={MAX_MONTE_CARLO}"
            )));
        }
        if let Some(i) = args.sample.filter(|&i| i >= n) {
            return Err(CliError(format!(
                "--sample {i}: the samples of --monte-carlo {n} are 0..={}",
                n - 1
            )));
        }
    }
    let sweep_ranges = args
        .sweep_var
        .iter()
        .map(|s| args::sweep_var(s, sweep::MAX_SWEEP_POINTS))
        .collect::<Result<Vec<_>, _>>()?;
    let t0 = std::time::Instant::now();
    let spec_model = model_spec::load(&args.spec).map_err(bad)?;
    let model = verify::model_on(&spec_model, args.backend).map_err(bad)?;
    let compiled = args.backend != Some(Backend::Interpreter);
    let scenario = verify::scenario::load(&args.scenario).map_err(bad)?;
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
    let setup = verify::sim::Setup::new(model.as_ref(), &scenario).map_err(bad)?;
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

    let sampler = verify::sim::Sampler::new(&spec_model, &uncertainty, args.seed);
    let sweep_on = args.sweep || !args.sweep_var.is_empty();
    if (sweep_on || args.monte_carlo.is_some()) && args.sample.is_none() {
        let vars = if sweep_ranges.is_empty() {
            sweep::default_vars(&setup)
        } else {
            sweep_ranges
                .into_iter()
                .map(|(name, values)| sweep::sweep_var(&setup, &name, values))
                .collect::<Result<Vec<_>, _>>()?
        };
        let cases: Vec<Case> = if let Some(n) = args.monte_carlo {
            (0..n).map(|k| sweep::sample_case(&sampler, k)).collect()
        } else {
            sweep::grid(&vars)?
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
        let pct = uncertainty.describe();
        let what = if let Some(n) = args.monte_carlo {
            format!("Monte Carlo: {n} plants with {pct} parameters (seed {}), controller on the nominal model", args.seed)
        } else {
            format!("operating-point sweep: {} points", cases.len())
        };
        if let Some(path) = &args.plot {
            // A title that fits the figure's width (the full description is printed above).
            let title = match args.monte_carlo {
                Some(n) => format!(
                    "Closed-loop poles: {n} plants, ±{}% parameters (seed {})",
                    fmt::num(args.uncertainty),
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
                    (c.display_name(), pts)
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
                    if let Some((seed, factors)) = &case.sample {
                        let f: Vec<String> = sampler
                            .named_factors(factors)
                            .iter()
                            .map(|(n, f)| format!("{n} ×{f:.4}"))
                            .collect();
                        let _ = writeln!(
                            out,
                            "    {} (seed {seed}; --sample {} reruns it) plant: {}",
                            case.label,
                            w.case,
                            f.join(", ")
                        );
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
                                "worst_mode": worst_summary(&results, w).and_then(|s| s.abscissa_mode.as_ref()).map(|(k, d)| serde_json::json!({"kind": k.as_str(), "dof": d})),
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
                let mut v = serde_json::json!({ "backend": backend, "cases": cases.len(), "controllers": m, "stable": ok, "verdict": verdict.to_json() });
                if let Some(o) = v.as_object_mut() {
                    if args.monte_carlo.is_some() {
                        o.insert(
                            "monte_carlo".into(),
                            serde_json::json!({
                                "seed": args.seed,
                                "uncertainty": sampler.uncertainty,
                                "parameters": sampler.parameters,
                            }),
                        );
                    } else {
                        o.insert(
                            "sweep".into(),
                            vars.iter()
                                .map(|v| serde_json::json!({"name": v.name, "values": v.values}))
                                .collect(),
                        );
                    }
                }
                v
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
    // `--monte-carlo N --sample I`: sample I's perturbed plant, the controller nominal.
    let sample = args.sample.map(|i| sweep::sample_case(&sampler, i));
    let owned_plant = match &sample {
        Some(case) => Some(
            verify::uncertainty::perturbed_plant(&spec_model, compiled, &case.params)
                .map_err(bad)?,
        ),
        None => None,
    };
    let plant: &dyn verify::VehicleModel = owned_plant.as_deref().unwrap_or(model.as_ref());
    let mut all = Vec::new();
    let mut extras = Vec::new();
    for c in &controllers {
        let cl = ClosedLoop::new(plant, model.as_ref(), &scenario, c, op.clone())
            .map_err(|e| CliError(format!("controller `{}`: {e}", c.name)))?;
        // A QP loop's designed poles are judged within the slack bias (stability::qp).
        let crit = Criteria {
            tol: verify::stability::design_tolerance(&cl, criteria.tol),
            ..criteria
        };
        let a =
            analyse(&cl, &crit).map_err(|e| CliError(format!("controller `{}`: {e}", c.name)))?;
        ensure_finite_analysis(&a)?;
        let margin = verify::stability::saturation_margins(&cl, &scenario, c)
            .map_err(|e| CliError(format!("controller `{}`: saturation margins: {e}", c.name)))?;
        extras.push(super::stability_extra::Extra::new(&cl, crit.tol, margin));
        all.push(a);
    }
    if let Some(path) = &args.plot {
        let sets: Vec<(String, Vec<(f64, f64)>)> = all
            .iter()
            .map(|a| {
                let label = controllers
                    .iter()
                    .find(|c| c.name == a.controller)
                    .map_or_else(
                        || crate::plots::display_name(&a.controller),
                        |c| c.display_name(),
                    );
                (label, a.eigenvalues.clone())
            })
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
    let sample_info = sample.as_ref().and_then(|case| {
        let (seed, factors) = case.sample.as_ref()?;
        Some((case.label.clone(), *seed, sampler.named_factors(factors)))
    });
    if let Some((label, seed, _)) = &sample_info {
        verdict.note(format!(
            "Monte Carlo {label} (seed {seed}, {} parameters): the perturbed plant differs \
             from the controller's nominal model, so the design match is not expected",
            uncertainty.describe()
        ));
    }
    for a in &all {
        if sample_info.is_some() {
            // A Monte Carlo sample is judged as the study judges it: stability, not the
            // design match (the failures are reported as notes).
            if !a.stable {
                verdict.fail(format!(
                    "controller `{}`: not stable: spectral abscissa {} 1/s{}",
                    a.controller,
                    fmt::fixed(a.spectral_abscissa, 6),
                    a.abscissa_mode
                        .as_ref()
                        .map(|(k, d)| format!(" ({} {d})", k.as_str()))
                        .unwrap_or_default()
                ));
            }
            for f in &a.failures {
                verdict.note(format!("controller `{}`: {f}", a.controller));
            }
            continue;
        }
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
            let head = match &sample_info {
                Some((label, seed, f)) => format!(
                    "Monte Carlo {label} (seed {seed}) plant: {}\n",
                    f.iter()
                        .map(|(n, f)| format!("{n} ×{f:.4}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                None => String::new(),
            };
            head + &all
                .iter()
                .zip(&extras)
                .map(|(a, e)| report::to_text(a, args.discrete) + &e.to_text())
                .collect::<String>()
        },
        || {
            let mut v = report::to_json_all(&all);
            super::stability_extra::insert_json(&mut v, &all, &extras);
            if let Some(o) = v.as_object_mut() {
                if let Some((label, seed, f)) = &sample_info {
                    o.insert(
                        "sample".into(),
                        serde_json::json!({"case": label, "seed": seed, "factors": f}),
                    );
                }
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
