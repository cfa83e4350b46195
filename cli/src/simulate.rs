//! `fathom simulate SPEC SCENARIO [--out DIR] [--json] [--backend B]`: run every controller
//! of a scenario on a vehicle and print the performance indices (Eq. 32–33).
//!
//! With `--monte-carlo N [--uncertainty PCT] [--uncertainty-group GROUP=PCT,...]
//! [--correlate-weight-buoyancy] [--seed S] [--shard K/M]` it runs N closed-loop
//! simulations on perturbed plants instead (`monte_carlo`); with `--sample I` (and the
//! same N, PCT, S) only sample I, reported as one ordinary run (CSV and figures with `--out`).

use super::{CliError, Report};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use verify::fmt;
use verify::metrics::{self, Metrics};
use verify::scenario::Scenario;
use verify::sim::SimLog;
use verify::Backend;
use verify::VehicleModel;

/// Arguments of `fathom simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Vehicle spec (TOML).
    pub spec: PathBuf,
    /// Scenario (TOML, see `verify::scenario`).
    pub scenario: PathBuf,
    /// Directory for the CSV time series (one `<controller>.csv` per controller, every 0.1 s).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// `compiled` (default for a compiled-in spec), `jit` (default otherwise) or `interpreter`.
    #[arg(long)]
    pub backend: Option<Backend>,
    /// Monte Carlo: N simulations on plants with perturbed parameters (controllers on the
    /// nominal model).
    #[arg(long, value_name = "N")]
    pub monte_carlo: Option<usize>,
    /// Uncertainty of the Monte Carlo, ± percent (uniform).
    #[arg(
        long,
        value_name = "PCT",
        default_value_t = 10.0,
        requires = "monte_carlo"
    )]
    pub uncertainty: f64,
    /// Per-group ranges of the Monte Carlo, ± percent:
    /// `added_mass=20,damping=30,restoring=5,mass_inertia=2` (mass and inertia are kept unless
    /// listed; [`verify::uncertainty`]).
    #[arg(long, value_name = "GROUP=PCT,...", requires = "monte_carlo")]
    pub uncertainty_group: Option<String>,
    /// W and B share one factor in the Monte Carlo (the net buoyancy scales with them).
    #[arg(long, requires = "monte_carlo")]
    pub correlate_weight_buoyancy: bool,
    /// Seed of the Monte Carlo.
    #[arg(long, default_value_t = 1, requires = "monte_carlo")]
    pub seed: u64,
    /// Run only the K-th of M equal sample ranges (1-based; merge the `--json` outputs with
    /// `fathom merge`).
    #[arg(
        long,
        value_name = "K/M",
        requires = "monte_carlo",
        conflicts_with = "sample"
    )]
    pub shard: Option<String>,
    /// Run only sample I of the Monte Carlo, as one ordinary simulation (to look at a case).
    #[arg(long, value_name = "I", requires = "monte_carlo")]
    pub sample: Option<usize>,
}

/// One controller's run and its indices.
pub struct Run {
    pub log: SimLog,
    pub metrics: Metrics,
    /// Why the run stopped before its end (a Monte Carlo sample rerun with `--sample`): then
    /// `log` holds the steps before the failure and `metrics` are its indices up to there.
    pub failure: Option<verify::sim::SimError>,
}

/// Simulate every controller of `scenario` on `model`.
/// Every index is checked finite ([`check_finite`]): a non-finite index of a finite scenario
/// (e.g. a 1e307 m reference) is an error naming the quantity.
/// `energy` says where each thruster's power comes from (shaft 2πnQ or a power table).
pub fn run_all(
    model: &dyn VehicleModel,
    scenario: &Scenario,
    energy: &metrics::EnergySource,
) -> Result<Vec<Run>, String> {
    let logs = verify::sim::simulate_all(model, scenario).map_err(|e| e.to_string())?;
    let runs: Vec<Run> = logs
        .into_iter()
        .map(|log| Run {
            metrics: metrics::compute_with(&log, energy),
            log,
            failure: None,
        })
        .collect();
    for r in &runs {
        check_finite(r)?;
    }
    Ok(runs)
}

