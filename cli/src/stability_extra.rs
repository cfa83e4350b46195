//! The parts of `fathom stability`'s report beyond the eigenvalues: the QP's active set at
//! the trim (QP scenarios), the design tolerance used, and the saturation margins
//! ([`verify::stability::ControllerCheck`]).
//!
//! JSON, added to each controller's object: `"active_set": {"thrusters": {name: "free" |
//! "lower" | "upper" | "fixed"}, "slack_used": bool, "slack": {dof: N or N·m}, "bias": ε,
//! "clarabel_difference": N, "rounds": k}` (QP only), `"design_tolerance": T`,
//! `"saturation_margin": {"headroom", "tightest", "dofs": {dof: {"disturbance": {"plus",
//! "minus", "unit", "plus_thruster", "minus_thruster"}, "step": {…, "plus_at", "minus_at"}}}}`
//! (a margin is `null` exactly when it is unbounded, no limited thruster approaching a limit:
//! each `disturbance` and `step` lists those directions in `"unbounded": ["plus", …]`, and
//! `"headroom_unbounded"` says the same of the headroom), `"reproduces_design": bool`, `"pass": bool` (the
//! controller's whole verdict: the real loop's and the design loop's), and, when the real loop
//! has motor lag or a disturbance, `"design_loop": {"idealized": [what it changes],
//! "tolerance", "trim": {name: value}, "modes", "clusters", "matches_design", "failures"}` and
//! `"shifts": [{"kind", "dof", "designed_re", "designed_im", "re", "im", "shift"}]` (the real
//! loop's controlled and actuator modes against their designed poles, 1/s).

use serde_json::{json, Map, Value};
use std::fmt::Write as _;
use verify::fmt;
use verify::stability::{ActiveSetAtTrim, ControllerCheck, Criteria, Directed, ModeKind};

/// The JSON of the QP's active set at the trim.
fn active_set_json(q: &ActiveSetAtTrim) -> Value {
    let th: Map<String, Value> = q
        .thrusters
        .iter()
        .map(|(n, b)| (n.clone(), json!(b.map_or("fixed", |b| b.as_str()))))
        .collect();
    let slack: Map<String, Value> = q.slack.iter().map(|(n, v)| (n.clone(), json!(v))).collect();
    json!({
        "thrusters": th,
        "slack_used": q.slack_used,
        "slack": slack,
        "bias": q.bias,
        "clarabel_difference": q.clarabel_difference,
        "rounds": q.rounds,
    })
}

/// The text line of the QP's active set at the trim.
fn active_set_text(q: &ActiveSetAtTrim) -> String {
    let list: Vec<String> = q
        .thrusters
        .iter()
        .filter_map(|(n, b)| b.map(|b| format!("{n} {}", b.as_str())))
        .collect();
    format!(
        "  QP active set at the trim: {}; slack {}used (max |s| = {:.3e}); bias ε = {:.3e}; |T − T_clarabel| ≤ {:.1e} N\n",
        list.join(", "),
        if q.slack_used { "" } else { "not " },
        q.max_slack(),
        q.bias,
        q.clarabel_difference
    )
}

/// The real loop's controlled and actuator modes, the ones whose shift from the design is
/// reported.
fn shifted(c: &ControllerCheck) -> impl Iterator<Item = &verify::stability::Mode> {
    c.analysis
        .modes
        .iter()
        .filter(|m| m.kind.is_controlled() || m.kind == ModeKind::Actuator)
}

/// "yes" / "NO".
fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "NO"
    }
}

