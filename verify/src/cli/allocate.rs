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
//!   ([`crate::allocation::thrust_limits`]) and the speed found by thrust inversion.
//! - `--fixed main=12.5`: hold thruster `main` at 12.5 rev/s; its thrust T(n, V_a) enters as
//!   a known force τ_fixed (the testbed's main thruster in the paper).
//! - A thruster without a speed limit has unbounded thrust (no bound rows; said in the
//!   output); its speed is found by inversion up to 1000 rev/s.
//! - Output: thrusts (N), propeller speeds (rev/s, by
//!   [`crate::inversion::invert_thrust`]), slack s = τ_d − τ_achieved, τ_achieved, status and
//!   saturation per thruster. JSON keys: `status`, `thrusts`, `speeds`, `slack`,
//!   `tau_achieved`, `saturated`, plus `method`, `dofs`, `thrusters`, `limits`,
//!   `unbounded`, `notes`.
//! - `--attainable`: per-DOF extents (the largest/smallest force or moment in a DOF alone,
//!   other DOFs at the fixed thrusters' value), the fraction of a ≤ 20 000-point grid over the
//!   bounding box that is attainable, and the condition number of B_free
//!   ([`crate::allocation::attainable`]). `--require heave=100,pitch=20`: each named DOF must
//!   reach at least that magnitude in both directions (max ≥ value and min ≤ −value). JSON
//!   infinities (unbounded thrusters) are written as `null`.
//!
//! Exit codes: 0 success, 1 a `--require` requirement is not met (named on stderr), 2 bad
//! input (message on stderr).

// Index loops over several parallel per-DOF / per-thruster arrays read clearer than zips.
#![allow(clippy::needless_range_loop)]

use crate::allocation::attainable::{
    attainable_fraction, bounding_box, condition_number, dof_extents,
};
use crate::allocation::{
    model_limits, AllocStatus, Allocation, Allocator, InverseAllocator, QpSettings, Saturation,
    ThrusterRole,
};
use crate::backend::{load_model, Backend};
use crate::model::PlantExt;
use crate::inversion::invert_thrust;
use crate::model::VehicleModel;
use std::path::PathBuf;
use std::process::ExitCode;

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
    /// `qp` (default) or `inverse` (square B_free only).
    #[arg(long, default_value = "qp")]
    pub method: Method,
    /// `compiled` (default for a compiled-in spec) or `interpreter`.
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
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "qp" => Ok(Method::Qp),
            "inverse" => Ok(Method::Inverse),
            _ => Err(format!("unknown method `{s}` (expected `qp` or `inverse`)")),
        }
    }
}

/// Run `fathom allocate`.
pub fn run(args: AllocateArgs) -> ExitCode {
    let r = if args.attainable {
        attainable(&args)
    } else {
        allocate(&args)
    };
    match r {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(super::EXIT_BAD_INPUT)
        }
    }
}

/// Comma-separated finite numbers, exactly `len` of them.
fn parse_numbers(what: &str, s: &str, len: usize) -> Result<Vec<f64>, String> {
    let v = s
        .split(',')
        .map(|t| parse_number(what, t.trim()))
        .collect::<Result<Vec<f64>, String>>()?;
    if v.len() != len {
        return Err(format!(
            "--{what}: expected {len} comma-separated values, got {}",
            v.len()
        ));
    }
    Ok(v)
}

fn parse_number(what: &str, t: &str) -> Result<f64, String> {
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("--{what}: `{t}` is not finite")),
        Err(_) => Err(format!("--{what}: `{t}` is not a number")),
    }
}

/// `name=value,...` pairs.
fn parse_pairs(what: &str, s: &str) -> Result<Vec<(String, f64)>, String> {
    s.split(',')
        .map(|item| {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| format!("--{what}: `{item}` is not `name=value`"))?;
            Ok((name.trim().to_string(), parse_number(what, value.trim())?))
        })
        .collect()
}