/// Refuse a run whose indices (tracking integrals, J_E, E_total, the final surge speed, the
/// peak speeds) are not all finite, naming the first such quantity and the controller.
pub fn check_finite(r: &Run) -> Result<(), String> {
    let m = &r.metrics;
    let mut named: Vec<(String, f64)> = m
        .tracking
        .iter()
        .map(|(dof, j)| (metrics::tracking_label(dof), *j))
        .collect();
    named.push(("J_E".into(), m.j_e));
    named.push((format!("E_total (∫ {} dt)", m.energy_basis), m.e_total_kws));
    named.push((
        format!("E_total_abs (∫ |{}| dt)", m.energy_basis),
        m.e_total_abs_kws,
    ));
    if let Some(u) = final_state(&r.log, "u") {
        named.push(("final surge speed u".into(), u));
    }
    for (name, v) in peak_speeds(&r.log) {
        named.push((format!("peak |n| of thruster `{name}`"), v));
    }
    match named.iter().find(|(_, v)| !v.is_finite()) {
        None => Ok(()),
        Some((q, v)) => Err(format!(
            "controller `{}`: {q} is {} (not finite): the scenario's values are too large to \
             integrate in double precision",
            r.log.controller,
            fmt::num(*v)
        )),
    }
}

/// Load spec and scenario and simulate.
pub fn load_and_run(
    spec: &Path,
    scenario: &Path,
    backend: Option<Backend>,
) -> Result<Loaded, String> {
    let spec_model = model_spec::load(spec).map_err(|e| e.to_string())?;
    let (model, backend) =
        verify::resolve_backend(&spec_model, backend).map_err(|e| e.to_string())?;
    let sc = verify::scenario::load(scenario).map_err(|e| e.to_string())?;
    let energy = metrics::EnergySource::of(&spec_model);
    let runs = run_all(model.as_ref(), &sc, &energy)?;
    Ok(Loaded {
        scenario: sc,
        runs,
        backend,
        model,
    })
}

/// The runs of one scenario on one vehicle and what their outputs need.
pub struct Loaded {
    /// The scenario (its controllers' display names label the figures).
    pub scenario: Scenario,
    /// One run per controller, in the scenario's order.
    pub runs: Vec<Run>,
    /// The backend that ran.
    pub backend: Backend,
    /// The controllers' model (the thrust limits of the figures are its).
    pub model: Box<dyn VehicleModel>,
}

impl Loaded {
    /// Write the CSVs and figures of the runs into `dir` ([`write_outputs`]).
    pub fn write_outputs(&self, dir: &Path) -> Result<Vec<PathBuf>, String> {
        let labels = self
            .runs
            .iter()
            .map(|r| {
                self.scenario
                    .controllers
                    .iter()
                    .find(|c| c.name == r.log.controller)
                    .map_or_else(
                        || crate::plots::display_name(&r.log.controller),
                        |c| c.display_name(),
                    )
            })
            .collect();
        let options = crate::plots::PaperOptions {
            labels,
            model: Some(self.model.as_ref()),
        };
        write_outputs(&self.runs, &options, dir)
    }
}

/// Write `<dir>/<controller>.csv` for every run (every 0.1 s); returns the paths. A
/// controller name that is not a safe file stem (only `[A-Za-z0-9_-]`) is refused before any
/// file is written, so no path leaves `dir`.
pub fn write_csvs(runs: &[Run], dir: &Path) -> Result<Vec<PathBuf>, String> {
    for r in runs {
        super::safe_file_stem("controller", &r.log.controller).map_err(|e| e.0)?;
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut out = Vec::new();
    // A run that failed before its first step has no rows to write.
    for r in runs.iter().filter(|r| !r.log.t.is_empty()) {
        let p = dir.join(format!("{}.csv", r.log.controller));
        crate::output::csv::write(&r.log, 0.1, &p)
            .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        out.push(p);
    }
    Ok(out)
}

/// Write the CSV series and the figures (Figs. 4–7 in the manner of the paper) of `runs`
/// into `dir`; returns the paths written.
/// `options` give the legend names and the model whose thrust limits Fig. 6 draws.
pub fn write_outputs(
    runs: &[Run],
    options: &crate::plots::PaperOptions<'_>,
    dir: &Path,
) -> Result<Vec<PathBuf>, String> {
    let mut written = write_csvs(runs, dir)?;
    // The runs with rows (a failed run: up to its failure), with their legend names.
    let (logs, labels): (Vec<&SimLog>, Vec<String>) = runs
        .iter()
        .zip(0..)
        .filter(|(r, _)| !r.log.t.is_empty())
        .map(|(r, i)| {
            let label = options
                .labels
                .get(i)
                .cloned()
                .unwrap_or_else(|| crate::plots::display_name(&r.log.controller));
            (&r.log, label)
        })
        .unzip();
    if logs.is_empty() {
        return Ok(written);
    }
    let options = crate::plots::PaperOptions {
        labels,
        model: options.model,
    };
    let figs = crate::plots::paper_figures_with(&logs, &options, dir)
        .map_err(|e| format!("figures: {e}"))?;
    written.extend(figs);
    Ok(written)
}

/// Largest |n| of every thruster over the run, rev/s, with the thruster names.
pub fn peak_speeds(log: &SimLog) -> Vec<(String, f64)> {
    log.thruster_names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let peak = log
                .speed
                .iter()
                .filter_map(|row| row.get(k))
                .fold(0.0f64, |m, v| m.max(v.abs()));
            (name.clone(), peak)
        })
        .collect()
}

