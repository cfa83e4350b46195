//! `fathom simulate SPEC SCENARIO [--out DIR] [--json] [--backend B]`: run every controller
//! of a scenario on a vehicle and print the performance indices (Eq. 32–33).

use crate::backend::{load_model_on, Backend};
use crate::metrics::{self, Metrics};
use crate::model::VehicleModel;
use crate::scenario::Scenario;
use crate::sim::SimLog;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    /// `compiled` (default for a compiled-in spec) or `interpreter`.
    #[arg(long)]
    pub backend: Option<Backend>,
}

/// One controller's run and its indices.
pub struct Run {
    pub log: SimLog,
    pub metrics: Metrics,
}

/// Simulate every controller of `scenario` on `model`.
pub fn run_all(model: &dyn VehicleModel, scenario: &Scenario) -> Result<Vec<Run>, String> {
    let logs = crate::sim::simulate_all(model, scenario).map_err(|e| e.to_string())?;
    Ok(logs
        .into_iter()
        .map(|log| Run {
            metrics: metrics::compute(&log),
            log,
        })
        .collect())
}

/// Load spec and scenario and simulate.
pub fn load_and_run(
    spec: &Path,
    scenario: &Path,
    backend: Option<Backend>,
) -> Result<(Scenario, Vec<Run>), String> {
    load_and_run_on(spec, scenario, backend).map(|(sc, runs, _)| (sc, runs))
}

/// [`load_and_run`], also saying which backend ran.
pub fn load_and_run_on(
    spec: &Path,
    scenario: &Path,
    backend: Option<Backend>,
) -> Result<(Scenario, Vec<Run>, Backend), String> {
    let (model, backend) = load_model_on(spec, backend).map_err(|e| e.to_string())?;
    let sc = crate::scenario::load(scenario).map_err(|e| e.to_string())?;
    let runs = run_all(model.as_ref(), &sc)?;
    Ok((sc, runs, backend))
}

/// Write `<dir>/<controller>.csv` for every run (every 0.1 s); returns the paths.
pub fn write_csvs(runs: &[Run], dir: &Path) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut out = Vec::new();
    for r in runs {
        let p = dir.join(format!("{}.csv", r.log.controller));
        crate::output::csv::write(&r.log, 0.1, &p)
            .map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        out.push(p);
    }
    Ok(out)
}

/// Write the CSV series and the figures (Figs. 4–7 in the manner of the paper) of `runs`
/// into `dir`; returns the paths written.
pub fn write_outputs(runs: &[Run], dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut written = write_csvs(runs, dir)?;
    let logs: Vec<&SimLog> = runs.iter().map(|r| &r.log).collect();
    let figs = crate::plots::paper_figures(&logs, dir).map_err(|e| format!("figures: {e}"))?;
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
/// `E_total_kWs`, `E_total_abs_kWs`, plus `tracking` per controlled DOF and the final surge
/// speed `u_final` (m/s, if surge is modelled).
pub fn metrics_json(r: &Run) -> serde_json::Value {
    let row = metrics::TableRow::from_metrics(&r.metrics);
    let tracking: serde_json::Map<String, serde_json::Value> = r
        .metrics
        .tracking
        .iter()
        .map(|(k, v)| (k.clone(), serde_json::json!(v)))
        .collect();
    serde_json::json!({
        "J_theta": row.j_theta,
        "J_z": row.j_z,
        "J_E": row.j_e,
        "E_total_kWs": row.e_total_kws,
        "E_total_abs_kWs": row.e_total_abs_kws,
        "tracking": tracking,
        "u_final": final_state(&r.log, "u"),
        "peak_speed": peak_speeds(&r.log).into_iter().map(|(n, v)| (n, serde_json::json!(v))).collect::<serde_json::Map<String, serde_json::Value>>(),
    })
}

/// Last value of state `name`, if it exists.
pub fn final_state(log: &SimLog, name: &str) -> Option<f64> {
    let i = log.state_index(name)?;
    log.x.last().map(|x| x[i])
}

/// Run `fathom simulate`.
pub fn run(args: SimulateArgs) -> ExitCode {
    let (_, runs, backend) = match load_and_run_on(&args.spec, &args.scenario, args.backend) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(super::EXIT_BAD_INPUT);
        }
    };
    if let Some(dir) = &args.out {
        match write_outputs(&runs, dir) {
            Ok(paths) => {
                if !args.json {
                    for p in paths {
                        println!("wrote {}", p.display());
                    }
                }
            }
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(super::EXIT_BAD_INPUT);
            }
        }
    }
    if args.json {
        let mut obj: serde_json::Map<String, serde_json::Value> = runs
            .iter()
            .map(|r| (r.log.controller.clone(), metrics_json(r)))
            .collect();
        obj.insert("backend".into(), backend.as_str().into());
        println!("{}", serde_json::Value::Object(obj));
    } else {
        for r in &runs {
            println!("{}:", r.log.controller);
            for (dof, j) in &r.metrics.tracking {
                println!("  ∫|e_{dof}| dt = {j:.3}");
            }
            println!("  J_E = {:.3}", r.metrics.j_e);
            println!(
                "  E_total = {:.3} kW·s (|power|: {:.3} kW·s)",
                r.metrics.e_total_kws, r.metrics.e_total_abs_kws
            );
            if let Some(u) = final_state(&r.log, "u") {
                println!("  final surge speed u = {u:.4} m/s");
            }
            let peaks: Vec<String> = peak_speeds(&r.log)
                .iter()
                .map(|(n, v)| format!("{n} {v:.1}"))
                .collect();
            println!("  peak |n| (rev/s): {}", peaks.join(", "));
        }
    }
    ExitCode::SUCCESS
}
