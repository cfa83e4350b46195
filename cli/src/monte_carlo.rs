//! `fathom simulate SPEC SCENARIO --monte-carlo N [--uncertainty PCT] [--seed S]
//! [--shard K/M] [--out DIR] [--json]`: N closed-loop simulations on perturbed plants
//! ([`verify::sim::monte_carlo`]), in parallel, with a progress bar on a terminal.
//!
//! Text: per controller, the completed and failed samples and min / percentiles / max / mean
//! of every index, and the worst sample (largest J_E) with its seed and the parameter factors
//! farthest from 1. `--json`: the [`Study`] (key, range, summary, every sample) plus
//! `"backend"` and `"timing"`; these files are what `fathom merge` joins. `--out DIR`: one
//! histogram per index, `DIR/monte_carlo_<index>.svg`, every controller on one axis.

use super::simulate::{Run, SimulateArgs};
use super::{bad, CliError, Report};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use verify::fmt;
use verify::metrics;
use verify::sim::Setup;
use verify::sim::{self as monte_carlo, Outcome, Shard, Study, MAX_SAMPLES};
use verify::sim::{run_on_plant_until_failure, Plant, SimError, SimLog, Stopped};
use verify::uncertainty::Uncertainty;
use verify::Backend;

/// Check N and read the uncertainty of `args` (`--uncertainty`, `--uncertainty-group`,
/// `--correlate-weight-buoyancy`).
fn check_args(args: &SimulateArgs, n: usize) -> Result<Uncertainty, CliError> {
    if n == 0 || n > MAX_SAMPLES {
        return Err(CliError(format!(
            "--monte-carlo {n}: the sample count must be in 1..={MAX_SAMPLES}"
        )));
    }
    Ok(super::args::uncertainty(
        args.uncertainty,
        args.uncertainty_group.as_deref(),
        args.correlate_weight_buoyancy,
    )?)
}

/// Load the spec (validated model and the controllers' model on the chosen backend) and the
/// scenario.
fn load(
    args: &SimulateArgs,
) -> Result<
    (
        model_spec::Model,
        Box<dyn verify::VehicleModel>,
        Backend,
        verify::scenario::Scenario,
    ),
    CliError,
> {
    let model = model_spec::load(&args.spec).map_err(bad)?;
    let (nominal, backend) = verify::resolve_backend(&model, args.backend).map_err(bad)?;
    let scenario = verify::scenario::load(&args.scenario).map_err(bad)?;
    Ok((model, nominal, backend, scenario))
}

/// `--monte-carlo N --sample I`: sample I's plant, every controller, as ordinary runs. A run
/// that fails keeps its log up to the failure and the failure ([`Run::failure`]); a plant
/// that cannot be built fails every controller before the run (no rows).
pub fn run_sample(
    args: &SimulateArgs,
    n: usize,
    i: usize,
) -> Result<super::simulate::Loaded, CliError> {
    let uncertainty = check_args(args, n)?;
    if i >= n {
        return Err(CliError(format!(
            "--sample {i}: the samples of --monte-carlo {n} are 0..={}",
            n - 1
        )));
    }
    let (model, nominal, backend, scenario) = load(args)?;
    let key = monte_carlo::study_key(&model, &scenario, n, &uncertainty, args.seed);
    let (_, factors) = key.sampler.sample(i);
    let setup = Setup::new(nominal.as_ref(), &scenario).map_err(bad)?;
    let energy = metrics::EnergySource::of(&model);
    let sampled = monte_carlo::sample_plant(
        &model,
        &scenario,
        &key,
        &factors,
        backend != Backend::Interpreter,
    );
    let mut runs = Vec::new();
    for c in &scenario.controllers {
        let ctrl = verify::sim::build_controller(c, &setup).map_err(bad)?;
        let (plant, plant_setup) = match &sampled {
            Ok((p, ps)) => (p, ps),
            Err(e) => {
                let log = SimLog {
                    controller: c.name.clone(),
                    ..SimLog::default()
                };
                runs.push(Run {
                    metrics: metrics::compute_with(&log, &energy),
                    log,
                    failure: Some(SimError::Setup(format!("the sample's plant: {e}"))),
                });
                continue;
            }
        };
        let p = Plant {
            model: plant.as_ref(),
            setup: plant_setup,
        };
        let (log, failure) = match run_on_plant_until_failure(
            nominal.as_ref(),
            &setup,
            p,
            ctrl.as_ref(),
            scenario.evaluation,
        ) {
            Ok(log) => (log, None),
            Err(Stopped { error, log }) => {
                let log = log.map_or_else(
                    || SimLog {
                        controller: c.name.clone(),
                        ..SimLog::default()
                    },
                    |l| *l,
                );
                (log, Some(error))
            }
        };
        let r = Run {
            metrics: metrics::compute_with(&log, &energy),
            log,
            failure,
        };
        if r.failure.is_none() {
            super::simulate::check_finite(&r)?;
        }
        runs.push(r);
    }
    Ok(super::simulate::Loaded {
        scenario,
        runs,
        backend,
        model: nominal,
    })
}