/// JSON of one run's indices: `J_theta`, `J_z` (heave/pitch, 0 if not controlled), `J_E`,
/// `E_total_kWs`, `E_total_abs_kWs`, plus `tracking` per controlled DOF, `peak_speed` and
/// `saturated_time` (s clamped to the speed limit) per thruster name, and the final surge
/// speed `u_final` (m/s; the key is absent if surge is not modelled). No value is `null`:
/// [`run_all`] refuses non-finite indices.
pub fn metrics_json(r: &Run) -> serde_json::Value {
    let row = metrics::TableRow::from_metrics(&r.metrics);
    let tracking: serde_json::Map<String, serde_json::Value> = r
        .metrics
        .tracking
        .iter()
        .map(|(k, v)| (k.clone(), serde_json::json!(v)))
        .collect();
    let mut v = serde_json::json!({
        "J_theta": row.j_theta,
        "J_z": row.j_z,
        "J_E": row.j_e,
        "E_total_kWs": row.e_total_kws,
        "E_total_abs_kWs": row.e_total_abs_kws,
        "energy_basis": r.metrics.energy_basis,
        "tracking": tracking,
        "peak_speed": peak_speeds(&r.log).into_iter().map(|(n, v)| (n, serde_json::json!(v))).collect::<serde_json::Map<String, serde_json::Value>>(),
        "saturated_time": r.log.thruster_names.iter().zip(&r.log.saturated_time).map(|(n, v)| (n.clone(), serde_json::json!(v))).collect::<serde_json::Map<String, serde_json::Value>>(),
    });
    // Absent (not null) when the vehicle has no surge.
    if let (Some(u), Some(o)) = (final_state(&r.log, "u"), v.as_object_mut()) {
        o.insert("u_final".into(), serde_json::json!(u));
    }
    if let (Some(e), Some(o)) = (&r.failure, v.as_object_mut()) {
        o.insert("failure".into(), failure_json(e, &r.log));
    }
    v
}

/// The `failure` object of a run that stopped: its category, time (absent before the run),
/// the message, and the time of the last logged row (absent when no row was logged).
pub fn failure_json(e: &verify::sim::SimError, log: &SimLog) -> serde_json::Value {
    let mut f = serde_json::json!({
        "kind": e.kind().as_str(),
        "error": e.to_string(),
    });
    if let Some(o) = f.as_object_mut() {
        if let Some(t) = e.time() {
            o.insert("t".into(), serde_json::json!(t));
        }
        if let Some(t) = log.t.last() {
            o.insert("logged_until".into(), serde_json::json!(t));
        }
    }
    f
}

/// The failure line of a run that stopped: category, time and reason.
pub fn failure_line(controller: &str, e: &verify::sim::SimError) -> String {
    match e.time() {
        Some(t) => format!(
            "`{controller}` failed ({}) at t = {} s: {e}",
            e.kind(),
            fmt::fixed(t, 3)
        ),
        None => format!("`{controller}` failed ({}) before the run: {e}", e.kind()),
    }
}

/// Last value of state `name`, if it exists.
pub fn final_state(log: &SimLog, name: &str) -> Option<f64> {
    let i = log.state_index(name)?;
    log.x.last().map(|x| x[i])
}

