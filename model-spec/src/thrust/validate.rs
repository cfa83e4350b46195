//! From a thruster's keys as written to its [`ThrustModel`], with located errors: the keys of
//! the selected `type` only (each model then checks its own: required ones present,
//! coefficients of the right sign, table rows of equal length and strictly increasing, …),
//! and the checks the models share.

use super::{four_quadrant, keys_of, RawThrustModel, ThrustModel, NAMES};
use crate::error::{ErrorKind, Source, SpecError};
use crate::fields::{finite, positive};
use crate::limits::{MAX_POLYNOMIAL_COEFFICIENTS, MAX_TABLE_POINTS};
use crate::raw::{Numbers, RawThruster};
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// Where a thrust model is being validated, for its checks and their messages.
pub(crate) struct Cx<'a> {
    /// The spec text.
    pub(crate) src: &'a Source<'a>,
    /// The thruster's name.
    pub(crate) name: &'a str,
    /// The thruster's keys, `thruster[k]`.
    pub(crate) prefix: &'a str,
    /// The whole thruster table.
    pub(crate) whole: Range<usize>,
    /// The thruster's `diameter`, if given.
    pub(crate) diameter: Option<&'a Spanned<f64>>,
    /// The model table's keys (`thruster[k].model`) and its span.
    pub(crate) at: String,
    /// The span of the model table.
    pub(crate) span: Range<usize>,
    /// The selected `type`.
    pub(crate) kind: &'a str,
    /// The directory propeller files are relative to.
    pub(crate) base_dir: &'a Path,
}

impl Cx<'_> {
    /// `thruster[k].model.<key>`.
    pub(crate) fn field(&self, key: &str) -> String {
        format!("{}.{key}", self.at)
    }

    /// The error for a required key that is missing; `what` says what it is.
    pub(crate) fn missing(&self, key: &str, what: &str) -> SpecError {
        self.src.error(
            ErrorKind::MissingField,
            self.span.clone(),
            self.field(key),
            format!(
                "the `{}` thrust model of thruster `{}` needs `{key}`: {what}",
                self.kind, self.name
            ),
        )
    }

    /// A required key's value.
    pub(crate) fn required<'v, T>(
        &self,
        v: &'v Option<T>,
        key: &str,
        what: &str,
    ) -> Result<&'v T, SpecError> {
        v.as_ref().ok_or_else(|| self.missing(key, what))
    }

    /// The thruster's `diameter`, which this model needs.
    pub(crate) fn diameter(&self) -> Result<f64, SpecError> {
        diameter(
            self.src,
            self.diameter,
            self.whole.clone(),
            self.prefix,
            self.name,
            self.kind,
        )
    }
}

/// The thrust model of thruster `r` (keys under `prefix`, e.g. `thruster[2]`; the whole table
/// at `whole`), and the speed limit to use when the spec gives none.
pub(crate) fn thrust_model(
    src: &Source<'_>,
    r: &RawThruster,
    whole: Range<usize>,
    prefix: &str,
    base_dir: &Path,
) -> Result<(ThrustModel, Option<f64>), SpecError> {
    let name = r.name.get_ref();
    let Some(m) = &r.model else {
        let diameter = diameter(
            src,
            r.diameter.as_ref(),
            whole.clone(),
            prefix,
            name,
            "four_quadrant",
        )?;
        let (file, inline) = (r.propeller_file.as_ref(), r.propeller.as_ref());
        let fq =
            four_quadrant::on_thruster(src, diameter, file, inline, whole, prefix, base_dir, name)?;
        return Ok((ThrustModel::FourQuadrant(fq), None));
    };
    not_also_a_propeller(src, r, prefix)?;
    let raw = m.get_ref();
    let kind = raw.kind.get_ref().as_str();
    let at = format!("{prefix}.model");
    only_its_keys(src, raw, &at)?;
    let cx = Cx {
        src,
        name,
        prefix,
        whole,
        diameter: r.diameter.as_ref(),
        at,
        span: m.span(),
        kind,
        base_dir,
    };
    let model = raw.validate(&cx, kind)?;
    let default_max = model.default_max_speed();
    Ok((model, default_max))
}

