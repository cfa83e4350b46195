//! `fathom stability SPEC SCENARIO [--controller NAME] [--trim-at T] [--at name=value,...] [--margin M]
//! [--tol T] [--json] [--discrete] [--backend B] [--sweep [--sweep-var NAME=LO:HI:N]...]
//! [--monte-carlo N --uncertainty PCT [--uncertainty-group GROUP=PCT,...]
//! [--correlate-weight-buoyancy] --seed S [--sample I]] [--plot FILE.svg]
//! [--require-margin DOF=MIN,...]`: linearize the closed loop at
//! its trim and check the eigenvalues against the designed spectrum (see
//! [`verify::stability`]); report the QP's active set (QP scenarios) and the saturation
//! margins ([`verify::stability::margin`]). The report begins with the operating point the
//! trim holds: the scenario's references, disturbance and fixed speeds at `--trim-at T`
//! (default the scenario's `trim_at`, else 0 s), with the `--at` overrides (JSON:
//! `operating_point`).
//!
//! With QP allocation the design match tolerance is T widened by the slack bias
//! ([`verify::stability::design_tolerance`]). `--require-margin heave=20,pitch=5` fails the
//! verdict (exit 1) when a listed DOF's disturbance margin (the smaller of the two signs) is
//! below its minimum (N or N·m).
//!
//! Exit 0 when every analysed controller passes (the words of
//! [`verify::stability::Criterion`]): every eigenvalue except the proven free integrators is
//! judged ([`verify::stability::judged`]); "stable": Re λ < 0; "meets margin": every
//! controlled mode Re λ < −M, every other Re λ < −M_u (`--margin-uncontrolled`, default 0);
//! with `--discrete` also |z| < 1, exp(−M dt), exp(−M_u dt) for the sampled loop;
//! "reproduces the design": every controlled mode within T·(1 + |λ_d|) of its designed pole
//! (a repeated root as a cluster: its mean within the tolerance, its spread within the
//! Jordan-block bound of [`verify::stability::cluster`]), judged on the design loop
//! ([`verify::stability::design_loop`]: ideal actuators, no disturbance) when the real loop
//! has motor lag or a disturbance that moves its poles; the real loop's shift from the design
//! is then reported and judged only against `--max-shift B`. 1 otherwise (each failure names
//! the mode, the DOF and the criterion); 2 on bad input or when the trim or linearization
//! cannot be computed.
//!
//! `--sweep` / `--monte-carlo`: the grid of [`verify::stability::sweep::grid`] (the variables of
//! `--sweep-var`, repeatable, which implies `--sweep`; default
//! [`verify::stability::sweep::default_vars`]) or N samples of plant parameters perturbed by
//! ±PCT % (per group with `--uncertainty-group`, W and B sharing one factor with
//! `--correlate-weight-buoyancy`; [`verify::uncertainty`]), controller on the nominal
//! model. `--sample I` analyses Monte Carlo sample I alone, as the single-point analysis (its
//! seed and factors are the study's). Exit 0 when every case is stable and meets the margins,
//! and (a sweep) reproduces the design; a Monte Carlo does not judge the design, since a
//! perturbed plant moves the poles. 1 otherwise, with the worst failure (case, mode, DOF,
//! criterion). The two cannot be
//! combined (bad input, exit 2): run them as two commands. N is at most [`MAX_MONTE_CARLO`].
//!
//! JSON (`--json`): one controller as `{"trim", "modes", "spectral_abscissa", "stable", …}`
//! ([`verify::stability::report`]); several as an object keyed by controller name. Sweeps:
//! `{"cases": n, "controllers": {name: {"worst_spectral_abscissa", "worst_case",
//! "worst_mode": {"kind", "dof"}, "worst_modes": [mode of the worst case, with its kind],
//! "max_design_error", "n_stable", "n_meets_margin", "n_reproduces_design" (null in a Monte
//! Carlo), "n_failed", "worst_failure", "n_errors", "first_error", "samples": [{"case",
//! "spectral_abscissa", "controlled_abscissa", "stable", "meets_margin", "reproduces_design",
//! "pass", "failures"} or {"case", "error"}, with "seed" for a Monte Carlo sample]}},
//! "stable", "meets_margin", "design_judged", "reproduces_design" (null when not judged),
//! "pass"}` (the spectral abscissae over every judged mode),
//! plus `"sweep": [{"name", "values"}]` or `"monte_carlo": {"seed", "uncertainty",
//! "parameters"}`. Every form also
//! carries `"verdict"` ([`verify::Verdict::to_json`]), so a controller may not be
//! named `verdict` when several are analysed.
//!
//! The check itself is [`verify::stability::check_point`] / [`verify::stability::check_study`];
//! this module parses the arguments, plots and formats their results.

