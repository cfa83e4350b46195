//! What every thrust model's validation shares: where it is being validated ([`Cx`], for
//! located messages) and the checks of numbers, polynomials and table rows.

use crate::error::{ErrorKind, Source, SpecError};
use crate::fields::{finite, positive};
use crate::limits::{MAX_POLYNOMIAL_COEFFICIENTS, MAX_TABLE_POINTS};
use crate::raw_values::Numbers;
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

/// The thruster's `diameter`, required by `kind`.
pub(crate) fn diameter(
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
