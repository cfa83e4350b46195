//! `fathom check SPEC [--json]`: validate a vehicle spec and print what it defines: the
//! modelled DOFs, the mass matrix M = M_RB + M_A (the paper's Eq. 4 for the testbed) and its
//! inverse, the thruster configuration matrix B with τ = B T (rows = DOFs, columns =
//! thrusters; the paper's Eq. 8), the bollard-pull coefficients K_T0 and K_Q0 of each
//! propeller, and the non-fatal warnings of [`model_spec::warnings`].
//!
//! Exit code 0 if the spec is valid, 2 if it is not (the error, `file:line:col: field `a.b`:
//! message`, goes to standard error and nothing to standard output) or if a derived value
//! (M⁻¹, K_T0, K_Q0, …) is not finite. `--json` adds `"verdict"` ([`Verdict::to_json`]).

use super::{backend_name, bad, ensure_finite, CliError, Report};
use model_spec::{CoriolisModel, Model};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;
use verify::fmt;
use verify::Verdict;

/// Arguments of `fathom check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// Vehicle spec (TOML).
    pub spec: PathBuf,
    /// Print one JSON object instead of the readable summary.
    #[arg(long)]
    pub json: bool,
}

/// One thruster's propeller and thrust model as the check reports it (in spec order).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct PropellerSummary {
    pub thruster: String,
    /// The thrust model's `type` (`four_quadrant`, `quadratic`, `open_water`, `table`).
    pub model: String,
    /// The four-quadrant propeller's name, or a description of the other models.
    pub propeller: String,
    /// Propeller file, if not inline.
    pub source: Option<String>,
    /// D, m (`null` for the models without a diameter).
    pub diameter: Option<f64>,
    /// |n| limit, rev/s (the key is absent without a limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    /// Bollard-pull K_T0 (T = K_T0 ρ n² D⁴ at n > 0): C_T*(0) · 0.49 π³ / 8 for the
    /// four-quadrant model, kt\[0\] for open water; `null` for quadratic and table.
    pub kt0: Option<f64>,
    /// Bollard-pull K_Q0 (Q = K_Q0 ρ n² D⁵) likewise.
    pub kq0: Option<f64>,
    /// Bollard thrust T(+max_speed, 0) and T(−max_speed, 0), N (absent without a limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bollard_thrust: Option<[f64; 2]>,
    /// Where the energy comes from: `"shaft"` (∫ 2π n Q dt) or `"electric"` (∫ P dt, a power
    /// table).
    pub energy: String,
}