/// The text report of the runs: every index with its unit.
pub fn render_text(runs: &[Run]) -> String {
    let mut out = String::new();
    for r in runs {
        let _ = writeln!(out, "{}:", r.log.controller);
        if let Some(e) = &r.failure {
            let _ = writeln!(out, "  {}", failure_line(&r.log.controller, e));
            match r.log.t.last() {
                Some(t) => {
                    let _ = writeln!(
                        out,
                        "  (the indices below are up to the last logged step, t = {} s)",
                        fmt::fixed(*t, 3)
                    );
                }
                None => continue,
            }
        }
        for (dof, j) in &r.metrics.tracking {
            let _ = writeln!(
                out,
                "  {} = {} {}",
                metrics::tracking_label(dof),
                fmt::fixed(*j, 3),
                metrics::tracking_unit(dof)
            );
        }
        let _ = writeln!(
            out,
            "  J_E = {} (the sum of the tracking indices above, m·s and deg·s as in Eq. 32)",
            fmt::fixed(r.metrics.j_e, 3)
        );
        let _ = writeln!(
            out,
            "  E_total = {} kW·s (|power|: {} kW·s), ∫ {} dt",
            fmt::fixed(r.metrics.e_total_kws, 3),
            fmt::fixed(r.metrics.e_total_abs_kws, 3),
            r.metrics.energy_basis
        );
        if let Some(u) = final_state(&r.log, "u") {
            let _ = writeln!(out, "  final surge speed u = {} m/s", fmt::fixed(u, 4));
        }
        let peaks: Vec<String> = peak_speeds(&r.log)
            .iter()
            .map(|(n, v)| format!("{n} {}", fmt::fixed(*v, 1)))
            .collect();
        let _ = writeln!(out, "  peak |n| (rev/s): {}", peaks.join(", "));
        let log = &r.log;
        for (k, name) in log.thruster_names.iter().enumerate() {
            if let (Some(time), Some(Some(first))) =
                (log.saturated_time.get(k), log.first_saturation.get(k))
            {
                let _ = writeln!(
                    out,
                    "  thruster `{name}` saturated for {} s (first at t = {} s: demand {} N, clamped to n = {} rev/s giving {} N)",
                    fmt::fixed(*time, 3),
                    fmt::fixed(first.t, 3),
                    fmt::fixed(first.demand, 3),
                    fmt::fixed(first.speed, 3),
                    fmt::fixed(first.thrust, 3)
                );
            }
        }
    }
    out
}

/// Run `fathom simulate` on the nominal plant.
pub fn run(args: SimulateArgs) -> Result<Report, CliError> {
    let t0 = std::time::Instant::now();
    let loaded = load_and_run(&args.spec, &args.scenario, args.backend)?;
    report(args, loaded, t0)
}

/// The report of the runs `loaded` (started at `t0`): text or JSON, and the CSV and figures
/// with `--out` (also for one Monte Carlo sample, `--sample`).
pub fn report(
    args: SimulateArgs,
    loaded: Loaded,
    t0: std::time::Instant,
) -> Result<Report, CliError> {
    let backend = loaded.backend.as_str();
    let info = vec![
        format!("backend: {backend}"),
        format!("simulation: {:.3} s", t0.elapsed().as_secs_f64()),
    ];
    let written = match &args.out {
        Some(dir) => loaded.write_outputs(dir)?,
        None => Vec::new(),
    };
    let runs = &loaded.runs;
    let report = Report::written(
        args.json,
        &written,
        info,
        || render_text(runs),
        || {
            let mut obj: serde_json::Map<String, serde_json::Value> = runs
                .iter()
                .map(|r| (r.log.controller.clone(), metrics_json(r)))
                .collect();
            obj.insert("backend".into(), backend.into());
            serde_json::Value::Object(obj)
        },
    );
    // A failed run (a Monte Carlo sample rerun with --sample) is a verdict: exit 1.
    if runs.iter().all(|r| r.failure.is_none()) {
        return Ok(report);
    }
    let mut verdict = verify::Verdict::new(match args.sample {
        Some(i) => format!("monte carlo sample {i}"),
        None => "the simulation".to_string(),
    });
    for r in runs {
        if let Some(e) = &r.failure {
            verdict.fail(failure_line(&r.log.controller, e));
        }
    }
    Ok(report.with_verdict(verdict))
}