/// The controller's verdict lines: the design loop and the real loop's shifts (when they
/// differ), each criterion's answer, and the failures.
pub fn verdict_text(c: &ControllerCheck, criteria: &Criteria, sample: bool) -> String {
    let a = &c.analysis;
    let mut t = String::new();
    if let Some(d) = &c.design_loop {
        let da = &d.analysis;
        let _ = writeln!(
            t,
            "  {}: max |λ − λ_designed| {:.3e} over its controlled modes (tolerance {:.3e}{})",
            d.label(),
            da.max_design_error(),
            d.tolerance,
            if da.clusters.is_empty() {
                String::new()
            } else {
                format!(
                    ", {} repeated root(s) judged as clusters",
                    da.clusters.len()
                )
            }
        );
        let _ = writeln!(
            t,
            "  shift of the real loop from the design ({}):",
            match criteria.max_shift {
                Some(b) => format!("judged: --max-shift {}", fmt::num(b)),
                None => "reported, not judged; --max-shift bounds it".into(),
            }
        );
        for m in shifted(c) {
            let _ = writeln!(
                t,
                "    {:<10} {:<12} designed {:>10.6}{:+.6}i  real {:>10.6}{:+.6}i  shift {:.3e}",
                m.kind.as_str(),
                m.dof,
                m.designed_re,
                m.designed_im,
                m.re,
                m.im,
                m.error
            );
        }
    }
    let margin = if criteria.margin > 0.0 || criteria.margin_uncontrolled > 0.0 {
        format!(
            "  meets margin {} 1/s (uncontrolled {} 1/s): {}\n",
            fmt::num(criteria.margin),
            fmt::num(criteria.margin_uncontrolled),
            yes(a.meets_margin)
        )
    } else {
        String::new()
    };
    let _ = write!(
        t,
        "  stable: {} (spectral abscissa {} 1/s)\n{margin}",
        yes(a.stable),
        fmt::fixed(a.spectral_abscissa, 6)
    );
    if sample {
        let _ = writeln!(
            t,
            "  reproduces the design: not judged (a perturbed plant is not the design model)"
        );
    } else {
        let _ = writeln!(
            t,
            "  reproduces the design: {}{}",
            yes(c.reproduces_design),
            if c.design_loop.is_some() {
                " (on the design loop)"
            } else {
                ""
            }
        );
    }
    let design_failures = c.design_loop.iter().flat_map(|d| {
        d.analysis
            .failures
            .iter()
            .map(move |f| format!("design loop: {f}"))
    });
    let failures: Vec<String> = a
        .failures
        .iter()
        .map(|f| f.to_string())
        .chain(design_failures)
        .collect();
    if failures.is_empty() {
        let _ = writeln!(t, "  verdict: PASS");
    } else {
        let _ = writeln!(t, "  verdict: FAIL");
        for f in failures {
            let _ = writeln!(t, "    {f}");
        }
    }
    t
}

/// Text lines appended to the controller's table.
pub fn to_text(c: &ControllerCheck) -> String {
    let mut t = c
        .active_set
        .as_ref()
        .map(active_set_text)
        .unwrap_or_default();
    let _ = writeln!(t, "  design tolerance: {:.3e}", c.design_tolerance);
    let m = &c.margins;
    let _ = writeln!(
        t,
        "  saturation margins (headroom at the trim {} N, {}):",
        fmt::fixed(m.headroom, 3),
        m.tightest.as_deref().unwrap_or("no limited thruster")
    );
    let d = |x: &Directed| match x.margin {
        Some(v) => {
            let why = match (&x.thruster, &x.at) {
                (Some(n), Some(a)) => format!(" ({n}, {a})"),
                (Some(n), None) => format!(" ({n})"),
                (None, Some(a)) => format!(" ({a})"),
                (None, None) => String::new(),
            };
            format!("{}{why}", fmt::fixed(v, 4))
        }
        None => "unbounded".into(),
    };
    for dm in &m.dofs {
        let _ = writeln!(
            t,
            "    {}: disturbance +{} / −{} {}; reference step +{} / −{} {}",
            dm.dof,
            d(&dm.disturbance_plus),
            d(&dm.disturbance_minus),
            dm.disturbance_unit,
            d(&dm.step_plus),
            d(&dm.step_minus),
            dm.step_unit
        );
    }
    t
}

