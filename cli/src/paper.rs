//! `fathom paper [--out DIR] [--json] [--root DIR] [--backend B]`: the paper's scenario end to
//! end — `specs/testbed_auv.toml` with `scenarios/paper.toml` (both controllers) — printed
//! beside Table I, with CSV time series and the figures written into DIR (default
//! `out/paper`).
//!
//! Nothing is tuned toward Table I. The propeller is a stand-in (Wageningen B4-70 for the
//! paper's Ka 4-70 in nozzle 19A, docs/guide/model.md), so surge speed, propeller speeds, torques and the
//! energy differ from the paper's for that reason alone.

use super::simulate::{final_state, load_and_run, metrics_json, Run};
use super::{CliError, Report};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use verify::metrics::{TableRow, PAPER_ALPHA_UDE, PAPER_FL};
use verify::Backend;

/// Arguments of `fathom paper`.
#[derive(clap::Args, Debug)]
pub struct PaperArgs {
    /// Output directory for CSV series and figures.
    #[arg(long, default_value = "out/paper")]
    pub out: PathBuf,
    /// Print one JSON object `{"fl": …, "alpha_ude": …, "paper": …}` instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Workspace root holding `specs/` and `scenarios/` (default: the source tree's).
    #[arg(long)]
    pub root: Option<PathBuf>,
    /// `compiled` (default for a compiled-in spec), `jit` (default otherwise) or `interpreter`.
    #[arg(long)]
    pub backend: Option<Backend>,
}

/// Default workspace root: the directory above the `verify` crate.
pub fn default_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn paper_row_json(r: &TableRow) -> serde_json::Value {
    serde_json::json!({"J_theta": r.j_theta, "J_z": r.j_z, "J_E": r.j_e, "E_total_kWs": r.e_total_kws})
}

/// (ours − paper) / paper.
fn rel(ours: f64, paper: f64) -> f64 {
    (ours - paper) / paper
}

fn table_text(runs: &[Run]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Table I (ours vs. the paper; rel = (ours - paper)/paper)"
    );
    let _ = writeln!(
        out,
        "{:<10} {:>24} {:>24} {:>24} {:>26}",
        "", "J_theta (deg·s)", "J_z (m·s)", "J_E (sum)", "E_total (kW·s)"
    );
    for r in runs {
        let ours = TableRow::from_metrics(&r.metrics);
        let paper = match r.log.controller.as_str() {
            "fl" => Some(PAPER_FL),
            "alpha_ude" => Some(PAPER_ALPHA_UDE),
            _ => None,
        };
        let cell = |o: f64, p: Option<f64>| match p {
            Some(p) => format!("{o:.3} / {p:.3} ({:+.1}%)", 100.0 * rel(o, p)),
            None => format!("{o:.3}"),
        };
        let _ = writeln!(
            out,
            "{:<10} {:>24} {:>24} {:>24} {:>26}",
            r.log.controller,
            cell(ours.j_theta, paper.map(|p| p.j_theta)),
            cell(ours.j_z, paper.map(|p| p.j_z)),
            cell(ours.j_e, paper.map(|p| p.j_e)),
            cell(ours.e_total_kws, paper.map(|p| p.e_total_kws)),
        );
    }
    for r in runs {
        let _ = writeln!(
        out,
            "{}: E_total with |2πnQ| = {:.3} kW·s; final surge speed u = {:.4} m/s (paper: about 1 knot = 0.514 m/s)",
            r.log.controller,
            r.metrics.e_total_abs_kws,
            final_state(&r.log, "u").unwrap_or(f64::NAN)
        );
    }
    let _ = writeln!(
        out,
        "note: the propeller is a stand-in (Wageningen B4-70 for the paper's Ka 4-70 / nozzle 19A): \
         surge speed, propeller speeds, torques and energy differ from the paper's for that reason; \
         initial conditions (rest at the origin) and the estimator realisation are our choices (docs/guide/model.md)."
    );
    out
}

/// Run `fathom paper`.
pub fn run(args: PaperArgs) -> Result<Report, CliError> {
    let root = args.root.clone().unwrap_or_else(default_root);
    let spec = root.join("specs/testbed_auv.toml");
    let scenario = root.join("scenarios/paper.toml");
    let t0 = std::time::Instant::now();
    let loaded = load_and_run(&spec, &scenario, args.backend)?;
    let sim_time = t0.elapsed().as_secs_f64();
    let written = loaded.write_outputs(&args.out)?;
    let runs = &loaded.runs;
    let report = Report::either(
        args.json,
        || {
            let mut text = table_text(runs);
            for p in &written {
                let _ = writeln!(text, "wrote {}", p.display());
            }
            text
        },
        || {
            let mut obj = serde_json::Map::new();
            for r in runs {
                obj.insert(r.log.controller.clone(), metrics_json(r));
            }
            obj.insert(
                "paper".into(),
                serde_json::json!({"fl": paper_row_json(&PAPER_FL), "alpha_ude": paper_row_json(&PAPER_ALPHA_UDE)}),
            );
            serde_json::Value::Object(obj)
        },
    );
    Ok(report
        .info(format!("simulation: {sim_time:.3} s"))
        .info(format!(
            "spec {}, scenario {}",
            spec.display(),
            scenario.display()
        )))
}
