//! What a controller sees of its own `[[controller]]` table: the raw TOML (with spans into the
//! scenario file), the scenario facts it may depend on (controlled DOFs, evaluation mode) and
//! the helpers that turn a bad value into a located [`ScenarioError`] (file, line, column,
//! field `controller[i].…`). Each controller's `parse` function (its
//! [`fathom_control::registry`] line) deserializes its own raw type from here, with
//! `#[serde(deny_unknown_fields)]` so that unknown keys are refused at their position.

use super::error::{position, Pos, ScenarioError};
use super::{Evaluation, Located};
use model_spec::Dof;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

/// Source text and file name, for positions and messages.
pub(crate) struct Ctx<'a> {
    pub(crate) text: &'a str,
    pub(crate) file: &'a Path,
}

impl Ctx<'_> {
    pub(crate) fn pos<T>(&self, s: &Spanned<T>) -> Pos {
        position(self.text, s.span().start)
    }
    pub(crate) fn err_at(&self, p: Pos, field: &str, msg: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.to_path_buf(),
            line: p.line,
            column: p.column,
            field: field.to_string(),
            message: msg.into(),
        }
    }
    pub(crate) fn err<T>(
        &self,
        at: &Spanned<T>,
        field: &str,
        msg: impl Into<String>,
    ) -> ScenarioError {
        self.err_at(self.pos(at), field, msg)
    }
    pub(crate) fn finite(&self, v: &Spanned<f64>, field: &str) -> Result<f64, ScenarioError> {
        let x = *v.get_ref();
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(v, field, format!("must be a finite number, got {x}")))
        }
    }
    pub(crate) fn positive(&self, v: &Spanned<f64>, field: &str) -> Result<f64, ScenarioError> {
        let x = self.finite(v, field)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(v, field, format!("must be > 0, got {x}")))
        }
    }
    pub(crate) fn located<T>(
        &self,
        at: &Spanned<impl Sized>,
        field: String,
        value: T,
    ) -> Located<T> {
        Located {
            value,
            pos: self.pos(at),
            field,
        }
    }
    pub(crate) fn dof(&self, name: &Spanned<String>, field: &str) -> Result<Dof, ScenarioError> {
        Dof::from_name(name.get_ref()).ok_or_else(|| {
            self.err(
                name,
                field,
                format!(
                    "unknown DOF `{}` (expected one of {})",
                    name.get_ref(),
                    model_spec::DOF_NAMES.join(", ")
                ),
            )
        })
    }
    /// A serde error at its span; `prefix` is prepended to the field it names.
    pub(crate) fn serde_err(&self, e: &toml::de::Error, prefix: &str) -> ScenarioError {
        let p = e
            .span()
            .map_or(Pos::default(), |s| position(self.text, s.start));
        let leaf = quoted(e.message());
        let field = match (prefix, leaf.as_str()) {
            ("", l) => l.to_string(),
            (p, "") => p.to_string(),
            (p, l) => format!("{p}.{l}"),
        };
        self.err_at(p, &field, e.message().trim())
    }
}

/// Field name quoted in a serde message such as "missing field `duration`".
pub(crate) fn quoted(msg: &str) -> String {
    let mut it = msg.split('`');
    it.next();
    it.next().unwrap_or("").to_string()
}

/// One `[[controller]]` table as its controller's `parse` function receives it: the keys
/// other than `name` and `type` (which the scenario parser has read), and the scenario facts a
/// controller may check against.
pub struct ControllerTable<'a> {
    pub(crate) value: Spanned<toml::de::DeValue<'a>>,
    pub(crate) cx: &'a Ctx<'a>,
    /// The field path of this table, `controller[i]`.
    pub base: String,
    /// Where the table starts.
    pub pos: Pos,
    /// The scenario's controlled DOFs, in order (per-DOF entries follow this order).
    pub controlled: &'a [Located<Dof>],
    /// The scenario's controller evaluation (ZOH or per RK4 stage).
    pub evaluation: Evaluation,
    /// The scenario's control and integration step, s.
    pub step: f64,
}

