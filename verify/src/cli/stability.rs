//! `fathom stability SPEC SCENARIO [--controller NAME] [--at name=value,...] [--margin M]
//! [--tol T] [--json] [--discrete] [--backend B] [--sweep] [--monte-carlo N --uncertainty PCT
//! --seed S] [--plot FILE.svg]`: linearize the closed loop at its trim and check the
//! eigenvalues against the designed spectrum (see [`crate::stability`]).
//!
//! Exit 0 when every analysed controller passes (every controlled mode has Re λ < −M and is
//! within T·(1 + |λ_d|) of its designed pole; with `--discrete` also |z| < exp(−M dt) for the
//! sampled loop); 1 otherwise (the failing modes are named); 2 on bad input or when the trim
//! or linearization cannot be computed.
//!
//! `--sweep` / `--monte-carlo`: the grid of [`crate::stability::sweep::grid`] or N samples of
//! plant parameters perturbed by ±PCT % (controller on the nominal model); exit 0 when every
//! case is stable (Re λ < −M on the controlled modes; the design match is reported, not
//! required, since a perturbed plant moves the poles), 1 otherwise.
//!
//! JSON (`--json`): one controller as `{"trim", "modes", "spectral_abscissa", "stable", …}`
//! ([`crate::stability::report`]); several as an object keyed by controller name. Sweeps:
//! `{"cases": n, "controllers": {name: {"worst_spectral_abscissa", "worst_case",
//! "max_design_error", "n_stable", "n_errors", "first_error"}}}`. Every JSON object also has
//! `"backend": "compiled" | "interpreter"`, the engine that evaluated the plant.

use crate::backend::Backend;
use crate::stability::analysis::{analyse, Criteria};
use crate::stability::operating::{parse_overrides, OperatingPoint};
use crate::stability::report;
use crate::stability::sweep::{self, Case};
use crate::stability::ClosedLoop;
use std::path::PathBuf;
use std::process::ExitCode;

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
    #[arg(long)]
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
}

fn bad(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(super::EXIT_BAD_INPUT)
}

