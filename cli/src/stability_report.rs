//! Text table and JSON of an [`Analysis`].
//!
//! JSON of one controller:
//! `{"trim": {"state": {name: value}, "speeds": {thruster: rev/s}, "thrusts": {thruster: N},
//!   "derivative": {name: value}, "free_integrators": [name], "iterations": k,
//!   "residual": r, "clipped": [thruster] (only when the pseudo-inverse clips some)}, "modes": [{"re", "im", "designed_re", "designed_im", "kind", "dof",
//!   "damping", "natural_frequency", "error"}], "clusters": [{"designed_re", "designed_im",
//!   "multiplicity", "dofs", "mean_re", "mean_im", "mean_error", "mean_limit", "spread",
//!   "spread_limit"}], "spectral_abscissa": a (every judged mode), "abscissa_mode": {"kind",
//!   "dof"}, "controlled_abscissa": c, "uncontrolled_abscissa": b, "stable": bool,
//!   "meets_margin": bool, "matches_design": bool, "pass": bool, "failures": [{"criterion":
//!   "stable" | "margin" | "design" | "shift", "dof", "mode", "sampled", "message"}],
//!   "warnings": [..],
//!   "discrete": {"dt", "spectral_radius" (judged modes), "controlled_spectral_radius",
//!   "stable", "modes": [{"re", "im", "abs", "designed_re", "designed_im", "kind", "dof",
//!   "error"}]} (or {"error": msg})}`. `uncontrolled_abscissa` is null when there is no
//!   uncontrolled mode (`n_uncontrolled` 0), `abscissa_mode` when there is no judged mode.
//! Several controllers: an object keyed by controller name, each of that form.

use serde_json::{json, Map, Value};
use std::fmt::Write;
use verify::stability::Analysis;

fn named(names: &[String], values: &[f64]) -> Value {
    Value::Object(
        names
            .iter()
            .zip(values)
            .map(|(n, v)| (n.clone(), json!(v)))
            .collect(),
    )
}

/// JSON of one analysis (module doc).
pub fn to_json(a: &Analysis) -> Value {
    let discrete = match &a.discrete {
        Ok(d) => json!({
            "dt": d.dt,
            "spectral_radius": d.spectral_radius,
            "controlled_spectral_radius": d.controlled_spectral_radius,
            "stable": d.stable,
            "meets_margin": d.meets_margin,
            "modes": d.modes,
        }),
        Err(e) => json!({ "error": e }),
    };
    let mut trim = json!({
            "state": named(&a.state_names, &a.trim.state),
            "speeds": named(&a.thruster_names, &a.trim.speeds),
            "thrusts": named(&a.thruster_names, &a.trim.thrusts),
            "derivative": named(&a.state_names, &a.trim.derivative),
            "free_integrators": a.trim.free_integrators.iter().map(|&i| a.state_names[i].clone()).collect::<Vec<_>>(),
            "iterations": a.trim.iterations,
            "residual": a.trim.residual,
    });
    if !a.trim.clipped.is_empty() {
        trim["clipped"] = json!(a.trim.clipped);
    }
    json!({
        "trim": trim,
        "modes": a.modes,
        "clusters": a.clusters,
        "spectral_abscissa": a.spectral_abscissa,
        "abscissa_mode": a.abscissa_mode.as_ref().map(|(k, d)| json!({"kind": k.as_str(), "dof": d})),
        "controlled_abscissa": a.controlled_abscissa,
        "uncontrolled_abscissa": if a.uncontrolled_abscissa.is_finite() { json!(a.uncontrolled_abscissa) } else { Value::Null },
        "n_uncontrolled": a.modes.iter().filter(|m| m.kind == verify::stability::ModeKind::Uncontrolled).count(),
        "stable": a.stable,
        "meets_margin": a.meets_margin,
        "matches_design": a.matches_design,
        "pass": a.pass,
        "failures": a.failures,
        "warnings": a.warnings,
        "discrete": discrete,
    })
}

/// JSON of several analyses: one analysis as itself, several keyed by controller name.
pub fn to_json_all(all: &[Analysis]) -> Value {
    if all.len() == 1 {
        return to_json(&all[0]);
    }
    let m: Map<String, Value> = all
        .iter()
        .map(|a| (a.controller.clone(), to_json(a)))
        .collect();
    Value::Object(m)
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |d| format!("{d:.4}"))
}

