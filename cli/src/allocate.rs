//! `fathom allocate`: thrust allocation for one demanded generalized force, or the attainable
//! set of a vehicle.
//!
//! ```text
//! fathom allocate SPEC --tau t1,t2,... [--va v1,...] [--fixed name=rev_per_s,...]
//!                      [--method qp|inverse] [--backend ...] [--json]
//! fathom allocate SPEC --attainable [--va v1,...] [--fixed name=rev_per_s,...]
//!                      [--require dof=value,...] [--backend ...] [--json]
//! ```
//!
//! - `--tau`: the demanded τ_d (body frame, N for surge/sway/heave, N·m for roll/pitch/yaw),
//!   one entry per modelled DOF in spec order.
//! - `--va`: the axial inflow V_a (m/s) of each thruster in spec order (default 0). It sets
//!   each speed-limited thruster's limits T_min(V_a), T_max(V_a) over |n| ≤ max_speed
//!   ([`verify::allocation::thrust_limits`]) and the speed found by thrust inversion.
//! - `--fixed main=12.5`: hold thruster `main` at 12.5 rev/s; its thrust T(n, V_a) enters as
//!   a known force τ_fixed (the testbed's main thruster in the paper).
//! - A thruster without a `max_speed` is bounded by the thrust inversion's speed cap
//!   ([`verify::speed_cap`]: 1000 rev/s), the one bound the inversion searches within: its
//!   limits are the thrust at that cap (said in the output, JSON `speed_capped`).
//! - A QP demand so far beyond reach that the solver finds no allocation is reported as a
//!   result, not an error: the demand, the attainable box per DOF, the unmet demand (at least
//!   the demand's distance to that box), the thrusters whose least-squares thrusts exceed
//!   their limits (JSON `status` `"beyond_reach"`), and a failed verdict (exit 1).
//! - Output: thrusts (N), propeller speeds (rev/s, by
//!   [`verify::invert_thrust`]), slack s = τ_d − τ_achieved, τ_achieved, status and
//!   saturation per thruster. JSON keys: `status`, `thrusts`, `speeds`, `slack`,
//!   `tau_achieved`, `saturated`, plus `method`, `dofs`, `thrusters`, `limits`,
//!   `speed_capped`, `notes`.
//! - `--attainable`: per-DOF extents (the largest/smallest force or moment in a DOF alone,
//!   other DOFs at the fixed thrusters' value), the fraction of a ≤ 20 000-point grid over the
//!   bounding box that is attainable, and the condition number of B_free
//!   ([`verify::allocation::AttainableSet`]). `--require heave=100,pitch=20`: each
//!   named DOF must reach at least that magnitude in both directions (max ≥ value and
//!   min ≤ −value; [`verify::allocation::check_requirements`]), judged by a
//!   [`verify::Verdict`] (`"verdict"` in the JSON).
//! - JSON never holds `null`: infinities are the strings `"inf"` /
//!   `"-inf"`, an extent with no attainable point is `"infeasible"`, and `fraction` is absent
//!   when the bounding box is infinite. A thrust no propeller speed reaches is an error.
//!
//! Exit codes: 0 success, 1 a `--require` requirement is not met (named on stderr), 2 bad
//! input (message on stderr).

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop)]

use super::{args, backend_name, bad, ensure_finite, CliError, Report};
use std::fmt::Write as _;
use std::path::PathBuf;
use verify::allocation::AttainableSet;
use verify::allocation::{
    check_requirements, AllocError, AllocStatus, Allocation, Allocator, InverseAllocator, Problem,
    QpSettings, Requirement, Saturation, Shortfall,
};
use verify::fmt;
use verify::Backend;
use verify::PlantExt;
use verify::VehicleModel;
use verify::Verdict;

/// Largest number of grid points of `--attainable`.
pub const MAX_GRID_POINTS: usize = 20_000;

