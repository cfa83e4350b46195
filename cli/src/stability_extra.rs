//! The parts of `fathom stability`'s report beyond the eigenvalues: the QP's active set at
//! the trim (QP scenarios), the design tolerance used, and the saturation margins
//! ([`verify::stability::ControllerCheck`]).
//!
//! JSON, added to each controller's object: `"active_set": {"thrusters": {name: "free" |
//! "lower" | "upper" | "fixed"}, "slack_used": bool, "slack": {dof: N or N·m}, "bias": ε,
//! "clarabel_difference": N, "rounds": k}` (QP only), `"design_tolerance": T`,
//! `"saturation_margin": {"headroom", "tightest", "dofs": {dof: {"disturbance": {"plus",
//! "minus", "unit", "plus_thruster", "minus_thruster"}, "step": {…, "plus_at", "minus_at"}}}}`
//! (a margin is `null` when unbounded).

use serde_json::{json, Map, Value};
use std::fmt::Write as _;
use verify::fmt;
use verify::stability::{ActiveSetAtTrim, ControllerCheck, Directed};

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
                        "unit": d.disturbance_unit,
                        "plus_thruster": d.disturbance_plus.thruster,
                        "minus_thruster": d.disturbance_minus.thruster,
                    },
                    "step": {
                        "plus": d.step_plus.margin,
                        "minus": d.step_minus.margin,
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
    let mut v = vec![
        ("design_tolerance".to_string(), json!(c.design_tolerance)),
        (
            "saturation_margin".to_string(),
            json!({
                "headroom": if m.headroom.is_finite() { json!(m.headroom) } else { Value::Null },
                "tightest": m.tightest,
                "dofs": dofs,
            }),
        ),
    ];
    if let Some(a) = &c.active_set {
        v.push(("active_set".into(), active_set_json(a)));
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