/// Human-readable report (trim, mode table, abscissa, discrete view); `error`: the heading
/// of |λ − λ_designed| (`error` where it is the design match, `shift` on a real loop with a
/// separate design loop).
pub fn to_text(a: &Analysis, show_discrete: bool, error: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "controller `{}`", a.controller);
    let _ = writeln!(
        s,
        "  trim ({} Newton iterations, residual {:.1e}):",
        a.trim.iterations, a.trim.residual
    );
    let st: Vec<String> = a
        .state_names
        .iter()
        .zip(&a.trim.state)
        .map(|(n, v)| format!("{n} = {v:.6}"))
        .collect();
    let _ = writeln!(s, "    {}", st.join(", "));
    let sp: Vec<String> = a
        .thruster_names
        .iter()
        .zip(a.trim.speeds.iter().zip(&a.trim.thrusts))
        .map(|(n, (v, t))| format!("n_{n} = {v:.4} rev/s ({t:.4} N)"))
        .collect();
    let _ = writeln!(s, "    {}", sp.join(", "));
    if !a.trim.clipped.is_empty() {
        let _ = writeln!(
            s,
            "    clipped at the limit (held at the limit speed): {}",
            a.trim.clipped.join(", ")
        );
    }
    for &i in &a.trim.free_integrators {
        let _ = writeln!(
            s,
            "    steady motion: d{}/dt = {:.6}",
            a.state_names[i], a.trim.derivative[i]
        );
    }
    let _ = writeln!(
        s,
        "  {:<16} {:>12} {:>12} {:>12} {:>12} {:>9} {:>9} {:>10}  dof",
        "mode", "re", "im", "designed re", "designed im", "damping", "ω_n", error
    );
    for m in &a.modes {
        let _ = writeln!(
            s,
            "  {:<16} {:>12.6} {:>12.6} {:>12.6} {:>12.6} {:>9} {:>9.4} {:>10.2e}  {}",
            m.kind.as_str(),
            m.re,
            m.im,
            m.designed_re,
            m.designed_im,
            opt(m.damping),
            m.natural_frequency,
            m.error,
            m.dof
        );
    }
    for c in &a.clusters {
        if error == "shift" {
            let _ = writeln!(
                s,
                "  repeated root {:.6}{:+.6}i ×{} ({}): shift of the mean {:.2e}, spread {:.2e} (not judged on the real loop)",
                c.designed_re, c.designed_im, c.multiplicity, c.dofs, c.mean_error, c.spread
            );
            continue;
        }
        let spread = match c.spread_limit {
            Some(l) => format!("≤ {l:.1e}, Jordan-block bound p = {}", c.jordan_size),
            None => format!(
                "not judged: its bound {:.1e} (p = {}) cannot tell the root from its neighbours",
                c.spread_bound, c.jordan_size
            ),
        };
        let _ = writeln!(
            s,
            "  repeated root {:.6}{:+.6}i ×{} ({}): mean error {:.2e} (≤ {:.1e}), spread {:.2e} ({spread})",
            c.designed_re,
            c.designed_im,
            c.multiplicity,
            c.dofs,
            c.mean_error,
            c.mean_limit,
            c.spread,
        );
    }
    let at = a
        .abscissa_mode
        .as_ref()
        .map(|(k, d)| format!(" ({} {d})", k.as_str()))
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "  spectral abscissa (every judged mode): {:.6} 1/s{at}",
        a.spectral_abscissa
    );
    let _ = writeln!(
        s,
        "  controlled modes: max Re λ = {:.6} 1/s",
        a.controlled_abscissa
    );
    if a.uncontrolled_abscissa.is_finite() {
        let _ = writeln!(
            s,
            "  uncontrolled modes: max Re λ = {:.6} 1/s",
            a.uncontrolled_abscissa
        );
    }
    match &a.discrete {
        Ok(d) => {
            let _ = writeln!(
                s,
                "  sampled loop (dt = {} s): spectral radius {:.9} (controlled {:.9}), {}",
                d.dt,
                d.spectral_radius,
                d.controlled_spectral_radius,
                if d.stable { "stable" } else { "NOT stable" }
            );
            if show_discrete {
                let _ = writeln!(
                    s,
                    "    {:<16} {:>14} {:>14} {:>14} {:>14} {:>10}  dof",
                    "mode", "re z", "im z", "|z|", "exp(λ_d dt)", "error"
                );
                for m in &d.modes {
                    let _ = writeln!(
                        s,
                        "    {:<16} {:>14.9} {:>14.9} {:>14.9} {:>14.9} {:>10.2e}  {}",
                        m.kind.as_str(),
                        m.re,
                        m.im,
                        m.abs,
                        m.designed_re,
                        m.error,
                        m.dof
                    );
                }
            }
        }
        Err(e) => {
            let _ = writeln!(s, "  sampled loop: not evaluated ({e})");
        }
    }
    for w in &a.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    s
}
