//! `fathom check SPEC [--json]`: validate a vehicle spec and print what it defines: the
//! modelled DOFs, the mass matrix M = M_RB + M_A (the paper's Eq. 4 for the testbed) and its
//! inverse, the thruster configuration matrix B with τ = B T (rows = DOFs, columns =
//! thrusters; the paper's Eq. 8), the bollard-pull coefficients K_T0 and K_Q0 of each
//! propeller, and the non-fatal warnings of [`model_spec::warnings`], as computed by
//! [`verify::model_check::summarize`].
//!
//! `--deny-warnings` makes any warning (a probable mistake, [`model_spec::warnings`]) an
//! error, exit 2; notes ([`model_spec::notes`], and an added-mass pair symmetrized within
//! [`model_spec::ADDED_MASS_SYMMETRIZE_TOLERANCE`], with both values) never fail.
//!
//! Exit code 0 if the spec is valid, 2 if it is not (the error, `file:line:col: field `a.b`:
//! message`, goes to standard error and nothing to standard output) or if a derived value
//! (M⁻¹, K_T0, K_Q0, …) is not finite. `--json` adds `"verdict"` ([`Verdict::to_json`]).

use super::{backend_name, bad, ensure_finite, CliError, Report};
use std::fmt::Write as _;
use std::path::PathBuf;
use verify::fmt;
use verify::model_check::{summarize, SpecSummary};
use verify::Verdict;

/// Arguments of `fathom check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Vehicle spec (TOML).
    pub spec: PathBuf,
    /// Print one JSON object instead of the readable summary.
    #[arg(long)]
    pub json: bool,
    /// Fail (exit 2) on any warning (a probable mistake: a unit, a sign, a missing term);
    /// notes never fail. For CI.
    #[arg(long)]
    pub deny_warnings: bool,
}

fn matrix_text(
    out: &mut String,
    title: &str,
    row_names: &[String],
    col_names: &[String],
    m: &[Vec<f64>],
) {
    let _ = writeln!(out, "{title}");
    // Column widths from the names, capped (a format width must stay small: a very long name
    // is printed in full but does not widen the other columns).
    let w0 = row_names
        .iter()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(0)
        .min(40);
    let w = col_names
        .iter()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(0)
        .clamp(12, 40);
    let _ = write!(out, "  {:w0$}", "");
    for c in col_names {
        let _ = write!(out, " {c:>w$}");
    }
    let _ = writeln!(out);
    for (name, row) in row_names.iter().zip(m) {
        let _ = write!(out, "  {name:w0$}");
        for x in row {
            let _ = write!(out, " {:>w$}", fmt::fixed(*x, 6));
        }
        let _ = writeln!(out);
    }
}

/// The readable summary.
pub fn render_text(r: &SpecSummary) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{}: valid vehicle spec `{}`", r.spec, r.name);
    let _ = writeln!(
        out,
        "  DOFs: {} (state x = [{}])",
        r.dofs.join(", "),
        r.states.join(", ")
    );
    let _ = writeln!(
        out,
        "  environment: water density {} kg/m³, g = {} m/s²; Coriolis model: {}",
        fmt::num(r.water_density),
        fmt::num(r.gravity),
        r.coriolis
    );
    let _ = writeln!(out);
    matrix_text(
        &mut out,
        "Mass matrix M = M_RB + M_A (kg, kg·m, kg·m²):",
        &r.dofs,
        &r.dofs,
        &r.mass_matrix,
    );
    let eig: Vec<String> = r
        .mass_matrix_eigenvalues
        .iter()
        .map(|x| fmt::fixed(*x, 6))
        .collect();
    let _ = writeln!(out, "  eigenvalues: [{}]", eig.join(", "));
    let _ = writeln!(out);
    matrix_text(
        &mut out,
        "Inverse mass matrix M⁻¹:",
        &r.dofs,
        &r.dofs,
        &r.mass_matrix_inv,
    );
    let _ = writeln!(out);
    matrix_text(
        &mut out,
        "Configuration matrix B, τ = B T (N or N·m per N of thrust):",
        &r.dofs,
        &r.thrusters,
        &r.configuration_matrix,
    );
    let _ = writeln!(
        out,
        "  rank {} of {} DOFs",
        r.configuration_rank,
        r.dofs.len()
    );
    let _ = writeln!(out);
    let _ = writeln!(out, "Propellers (bollard pull):");
    for p in &r.propellers {
        let limit = p
            .max_speed
            .map(|n| format!(", |n| ≤ {} rev/s", fmt::num(n)))
            .unwrap_or_default();
        let from = p
            .source
            .as_deref()
            .map(|s| format!(" from {s}"))
            .unwrap_or_else(|| " (inline)".into());
        if p.model == "four_quadrant" {
            let _ = writeln!(
                out,
                "  {}: {}{from}, D = {} m{limit}: K_T0 = {}, K_Q0 = {}",
                p.thruster,
                p.propeller,
                p.diameter.map(fmt::num).unwrap_or_default(),
                p.kt0.map(|k| fmt::fixed(k, 6)).unwrap_or_default(),
                p.kq0.map(|k| fmt::fixed(k, 6)).unwrap_or_default()
            );
        } else {
            let d = p
                .diameter
                .map(|d| format!(", D = {} m", fmt::num(d)))
                .unwrap_or_default();
            let _ = writeln!(
                out,
                "  {}: {} ({}){d}{limit}",
                p.thruster, p.model, p.propeller
            );
        }
        if let Some([fwd, rev]) = p.bollard_thrust {
            let _ = writeln!(
                out,
                "    bollard thrust at ±max_speed: {} N forward, {} N reverse; energy from {} power",
                fmt::fixed(fwd, 3),
                fmt::fixed(rev, 3),
                p.energy
            );
        }
    }
    let _ = writeln!(out);
    if r.warnings.is_empty() {
        let _ = writeln!(out, "No warnings.");
    } else {
        let _ = writeln!(out, "Warnings (probable mistakes):");
        for w in &r.warnings {
            let _ = writeln!(out, "  - {w}");
        }
    }
    if !r.notes.is_empty() {
        let _ = writeln!(out, "Notes:");
        for n in &r.notes {
            let _ = writeln!(out, "  - {n}");
        }
    }
    out
}

