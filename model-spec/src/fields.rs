//! Reading spanned scalars, vectors and matrices with the checks every number gets:
//! finite (TOML allows `nan` and `inf`), positive where required, the right length.

use crate::error::{ErrorKind, Source, SpecError};
use crate::raw_values::{Matrix, Numbers};
use toml::Spanned;

/// The value, or [`ErrorKind::NonFinite`] if it is NaN or ±∞.
pub(crate) fn finite(src: &Source<'_>, v: &Spanned<f64>, field: &str) -> Result<f64, SpecError> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(src.error(
            ErrorKind::NonFinite,
            v.span(),
            field,
            format!("expected a finite number, got {x}"),
        ))
    }
}

/// The value, or [`ErrorKind::NonPositive`] unless it is finite and > 0. `what` describes it
/// with its unit, e.g. "the mass m (kg)".
pub(crate) fn positive(
    src: &Source<'_>,
    v: &Spanned<f64>,
    field: &str,
    what: &str,
) -> Result<f64, SpecError> {
    let x = finite(src, v, field)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(src.error(
            ErrorKind::NonPositive,
            v.span(),
            field,
            format!("{what} must be > 0, got {x}"),
        ))
    }
}

/// A 3-vector `[x, y, z]` of finite numbers.
pub(crate) fn vec3(src: &Source<'_>, v: &Numbers, field: &str) -> Result<[f64; 3], SpecError> {
    let items = v.get_ref();
    if items.len() != 3 {
        return Err(src.error(
            ErrorKind::InvalidValue,
            v.span(),
            field,
            format!(
                "expected 3 components [x, y, z] in the body frame, got {}",
                items.len()
            ),
        ));
    }
    let mut out = [0.0; 3];
    for (i, x) in items.iter().enumerate() {
        out[i] = finite(src, x, &format!("{field}[{i}]"))?;
    }
    Ok(out)
}

/// An n×n matrix of finite numbers, given as an array of n rows.
pub(crate) fn square(
    src: &Source<'_>,
    m: &Matrix,
    field: &str,
    n: usize,
) -> Result<Vec<Vec<f64>>, SpecError> {
    let rows = m.get_ref();
    if rows.len() != n {
        return Err(src.error(
            ErrorKind::InvalidValue,
            m.span(),
            field,
            format!(
                "expected a {n}×{n} matrix (an array of {n} rows), got {} rows",
                rows.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(n);
    for (i, row) in rows.iter().enumerate() {
        let r = row.get_ref();
        if r.len() != n {
            return Err(src.error(
                ErrorKind::InvalidValue,
                row.span(),
                format!("{field}[{i}]"),
                format!("expected a row of {n} numbers, got {}", r.len()),
            ));
        }
        let mut vals = Vec::with_capacity(n);
        for (j, x) in r.iter().enumerate() {
            vals.push(finite(src, x, &format!("{field}[{i}][{j}]"))?);
        }
        out.push(vals);
    }
    Ok(out)
}
