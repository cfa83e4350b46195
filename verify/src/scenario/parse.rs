//! TOML → [`Scenario`]: serde into span-carrying raw types, then validation.

use super::error::{Pos, ScenarioError};
use super::signal::{Disturbance, Reference, Segment};
use super::table::{ControllerTable, Ctx};
use super::*;
use serde::Deserialize;
use std::path::Path;
use std::sync::Arc;
use toml::de::DeValue;
use toml::Spanned;

use super::raw::{RawScenario, S};

/// Read and validate the scenario file at `path`.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    // The one reader of Fathom's input files: regular files up to 16 MiB (a FIFO would block
    // forever, /dev/zero read gigabytes), invalid UTF-8 located at its line and column.
    let text = model_spec::read_input_file(path, "scenario").map_err(|e| ScenarioError {
        file: e.file,
        line: e.line,
        column: e.column,
        field: e.field,
        message: e.message,
    })?;
    parse_str(&text, path)
}

/// A DOF state, or `n_<thruster>`: the speed state of a thruster with a motor lag (whether
/// the vehicle has it is checked against the model, `Scenario::check_model`).
fn is_state_name(s: &str) -> bool {
    model_spec::POSITION_NAMES.contains(&s)
        || model_spec::VELOCITY_LETTERS.contains(&s)
        || s.strip_prefix("n_").is_some_and(is_identifier)
}

