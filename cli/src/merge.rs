//! `fathom merge SHARD.json… [--json] [--out DIR]`: join the `--json` reports of the shards of
//! one Monte Carlo simulation (`fathom simulate … --monte-carlo N --shard K/M --json`) into the
//! report of the unsharded run ([`verify::sim::merge`]): the same samples and the
//! same summary, bit for bit, the `timing` field aside. Shards of different studies, missing
//! or overlapping shards are bad input (exit 2).

use super::monte_carlo::{render_text, study_json, write_histograms};
use super::{CliError, Report};
use std::path::{Path, PathBuf};
use verify::sim::{merge, Study};

/// Arguments of `fathom merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The shards' `--json` reports, in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Print the merged report as JSON (the form `fathom simulate --monte-carlo --json`
    /// prints).
    #[arg(long)]
    pub json: bool,
    /// Directory for the histograms of the merged study.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Largest shard report read, bytes (a 100,000-sample study is about 60 MB).
const MAX_REPORT_BYTES: u64 = 256 << 20;

/// Read one shard report: the study and its backend. The file is read as every input file is
/// ([`model_spec::read_input_file_limited`]: a regular file, at most [`MAX_REPORT_BYTES`],
/// UTF-8).
fn read(path: &Path) -> Result<(Study, String), CliError> {
    let name = path.display();
    let text = model_spec::read_input_file_limited(path, "shard report", "JSON", MAX_REPORT_BYTES)
        .map_err(|e| CliError(e.to_string()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| CliError(format!("{name}:{}:{}: not JSON: {e}", e.line(), e.column())))?;
    let backend = v
        .get("backend")
        .and_then(|b| b.as_str())
        .unwrap_or("")
        .to_string();
    let study: Study = serde_json::from_value(v).map_err(|e| {
        CliError(format!(
            "{name}: not the --json report of `fathom simulate --monte-carlo`: {e}"
        ))
    })?;
    Ok((study, backend))
}

/// Run `fathom merge`.
pub fn run(args: MergeArgs) -> Result<Report, CliError> {
    let t0 = std::time::Instant::now();
    let mut studies = Vec::new();
    let mut backends = Vec::new();
    for p in &args.shards {
        let (s, b) = read(p)?;
        studies.push(s);
        backends.push(b);
    }
    backends.dedup();
    let backend = match backends.as_slice() {
        [one] => one.clone(),
        _ => {
            return Err(CliError(format!(
                "the shards ran on different backends ({}): their numbers differ in the last \
                 digits; rerun them on one",
                backends.join(", ")
            )))
        }
    };
    let merged = merge(studies)?;
    let written = match &args.out {
        Some(dir) => write_histograms(&merged, None, dir)?,
        None => Vec::new(),
    };
    let elapsed = t0.elapsed().as_secs_f64();
    Ok(Report::written(
        args.json,
        &written,
        Vec::new(),
        || render_text(&merged),
        || study_json(&merged, &backend, elapsed),
    ))
}
