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

use super::raw::{RawDisturbance, RawScenario, RawSegment, RawThrusters, Table, S};
use std::collections::BTreeMap;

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
///
/// The parts are validated in the order of the fields below (timing, integrator, evaluation,
/// uncontrolled DOFs, controlled DOFs, initial state, references, disturbances, thrusters,
/// controllers): the first error in that order is the one reported.
pub fn parse_str(text: &str, file: &Path) -> Result<Scenario, ScenarioError> {
    let cx = Ctx { text, file };
    let doc = toml::de::DeTable::parse(text).map_err(|e| cx.serde_err(&e, ""))?;
    let doc_span = doc.span();
    let mut root = doc.into_inner();
    let controller = root.remove("controller");
    let raw = RawScenario::deserialize(toml::de::Deserializer::from(Spanned::new(doc_span, root)))
        .map_err(|e| cx.serde_err(&e, ""))?;

    let (duration, step) = timing(&cx, &raw.duration, &raw.step)?;
    let trim_at = trim_at(&cx, raw.trim_at.as_ref(), duration)?;
    let integrator = integrator(&cx, raw.integrator.as_ref())?;
    let evaluation = evaluation(&cx, raw.controller_evaluation.as_ref())?;
    let uncontrolled = uncontrolled(&cx, raw.uncontrolled.as_ref())?;
    let controlled = controlled(&cx, &raw.controlled)?;
    let initial = initial(&cx, &raw.initial)?;
    let references = references(&cx, &raw.reference)?;
    let disturbances = disturbances(&cx, &raw.disturbance)?;
    let thrusters = thrusters(&cx, raw.thrusters.as_ref())?;
    let controllers = controllers(&cx, controller, &controlled, evaluation, step)?;

    Ok(Scenario {
        file: file.to_path_buf(),
        name: raw
            .name
            .map_or_else(|| "scenario".to_string(), |n| n.into_inner()),
        duration,
        step,
        trim_at,
        integrator,
        evaluation,
        initial,
        references,
        disturbances,
        controlled,
        uncontrolled,
        fixed_speed: thrusters.fixed_speed,
        priority: thrusters.priority,
        weights: thrusters.weights,
        allocation: thrusters.allocation,
        controllers,
    })
}