use super::{args, backend_name, bad, CliError, Report};
use crate::stability_extra as extra;
use crate::stability_report as report;
use std::fmt::Write as _;
use std::path::PathBuf;
use verify::fmt;
use verify::scenario::{ControllerSpec, Scenario};
use verify::sim::{Sampler, Setup};
use verify::stability::{self as sweep, abscissa_mode_text, worst_summary, Case};
use verify::stability::{check_point, check_study, CheckInput, PointCheck, Study, StudyCheck};
use verify::stability::{Criteria, OperatingPoint};
use verify::uncertainty::Uncertainty;
use verify::Backend;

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
    /// The time (s) whose references, disturbance and fixed speeds define the operating point
    /// (the trim holds those references against that disturbance); `--at` then overrides.
    /// Default: the scenario's `trim_at`, else 0.
    #[arg(long, value_name = "T")]
    pub trim_at: Option<f64>,
    /// Stability margin M: controlled modes need Re λ < −M (1/s).
    #[arg(long, default_value_t = 0.0)]
    pub margin: f64,
    /// Margin M_u of every other judged mode (uncontrolled): Re λ < −M_u (1/s). Default 0
    /// (asymptotically stable); only proven free integrators are exempt.
    #[arg(long, default_value_t = 0.0, value_name = "M_U")]
    pub margin_uncontrolled: f64,
    /// Relative+absolute tolerance of the designed-pole match, judged on the design loop
    /// (ideal actuators, no disturbance): |λ − λ_d| ≤ T·(1 + |λ_d|).
    #[arg(long, default_value_t = 1e-6)]
    pub tol: f64,
    /// Bound the real loop's shift from the designed poles (motor lag, disturbance):
    /// |λ − λ_d| ≤ B·(1 + |λ_d|) per controlled mode. Default: reported, not judged.
    #[arg(long, value_name = "B")]
    pub max_shift: Option<f64>,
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