/// Everything `fathom check` reports; serialized as is by `--json`.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct CheckReport {
    pub name: String,
    pub spec: String,
    /// Modelled DOFs in Fossen's order (the row/column order of every matrix below).
    pub dofs: Vec<String>,
    /// State vector names x = [η; ν].
    pub states: Vec<String>,
    /// ρ (kg/m³) and g (m/s²).
    pub water_density: f64,
    pub gravity: f64,
    /// `"full"` or `"paper_eq5"`.
    pub coriolis: String,
    /// M = M_RB + M_A restricted to the DOFs, as rows.
    pub mass_matrix: Vec<Vec<f64>>,
    /// M⁻¹ (from the Cholesky factor of M), as rows.
    pub mass_matrix_inv: Vec<Vec<f64>>,
    /// Eigenvalues of M, ascending.
    pub mass_matrix_eigenvalues: Vec<f64>,
    /// Thruster names in spec order (the column order of the configuration matrix).
    pub thrusters: Vec<String>,
    /// B (rows = DOFs, columns = thrusters): column k is [e_k; r_k × e_k] restricted to the DOFs.
    pub configuration_matrix: Vec<Vec<f64>>,
    /// Numerical rank of B (tolerance 1e-9 · max |B|).
    pub configuration_rank: usize,
    /// K_T0 of each thruster's propeller, in thruster order (`null` where the model has none).
    pub kt0: Vec<Option<f64>>,
    /// K_Q0 of each thruster's propeller, in thruster order (`null` where the model has none).
    pub kq0: Vec<Option<f64>>,
    pub propellers: Vec<PropellerSummary>,
    pub warnings: Vec<String>,
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// Build the report of a validated model. Fails only if M cannot be inverted, which a
/// validated model excludes (M is checked positive definite).
pub fn report(model: &Model, spec: &str) -> Result<CheckReport, String> {
    let m = model.mass_matrix();
    let inv = m
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .ok_or_else(|| "the mass matrix is not positive definite".to_string())?;
    let mut eig: Vec<f64> = nalgebra::SymmetricEigen::new(m.clone())
        .eigenvalues
        .iter()
        .copied()
        .collect();
    eig.sort_by(f64::total_cmp);
    let b = model.configuration_matrix();
    let rank = b
        .clone()
        .svd(false, false)
        .rank(1e-9 * b.amax().max(f64::MIN_POSITIVE));
    let propellers: Vec<PropellerSummary> = model
        .thrusters
        .iter()
        .map(|t| {
            let rho = model.environment.water_density;
            let m = t.model.summary(&fmt::num);
            let (propeller, source, kt0, kq0) = (m.description, m.source, m.kt0, m.kq0);
            PropellerSummary {
                thruster: t.name.clone(),
                model: t.model.type_name().to_string(),
                propeller,
                source,
                diameter: t.model.diameter(),
                max_speed: t.max_speed,
                kt0,
                kq0,
                bollard_thrust: t.max_speed.map(|n| {
                    [
                        t.model.bollard_thrust(n, rho),
                        t.model.bollard_thrust(-n, rho),
                    ]
                }),
                energy: if t.model.electric_power(0.0).is_some() {
                    "electric".into()
                } else {
                    "shaft".into()
                },
            }
        })
        .collect();
    Ok(CheckReport {
        name: model.name.clone(),
        spec: spec.to_string(),
        dofs: model.dofs.iter().map(|d| d.name().to_string()).collect(),
        states: model.state_names().iter().map(|s| s.to_string()).collect(),
        water_density: model.environment.water_density,
        gravity: model.environment.gravity,
        coriolis: match model.options.coriolis {
            CoriolisModel::Full => "full".into(),
            CoriolisModel::PaperEq5 => "paper_eq5".into(),
        },
        mass_matrix: rows(&m),
        mass_matrix_inv: rows(&inv),
        mass_matrix_eigenvalues: eig,
        thrusters: model.thrusters.iter().map(|t| t.name.clone()).collect(),
        configuration_matrix: rows(&b),
        configuration_rank: rank,
        kt0: propellers.iter().map(|p| p.kt0).collect(),
        kq0: propellers.iter().map(|p| p.kq0).collect(),
        propellers,
        warnings: model_spec::warnings(model),
    })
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
pub fn render_text(r: &CheckReport) -> String {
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
        let _ = writeln!(out, "Warnings:");
        for w in &r.warnings {
            let _ = writeln!(out, "  - {w}");
        }
    }
    out
}

/// Refuse a report holding a non-finite derived value (it would print as `inf` or become
/// JSON `null`), naming the quantity.
fn ensure_finite_report(r: &CheckReport) -> Result<(), CliError> {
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
    let model = model_spec::load(&args.spec).map_err(bad)?;
    // A DOF set the kinematics do not close (heave and pitch without surge) is valid TOML and
    // physically plausible, but no later command can build its equations: refuse it here.
    codegen::vehicle::check_dofs(&model)
        .map_err(|e| CliError(format!("{}: field `dofs`: {e}", args.spec.display())))?;
    let report = report(&model, &args.spec.display().to_string())
        .map_err(|e| CliError(format!("{}: {e}", args.spec.display())))?;
    ensure_finite_report(&report)?;
    let mut verdict = Verdict::new(format!("vehicle spec `{}` is valid", report.name));
    for w in &report.warnings {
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
    fn testbed_report() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/testbed_auv.toml");
        let model = model_spec::load(std::path::Path::new(path)).unwrap();
        let r = report(&model, path).unwrap();
        assert_eq!(r.dofs, ["surge", "heave", "pitch"]);
        assert_eq!(r.thrusters, ["p", "vf", "va"]);
        assert_eq!(
            r.configuration_matrix,
            vec![
                vec![1.0, 0.0, 0.0],
                vec![0.0, -1.0, -1.0],
                vec![0.0, 0.585, -0.585]
            ]
        );
        assert_eq!(r.configuration_rank, 3);
        // M M⁻¹ = I.
        for i in 0..3 {
            for j in 0..3 {
                let p: f64 = (0..3)
                    .map(|k| r.mass_matrix[i][k] * r.mass_matrix_inv[k][j])
                    .sum();
                assert!((p - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        let text = render_text(&r);
        assert!(
            text.contains("84.118000") && text.contains("K_T0"),
            "{text}"
        );
    }
}