/// Arguments of `fathom allocate`.
#[derive(clap::Args, Debug)]
pub struct AllocateArgs {
    /// Vehicle spec (TOML).
    pub spec: PathBuf,
    /// Demanded generalized force τ_d, one value per modelled DOF (N, N·m), comma-separated.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["attainable", "require"], required_unless_present = "attainable")]
    pub tau: Option<String>,
    /// Report the attainable set instead of allocating one demand.
    #[arg(long)]
    pub attainable: bool,
    /// Axial inflow V_a of each thruster, m/s, comma-separated (default 0).
    #[arg(long, allow_hyphen_values = true)]
    pub va: Option<String>,
    /// Thrusters held at a fixed speed: `name=rev_per_s,...`.
    #[arg(long, allow_hyphen_values = true)]
    pub fixed: Option<String>,
    /// With --attainable: required magnitude per DOF in both directions, `dof=value,...`
    /// (N or N·m).
    #[arg(long, requires = "attainable")]
    pub require: Option<String>,
    /// `qp` (default), `inverse` (square B_free only) or `pseudo_inverse` (the least-norm
    /// right inverse of B_free, each thrust clipped at its limit).
    #[arg(long, default_value = "qp")]
    pub method: Method,
    /// `compiled` (default for a compiled-in spec), `jit` (default otherwise) or `interpreter`.
    #[arg(long)]
    pub backend: Option<Backend>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Allocation method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Qp,
    Inverse,
    PseudoInverse,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "qp" => Ok(Method::Qp),
            "inverse" => Ok(Method::Inverse),
            "pseudo_inverse" => Ok(Method::PseudoInverse),
            _ => Err(format!(
                "unknown method `{s}` (expected `qp`, `inverse` or `pseudo_inverse`)"
            )),
        }
    }
}

/// Run `fathom allocate`.
pub fn run(args: AllocateArgs) -> Result<Report, CliError> {
    let spec = model_spec::load(&args.spec).map_err(bad)?;
    let model = verify::model_on(&spec, args.backend).map_err(bad)?;
    let problem = problem(&args, model.as_ref())?;
    let report = if args.attainable {
        attainable(&args, model.as_ref(), &problem)?
    } else {
        allocate(&args, model.as_ref(), &problem)?
    };
    Ok(report.info(format!("backend: {}", backend_name(&spec, args.backend))))
}

/// `--va` and `--fixed` into the library's [`Problem`].
fn problem(args: &AllocateArgs, model: &dyn VehicleModel) -> Result<Problem, CliError> {
    let names = model.thruster_names();
    let va = match &args.va {
        Some(s) => args::numbers("--va", s, &names)?,
        None => vec![0.0; names.len()],
    };
    let mut p = Problem::new(model, &va).map_err(|e| CliError(format!("--va: {e}")))?;
    if let Some(s) = &args.fixed {
        for (name, n) in args::assignments_in("--fixed", s, "thruster", &names)? {
            let k = names.iter().position(|t| *t == name).unwrap_or(usize::MAX);
            p.fix(model, k, n)
                .map_err(|e| CliError(format!("--fixed: {e}")))?;
        }
    }
    Ok(p)
}

/// The unit of a generalized force in DOF `name`: N·m for rotations, N for translations.
fn force_unit(name: &str) -> &'static str {
    match model_spec::Dof::from_name(name) {
        Some(d) if d.is_rotational() => "N·m",
        _ => "N",
    }
}

fn sat_name(s: Saturation) -> &'static str {
    match s {
        Saturation::None => "none",
        Saturation::Lower => "lower",
        Saturation::Upper => "upper",
    }
}

/// A number for JSON: a finite value as a number, ±∞ (unbounded thrust) as the strings
/// `"inf"` / `"-inf"` (JSON has no infinity, and `null` would hide a NaN).
fn json_num(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::json!(fmt::num(v))
    }
}

/// An extent end for JSON: `"infeasible"` when no attainable point exists.
fn json_extent(v: Option<f64>) -> serde_json::Value {
    v.map_or(serde_json::json!("infeasible"), json_num)
}