/// The keys one controller adds.
fn json(c: &ControllerCheck) -> Vec<(String, Value)> {
    let m = &c.margins;
    // A margin is `null` exactly when it is unbounded, and `unbounded` lists which.
    fn unbounded(pairs: [(&'static str, &Directed); 2]) -> Vec<&'static str> {
        pairs
            .iter()
            .filter(|(_, x)| x.margin.is_none())
            .map(|(n, _)| *n)
            .collect()
    }
    let dofs: Map<String, Value> = m
        .dofs
        .iter()
        .map(|d| {
            (
                d.dof.clone(),
                json!({
                    "disturbance": {
                        "plus": d.disturbance_plus.margin,
                        "minus": d.disturbance_minus.margin,
                        "unbounded": unbounded([("plus", &d.disturbance_plus), ("minus", &d.disturbance_minus)]),
                        "unit": d.disturbance_unit,
                        "plus_thruster": d.disturbance_plus.thruster,
                        "minus_thruster": d.disturbance_minus.thruster,
                    },
                    "step": {
                        "plus": d.step_plus.margin,
                        "minus": d.step_minus.margin,
                        "unbounded": unbounded([("plus", &d.step_plus), ("minus", &d.step_minus)]),
                        "unit": d.step_unit,
                        "plus_thruster": d.step_plus.thruster,
                        "minus_thruster": d.step_minus.thruster,
                        "plus_at": d.step_plus.at,
                        "minus_at": d.step_minus.at,
                    },
                }),
            )
        })
        .collect();
    let design_pass = c.design_loop.as_ref().is_none_or(|d| d.analysis.pass);
    let mut v = vec![
        ("design_tolerance".to_string(), json!(c.design_tolerance)),
        ("reproduces_design".to_string(), json!(c.reproduces_design)),
        ("pass".to_string(), json!(c.analysis.pass && design_pass)),
        (
            "saturation_margin".to_string(),
            json!({
                "headroom": if m.headroom.is_finite() { json!(m.headroom) } else { Value::Null },
                "headroom_unbounded": !m.headroom.is_finite(),
                "tightest": m.tightest,
                "dofs": dofs,
            }),
        ),
    ];
    if let Some(a) = &c.active_set {
        v.push(("active_set".into(), active_set_json(a)));
    }
    if let Some(d) = &c.design_loop {
        let da = &d.analysis;
        let trim: Map<String, Value> = da
            .state_names
            .iter()
            .zip(&da.trim.state)
            .map(|(n, x)| (n.clone(), json!(x)))
            .collect();
        v.push((
            "design_loop".into(),
            json!({
                "idealized": d.idealized,
                "tolerance": d.tolerance,
                "trim": trim,
                "modes": da.modes,
                "clusters": da.clusters,
                "matches_design": da.matches_design,
                "failures": da.failures,
            }),
        ));
        let shifts: Vec<Value> = shifted(c)
            .map(|m| {
                json!({"kind": m.kind.as_str(), "dof": m.dof, "designed_re": m.designed_re,
                       "designed_im": m.designed_im, "re": m.re, "im": m.im, "shift": m.error})
            })
            .collect();
        v.push(("shifts".into(), json!(shifts)));
    }
    v
}

/// Insert each controller's extra keys into the JSON of [`crate::stability_report::to_json_all`]
/// (one controller: the top-level object; several: keyed by controller name).
pub fn insert_json(v: &mut Value, checks: &[ControllerCheck]) {
    let single = checks.len() == 1;
    for c in checks {
        let a = &c.analysis;
        let target = if single {
            v.as_object_mut()
        } else {
            v.get_mut(&a.controller).and_then(Value::as_object_mut)
        };
        if let Some(o) = target {
            for (k, x) in json(c) {
                o.insert(k, x);
            }
        }
    }
}