/// A `model` table excludes the thruster's `propeller_file` / `propeller`.
fn not_also_a_propeller(src: &Source<'_>, r: &RawThruster, prefix: &str) -> Result<(), SpecError> {
    let (key, span) = match (&r.propeller_file, &r.propeller) {
        (Some(f), _) => ("propeller_file", f.span()),
        (None, Some(p)) => ("propeller", p.span()),
        (None, None) => return Ok(()),
    };
    Err(src.error(
        ErrorKind::Conflict,
        span,
        format!("{prefix}.{key}"),
        format!("give the thrust model either as `model = {{ type = … }}` or as `{key}` (the four-quadrant propeller), not both"),
    ))
}

/// A known `type`, and only its keys.
fn only_its_keys(src: &Source<'_>, raw: &RawThrustModel, at: &str) -> Result<(), SpecError> {
    let kind = raw.kind.get_ref().as_str();
    let Some(allowed) = keys_of(kind) else {
        let names: Vec<String> = NAMES.iter().map(|t| format!("`{t}`")).collect();
        return Err(src.error(
            ErrorKind::InvalidValue,
            raw.kind.span(),
            format!("{at}.type"),
            format!(
                "unknown thrust model `{kind}`: expected one of {}",
                names.join(", ")
            ),
        ));
    };
    for (key, span) in raw.present_keys() {
        if !allowed.contains(&key) {
            return Err(src.error(
                ErrorKind::UnknownKey,
                span,
                format!("{at}.{key}"),
                format!(
                    "`{key}` is not a key of the `{kind}` thrust model (its keys: type, {})",
                    allowed.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// The thruster's `diameter`, required by `kind`.
fn diameter(
    src: &Source<'_>,
    d: Option<&Spanned<f64>>,
    whole: Range<usize>,
    prefix: &str,
    name: &str,
    kind: &str,
) -> Result<f64, SpecError> {
    match d {
        Some(d) => positive(
            src,
            d,
            &format!("{prefix}.diameter"),
            "the propeller diameter D (m)",
        ),
        None => Err(src.error(
            ErrorKind::MissingField,
            whole,
            format!("{prefix}.diameter"),
            format!(
                "thruster `{name}` needs `diameter` (the propeller diameter D, m) for its `{kind}` thrust model"
            ),
        )),
    }
}

/// A finite value ≥ 0.
pub(crate) fn non_negative(
    src: &Source<'_>,
    v: &Spanned<f64>,
    field: &str,
    what: &str,
) -> Result<f64, SpecError> {
    let x = finite(src, v, field)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(src.error(
            ErrorKind::Negative,
            v.span(),
            field,
            format!("{what} must be ≥ 0, got {x}"),
        ))
    }
}

/// Finite numbers.
pub(crate) fn numbers(src: &Source<'_>, v: &Numbers, field: &str) -> Result<Vec<f64>, SpecError> {
    v.get_ref()
        .iter()
        .enumerate()
        .map(|(i, x)| finite(src, x, &format!("{field}[{i}]")))
        .collect()
}

/// Polynomial coefficients: 1 to [`MAX_POLYNOMIAL_COEFFICIENTS`] finite numbers.
pub(crate) fn polynomial(
    src: &Source<'_>,
    v: &Numbers,
    field: &str,
) -> Result<Vec<f64>, SpecError> {
    let n = v.get_ref().len();
    if n == 0 {
        return Err(src.error(
            ErrorKind::Empty,
            v.span(),
            field,
            "no coefficients: give at least the constant term",
        ));
    }
    if n > MAX_POLYNOMIAL_COEFFICIENTS {
        return Err(src.error(
            ErrorKind::LimitExceeded,
            v.span(),
            field,
            format!("{n} coefficients, the limit is {MAX_POLYNOMIAL_COEFFICIENTS}"),
        ));
    }
    numbers(src, v, field)
}

/// A table row: 2 to [`MAX_TABLE_POINTS`] finite numbers.
pub(crate) fn row(src: &Source<'_>, v: &Numbers, field: &str) -> Result<Vec<f64>, SpecError> {
    let n = v.get_ref().len();
    if n < 2 {
        return Err(src.error(
            ErrorKind::Empty,
            v.span(),
            field,
            format!("a table row needs at least 2 points, got {n}"),
        ));
    }
    if n > MAX_TABLE_POINTS {
        return Err(src.error(
            ErrorKind::LimitExceeded,
            v.span(),
            field,
            format!("{n} points, the limit is {MAX_TABLE_POINTS}"),
        ));
    }
    numbers(src, v, field)
}