/// Parse and validate scenario text; `file` is used in error messages.
pub fn parse_str(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
    let cx = Ctx { text, file };
    let doc = toml::de::DeTable::parse(text).map_err(|e| cx.serde_err(&e, ""))?;
    let doc_span = doc.span();
    let mut root = doc.into_inner();
    let controller = root.remove("controller");
    let raw = RawScenario::deserialize(toml::de::Deserializer::from(Spanned::new(doc_span, root)))
        .map_err(|e| cx.serde_err(&e, ""))?;

    let duration = cx.positive(&raw.duration, "duration")?;
    let step = cx.positive(&raw.step, "step")?;
    if step > duration {
        return Err(cx.err(
            &raw.step,
            "step",
            format!("step {step} s exceeds duration {duration} s"),
        ));
    }
    let n_steps = (duration / step).round();
    if !(n_steps <= super::MAX_STEPS as f64) {
        return Err(cx.err(
            &raw.step,
            "step",
            format!(
                "duration / step = {} s / {} s = {} steps exceeds the limit of {} steps \
                 (the time series is kept in memory, one row per step); use a larger `step` or \
                 a shorter `duration`",
                crate::fmt::num(duration),
                crate::fmt::num(step),
                crate::fmt::num(n_steps),
                super::MAX_STEPS
            ),
        ));
    }
    let integrator = match &raw.integrator {
        None => Integrator::Rk4,
        Some(s) if s.get_ref() == "rk4" => Integrator::Rk4,
        Some(s) => {
            return Err(cx.err(
                s,
                "integrator",
                format!("unknown integrator `{}` (expected \"rk4\")", s.get_ref()),
            ))
        }
    };
    let evaluation = match &raw.controller_evaluation {
        None => Evaluation::Zoh,
        Some(s) => match s.get_ref().as_str() {
            "zoh" => Evaluation::Zoh,
            "per_stage" => Evaluation::PerStage,
            o => {
                return Err(cx.err(
                    s,
                    "controller_evaluation",
                    format!("unknown evaluation `{o}` (expected \"zoh\" or \"per_stage\")"),
                ))
            }
        },
    };
    let uncontrolled = match &raw.uncontrolled {
        None => Uncontrolled::Constrained,
        Some(s) => match s.get_ref().as_str() {
            "constrained" => Uncontrolled::Constrained,
            "zero_acceleration" => Uncontrolled::ZeroAcceleration,
            o => {
                return Err(cx.err(
                    s,
                    "uncontrolled",
                    format!(
                    "unknown treatment `{o}` (expected \"constrained\" or \"zero_acceleration\")"
                ),
                ))
            }
        },
    };

    let mut controlled: Vec<Located<Dof>> = Vec::new();
    if raw.controlled.get_ref().is_empty() {
        return Err(cx.err(
            &raw.controlled,
            "controlled",
            "at least one DOF must be controlled",
        ));
    }
    for (i, c) in raw.controlled.get_ref().iter().enumerate() {
        let field = format!("controlled[{i}]");
        let d = cx.dof(c, &field)?;
        if controlled.iter().any(|x| x.value == d) {
            return Err(cx.err(c, &field, format!("DOF `{}` listed twice", d.name())));
        }
        controlled.push(cx.located(c, field, d));
    }

    let mut initial = Vec::new();
    for (k, v) in &raw.initial {
        let field = format!("initial.{}", k.get_ref());
        if !is_state_name(k.get_ref()) {
            return Err(cx.err(k, &field, format!("unknown state `{}`", k.get_ref())));
        }
        let x = cx.finite(v, &field)?;
        initial.push(cx.located(k, field, (k.get_ref().clone(), x)));
    }

    let mut references = Vec::new();
    for (k, segs) in &raw.reference {
        let base = format!("reference.{}", k.get_ref());
        if !model_spec::POSITION_NAMES.contains(&k.get_ref().as_str()) {
            return Err(cx.err(
                k,
                &base,
                format!(
                    "`{}` is not a position state (expected one of {})",
                    k.get_ref(),
                    model_spec::POSITION_NAMES.join(", ")
                ),
            ));
        }
        if segs.get_ref().is_empty() {
            return Err(cx.err(segs, &base, "a reference needs at least one segment"));
        }
        let mut out: Vec<Segment> = Vec::new();
        for (i, s) in segs.get_ref().iter().enumerate() {
            let f = format!("{base}[{i}]");
            let seg = s.get_ref();
            let from = cx.finite(&seg.from, &format!("{f}.from"))?;
            if let Some(prev) = out.last() {
                if from <= prev.from() {
                    return Err(cx.err(
                        &seg.from,
                        &format!("{f}.from"),
                        format!(
                            "segments must start at increasing times ({from} <= {})",
                            prev.from()
                        ),
                    ));
                }
            }
            let segment = match (&seg.value, &seg.table) {
                (Some(v), None) => {
                    let value = cx.finite(v, &format!("{f}.value"))?;
                    let rate = match &seg.rate {
                        Some(r) => cx.finite(r, &format!("{f}.rate"))?,
                        None => 0.0,
                    };
                    Segment::Ramp { from, value, rate }
                }
                (None, Some(tab)) => {
                    if let Some(r) = &seg.rate {
                        return Err(cx.err(
                            r,
                            &format!("{f}.rate"),
                            "`rate` applies to `value` segments, not to `table`",
                        ));
                    }
                    let mut points: Vec<(f64, f64)> = Vec::new();
                    for (j, p) in tab.get_ref().iter().enumerate() {
                        let pf = format!("{f}.table[{j}]");
                        if p.get_ref().len() != 2 {
                            return Err(cx.err(p, &pf, "each table entry is a pair [t, value]"));
                        }
                        let t = cx.finite(&p.get_ref()[0], &pf)?;
                        let v = cx.finite(&p.get_ref()[1], &pf)?;
                        if let Some(&(tp, _)) = points.last() {
                            if t <= tp {
                                return Err(cx.err(
                                    p,
                                    &pf,
                                    format!("table times must increase strictly ({t} <= {tp})"),
                                ));
                            }
                        }
                        points.push((t, v));
                    }
                    if points.is_empty() {
                        return Err(cx.err(tab, &format!("{f}.table"), "table is empty"));
                    }
                    Segment::Table { from, points }
                }
                (Some(_), Some(tab)) => {
                    return Err(cx.err(
                        tab,
                        &format!("{f}.table"),
                        "give either `value` or `table`, not both",
                    ))
                }
                (None, None) => return Err(cx.err(s, &f, "missing field `value` (or `table`)")),
            };
            out.push(segment);
        }
        references.push(cx.located(k, base, (k.get_ref().clone(), Reference { segments: out })));
    }

    let mut disturbances = Vec::new();
    for (k, d) in &raw.disturbance {
        let base = format!("disturbance.{}", k.get_ref());
        let dof = cx.dof(k, &base)?;
        let r = d.get_ref();
        let get = |v: &Option<S<f64>>, name: &str| -> Result<f64, ScenarioError> {
            match v {
                Some(v) => cx.finite(v, &format!("{base}.{name}")),
                None => Ok(0.0),
            }
        };
        let dist = Disturbance {
            constant: get(&r.constant, "constant")?,
            amplitude: get(&r.amplitude, "amplitude")?,
            omega: get(&r.omega, "omega")?,
            phase: get(&r.phase, "phase")?,
        };
        disturbances.push(cx.located(k, base, (dof, dist)));
    }

    let mut fixed_speed = Vec::new();
    let mut priority = Vec::new();
    let mut allocation = Located {
        value: Allocation::Inverse,
        pos: Pos::default(),
        field: "thrusters.allocation".into(),
    };
    if let Some(th) = &raw.thrusters {
        for (k, v) in &th.get_ref().fixed_speed {
            let field = format!("thrusters.fixed_speed.{}", k.get_ref());
            let n = cx.finite(v, &field)?;
            fixed_speed.push(cx.located(k, field, (k.get_ref().clone(), n)));
        }
        for (k, v) in &th.get_ref().priority {
            let field = format!("thrusters.priority.{}", k.get_ref());
            let Some(dof) = Dof::from_name(k.get_ref()) else {
                return Err(cx.err(
                    k,
                    &field,
                    format!(
                        "`{}` is not a DOF (surge, sway, heave, roll, pitch, yaw)",
                        k.get_ref()
                    ),
                ));
            };
            let w = cx.positive(v, &field)?;
            priority.push(cx.located(k, field, (dof, w)));
        }
        if let Some(a) = &th.get_ref().allocation {
            let value = match a.get_ref().as_str() {
                "inverse" => Allocation::Inverse,
                "qp" => Allocation::Qp,
                o => {
                    return Err(cx.err(
                        a,
                        "thrusters.allocation",
                        format!("unknown allocation `{o}` (expected \"inverse\" or \"qp\")"),
                    ))
                }
            };
            allocation = cx.located(a, "thrusters.allocation".into(), value);
        } else {
            allocation.pos = cx.pos(th);
        }
        if allocation.value == Allocation::Inverse {
            if let Some((k, _)) = th.get_ref().priority.iter().next() {
                return Err(cx.err(
                    k,
                    &format!("thrusters.priority.{}", k.get_ref()),
                    "`priority` weighs the QP's slack: it needs allocation = \"qp\"",
                ));
            }
        }
    }

    let controllers = controllers(&cx, controller, &controlled, evaluation)?;

    Ok(Scenario {
        file: file.to_path_buf(),
        name: raw
            .name
            .map_or_else(|| "scenario".to_string(), |n| n.into_inner()),
        duration,
        step,
        integrator,
        evaluation,
        initial,
        references,
        disturbances,
        controlled,
        uncontrolled,
        fixed_speed,
        priority,
        allocation,
        controllers,
    })
}