/// The common setup: model, inflows, fixed thrusters (mask and thrusts), limits.
struct Setup {
    model: Box<dyn VehicleModel>,
    names: Vec<String>,
    dofs: Vec<String>,
    va: Vec<f64>,
    fixed_mask: Vec<bool>,
    fixed_speed: Vec<f64>,
    fixed_thrust: Vec<f64>,
    limits: Vec<(f64, f64)>,
}

fn setup(args: &AllocateArgs) -> Result<Setup, String> {
    let model = load_model(&args.spec, args.backend).map_err(|e| e.to_string())?;
    let nt = model.n_thrusters();
    let names = model.thruster_names();
    let dofs = model.dofs().iter().map(|d| d.name().to_string()).collect();
    let va = match &args.va {
        Some(s) => parse_numbers("va", s, nt)?,
        None => vec![0.0; nt],
    };
    let mut fixed_mask = vec![false; nt];
    let mut fixed_speed = vec![0.0; nt];
    let mut fixed_thrust = vec![0.0; nt];
    if let Some(s) = &args.fixed {
        for (name, n) in parse_pairs("fixed", s)? {
            let k = names.iter().position(|t| *t == name).ok_or_else(|| {
                format!(
                    "--fixed: no thruster `{name}` (thrusters: {})",
                    names.join(", ")
                )
            })?;
            if fixed_mask[k] {
                return Err(format!("--fixed: thruster `{name}` given twice"));
            }
            if let Some(max) = model.max_speed(k) {
                if n.abs() > max {
                    return Err(format!(
                        "--fixed: {name} = {n} rev/s exceeds its speed limit {max} rev/s"
                    ));
                }
            }
            fixed_mask[k] = true;
            fixed_speed[k] = n;
            fixed_thrust[k] = model.thrust(k, n, va[k]);
        }
    }
    if fixed_mask.iter().all(|f| *f) {
        return Err("--fixed: every thruster is fixed, nothing to allocate".into());
    }
    let mut limits = vec![(0.0, 0.0); nt];
    model_limits(model.as_ref(), &va, &mut limits);
    for k in 0..nt {
        if fixed_mask[k] {
            // Reported as the single thrust the fixed speed gives (the allocators ignore it).
            limits[k] = (fixed_thrust[k], fixed_thrust[k]);
        } else if limits[k].0.is_nan() || limits[k].1.is_nan() {
            return Err(format!(
                "thruster {}: thrust limits at V_a = {} m/s are not finite",
                names[k], va[k]
            ));
        }
    }
    Ok(Setup {
        model,
        names,
        dofs,
        va,
        fixed_mask,
        fixed_speed,
        fixed_thrust,
        limits,
    })
}

fn roles_of(s: &Setup) -> Vec<ThrusterRole> {
    (0..s.names.len())
        .map(|k| {
            if s.fixed_mask[k] {
                ThrusterRole::Fixed
            } else {
                ThrusterRole::Free {
                    weight: 1.0,
                    bounded: s.model.max_speed(k).is_some(),
                }
            }
        })
        .collect()
}

fn sat_name(s: Saturation) -> &'static str {
    match s {
        Saturation::None => "none",
        Saturation::Lower => "lower",
        Saturation::Upper => "upper",
    }
}

/// A number for JSON: infinities become null.
fn json_num(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::Value::Null
    }
}