fn allocate(
    args: &AllocateArgs,
    model: &dyn VehicleModel,
    s: &Problem,
) -> Result<Report, CliError> {
    let nd = model.n_dof();
    let nt = s.thrusters.len();
    let tau = args::numbers("--tau", args.tau.as_deref().unwrap_or(""), &s.dofs)?;
    let mask = s.fixed_mask();
    let mut alloc = Allocation::new(nd, nt);
    let beyond: Option<Shortfall> = match args.method {
        Method::Qp => {
            Allocator::for_model(model, &mask, QpSettings::default()).and_then(|mut a| {
                let solved = a.solve_into(&tau, &s.limits, &s.fixed_thrust, &mut alloc);
                match solved {
                    // The QP is feasible for every demand through its slack: its solver fails
                    // only on demands far beyond reach. That is the result, not bad input.
                    Err(ref e)
                        if !matches!(e, AllocError::InvalidInput(_) | AllocError::Setup(_)) =>
                    {
                        let why = a.shortfall(&tau, &s.limits, &s.fixed_thrust, e);
                        if why.attainable == Some(false) {
                            return Ok(Some(why));
                        }
                        solved.map(|()| None)
                    }
                    other => other.map(|()| None),
                }
            })
        }
        Method::Inverse => InverseAllocator::for_model(model, &mask)
            .and_then(|mut a| a.solve_into(&tau, &s.limits, &s.fixed_thrust, &mut alloc))
            .map(|()| None),
        Method::PseudoInverse => InverseAllocator::pseudo_for_model(model, &mask)
            .and_then(|mut a| a.solve_into(&tau, &s.limits, &s.fixed_thrust, &mut alloc))
            .map(|()| None),
    }
    .map_err(bad)?;
    if let Some(why) = beyond {
        return Ok(beyond_reach(args, model, s, &why));
    }
    ensure_finite("allocated thrust of thruster", &s.thrusters, &alloc.thrusts)?;
    ensure_finite("achieved τ in DOF", &s.dofs, &alloc.tau_achieved)?;
    ensure_finite("slack in DOF", &s.dofs, &alloc.slack)?;
    let speeds: Vec<f64> = s
        .speeds(model, &alloc.thrusts)
        .into_iter()
        .collect::<Result<_, _>>()
        .map_err(|e| CliError(format!("no propeller speed for the allocated thrust: {e}")))?;

    let mut notes = Vec::new();
    let capped: Vec<bool> = (0..nt).map(|k| s.is_capped(k)).collect();
    for k in (0..nt).filter(|&k| capped[k]) {
        notes.push(format!(
            "thruster {} has no max_speed: its thrust is bounded at the thrust inversion's \
             speed cap of {} rev/s",
            s.thrusters[k],
            fmt::num(verify::DEFAULT_MAX_SPEED)
        ));
    }
    if alloc.status == AllocStatus::AlmostSolved {
        notes.push("clarabel reached only its reduced accuracy (AlmostSolved)".into());
    }
    let status = match alloc.status {
        AllocStatus::Solved => "solved",
        AllocStatus::AlmostSolved => "almost_solved",
    };
    let method = match args.method {
        Method::Qp => "qp",
        Method::Inverse => "inverse",
        Method::PseudoInverse => "pseudo_inverse",
    };
    Ok(Report::either(
        args.json,
        || {
            let mut out = String::new();
            let _ = writeln!(
                out,
                "vehicle {}: allocation by {method}, status {status}",
                model.name()
            );
            let _ = writeln!(
                out,
                "  {:<10} {:>6} {:>9} {:>11} {:>11} {:>11} {:>12} {:>9}",
                "thruster",
                "role",
                "V_a m/s",
                "T_min N",
                "T_max N",
                "thrust N",
                "speed rev/s",
                "saturated"
            );
            for k in 0..nt {
                let role = if s.is_fixed(k) { "fixed" } else { "free" };
                let (lo, hi) = s.limits[k];
                let _ = writeln!(
                    out,
                    "  {:<10} {:>6} {:>9} {:>11} {:>11} {:>11} {:>12} {:>9}",
                    s.thrusters[k],
                    role,
                    fmt::fixed(s.va[k], 3),
                    fmt::fixed(lo, 4),
                    fmt::fixed(hi, 4),
                    fmt::fixed(alloc.thrusts[k], 4),
                    fmt::fixed(speeds[k], 4),
                    sat_name(alloc.saturated[k])
                );
            }
            let _ = writeln!(
                out,
                "  {:<10} {:>12} {:>12} {:>12}  unit",
                "DOF", "demanded", "achieved", "slack"
            );
            for i in 0..nd {
                let _ = writeln!(
                    out,
                    "  {:<10} {:>12} {:>12} {:>12.3e}  {}",
                    s.dofs[i],
                    fmt::fixed(tau[i], 6),
                    fmt::fixed(alloc.tau_achieved[i], 6),
                    alloc.slack[i],
                    force_unit(&s.dofs[i])
                );
            }
            for n in &notes {
                let _ = writeln!(out, "note: {n}");
            }
            out
        },
        || {
            serde_json::json!({
                "method": method,
                "status": status,
                "dofs": s.dofs,
                "thrusters": s.thrusters,
                "thrusts": alloc.thrusts,
                "speeds": speeds,
                "slack": alloc.slack,
                "tau_achieved": alloc.tau_achieved,
                "saturated": alloc.saturated.iter().map(|x| sat_name(*x)).collect::<Vec<_>>(),
                "limits": s.limits.iter().map(|(a, b)| [json_num(*a), json_num(*b)]).collect::<Vec<_>>(),
                "speed_capped": capped,
                "notes": notes,
            })
        },
    ))
}