/// Run `fathom stability`.
pub fn run(args: StabilityArgs) -> ExitCode {
    if !args.margin.is_finite() || !args.tol.is_finite() || args.tol < 0.0 {
        return bad("--margin and --tol must be finite (and --tol >= 0)");
    }
    if !args.uncertainty.is_finite() || !(0.0..100.0).contains(&args.uncertainty) {
        return bad("--uncertainty must be in [0, 100) percent");
    }
    let spec_model = match model_spec::load(&args.spec) {
        Ok(m) => m,
        Err(e) => return bad(e),
    };
    let (model, backend) = match crate::backend::resolve(&spec_model, args.backend) {
        Ok(m) => m,
        Err(e) => return bad(e),
    };
    let compiled = args.backend != Some(Backend::Interpreter);
    let scenario = match crate::scenario::load(&args.scenario) {
        Ok(s) => s,
        Err(e) => return bad(e),
    };
    let controllers: Vec<_> = match &args.controller {
        Some(name) => match scenario.controllers.iter().find(|c| &c.name == name) {
            Some(c) => vec![c.clone()],
            None => {
                let names: Vec<&str> = scenario
                    .controllers
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect();
                return bad(format!(
                    "no controller `{name}` in the scenario (controllers: {})",
                    names.join(", ")
                ));
            }
        },
        None => scenario.controllers.clone(),
    };
    if controllers.is_empty() {
        return bad("the scenario defines no controller");
    }
    let at = match args.at.as_deref().map(parse_overrides).transpose() {
        Ok(v) => v.unwrap_or_default(),
        Err(e) => return bad(e),
    };
    let criteria = Criteria {
        margin: args.margin,
        tol: args.tol,
        discrete: args.discrete,
    };
    let setup = match crate::sim::Setup::new(model.as_ref(), &scenario) {
        Ok(s) => s,
        Err(e) => return bad(e),
    };
    let mut op = OperatingPoint::at_start(&setup);
    if let Err(e) = op.apply(&setup, &at) {
        return bad(e);
    }

    if args.sweep || args.monte_carlo.is_some() {
        let cases: Vec<Case> = if let Some(n) = args.monte_carlo {
            if n == 0 {
                return bad("--monte-carlo needs N >= 1");
            }
            sweep::monte_carlo(&spec_model, args.uncertainty, n, args.seed)
        } else {
            sweep::grid(&setup)
        };
        let results = match sweep::run_cases(
            &spec_model,
            model.as_ref(),
            compiled,
            &scenario,
            &controllers,
            &at,
            &cases,
            &criteria,
        ) {
            Ok(r) => r,
            Err(e) => return bad(e),
        };
        let worst = sweep::worst(&results, &cases, &controllers);
        let what = if let Some(n) = args.monte_carlo {
            format!("Monte Carlo: {n} plants with ±{}% parameters (seed {}), controller on the nominal model", args.uncertainty, args.seed)
        } else {
            format!("operating-point sweep: {} points", cases.len())
        };
        if let Some(path) = &args.plot {
            // A title that fits the figure's width (the full description is printed above).
            let title = match args.monte_carlo {
                Some(n) => format!(
                    "Closed-loop poles: {n} plants, ±{}% parameters (seed {})",
                    args.uncertainty, args.seed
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
            if let Err(e) = crate::plots::pole_map(path, &title, &refs) {
                return bad(e);
            }
        }
        let ok = worst
            .iter()
            .all(|w| w.n_errors == 0 && w.n_stable == w.n_cases);
        if args.json {
            let m: serde_json::Map<String, serde_json::Value> = worst
                .iter()
                .map(|w| {
                    (
                        w.controller.clone(),
                        serde_json::json!({
                            "worst_spectral_abscissa": w.spectral_abscissa,
                            "worst_case": w.label,
                            "max_design_error": w.max_design_error,
                            "n_cases": w.n_cases,
                            "n_stable": w.n_stable,
                            "n_errors": w.n_errors,
                            "first_error": w.first_error,
                        }),
                    )
                })
                .collect();
            println!(
                "{}",
                serde_json::json!({
                    "backend": backend.as_str(),
                    "cases": cases.len(),
                    "controllers": m,
                    "stable": ok
                })
            );
        } else {
            println!("{what}");
            for w in &worst {
                println!(
                    "  {}: worst spectral abscissa {:.6} 1/s at {}; max |λ − λ_designed| {:.3e}; stable {}/{}; errors {}",
                    w.controller, w.spectral_abscissa, w.label, w.max_design_error, w.n_stable, w.n_cases, w.n_errors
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
                    println!("    {} plant: {}", case.label, f.join(", "));
                }
                if let Some(e) = &w.first_error {
                    println!("    first error: {e}");
                }
            }
            println!(
                "verdict: {}",
                if ok {
                    "PASS (every case stable)"
                } else {
                    "FAIL"
                }
            );
        }
        return if ok {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(super::EXIT_FAIL)
        };
    }

    let mut all = Vec::new();
    for c in &controllers {
        let cl = match ClosedLoop::new(model.as_ref(), model.as_ref(), &scenario, c, op.clone()) {
            Ok(cl) => cl,
            Err(e) => return bad(e),
        };
        match analyse(&cl, &criteria) {
            Ok(a) => all.push(a),
            Err(e) => return bad(format!("controller `{}`: {e}", c.name)),
        }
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
        if let Err(e) = crate::plots::pole_map(path, "closed-loop poles at the trim", &refs) {
            return bad(e);
        }
    }
    if args.json {
        let mut v = report::to_json_all(&all);
        if let Some(o) = v.as_object_mut() {
            o.insert("backend".into(), backend.as_str().into());
        }
        println!("{v}");
    } else {
        for a in &all {
            print!("{}", report::to_text(a, args.discrete));
        }
    }
    if all.iter().all(|a| a.pass) {
        ExitCode::SUCCESS
    } else {
        if !args.json {
            for a in all.iter().filter(|a| !a.pass) {
                eprintln!(
                    "controller `{}` fails: {}",
                    a.controller,
                    a.failures.join("; ")
                );
            }
        }
        ExitCode::from(super::EXIT_FAIL)
    }
}
