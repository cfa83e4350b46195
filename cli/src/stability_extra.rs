//! The parts of `fathom stability`'s report beyond the eigenvalues: the QP's active set at
//! the trim (QP scenarios), the design tolerance used, the saturation margins, and the
//! `--require-margin` gate.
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
use verify::stability::Analysis;
use verify::stability::ClosedLoop;
use verify::stability::{Directed, SaturationMargin};
use verify::Verdict;

/// What one controller's report adds.
pub struct Extra {
    active_set: Option<Value>,
    active_text: Option<String>,
    tolerance: f64,
    margin: SaturationMargin,
}

impl Extra {
    pub fn new(cl: &ClosedLoop<'_>, tolerance: f64, margin: SaturationMargin) -> Self {
        let s = &cl.setup;
        let (active_set, active_text) = match cl.qp_trim() {
            Some(q) => {
                let bounds = q.bounds(s.nt);
                let th: Map<String, Value> = s
                    .thruster_names
                    .iter()
                    .zip(&bounds)
                    .map(|(n, b)| (n.clone(), json!(b.map_or("fixed", |b| b.as_str()))))
                    .collect();
                let slack: Map<String, Value> = s
                    .dof_names
                    .iter()
                    .zip(&q.identified.slack)
                    .map(|(n, v)| (n.clone(), json!(v)))
                    .collect();
                let id = &q.identified;
                let v = json!({
                    "thrusters": th,
                    "slack_used": id.slack_used,
                    "slack": slack,
                    "bias": q.bias,
                    "clarabel_difference": id.clarabel_difference,
                    "rounds": q.rounds,
                });
                let mut t = String::new();
                let list: Vec<String> = s
                    .thruster_names
                    .iter()
                    .zip(&bounds)
                    .filter_map(|(n, b)| b.map(|b| format!("{n} {}", b.as_str())))
                    .collect();
                let _ = writeln!(
                    t,
                    "  QP active set at the trim: {}; slack {}used (max |s| = {:.3e}); bias ε = {:.3e}; |T − T_clarabel| ≤ {:.1e} N",
                    list.join(", "),
                    if id.slack_used { "" } else { "not " },
                    id.slack.iter().fold(0.0f64, |m, v| m.max(v.abs())),
                    q.bias,
                    id.clarabel_difference
                );
                (Some(v), Some(t))
            }
            None => (None, None),
        };
        Extra {
            active_set,
            active_text,
            tolerance,
            margin,
        }
    }

    /// Text lines appended to the controller's table.
    pub fn to_text(&self) -> String {
        let mut t = self.active_text.clone().unwrap_or_default();
        let _ = writeln!(t, "  design tolerance: {:.3e}", self.tolerance);
        let m = &self.margin;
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

    fn json(&self) -> Vec<(String, Value)> {
        let m = &self.margin;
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
            ("design_tolerance".to_string(), json!(self.tolerance)),
            (
                "saturation_margin".to_string(),
                json!({
                    "headroom": if m.headroom.is_finite() { json!(m.headroom) } else { Value::Null },
                    "tightest": m.tightest,
                    "dofs": dofs,
                }),
            ),
        ];
        if let Some(a) = &self.active_set {
            v.push(("active_set".into(), a.clone()));
        }
        v
    }

    /// `--require-margin`: each listed DOF's disturbance margin (both signs) ≥ its minimum.
    pub fn judge(&self, controller: &str, required: &[(String, f64)], verdict: &mut Verdict) {
        for (dof, min) in required {
            if let Some(d) = self.margin.dofs.iter().find(|d| &d.dof == dof) {
                for (sign, x) in [("+", &d.disturbance_plus), ("−", &d.disturbance_minus)] {
                    let v = x.margin.unwrap_or(f64::INFINITY);
                    verdict.require(v >= *min, || {
                        format!(
                            "controller `{controller}`: saturation margin of {dof} ({sign}) is {} {} < required {} {}{}",
                            fmt::fixed(v, 4),
                            d.disturbance_unit,
                            fmt::num(*min),
                            d.disturbance_unit,
                            x.thruster
                                .as_ref()
                                .map(|n| format!(" (thruster `{n}` reaches its limit)"))
                                .unwrap_or_default()
                        )
                    });
                }
            }
        }
    }
}

/// Insert each controller's extra keys into the JSON of [`crate::stability_report::to_json_all`]
/// (one controller: the top-level object; several: keyed by controller name).
pub fn insert_json(v: &mut Value, all: &[Analysis], extras: &[Extra]) {
    let single = all.len() == 1;
    for (a, e) in all.iter().zip(extras) {
        let target = if single {
            v.as_object_mut()
        } else {
            v.get_mut(&a.controller).and_then(Value::as_object_mut)
        };
        if let Some(o) = target {
            for (k, x) in e.json() {
                o.insert(k, x);
            }
        }
    }
}