/// The report of a QP demand beyond what the thrusters can give (the solver found no
/// allocation, [`Shortfall`]): the demand, the attainable box per DOF, the unmet demand per
/// DOF (the demand's signed distance to that box, τ_d − clamp(τ_d, box): the slack of any
/// allocation is at least this in magnitude),
/// the thrusters whose least-squares thrusts lie beyond their limits; a failed verdict.
fn beyond_reach(
    args: &AllocateArgs,
    model: &dyn VehicleModel,
    s: &Problem,
    why: &Shortfall,
) -> Report {
    let unmet: Vec<f64> = why
        .tau_d
        .iter()
        .zip(&why.reach)
        .map(|(t, (lo, hi))| t - t.clamp(*lo, *hi))
        .collect();
    let mut verdict = Verdict::new(format!("allocation of the demand on {}", model.name()));
    for (i, u) in unmet.iter().enumerate().filter(|(_, u)| **u != 0.0) {
        let (lo, hi) = why.reach[i];
        verdict.fail(format!(
            "{}: demanded {} {unit}, the thrusters reach at most {} … {} {unit} (at least {} \
             {unit} unmet)",
            s.dofs[i],
            fmt::fixed(why.tau_d[i], 3),
            fmt::fixed(lo, 3),
            fmt::fixed(hi, 3),
            fmt::fixed(u.abs(), 3),
            unit = force_unit(&s.dofs[i])
        ));
    }
    if verdict.failures.is_empty() {
        verdict.fail("the demand lies outside the attainable set (a feasibility LP)".to_string());
    }
    let beyond: Vec<(String, f64, f64, f64)> = why
        .beyond_limits
        .iter()
        .map(|&(k, t, lo, hi)| (s.thrusters[k].clone(), t, lo, hi))
        .collect();
    let report = Report::either(
        args.json,
        || {
            let mut out = String::new();
            let _ = writeln!(
                out,
                "vehicle {}: allocation by qp: the demand is beyond what the thrusters can give \
                 (the QP solver stopped: {})",
                model.name(),
                why.solver
            );
            let _ = writeln!(
                out,
                "  {:<10} {:>14} {:>14} {:>14} {:>14}  unit",
                "DOF", "demanded", "reach min", "reach max", "unmet ≥"
            );
            for i in 0..s.dofs.len() {
                let (lo, hi) = why.reach[i];
                let _ = writeln!(
                    out,
                    "  {:<10} {:>14} {:>14} {:>14} {:>14}  {}",
                    s.dofs[i],
                    fmt::fixed(why.tau_d[i], 3),
                    fmt::fixed(lo, 3),
                    fmt::fixed(hi, 3),
                    fmt::fixed(unmet[i].abs(), 3),
                    force_unit(&s.dofs[i])
                );
            }
            for (n, t, lo, hi) in &beyond {
                let _ = writeln!(
                    out,
                    "  thruster {n}: least-squares thrust {} N beyond its limits {} … {} N",
                    fmt::fixed(*t, 3),
                    fmt::fixed(*lo, 3),
                    fmt::fixed(*hi, 3)
                );
            }
            out
        },
        || {
            serde_json::json!({
                "method": "qp",
                "status": "beyond_reach",
                "solver": why.solver,
                "dofs": s.dofs,
                "thrusters": s.thrusters,
                "tau_demanded": why.tau_d,
                "reach": why.reach.iter().map(|(a, b)| [json_num(*a), json_num(*b)]).collect::<Vec<_>>(),
                "unmet": unmet,
                "beyond_limits": beyond.iter().map(|(n, t, lo, hi)| serde_json::json!({
                    "thruster": n, "least_squares_thrust": t, "limits": [json_num(*lo), json_num(*hi)],
                })).collect::<Vec<_>>(),
                "limits": s.limits.iter().map(|(a, b)| [json_num(*a), json_num(*b)]).collect::<Vec<_>>(),
                "verdict": verdict.to_json(),
            })
        },
    );
    report.with_verdict(verdict)
}