/// Refuse a report holding a non-finite derived value (it would print as `inf` or become
/// JSON `null`), naming the quantity.
fn ensure_finite_report(r: &SpecSummary) -> Result<(), CliError> {
    let flat = |m: &[Vec<f64>]| m.iter().flatten().copied().collect::<Vec<f64>>();
    ensure_finite("mass matrix M (row-major)", &[], &flat(&r.mass_matrix))?;
    ensure_finite(
        "inverse mass matrix M⁻¹ (row-major)",
        &[],
        &flat(&r.mass_matrix_inv),
    )?;
    ensure_finite("eigenvalues of M", &[], &r.mass_matrix_eigenvalues)?;
    ensure_finite(
        "configuration matrix B (row-major)",
        &[],
        &flat(&r.configuration_matrix),
    )?;
    let some = |v: &[Option<f64>]| v.iter().map(|x| x.unwrap_or(0.0)).collect::<Vec<f64>>();
    ensure_finite("K_T0 of thruster", &r.thrusters, &some(&r.kt0))?;
    ensure_finite("K_Q0 of thruster", &r.thrusters, &some(&r.kq0))?;
    let bollard: Vec<f64> = r
        .propellers
        .iter()
        .map(|p| p.bollard_thrust.map_or(0.0, |[a, b]| a + b))
        .collect();
    ensure_finite("bollard thrust of thruster", &r.thrusters, &bollard)?;
    let d: Vec<f64> = r
        .propellers
        .iter()
        .map(|p| p.diameter.unwrap_or(1.0))
        .collect();
    ensure_finite("diameter of thruster", &r.thrusters, &d)
}

/// Run `fathom check`: the report, with a verdict that passes for every valid spec (the
/// warnings are its notes).
pub fn run(args: CheckArgs) -> Result<Report, CliError> {
    let (model, changed) = model_spec::load_noted(&args.spec).map_err(bad)?;
    // A DOF set the kinematics do not close (heave and pitch without surge) is valid TOML and
    // physically plausible, but no later command can build its equations: refuse it here.
    codegen::vehicle::check_dofs(&model)
        .map_err(|e| CliError(format!("{}: field `dofs`: {e}", args.spec.display())))?;
    let mut report = summarize(&model, &args.spec.display().to_string())
        .map_err(|e| CliError(format!("{}: {e}", args.spec.display())))?;
    // A pair symmetrized within the rounding tolerance is accepted: a note, not a warning.
    report.notes.splice(0..0, changed);
    ensure_finite_report(&report)?;
    if args.deny_warnings && !report.warnings.is_empty() {
        return Err(CliError(format!(
            "{}: --deny-warnings: {} warning{}: {}",
            args.spec.display(),
            report.warnings.len(),
            if report.warnings.len() == 1 { "" } else { "s" },
            report.warnings.join("; ")
        )));
    }
    let mut verdict = Verdict::new(format!("vehicle spec `{}` is valid", report.name));
    for w in report.warnings.iter().chain(&report.notes) {
        verdict.note(w.clone());
    }
    let out = if args.json {
        let mut v = serde_json::to_value(&report).map_err(bad)?;
        if let Some(o) = v.as_object_mut() {
            o.insert("verdict".into(), verdict.to_json());
        }
        Report {
            data: Some(serde_json::to_string_pretty(&v).map_err(bad)? + "\n"),
            ..Report::default()
        }
    } else {
        Report::text(render_text(&report))
    };
    Ok(out
        .with_verdict(verdict)
        .info(format!("backend: {}", backend_name(&model, None))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn testbed_text() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/testbed_auv.toml");
        let model = model_spec::load(std::path::Path::new(path)).unwrap();
        let text = render_text(&summarize(&model, path).unwrap());
        assert!(
            text.contains("84.118000") && text.contains("K_T0"),
            "{text}"
        );
    }
}