fn allocate(args: &AllocateArgs) -> Result<ExitCode, String> {
    let s = setup(args)?;
    let nd = s.model.n_dof();
    let nt = s.names.len();
    let tau = parse_numbers("tau", args.tau.as_deref().unwrap_or(""), nd)?;
    let mut alloc = Allocation::new(nd, nt);
    match args.method {
        Method::Qp => Allocator::for_model(s.model.as_ref(), &s.fixed_mask, QpSettings::default())
            .and_then(|mut a| a.solve_into(&tau, &s.limits, &s.fixed_thrust, &mut alloc)),
        Method::Inverse => InverseAllocator::for_model(s.model.as_ref(), &s.fixed_mask)
            .and_then(|mut a| a.solve_into(&tau, &s.limits, &s.fixed_thrust, &mut alloc)),
    }
    .map_err(|e| e.to_string())?;

    let mut notes = Vec::new();
    let unbounded: Vec<bool> = (0..nt)
        .map(|k| !s.fixed_mask[k] && s.model.max_speed(k).is_none())
        .collect();
    for k in (0..nt).filter(|&k| unbounded[k]) {
        notes.push(format!(
            "thruster {} has no speed limit: its thrust is unbounded in the allocation",
            s.names[k]
        ));
    }
    let mut speeds: Vec<Option<f64>> = vec![None; nt];
    for k in 0..nt {
        if s.fixed_mask[k] {
            speeds[k] = Some(s.fixed_speed[k]);
            continue;
        }
        match invert_thrust(s.model.as_ref(), k, alloc.thrusts[k], s.va[k], 0.0) {
            Ok(n) => speeds[k] = Some(n),
            Err(e) => notes.push(format!("thruster {}: no speed: {e}", s.names[k])),
        }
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
    };
    if args.json {
        let v = serde_json::json!({
            "method": method,
            "status": status,
            "dofs": s.dofs,
            "thrusters": s.names,
            "thrusts": alloc.thrusts,
            "speeds": speeds,
            "slack": alloc.slack,
            "tau_achieved": alloc.tau_achieved,
            "saturated": alloc.saturated.iter().map(|x| sat_name(*x)).collect::<Vec<_>>(),
            "limits": s.limits.iter().map(|(a, b)| [json_num(*a), json_num(*b)]).collect::<Vec<_>>(),
            "unbounded": unbounded,
            "notes": notes,
        });
        println!("{v}");
    } else {
        println!(
            "vehicle {}: allocation by {method}, status {status}",
            s.model.name()
        );
        println!(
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
            let role = if s.fixed_mask[k] { "fixed" } else { "free" };
            let (lo, hi) = s.limits[k];
            let sp = speeds[k].map_or("-".to_string(), |n| format!("{n:.4}"));
            println!(
                "  {:<10} {:>6} {:>9.3} {:>11.4} {:>11.4} {:>11.4} {:>12} {:>9}",
                s.names[k],
                role,
                s.va[k],
                lo,
                hi,
                alloc.thrusts[k],
                sp,
                sat_name(alloc.saturated[k])
            );
        }
        println!(
            "  {:<10} {:>12} {:>12} {:>12}",
            "DOF", "demanded", "achieved", "slack"
        );
        for i in 0..nd {
            println!(
                "  {:<10} {:>12.6} {:>12.6} {:>12.3e}",
                s.dofs[i], tau[i], alloc.tau_achieved[i], alloc.slack[i]
            );
        }
        for n in &notes {
            println!("note: {n}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn attainable(args: &AllocateArgs) -> Result<ExitCode, String> {
    let s = setup(args)?;
    let nd = s.model.n_dof();
    let nt = s.names.len();
    let requirements = match &args.require {
        Some(r) => parse_pairs("require", r)?
            .into_iter()
            .map(|(name, v)| {
                let i = s.dofs.iter().position(|d| *d == name).ok_or_else(|| {
                    format!(
                        "--require: `{name}` is not a modelled DOF (DOFs: {})",
                        s.dofs.join(", ")
                    )
                })?;
                if v < 0.0 {
                    return Err(format!("--require: {name} = {v} must be ≥ 0"));
                }
                Ok((i, v))
            })
            .collect::<Result<Vec<_>, String>>()?,
        None => vec![],
    };
    let mut b = vec![0.0; nd * nt];
    s.model.configuration_matrix(&mut b);
    let roles = roles_of(&s);
    let e = |x: crate::allocation::AllocError| x.to_string();
    let extents = dof_extents(&b, nd, &roles, &s.limits, &s.fixed_thrust).map_err(e)?;
    let bbox = bounding_box(&b, nd, &roles, &s.limits, &s.fixed_thrust).map_err(e)?;
    let fraction = attainable_fraction(&b, nd, &roles, &s.limits, &s.fixed_thrust, MAX_GRID_POINTS)
        .map_err(e)?;
    let (kappa, rows) = condition_number(&b, nd, &roles).map_err(e)?;
    let unbounded: Vec<String> = (0..nt)
        .filter(|&k| !s.fixed_mask[k] && s.model.max_speed(k).is_none())
        .map(|k| s.names[k].clone())
        .collect();

    let mut failures = Vec::new();
    let mut req_json = Vec::new();
    for &(i, v) in &requirements {
        let (lo, hi) = (extents[i].min, extents[i].max);
        let met = matches!((lo, hi), (Some(lo), Some(hi)) if hi >= v && lo <= -v);
        if !met {
            failures.push(format!(
                "{} needs ±{v} but attains [{}, {}]",
                s.dofs[i],
                lo.map_or("none".into(), |x| format!("{x:.4}")),
                hi.map_or("none".into(), |x| format!("{x:.4}"))
            ));
        }
        req_json.push(serde_json::json!({
            "dof": s.dofs[i], "value": v, "min": lo.map(json_num), "max": hi.map(json_num), "met": met,
        }));
    }

    if args.json {
        let v = serde_json::json!({
            "dofs": s.dofs,
            "thrusters": s.names,
            "limits": s.limits.iter().map(|(a, b)| [json_num(*a), json_num(*b)]).collect::<Vec<_>>(),
            "unbounded_thrusters": unbounded,
            "extents": extents.iter().enumerate().map(|(i, x)| serde_json::json!({
                "dof": s.dofs[i], "min": x.min.map(json_num), "max": x.max.map(json_num),
            })).collect::<Vec<_>>(),
            "bounding_box": bbox.iter().map(|(a, b)| [json_num(*a), json_num(*b)]).collect::<Vec<_>>(),
            "fraction": fraction.as_ref().map(|f| serde_json::json!({
                "points": f.points, "attained": f.attained, "undecided": f.undecided,
                "points_per_dof": f.points_per_dof, "fraction": f.fraction(),
            })),
            "condition_number": json_num(kappa),
            "condition_dofs": rows.iter().map(|&i| s.dofs[i].clone()).collect::<Vec<_>>(),
            "requirements": req_json,
            "ok": failures.is_empty(),
        });
        println!("{v}");
    } else {
        println!("vehicle {}: attainable generalized forces", s.model.name());
        for k in 0..nt {
            let (lo, hi) = s.limits[k];
            let role = if s.fixed_mask[k] { "fixed" } else { "free" };
            println!(
                "  thruster {:<10} {role:<5} V_a {:>7.3} m/s  T ∈ [{lo:.4}, {hi:.4}] N",
                s.names[k], s.va[k]
            );
        }
        for u in &unbounded {
            println!("  note: thruster {u} has no speed limit: unbounded thrust, every demand in its span is attainable");
        }
        println!(
            "  {:<8} {:>14} {:>14}   (the DOF alone; others at the fixed thrusters' value)",
            "DOF", "min", "max"
        );
        for (i, x) in extents.iter().enumerate() {
            let f = |v: Option<f64>| v.map_or("infeasible".to_string(), |v| format!("{v:.4}"));
            println!("  {:<8} {:>14} {:>14}", s.dofs[i], f(x.min), f(x.max));
        }
        match &fraction {
            Some(f) => println!(
                "  attainable fraction of the bounding box: {:.4} ({} of {} grid points, {:?} per DOF{})",
                f.fraction(),
                f.attained,
                f.points,
                f.points_per_dof,
                if f.undecided > 0 { format!(", {} undecided", f.undecided) } else { String::new() }
            ),
            None => println!("  attainable fraction: not defined (unbounded thrust: the bounding box is infinite)"),
        }
        let rn: Vec<&str> = rows.iter().map(|&i| s.dofs[i].as_str()).collect();
        println!(
            "  condition number of B_free over [{}]: {kappa:.6}",
            rn.join(", ")
        );
        for &(i, v) in &requirements {
            let met = !failures
                .iter()
                .any(|f| f.starts_with(&format!("{} ", s.dofs[i])));
            println!(
                "  require {} ±{v}: {}",
                s.dofs[i],
                if met { "met" } else { "NOT met" }
            );
        }
    }
    if failures.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        for f in &failures {
            eprintln!("requirement not met: {f}");
        }
        Ok(ExitCode::from(super::EXIT_FAIL))
    }
}