fn attainable(
    args: &AllocateArgs,
    model: &dyn VehicleModel,
    s: &Problem,
) -> Result<Report, CliError> {
    let nd = model.n_dof();
    let nt = s.thrusters.len();
    let requirements: Vec<Requirement> = match &args.require {
        Some(r) => args::assignments_in("--require", r, "DOF", &s.dofs)?
            .into_iter()
            .map(|(name, magnitude)| Requirement {
                dof: s.dofs.iter().position(|d| *d == name).unwrap_or(usize::MAX),
                magnitude,
            })
            .collect(),
        None => vec![],
    };
    let mut b = vec![0.0; nd * nt];
    model.configuration_matrix(&mut b);
    let set = AttainableSet::new(
        &b,
        nd,
        &s.roles(),
        &s.limits,
        &s.fixed_thrust,
        MAX_GRID_POINTS,
    )
    .map_err(bad)?;
    let checks = check_requirements(&set.extents, &requirements)
        .map_err(|e| CliError(format!("--require: {e}")))?;
    let capped: Vec<String> = (0..nt)
        .filter(|&k| s.is_capped(k))
        .map(|k| s.thrusters[k].clone())
        .collect();
    let ext = |v: Option<f64>| v.map_or("infeasible".to_string(), |x| fmt::fixed(x, 4));
    let mut verdict = Verdict::new("the attainable set meets every --require");
    for c in &checks {
        let dof = &s.dofs[c.requirement.dof];
        verdict.require(c.met, || {
            format!(
                "requirement not met: {dof} needs ±{} {} but attains [{}, {}]",
                fmt::num(c.requirement.magnitude),
                force_unit(dof),
                ext(c.min),
                ext(c.max)
            )
        });
    }
    let report = Report::either(
        args.json,
        || {
            let mut out = String::new();
            let _ = writeln!(
                out,
                "vehicle {}: attainable generalized forces",
                model.name()
            );
            for k in 0..nt {
                let (lo, hi) = s.limits[k];
                let role = if s.is_fixed(k) { "fixed" } else { "free" };
                let _ = writeln!(
                    out,
                    "  thruster {:<10} {role:<5} V_a {:>7} m/s  T ∈ [{}, {}] N",
                    s.thrusters[k],
                    fmt::fixed(s.va[k], 3),
                    fmt::fixed(lo, 4),
                    fmt::fixed(hi, 4)
                );
            }
            for u in &capped {
                let _ = writeln!(out, "  note: thruster {u} has no max_speed: bounded at the thrust inversion's speed cap of {} rev/s", fmt::num(verify::DEFAULT_MAX_SPEED));
            }
            let _ = writeln!(
                out,
                "  {:<8} {:>14} {:>14}  unit   (the DOF alone; others at the fixed thrusters' value)",
                "DOF", "min", "max"
            );
            for (i, x) in set.extents.iter().enumerate() {
                let _ = writeln!(
                    out,
                    "  {:<8} {:>14} {:>14}  {}",
                    s.dofs[i],
                    ext(x.min),
                    ext(x.max),
                    force_unit(&s.dofs[i])
                );
            }
            match &set.fraction {
                Some(f) => {
                    let _ = writeln!(
                        out,
                        "  attainable fraction of the bounding box: {:.4} ({} of {} grid points, {:?} per DOF{})",
                        f.fraction(),
                        f.attained,
                        f.points,
                        f.points_per_dof,
                        if f.undecided > 0 { format!(", {} undecided", f.undecided) } else { String::new() }
                    );
                }
                None => {
                    let _ = writeln!(out, "  attainable fraction: not defined (unbounded thrust: the bounding box is infinite)");
                }
            }
            let rn: Vec<&str> = set
                .condition_dofs
                .iter()
                .map(|&i| s.dofs[i].as_str())
                .collect();
            let _ = writeln!(
                out,
                "  condition number of B_free over [{}]: {}",
                rn.join(", "),
                fmt::fixed(set.condition_number, 6)
            );
            for c in &checks {
                let dof = &s.dofs[c.requirement.dof];
                let _ = writeln!(
                    out,
                    "  require {dof} ±{} {}: {}",
                    fmt::num(c.requirement.magnitude),
                    force_unit(dof),
                    if c.met { "met" } else { "NOT met" }
                );
            }
            out
        },
        || {
            let mut v = serde_json::json!({
                "dofs": s.dofs,
                "thrusters": s.thrusters,
                "limits": s.limits.iter().map(|(a, b)| [json_num(*a), json_num(*b)]).collect::<Vec<_>>(),
                "speed_capped_thrusters": capped,
                "extents": set.extents.iter().enumerate().map(|(i, x)| serde_json::json!({
                    "dof": s.dofs[i], "min": json_extent(x.min), "max": json_extent(x.max),
                })).collect::<Vec<_>>(),
                "bounding_box": set.bounding_box.iter().map(|(a, b)| [json_num(*a), json_num(*b)]).collect::<Vec<_>>(),
                "condition_number": json_num(set.condition_number),
                "condition_dofs": set.condition_dofs.iter().map(|&i| s.dofs[i].clone()).collect::<Vec<_>>(),
                "requirements": checks.iter().map(|c| serde_json::json!({
                    "dof": s.dofs[c.requirement.dof], "value": c.requirement.magnitude,
                    "min": json_extent(c.min), "max": json_extent(c.max), "met": c.met,
                })).collect::<Vec<_>>(),
                "ok": verdict.pass(),
                "verdict": verdict.to_json(),
            });
            if let (Some(f), Some(o)) = (&set.fraction, v.as_object_mut()) {
                o.insert(
                    "fraction".into(),
                    serde_json::json!({
                        "points": f.points, "attained": f.attained, "undecided": f.undecided,
                        "points_per_dof": f.points_per_dof, "fraction": f.fraction(),
                    }),
                );
            }
            v
        },
    );
    // Without --require there is nothing to judge: no verdict line.
    Ok(if requirements.is_empty() {
        report
    } else {
        report.with_verdict(verdict)
    })
}