/// " (uncontrolled surge)": the kind and DOF of the worst case's abscissa mode.
fn worst_mode_text(results: &[sweep::CaseResult], w: &sweep::Worst) -> String {
    abscissa_mode_text(worst_summary(results, w).and_then(|s| s.abscissa_mode.as_ref()))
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
                    "meets_margin": s.meets_margin,
                    "reproduces_design": s.reproduces_design,
                    "pass": s.pass,
                    "failures": s.failures,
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

/// The verdict's criteria from `--margin`, `--margin-uncontrolled`, `--tol`, `--discrete`.
fn criteria(args: &StabilityArgs) -> Criteria {
    Criteria {
        margin: args.margin,
        margin_uncontrolled: args.margin_uncontrolled,
        tol: args.tol,
        discrete: args.discrete,
        max_shift: args.max_shift,
        ..Criteria::default()
    }
}

/// The `--sweep-var` ranges: each variable's name and values.
type SweepRanges = Vec<(String, Vec<f64>)>;

/// Check the numeric arguments; the uncertainty model and the `--sweep-var` ranges.
fn validate(args: &StabilityArgs) -> Result<(Uncertainty, SweepRanges), CliError> {
    criteria(args).check().map_err(|e| {
        CliError(format!(
            "--margin, --margin-uncontrolled, --tol, --max-shift: {e}"
        ))
    })?;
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
    Ok((uncertainty, sweep_ranges))
}

/// The controllers `--controller` selects (default: all of the scenario's).
fn select_controllers(
    args: &StabilityArgs,
    scenario: &Scenario,
) -> Result<Vec<ControllerSpec>, CliError> {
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
    Ok(controllers)
}

/// The scenario's operating point at `--trim-at` with the `--at` overrides.
fn operating_point(
    setup: &Setup,
    t: f64,
    duration: f64,
    at: &[(String, f64)],
) -> Result<OperatingPoint, CliError> {
    if !(t.is_finite() && (0.0..=duration).contains(&t)) {
        return Err(CliError(format!(
            "--trim-at {}: must be a time within the scenario, 0 to {} s",
            fmt::num(t),
            fmt::num(duration)
        )));
    }
    let mut op = OperatingPoint::at_time(setup, t);
    op.apply(setup, at).map_err(|e| {
        let m = e.to_string();
        CliError(if m.contains("--at") {
            m
        } else {
            format!("--at: {m}")
        })
    })?;
    Ok(op)
}

/// The study `--sweep` / `--sweep-var` / `--monte-carlo` asks for (none with `--sample`).
fn study(
    args: &StabilityArgs,
    setup: &Setup,
    sweep_ranges: SweepRanges,
) -> Result<Option<Study>, CliError> {
    let sweep_on = args.sweep || !args.sweep_var.is_empty();
    if !(sweep_on || args.monte_carlo.is_some()) || args.sample.is_some() {
        return Ok(None);
    }
    let vars = if sweep_ranges.is_empty() {
        sweep::default_vars(setup)
    } else {
        sweep_ranges
            .into_iter()
            .map(|(name, values)| sweep::sweep_var(setup, &name, values))
            .collect::<Result<Vec<_>, _>>()?
    };
    Ok(Some(match args.monte_carlo {
        Some(n) => Study::MonteCarlo(n),
        None => Study::Sweep(vars),
    }))
}

/// Run `fathom stability`.
pub fn run(args: StabilityArgs) -> Result<Report, CliError> {
    let (uncertainty, sweep_ranges) = validate(&args)?;
    let t0 = std::time::Instant::now();
    let spec_model = model_spec::load(&args.spec).map_err(bad)?;
    let model = verify::model_on(&spec_model, args.backend).map_err(bad)?;
    let scenario = verify::scenario::load(&args.scenario).map_err(bad)?;
    let controllers = select_controllers(&args, &scenario)?;
    let at = match &args.at {
        Some(s) => args::assignments("--at", s)?,
        None => Vec::new(),
    };
    let setup = Setup::new(model.as_ref(), &scenario).map_err(bad)?;
    let trim_at = args.trim_at.or(scenario.trim_at).unwrap_or(0.0);
    let op = operating_point(&setup, trim_at, scenario.duration, &at)?;
    let held = Held::new(&setup, &op, trim_at, &at);
    let backend = backend_name(&spec_model, args.backend);
    let sampler = Sampler::new(&spec_model, &uncertainty, args.seed);
    let input = CheckInput {
        spec: &spec_model,
        model: model.as_ref(),
        compiled: args.backend != Some(Backend::Interpreter),
        scenario: &scenario,
        controllers: &controllers,
        at: &at,
        operating_point: &op,
        criteria: criteria(&args),
        sampler: &sampler,
    };
    let report = match study(&args, &setup, sweep_ranges)? {
        Some(study) => {
            let check = check_study(&input, &study).map_err(bad)?;
            plot_study(&args, &controllers, &check)?;
            study_report(&args, &sampler, &study, check, backend, &held)
        }
        None => {
            let required = required_margins(&args, &setup)?;
            let check = check_point(&input, args.sample, &required).map_err(bad)?;
            plot_point(&args, &controllers, &check)?;
            point_report(&args, check, backend, &held)
        }
    };
    Ok(report
        .info(format!("backend: {backend}"))
        .info(format!("analysis: {:.3} s", t0.elapsed().as_secs_f64())))
}

/// `--plot`: the poles of every case, one set per controller.
fn plot_study(
    args: &StabilityArgs,
    controllers: &[ControllerSpec],
    check: &StudyCheck,
) -> Result<(), CliError> {
    let Some(path) = &args.plot else {
        return Ok(());
    };
    // A title that fits the figure's width (the full description is printed above).
    let title = match args.monte_carlo {
        Some(n) => format!(
            "Closed-loop poles: {n} plants, ±{}% parameters (seed {})",
            fmt::num(args.uncertainty),
            args.seed
        ),
        None => format!("Closed-loop poles: {} operating points", check.cases.len()),
    };
    let sets: Vec<(String, Vec<(f64, f64)>)> = controllers
        .iter()
        .map(|c| {
            let pts = check
                .results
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
    crate::plots::pole_map(path, &title, &refs).map_err(bad)
}

/// The text of a study: what it covers, then each controller's worst case.
fn study_text(args: &StabilityArgs, sampler: &Sampler, check: &StudyCheck) -> String {
    let cases = &check.cases;
    let mut out = String::new();
    let _ = match args.monte_carlo {
        Some(n) => writeln!(
            out,
            "Monte Carlo: {n} plants with {} parameters (seed {}), controller on the nominal model",
            sampler.uncertainty.describe(),
            args.seed
        ),
        None => writeln!(out, "operating-point sweep: {} points", cases.len()),
    };
    for w in &check.worst {
        let _ = writeln!(
            out,
            "  {}: worst spectral abscissa (every judged mode) {} 1/s{} at {}; max |λ − λ_designed| {:.3e} 1/s; stable {}/{}, meets margin {}/{}{}; errors {}",
            w.controller, fmt::fixed(w.spectral_abscissa, 6), worst_mode_text(&check.results, w), w.label, w.max_design_error, w.n_stable, w.n_cases, w.n_meets_margin, w.n_cases,
            w.n_reproduces_design.map(|n| format!(", reproduces the design {n}/{}", w.n_cases)).unwrap_or_default(), w.n_errors
        );
        if let Some(f) = &w.worst_failure {
            let _ = writeln!(out, "    worst failure: {f}");
        }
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
}

/// The JSON of a study (module doc).
fn study_json(
    args: &StabilityArgs,
    sampler: &Sampler,
    study: &Study,
    check: &StudyCheck,
    backend: &str,
) -> serde_json::Value {
    let (results, cases) = (&check.results, &check.cases);
    let m: serde_json::Map<String, serde_json::Value> = check
        .worst
        .iter()
        .map(|w| {
            (
                w.controller.clone(),
                serde_json::json!({
                    "worst_spectral_abscissa": w.spectral_abscissa,
                    "worst_case": w.label,
                    "worst_mode": worst_summary(results, w).and_then(|s| s.abscissa_mode.as_ref()).map(|(k, d)| serde_json::json!({"kind": k.as_str(), "dof": d})),
                    "worst_modes": worst_summary(results, w).map(|s| s.modes.clone()).unwrap_or_default(),
                    "samples": samples_json(results, cases, &w.controller),
                    "max_design_error": w.max_design_error,
                    "n_cases": w.n_cases,
                    "n_stable": w.n_stable,
                    "n_meets_margin": w.n_meets_margin,
                    "n_reproduces_design": w.n_reproduces_design,
                    "n_failed": w.n_failed,
                    "worst_failure": w.worst_failure,
                    "n_errors": w.n_errors,
                    "first_error": w.first_error,
                }),
            )
        })
        .collect();
    let verdict = &check.verdict;
    let all = |f: fn(&sweep::Worst) -> bool| check.worst.iter().all(f);
    let mut v = serde_json::json!({
        "backend": backend, "cases": cases.len(), "controllers": m,
        "stable": all(|w| w.n_errors == 0 && w.n_stable == w.n_cases),
        "meets_margin": all(|w| w.n_errors == 0 && w.n_meets_margin == w.n_cases),
        // A Monte Carlo does not judge the design (`design_judged` false, this field null).
        "design_judged": matches!(study, Study::Sweep(_)),
        "reproduces_design": match study {
            Study::Sweep(_) => serde_json::json!(all(|w| w.n_errors == 0 && w.n_reproduces_design == Some(w.n_cases))),
            Study::MonteCarlo(_) => serde_json::Value::Null,
        },
        "pass": verdict.pass(),
        "verdict": verdict.to_json() });
    if let Some(o) = v.as_object_mut() {
        match study {
            Study::MonteCarlo(_) => {
                o.insert(
                    "monte_carlo".into(),
                    serde_json::json!({
                        "seed": args.seed,
                        "uncertainty": sampler.uncertainty,
                        "parameters": sampler.parameters,
                    }),
                );
            }
            Study::Sweep(vars) => {
                o.insert(
                    "sweep".into(),
                    vars.iter()
                        .map(|v| serde_json::json!({"name": v.name, "values": v.values}))
                        .collect(),
                );
            }
        }
    }
    v
}

/// The report of a study.
fn study_report(
    args: &StabilityArgs,
    sampler: &Sampler,
    study: &Study,
    check: StudyCheck,
    backend: &str,
    held: &Held,
) -> Report {
    Report::either(
        args.json,
        || held.text("base operating point") + &study_text(args, sampler, &check),
        || held.insert(study_json(args, sampler, study, &check, backend)),
    )
    .with_verdict(check.verdict)
}

/// What the trim holds (the operating point), for the report: its time, the `--at`
/// overrides and the values.
struct Held {
    t: f64,
    at: Vec<(String, f64)>,
    description: String,
    json: serde_json::Value,
}

impl Held {
    fn new(setup: &Setup, op: &OperatingPoint, t: f64, at: &[(String, f64)]) -> Self {
        let named = |pairs: Vec<(String, f64)>| {
            serde_json::Value::Object(pairs.into_iter().map(|(k, v)| (k, v.into())).collect())
        };
        let refs = setup
            .structure
            .controlled
            .iter()
            .map(|&c| (setup.state_names[c].clone(), op.eta_d[c]))
            .collect();
        let dist = (0..setup.nd)
            .map(|i| (setup.dof_names[i].clone(), op.d0[i]))
            .collect();
        let fixed = setup
            .thruster_names
            .iter()
            .zip(&op.fixed_speed)
            .filter_map(|(n, f)| f.map(|v| (n.clone(), v)))
            .collect();
        let json = serde_json::json!({
            "t": t,
            "at": named(at.to_vec()),
            "references": named(refs),
            "disturbance": named(dist),
            "fixed_speeds": named(fixed),
        });
        Held {
            t,
            at: at.to_vec(),
            description: op.describe(setup),
            json,
        }
    }

    /// `<what> (t = T s[, with --at]): …` and a newline.
    fn text(&self, what: &str) -> String {
        let with = if self.at.is_empty() {
            ""
        } else {
            ", with --at"
        };
        format!(
            "{what} (t = {} s{with}): {}\n",
            fmt::num(self.t),
            self.description
        )
    }

    /// `v` with an `operating_point` field.
    fn insert(&self, mut v: serde_json::Value) -> serde_json::Value {
        if let Some(o) = v.as_object_mut() {
            o.insert("operating_point".into(), self.json.clone());
        }
        v
    }
}

/// `--require-margin`: the minimum disturbance margin per controlled DOF (N or N·m).
fn required_margins(args: &StabilityArgs, setup: &Setup) -> Result<Vec<(String, f64)>, CliError> {
    let Some(s) = &args.require_margin else {
        return Ok(Vec::new());
    };
    let controlled: Vec<String> = setup
        .structure
        .controlled
        .iter()
        .map(|&c| setup.dof_names[c].clone())
        .collect();
    let v = args::assignments_in("--require-margin", s, "controlled DOF", &controlled)?;
    if let Some((n, m)) = v.iter().find(|(_, m)| *m < 0.0) {
        return Err(CliError(format!(
            "--require-margin: `{n}={}` is negative",
            fmt::num(*m)
        )));
    }
    Ok(v)
}

/// `--plot`: the poles at the trim, one set per controller.
fn plot_point(
    args: &StabilityArgs,
    controllers: &[ControllerSpec],
    check: &PointCheck,
) -> Result<(), CliError> {
    let Some(path) = &args.plot else {
        return Ok(());
    };
    let sets: Vec<(String, Vec<(f64, f64)>)> = check
        .controllers
        .iter()
        .map(|c| {
            let a = &c.analysis;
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
    crate::plots::pole_map(path, "closed-loop poles at the trim", &refs).map_err(bad)
}

/// The text of a single-point check: the sample's plant (`--sample`), then each controller.
fn point_text(args: &StabilityArgs, check: &PointCheck) -> String {
    let head = match &check.sample {
        Some(s) => format!(
            "Monte Carlo {} (seed {}) plant: {}\n",
            s.label,
            s.seed,
            s.factors
                .iter()
                .map(|(n, f)| format!("{n} ×{f:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        None => String::new(),
    };
    head + &check
        .controllers
        .iter()
        .map(|c| {
            let error = if c.design_loop.is_some() {
                "shift"
            } else {
                "error"
            };
            report::to_text(&c.analysis, args.discrete, error)
                + &extra::to_text(c)
                + &extra::verdict_text(c, &criteria(args), check.sample.is_some())
        })
        .collect::<String>()
}

/// The JSON of a single-point check (module doc).
fn point_json(check: &PointCheck, backend: &str) -> serde_json::Value {
    let all: Vec<_> = check
        .controllers
        .iter()
        .map(|c| c.analysis.clone())
        .collect();
    let mut v = report::to_json_all(&all);
    extra::insert_json(&mut v, &check.controllers);
    if let Some(o) = v.as_object_mut() {
        if let Some(s) = &check.sample {
            o.insert(
                "sample".into(),
                serde_json::json!({"case": s.label, "seed": s.seed, "factors": s.factors}),
            );
        }
        o.insert("verdict".into(), check.verdict.to_json());
        o.insert("backend".into(), backend.into());
    }
    v
}

/// The report of a single-point check.
fn point_report(args: &StabilityArgs, check: PointCheck, backend: &str, held: &Held) -> Report {
    Report::either(
        args.json,
        || held.text("operating point") + &point_text(args, &check),
        || held.insert(point_json(&check, backend)),
    )
    .with_verdict(check.verdict)
}