impl ControllerTable<'_> {
    /// The table as the controller's raw type `T` (use `toml::Spanned` fields to keep
    /// positions, `#[serde(deny_unknown_fields)]` to refuse unknown keys). Errors are located,
    /// their field prefixed with `controller[i]`.
    pub fn deserialize<T: DeserializeOwned>(&self) -> Result<T, ScenarioError> {
        let de = toml::de::ValueDeserializer::from(self.value.clone());
        T::deserialize(de).map_err(|e| self.cx.serde_err(&e, &self.base))
    }
    /// `controller[i].<rel>`.
    pub fn field(&self, rel: &str) -> String {
        format!("{}.{rel}", self.base)
    }
    /// An error at `at`, field `controller[i].<rel>`.
    pub fn err<T>(&self, at: &Spanned<T>, rel: &str, msg: impl Into<String>) -> ScenarioError {
        self.cx.err(at, &self.field(rel), msg)
    }
    /// An error at the start of the table, field `controller[i].<rel>`.
    pub fn err_here(&self, rel: &str, msg: impl Into<String>) -> ScenarioError {
        self.cx.err_at(self.pos, &self.field(rel), msg)
    }
    /// A finite number (field `controller[i].<rel>`).
    pub fn finite(&self, v: &Spanned<f64>, rel: &str) -> Result<f64, ScenarioError> {
        self.cx.finite(v, &self.field(rel))
    }
    /// A finite number > 0.
    pub fn positive(&self, v: &Spanned<f64>, rel: &str) -> Result<f64, ScenarioError> {
        self.cx.positive(v, &self.field(rel))
    }
    /// The largest step / τ at which a controller state with time constant τ (its pole
    /// −1/τ) is stable as the simulator integrates it, and why: under zero-order hold the
    /// controller's states advance by forward Euler once per step (stable for step/τ < 2);
    /// evaluated per RK4 stage, by RK4 (stable on the real axis for step/τ ≤
    /// [`crate::sim::RK4_REAL_LIMIT`]).
    pub fn step_resolution(&self) -> (f64, &'static str) {
        match self.evaluation {
            Evaluation::Zoh => (
                2.0,
                "under zero-order hold the controller's states advance by forward Euler, stable \
                 only for step/τ < 2",
            ),
            Evaluation::PerStage => (
                crate::sim::RK4_REAL_LIMIT,
                "evaluated per RK4 stage, the controller's states are integrated by RK4, stable \
                 on the real axis only for step/τ ≤ 2.785",
            ),
        }
    }
    /// A filter time constant τ (s) of a controller state: finite, > 0 and resolvable at the
    /// scenario's step ([`ControllerTable::step_resolution`]). A shorter τ makes the
    /// simulated filter unstable, not fast: its result is not the designed law's.
    pub fn time_constant(&self, v: &Spanned<f64>, rel: &str) -> Result<f64, ScenarioError> {
        let tau = self.positive(v, rel)?;
        let (limit, why) = self.step_resolution();
        let ratio = self.step / tau;
        let ok = match self.evaluation {
            Evaluation::Zoh => ratio < limit,
            Evaluation::PerStage => ratio <= limit,
        };
        if ok {
            return Ok(tau);
        }
        Err(self.err(
            v,
            rel,
            format!(
                "time constant {} s is too short for the step {} s (step/τ = {}): {why}; \
                 lengthen it to more than step/{} = {} s or shorten `step`",
                crate::fmt::num(tau),
                crate::fmt::num(self.step),
                crate::fmt::num(ratio),
                crate::fmt::num(limit),
                crate::fmt::num(self.step / limit),
            ),
        ))
    }
    /// One entry per controlled DOF (in [`ControllerTable::controlled`] order) from a
    /// `{dof = {...}}` table at `controller[i].<rel>`: unknown or uncontrolled DOFs and missing
    /// ones are errors. `conv` gets each entry and its relative field path (`<rel>.<dof>`, for
    /// [`ControllerTable::finite`] and friends).
    pub fn per_dof<R, T>(
        &self,
        table: &Spanned<BTreeMap<Spanned<String>, Spanned<R>>>,
        rel: &str,
        mut conv: impl FnMut(&R, &str) -> Result<T, ScenarioError>,
    ) -> Result<Vec<T>, ScenarioError> {
        let base = self.field(rel);
        for k in table.get_ref().keys() {
            let f = format!("{base}.{}", k.get_ref());
            let d = self.cx.dof(k, &f)?;
            if !self.controlled.iter().any(|c| c.value == d) {
                return Err(self.cx.err(
                    k,
                    &f,
                    format!("DOF `{}` is not in `controlled`", d.name()),
                ));
            }
        }
        let mut out = Vec::with_capacity(self.controlled.len());
        for c in self.controlled {
            let name = c.value.name();
            let f = format!("{base}.{name}");
            let (_, v) = table
                .get_ref()
                .iter()
                .find(|(k, _)| k.get_ref() == name)
                .ok_or_else(|| {
                    self.cx.err(
                        table,
                        &f,
                        format!("missing entry for controlled DOF `{name}`"),
                    )
                })?;
            out.push(conv(v.get_ref(), &format!("{rel}.{name}"))?);
        }
        Ok(out)
    }
}