/// `"a"`, `"a" or "b"`, `"a", "b" or "c"`.
fn or_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [a] => a.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// The `[[controller]]` tables: `type` and `name` are read here, everything else by the
/// registered controller's own `parse` (see [`fathom_control::registry`]).
fn controllers(
    cx: &Ctx<'_>,
    value: Option<Spanned<DeValue<'_>>>,
    controlled: &[Located<Dof>],
    evaluation: Evaluation,
) -> Result<Vec<ControllerSpec>, ScenarioError> {
    let start = Pos { line: 1, column: 1 };
    let Some(value) = value else {
        return Err(cx.err_at(start, "controller", "missing field `controller`"));
    };
    let DeValue::Array(items) = value.get_ref() else {
        return Err(cx.err(
            &value,
            "controller",
            "`controller` must be an array of tables ([[controller]])",
        ));
    };
    if items.is_empty() {
        return Err(cx.err(
            &value,
            "controller",
            "at least one [[controller]] is needed",
        ));
    }
    let mut out: Vec<ControllerSpec> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let base = format!("controller[{i}]");
        let DeValue::Table(table) = item.get_ref() else {
            return Err(cx.err(item, &base, "each [[controller]] entry must be a table"));
        };
        let mut table = table.clone();
        let string =
            |v: &Spanned<DeValue<'_>>, key: &str| -> Result<Spanned<String>, ScenarioError> {
                match v.get_ref() {
                    DeValue::String(s) => Ok(Spanned::new(v.span(), s.to_string())),
                    o => Err(cx.err(
                        v,
                        &format!("{base}.{key}"),
                        format!("invalid type: {}, expected a string", o.type_str()),
                    )),
                }
            };
        let Some(kind_v) = table.remove("type") else {
            return Err(cx.err(item, &format!("{base}.type"), "missing field `type`"));
        };
        let kind = string(&kind_v, "type")?;
        let name_s = match table.remove("name") {
            Some(v) => Some(string(&v, "name")?),
            None => None,
        };
        let label = match table.remove("label") {
            Some(v) => {
                let l = string(&v, "label")?;
                let text = l.get_ref();
                if text.trim().is_empty()
                    || text.chars().count() > MAX_CONTROLLER_NAME
                    || text.chars().any(char::is_control)
                {
                    return Err(cx.err(
                        &l,
                        &format!("{base}.label"),
                        format!(
                            "label `{}` must be 1 to {MAX_CONTROLLER_NAME} characters without \
                             control characters",
                            text.escape_debug()
                        ),
                    ));
                }
                Some(l.into_inner())
            }
            None => None,
        };
        let Some(parse) = super::controllers::registered(kind.get_ref()).map(|c| c.parse) else {
            let known: Vec<String> = super::controllers::type_names()
                .iter()
                .map(|n| format!("\"{n}\""))
                .collect();
            return Err(cx.err(
                &kind,
                &format!("{base}.type"),
                format!(
                    "unknown controller type `{}` (expected {})",
                    kind.get_ref(),
                    or_list(&known)
                ),
            ));
        };
        let name = name_s
            .as_ref()
            .map_or_else(|| kind.get_ref().clone(), |n| n.get_ref().clone());
        if !is_identifier(&name) {
            let at = name_s.as_ref().map_or(cx.pos(&kind), |n| cx.pos(n));
            return Err(cx.err_at(
                at,
                &format!("{base}.name"),
                format!(
                    "controller name `{name}` is not an identifier ([A-Za-z_][A-Za-z0-9_]*, at most {MAX_CONTROLLER_NAME} characters; it names output files)"
                ),
            ));
        }
        if out.iter().any(|x| x.name == name) {
            let at = name_s.as_ref().map_or(cx.pos(item), |n| cx.pos(n));
            return Err(cx.err_at(
                at,
                &format!("{base}.name"),
                format!("two controllers named `{name}`"),
            ));
        }
        let own = ControllerTable {
            value: Spanned::new(item.span(), DeValue::Table(table)),
            cx,
            base,
            pos: cx.pos(item),
            controlled,
            evaluation,
        };
        let config = parse(&own)?;
        out.push(ControllerSpec {
            name,
            label,
            kind: kind.into_inner(),
            config: Arc::from(config),
            pos: own.pos,
        });
    }
    Ok(out)
}