/// `duration` and `step`: both > 0, the step at most the duration, and at most
/// [`super::MAX_STEPS`] steps.
fn timing(cx: &Ctx<'_>, duration: &S<f64>, step: &S<f64>) -> Result<(f64, f64), ScenarioError> {
    let raw_step = step;
    let duration = cx.positive(duration, "duration")?;
    let step = cx.positive(raw_step, "step")?;
    if step > duration {
        return Err(cx.err(
            raw_step,
            "step",
            format!("step {step} s exceeds duration {duration} s"),
        ));
    }
    let n_steps = (duration / step).round();
    if !(n_steps <= super::MAX_STEPS as f64) {
        return Err(cx.err(
            raw_step,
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
    Ok((duration, step))
}

/// `trim_at`: a time within the scenario, 0 to `duration` s.
fn trim_at(
    cx: &Ctx<'_>,
    raw: Option<&S<f64>>,
    duration: f64,
) -> Result<Option<f64>, ScenarioError> {
    let Some(v) = raw else {
        return Ok(None);
    };
    let t = cx.finite(v, "trim_at")?;
    if (0.0..=duration).contains(&t) {
        Ok(Some(t))
    } else {
        Err(cx.err(
            v,
            "trim_at",
            format!(
                "must be a time within the scenario, 0 to {} s, got {}",
                crate::fmt::num(duration),
                crate::fmt::num(t)
            ),
        ))
    }
}

/// `integrator`: "rk4" (the default).
fn integrator(cx: &Ctx<'_>, raw: Option<&S<String>>) -> Result<Integrator, ScenarioError> {
    match raw {
        None => Ok(Integrator::Rk4),
        Some(s) if s.get_ref() == "rk4" => Ok(Integrator::Rk4),
        Some(s) => Err(cx.err(
            s,
            "integrator",
            format!("unknown integrator `{}` (expected \"rk4\")", s.get_ref()),
        )),
    }
}

/// `controller_evaluation`: "zoh" (the default) or "per_stage".
fn evaluation(cx: &Ctx<'_>, raw: Option<&S<String>>) -> Result<Evaluation, ScenarioError> {
    let Some(s) = raw else {
        return Ok(Evaluation::Zoh);
    };
    match s.get_ref().as_str() {
        "zoh" => Ok(Evaluation::Zoh),
        "per_stage" => Ok(Evaluation::PerStage),
        o => Err(cx.err(
            s,
            "controller_evaluation",
            format!("unknown evaluation `{o}` (expected \"zoh\" or \"per_stage\")"),
        )),
    }
}

/// `uncontrolled`: "constrained" (the default) or "zero_acceleration".
fn uncontrolled(cx: &Ctx<'_>, raw: Option<&S<String>>) -> Result<Uncontrolled, ScenarioError> {
    let Some(s) = raw else {
        return Ok(Uncontrolled::Constrained);
    };
    match s.get_ref().as_str() {
        "constrained" => Ok(Uncontrolled::Constrained),
        "zero_acceleration" => Ok(Uncontrolled::ZeroAcceleration),
        o => Err(cx.err(
            s,
            "uncontrolled",
            format!("unknown treatment `{o}` (expected \"constrained\" or \"zero_acceleration\")"),
        )),
    }
}

/// `controlled`: at least one DOF, none twice.
fn controlled(cx: &Ctx<'_>, raw: &S<Vec<S<String>>>) -> Result<Vec<Located<Dof>>, ScenarioError> {
    if raw.get_ref().is_empty() {
        return Err(cx.err(raw, "controlled", "at least one DOF must be controlled"));
    }
    let mut controlled: Vec<Located<Dof>> = Vec::new();
    for (i, c) in raw.get_ref().iter().enumerate() {
        let field = format!("controlled[{i}]");
        let d = cx.dof(c, &field)?;
        if controlled.iter().any(|x| x.value == d) {
            return Err(cx.err(c, &field, format!("DOF `{}` listed twice", d.name())));
        }
        controlled.push(cx.located(c, field, d));
    }
    Ok(controlled)
}

/// `[initial]`: finite values of known state names.
fn initial(
    cx: &Ctx<'_>,
    raw: &BTreeMap<S<String>, S<f64>>,
) -> Result<Vec<Located<(String, f64)>>, ScenarioError> {
    let mut initial = Vec::new();
    for (k, v) in raw {
        let field = format!("initial.{}", k.get_ref());
        if !is_state_name(k.get_ref()) {
            return Err(cx.err(k, &field, format!("unknown state `{}`", k.get_ref())));
        }
        let x = cx.finite(v, &field)?;
        if matches!(k.get_ref().as_str(), "x" | "y" | "z") && !(x.abs() <= super::MAX_POSITION) {
            return Err(cx.err(
                v,
                &field,
                format!(
                    "initial position {} m is beyond ±{} m: a local NED frame describes no \
                     vehicle that far from its origin (the Earth's radius is 6.4e6 m)",
                    crate::fmt::num(x),
                    crate::fmt::num(super::MAX_POSITION)
                ),
            ));
        }
        initial.push(cx.located(k, field, (k.get_ref().clone(), x)));
    }
    Ok(initial)
}

/// `[[reference.<s>]]`: per position state, at least one segment, starting at increasing
/// times.
fn references(
    cx: &Ctx<'_>,
    raw: &BTreeMap<S<String>, S<Vec<S<RawSegment>>>>,
) -> Result<Vec<Located<(String, Reference)>>, ScenarioError> {
    let mut references = Vec::new();
    for (k, segs) in raw {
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
            let segment = segment(cx, &format!("{base}[{i}]"), s, out.last())?;
            out.push(segment);
        }
        references.push(cx.located(k, base, (k.get_ref().clone(), Reference { segments: out })));
    }
    Ok(references)
}

/// One reference segment (field `f`): `from` after the previous segment's, then a `value`
/// (with an optional `rate`) or a `table`.
fn segment(
    cx: &Ctx<'_>,
    f: &str,
    s: &S<RawSegment>,
    prev: Option<&Segment>,
) -> Result<Segment, ScenarioError> {
    let seg = s.get_ref();
    let from = cx.finite(&seg.from, &format!("{f}.from"))?;
    if let Some(prev) = prev {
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
    match (&seg.value, &seg.table) {
        (Some(v), None) => {
            let value = cx.finite(v, &format!("{f}.value"))?;
            let rate = match &seg.rate {
                Some(r) => cx.finite(r, &format!("{f}.rate"))?,
                None => 0.0,
            };
            Ok(Segment::Ramp { from, value, rate })
        }
        (None, Some(tab)) => {
            if let Some(r) = &seg.rate {
                return Err(cx.err(
                    r,
                    &format!("{f}.rate"),
                    "`rate` applies to `value` segments, not to `table`",
                ));
            }
            let points = table_points(cx, f, tab)?;
            Ok(Segment::Table { from, points })
        }
        (Some(_), Some(tab)) => Err(cx.err(
            tab,
            &format!("{f}.table"),
            "give either `value` or `table`, not both",
        )),
        (None, None) => Err(cx.err(s, f, "missing field `value` (or `table`)")),
    }
}

/// The `table` of segment `f`: finite [t, value] pairs, times strictly increasing, at least
/// one.
fn table_points(cx: &Ctx<'_>, f: &str, tab: &S<Table>) -> Result<Vec<(f64, f64)>, ScenarioError> {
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
    Ok(points)
}

/// `[disturbance.<dof>]`: finite terms, missing ones 0.
fn disturbances(
    cx: &Ctx<'_>,
    raw: &BTreeMap<S<String>, S<RawDisturbance>>,
) -> Result<Vec<Located<(Dof, Disturbance)>>, ScenarioError> {
    let mut disturbances = Vec::new();
    for (k, d) in raw {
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
    Ok(disturbances)
}

/// What `[thrusters]` sets: the fields of [`Scenario`] of the same names.
struct Thrusters {
    fixed_speed: Vec<Located<(String, f64)>>,
    priority: Vec<Located<(Dof, f64)>>,
    weights: Vec<Located<(String, f64)>>,
    allocation: Located<Allocation>,
}

/// `[thrusters]`: fixed speeds (finite), priorities (per DOF, > 0, QP only) and the
/// allocation ("inverse" by default).
fn thrusters(cx: &Ctx<'_>, raw: Option<&S<RawThrusters>>) -> Result<Thrusters, ScenarioError> {
    let mut out = Thrusters {
        fixed_speed: Vec::new(),
        priority: Vec::new(),
        weights: Vec::new(),
        allocation: Located {
            value: Allocation::Inverse,
            pos: Pos::default(),
            field: "thrusters.allocation".into(),
        },
    };
    let Some(th) = raw else {
        return Ok(out);
    };
    for (k, v) in &th.get_ref().fixed_speed {
        let field = format!("thrusters.fixed_speed.{}", k.get_ref());
        let n = cx.finite(v, &field)?;
        out.fixed_speed
            .push(cx.located(k, field, (k.get_ref().clone(), n)));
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
        out.priority.push(cx.located(k, field, (dof, w)));
    }
    for (k, v) in &th.get_ref().weights {
        let field = format!("thrusters.weights.{}", k.get_ref());
        let w = cx.positive(v, &field)?;
        out.weights
            .push(cx.located(k, field, (k.get_ref().clone(), w)));
    }
    if let Some(a) = &th.get_ref().allocation {
        let value = match a.get_ref().as_str() {
            "inverse" => Allocation::Inverse,
            "pseudo_inverse" => Allocation::PseudoInverse,
            "qp" => Allocation::Qp,
            o => {
                let known = "\"inverse\", \"pseudo_inverse\" or \"qp\"";
                let msg = format!("unknown allocation `{o}` (expected {known})");
                return Err(cx.err(a, "thrusters.allocation", msg));
            }
        };
        out.allocation = cx.located(a, "thrusters.allocation".into(), value);
    } else {
        out.allocation.pos = cx.pos(th);
    }
    if out.allocation.value != Allocation::PseudoInverse {
        if let Some((k, _)) = th.get_ref().weights.iter().next() {
            return Err(cx.err(
                k,
                &format!("thrusters.weights.{}", k.get_ref()),
                "`weights` weighs the pseudo-inverse's thrusts: it needs allocation = \"pseudo_inverse\"",
            ));
        }
    }
    if out.allocation.value != Allocation::Qp {
        if let Some((k, _)) = th.get_ref().priority.iter().next() {
            return Err(cx.err(
                k,
                &format!("thrusters.priority.{}", k.get_ref()),
                "`priority` weighs the QP's slack: it needs allocation = \"qp\"",
            ));
        }
    }
    Ok(out)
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
    step: f64,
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
        let spec = controller(
            cx,
            format!("controller[{i}]"),
            item,
            &out,
            controlled,
            evaluation,
            step,
        )?;
        out.push(spec);
    }
    Ok(out)
}

/// One `[[controller]]` table (field `base`): its `type`, `name` (an identifier, not one of
/// `earlier`'s) and `label`, then the rest by the controller's own `parse`.
fn controller(
    cx: &Ctx<'_>,
    base: String,
    item: &Spanned<DeValue<'_>>,
    earlier: &[ControllerSpec],
    controlled: &[Located<Dof>],
    evaluation: Evaluation,
    step: f64,
) -> Result<ControllerSpec, ScenarioError> {
    let DeValue::Table(table) = item.get_ref() else {
        return Err(cx.err(item, &base, "each [[controller]] entry must be a table"));
    };
    let mut table = table.clone();
    let Some(kind_v) = table.remove("type") else {
        return Err(cx.err(item, &format!("{base}.type"), "missing field `type`"));
    };
    let kind = string(cx, &base, &kind_v, "type")?;
    let name_s = match table.remove("name") {
        Some(v) => Some(string(cx, &base, &v, "name")?),
        None => None,
    };
    let label = match table.remove("label") {
        Some(v) => Some(label(cx, &base, &v)?),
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
    if earlier.iter().any(|x| x.name == name) {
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
        step,
    };
    let config = parse(&own)?;
    Ok(ControllerSpec {
        name,
        label,
        kind: kind.into_inner(),
        config: Arc::from(config),
        pos: own.pos,
    })
}

/// The string value `v` of key `key` of the controller table `base`.
fn string(
    cx: &Ctx<'_>,
    base: &str,
    v: &Spanned<DeValue<'_>>,
    key: &str,
) -> Result<Spanned<String>, ScenarioError> {
    match v.get_ref() {
        DeValue::String(s) => Ok(Spanned::new(v.span(), s.to_string())),
        o => Err(cx.err(
            v,
            &format!("{base}.{key}"),
            format!("invalid type: {}, expected a string", o.type_str()),
        )),
    }
}

/// The `label` of the controller table `base`: 1 to [`MAX_CONTROLLER_NAME`] characters, not
/// blank, no control characters.
fn label(cx: &Ctx<'_>, base: &str, v: &Spanned<DeValue<'_>>) -> Result<String, ScenarioError> {
    let l = string(cx, base, v, "label")?;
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
    Ok(l.into_inner())
}
