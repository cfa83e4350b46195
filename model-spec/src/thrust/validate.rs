//! From a thruster's keys as written to its [`ThrustModel`], with located errors: the keys of
//! the selected `type` only (each model then checks its own: required ones present,
//! coefficients of the right sign, table rows of equal length and strictly increasing, …),
//! and the checks the models share.

use super::context::{diameter, Cx};
use super::{four_quadrant, keys_of, RawThrustModel, ThrustModel, NAMES};
use crate::error::{ErrorKind, Source, SpecError};
use crate::raw::RawThruster;
use std::ops::Range;
use std::path::Path;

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