/// Run the Monte Carlo study of `args`.
pub fn run(args: &SimulateArgs) -> Result<Report, CliError> {
    let n = args.monte_carlo.unwrap_or(0);
    let uncertainty = check_args(args, n)?;
    let shard = match &args.shard {
        Some(s) => super::args::shard(s)?,
        None => Shard::ALL,
    };
    let t0 = std::time::Instant::now();
    let (model, nominal, backend, scenario) = load(args)?;
    let key = monte_carlo::study_key(&model, &scenario, n, &uncertainty, args.seed);
    let (start, end) = shard.range(n);
    let bar = indicatif::ProgressBar::with_draw_target(
        Some((end - start) as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:40}] {pos}/{len} samples, {elapsed} elapsed, ETA {eta}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message("monte carlo");
    let study = monte_carlo::run_study(
        &model,
        nominal.as_ref(),
        &scenario,
        key,
        shard,
        backend != Backend::Interpreter,
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    let elapsed = t0.elapsed().as_secs_f64();
    let info = vec![
        format!("backend: {}", backend.as_str()),
        format!("monte carlo: {} samples in {elapsed:.3} s", end - start),
    ];
    let written = match &args.out {
        Some(dir) => write_histograms(&study, Some(&scenario), dir)?,
        None => Vec::new(),
    };
    Ok(Report::written(
        args.json,
        &written,
        info,
        || render_text(&study),
        || study_json(&study, backend.as_str(), elapsed),
    ))
}

/// The `--json` document of a study: the [`Study`] plus `"backend"` and
/// `"timing": {"elapsed_s"}`.
pub fn study_json(study: &Study, backend: &str, elapsed_s: f64) -> serde_json::Value {
    let mut v = serde_json::to_value(study).unwrap_or(serde_json::Value::Null);
    if let Some(o) = v.as_object_mut() {
        o.insert("backend".into(), backend.into());
        o.insert(
            "timing".into(),
            serde_json::json!({ "elapsed_s": elapsed_s }),
        );
    }
    v
}

/// One histogram per index: `dir/monte_carlo_<index>.svg`, each controller named by the
/// scenario's display name when the scenario is at hand (else [`crate::plots::display_name`]:
/// `fathom merge` has only the study).
pub fn write_histograms(
    study: &Study,
    scenario: Option<&verify::scenario::Scenario>,
    dir: &Path,
) -> Result<Vec<PathBuf>, CliError> {
    let mut written = Vec::new();
    for (m, name) in study.study.metrics.iter().enumerate() {
        let columns: Vec<Vec<f64>> = (0..study.study.controllers.len())
            .map(|c| {
                study
                    .samples
                    .iter()
                    .filter_map(|s| match s.outcomes.get(c) {
                        Some(Outcome::Ok { values, .. }) => values.get(m).copied(),
                        _ => None,
                    })
                    .collect()
            })
            .collect();
        let legend: Vec<String> = study
            .study
            .controllers
            .iter()
            .map(|c| {
                scenario
                    .and_then(|s| s.controllers.iter().find(|x| &x.name == c))
                    .map_or_else(|| crate::plots::display_name(c), |x| x.display_name())
            })
            .collect();
        let sets: Vec<(&str, &[f64])> = legend
            .iter()
            .map(String::as_str)
            .zip(columns.iter().map(Vec::as_slice))
            .collect();
        if sets.iter().all(|(_, v)| v.is_empty()) {
            continue;
        }
        let path = dir.join(format!("monte_carlo_{name}.svg"));
        let title = format!(
            "{}: {} over {} plants ({}, seed {})",
            study.study.scenario,
            display_name(name),
            study.samples.len(),
            study.study.sampler.uncertainty.describe(),
            study.study.sampler.seed
        );
        crate::plots::histogram(&path, &title, &display_name(name), &sets).map_err(bad)?;
        written.push(path);
    }
    Ok(written)
}

/// The label and unit of an index name.
fn display_name(name: &str) -> String {
    match name {
        "J_z" => "J_z (m·s)".into(),
        "J_theta" => "J_θ (deg·s)".into(),
        "J_E" => "J_E (m·s + deg·s)".into(),
        "E_total_kWs" => "E_total (kW·s)".into(),
        other => match other.strip_prefix("J_") {
            Some(dof) => format!("{other} ({})", metrics::tracking_unit(dof)),
            None => other.into(),
        },
    }
}

/// Failed samples listed one by one in the text report (all of them are in the JSON).
const MAX_LISTED_FAILURES: usize = 10;

/// The five parameter factors farthest from 1, as text (`Z_ww ×0.902, …`).
fn farthest(factors: &[(String, f64)]) -> String {
    let mut far: Vec<&(String, f64)> = factors.iter().collect();
    far.sort_by(|a, b| (b.1 - 1.0).abs().total_cmp(&(a.1 - 1.0).abs()));
    far.iter()
        .take(5)
        .map(|(p, f)| format!("{p} ×{}", fmt::fixed(*f, 3)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The text report of a study.
pub fn render_text(study: &Study) -> String {
    let k = &study.study;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "monte carlo: {} of `{}` on `{}`, samples {}..{} of {} ({}, seed {})",
        k.controllers.join(", "),
        k.scenario,
        k.vehicle,
        study.range.0,
        study.range.1,
        k.samples,
        k.sampler.uncertainty.describe(),
        k.sampler.seed
    );
    for s in &study.summary {
        let counts: Vec<String> = s
            .failure_counts
            .iter()
            .map(|(kind, n)| format!("{n} {kind}"))
            .collect();
        let _ = writeln!(
            out,
            "{}: {} completed, {} failed{}",
            s.controller,
            s.n_ok,
            s.n_failed,
            if counts.is_empty() {
                String::new()
            } else {
                format!(" ({})", counts.join(", "))
            }
        );
        if s.n_saturated > 0 {
            let _ = writeln!(
                out,
                "  {} of them reached a thruster's speed limit (clamped there; longest {} s)",
                s.n_saturated,
                fmt::fixed(s.max_saturated_s, 2)
            );
        }
        for f in s.failures.iter().take(MAX_LISTED_FAILURES) {
            let when = match f.t {
                Some(t) => format!("at t = {} s", fmt::fixed(t, 3)),
                None => "before the run".to_string(),
            };
            let _ = writeln!(
                out,
                "  failed: sample {} (seed {}), {} {when}: {}",
                f.index, f.seed, f.kind, f.error
            );
            let _ = writeln!(
                out,
                "    factors farthest from 1: {} (rerun with --sample {})",
                farthest(&f.factors),
                f.index
            );
        }
        if s.failures.len() > MAX_LISTED_FAILURES {
            let _ = writeln!(
                out,
                "  … and {} more failed samples (every one in the --json report)",
                s.failures.len() - MAX_LISTED_FAILURES
            );
        }
        if !s.stats.is_empty() {
            let _ = writeln!(
                out,
                "  {:<22} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
                "index", "min", "p5", "median", "p95", "max", "mean"
            );
        }
        for (name, st) in &s.stats {
            let f = |v: f64| fmt::fixed(v, 3);
            let _ = writeln!(
                out,
                "  {:<22} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}",
                display_name(name),
                f(st.min),
                f(st.p05),
                f(st.p50),
                f(st.p95),
                f(st.max),
                f(st.mean)
            );
        }
        if let Some(w) = &s.worst {
            let _ = writeln!(
                out,
                "  worst: sample {} (seed {}), J_E = {}; factors farthest from 1: {} \
                 (rerun with --sample {})",
                w.index,
                w.seed,
                fmt::fixed(w.j_e, 3),
                farthest(&w.factors),
                w.index
            );
        }
    }
    out
}
