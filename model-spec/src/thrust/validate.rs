//! From a thruster's keys as written to its [`ThrustModel`], with located errors: the keys of
//! the selected `type` only, required ones present, coefficients of the right sign, table rows
//! of equal length and strictly increasing, a `valid_j` range that contains J = 0.

use super::{FourQuadrant, OpenWater, Pchip, Quadratic, TableShaft, ThrustModel, ThrustTable};
use crate::error::{ErrorKind, Source, SpecError};
use crate::fields::{finite, positive};
use crate::limits::{MAX_POLYNOMIAL_COEFFICIENTS, MAX_TABLE_POINTS};
use crate::propeller;
use crate::raw::{Numbers, RawThrustModel, RawThruster};
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// The model types and the keys each accepts (besides `type`).
const TYPES: [(&str, &[&str]); 4] = [
    ("four_quadrant", &["propeller_file", "propeller"]),
    (
        "quadratic",
        &[
            "k_forward",
            "k_reverse",
            "kq_forward",
            "kq_reverse",
            "k_inflow",
            "kq_inflow",
        ],
    ),
    ("open_water", &["kt", "kq", "valid_j"]),
    ("table", &["speed", "thrust", "torque", "power"]),
];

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
    let legacy = r.propeller_file.is_some() || r.propeller.is_some();
    let Some(m) = &r.model else {
        let diameter = diameter(src, r, whole.clone(), prefix, "four_quadrant")?;
        let propeller = four_quadrant_propeller(
            src,
            r.propeller_file.as_ref(),
            r.propeller.as_ref(),
            whole,
            prefix,
            base_dir,
            name,
        )?;
        return Ok((
            ThrustModel::FourQuadrant(FourQuadrant {
                diameter,
                propeller,
            }),
            None,
        ));
    };
    let at = format!("{prefix}.model");
    if legacy {
        let (key, span) = match (&r.propeller_file, &r.propeller) {
            (Some(f), _) => ("propeller_file", f.span()),
            (None, Some(p)) => ("propeller", p.span()),
            (None, None) => ("model", m.span()),
        };
        return Err(src.error(
            ErrorKind::Conflict,
            span,
            format!("{prefix}.{key}"),
            format!("give the thrust model either as `model = {{ type = … }}` or as `{key}` (the four-quadrant propeller), not both"),
        ));
    }
    let raw = m.get_ref();
    let kind = raw.kind.get_ref().as_str();
    let Some((_, allowed)) = TYPES.iter().find(|(t, _)| *t == kind) else {
        let names: Vec<String> = TYPES.iter().map(|(t, _)| format!("`{t}`")).collect();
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
    for (key, span) in present_keys(raw) {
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
    let missing = |key: &str, what: &str| {
        src.error(
            ErrorKind::MissingField,
            m.span(),
            format!("{at}.{key}"),
            format!("the `{kind}` thrust model of thruster `{name}` needs `{key}`: {what}"),
        )
    };
    let model = match kind {
        "four_quadrant" => {
            let diameter = diameter(src, r, whole.clone(), prefix, kind)?;
            let propeller = four_quadrant_propeller(
                src,
                raw.propeller_file.as_ref(),
                raw.propeller.as_ref(),
                m.span(),
                &at,
                base_dir,
                name,
            )?;
            ThrustModel::FourQuadrant(FourQuadrant {
                diameter,
                propeller,
            })
        }
        "quadratic" => {
            fn req<'a>(
                v: &'a Option<Spanned<f64>>,
                err: impl FnOnce() -> SpecError,
            ) -> Result<&'a Spanned<f64>, SpecError> {
                v.as_ref().ok_or_else(err)
            }
            let k_forward = positive(
                src,
                req(&raw.k_forward, || {
                    missing("k_forward", "T = k_forward n² for n > 0, N/(rev/s)²")
                })?,
                &format!("{at}.k_forward"),
                "the forward thrust coefficient k_forward (N/(rev/s)²)",
            )?;
            let k_reverse = positive(
                src,
                req(&raw.k_reverse, || missing("k_reverse", "T = −k_reverse n² for n < 0, N/(rev/s)² (a magnitude)"))?,
                &format!("{at}.k_reverse"),
                "the reverse thrust coefficient k_reverse (N/(rev/s)², a magnitude: T = −k_reverse n² for n < 0)",
            )?;
            let kq_forward = non_negative(
                src,
                req(&raw.kq_forward, || {
                    missing("kq_forward", "Q = kq_forward n² for n > 0, N·m/(rev/s)²")
                })?,
                &format!("{at}.kq_forward"),
                "the forward torque coefficient kq_forward (N·m/(rev/s)²)",
            )?;
            let kq_reverse = non_negative(
                src,
                req(&raw.kq_reverse, || {
                    missing("kq_reverse", "Q = −kq_reverse n² for n < 0, N·m/(rev/s)²")
                })?,
                &format!("{at}.kq_reverse"),
                "the reverse torque coefficient kq_reverse (N·m/(rev/s)², a magnitude)",
            )?;
            let opt = |v: &Option<Spanned<f64>>, key: &str| match v {
                Some(x) => finite(src, x, &format!("{at}.{key}")),
                None => Ok(0.0),
            };
            ThrustModel::Quadratic(Quadratic {
                k_forward,
                k_reverse,
                kq_forward,
                kq_reverse,
                k_inflow: opt(&raw.k_inflow, "k_inflow")?,
                kq_inflow: opt(&raw.kq_inflow, "kq_inflow")?,
            })
        }
        "open_water" => {
            let diameter = diameter(src, r, whole.clone(), prefix, kind)?;
            let kt_raw = raw.kt.as_ref().ok_or_else(|| {
                missing(
                    "kt",
                    "the K_T(J) polynomial coefficients, constant term first",
                )
            })?;
            let kq_raw = raw.kq.as_ref().ok_or_else(|| {
                missing(
                    "kq",
                    "the K_Q(J) polynomial coefficients, constant term first",
                )
            })?;
            let vj_raw = raw.valid_j.as_ref().ok_or_else(|| {
                missing(
                    "valid_j",
                    "[J_min, J_max], the advance ratios the curves are valid for",
                )
            })?;
            let kt = polynomial(src, kt_raw, &format!("{at}.kt"))?;
            let kq = polynomial(src, kq_raw, &format!("{at}.kq"))?;
            if kt[0] <= 0.0 {
                return Err(src.error(
                    ErrorKind::NonPositive,
                    kt_raw.get_ref()[0].span(),
                    format!("{at}.kt[0]"),
                    format!("the bollard-pull thrust coefficient K_T(0) = kt[0] must be > 0 (the thruster must push forward for n > 0), got {}", kt[0]),
                ));
            }
            let vj = numbers(src, vj_raw, &format!("{at}.valid_j"))?;
            if vj.len() != 2 {
                return Err(src.error(
                    ErrorKind::InvalidValue,
                    vj_raw.span(),
                    format!("{at}.valid_j"),
                    format!(
                        "expected two advance ratios [J_min, J_max], got {}",
                        vj.len()
                    ),
                ));
            }
            if !(vj[0] < vj[1]) || vj[0] > 0.0 || vj[1] < 0.0 {
                return Err(src.error(
                    ErrorKind::InvalidValue,
                    vj_raw.span(),
                    format!("{at}.valid_j"),
                    format!(
                        "valid_j = [{}, {}] must be an interval J_min < J_max that contains J = 0 (bollard pull, and the reverse branch by odd symmetry)",
                        vj[0], vj[1]
                    ),
                ));
            }
            ThrustModel::OpenWater(OpenWater {
                diameter,
                kt,
                kq,
                valid_j: [vj[0], vj[1]],
            })
        }
        _ => {
            // "table"
            let speed_raw = raw.speed.as_ref().ok_or_else(|| {
                missing(
                    "speed",
                    "the propeller speeds n, rev/s, strictly increasing",
                )
            })?;
            let thrust_raw = raw
                .thrust
                .as_ref()
                .ok_or_else(|| missing("thrust", "the thrust T at each speed, N"))?;
            let speed = row(src, speed_raw, &format!("{at}.speed"))?;
            let thrust = row(src, thrust_raw, &format!("{at}.thrust"))?;
            same_length(src, &speed, thrust_raw, &thrust, &at, "thrust")?;
            increasing(src, speed_raw, &speed, &format!("{at}.speed"), "speed")?;
            increasing(src, thrust_raw, &thrust, &format!("{at}.thrust"), "thrust")?;
            let shaft = match (&raw.torque, &raw.power) {
                (Some(_), Some(p)) => {
                    return Err(src.error(
                        ErrorKind::Conflict,
                        p.span(),
                        format!("{at}.power"),
                        "give either `torque` (N·m) or `power` (W), not both",
                    ))
                }
                (None, None) => {
                    return Err(src.error(
                        ErrorKind::MissingField,
                        m.span(),
                        format!("{at}.torque"),
                        format!("the `table` thrust model of thruster `{name}` needs `torque` (shaft torque, N·m) or `power` (electrical power, W) at each speed"),
                    ))
                }
                (Some(q), None) => {
                    let v = row(src, q, &format!("{at}.torque"))?;
                    same_length(src, &speed, q, &v, &at, "torque")?;
                    TableShaft::Torque(Pchip::new(&speed, &v))
                }
                (None, Some(p)) => {
                    let v = row(src, p, &format!("{at}.power"))?;
                    same_length(src, &speed, p, &v, &at, "power")?;
                    if let Some(i) = v.iter().position(|x| *x < 0.0) {
                        return Err(src.error(
                            ErrorKind::Negative,
                            p.get_ref()[i].span(),
                            format!("{at}.power[{i}]"),
                            format!("electrical power must be ≥ 0 W, got {}", v[i]),
                        ));
                    }
                    TableShaft::Power(Pchip::new(&speed, &v))
                }
            };
            let default_max = speed[0].abs().max(speed[speed.len() - 1].abs());
            return Ok((
                ThrustModel::Table(ThrustTable {
                    thrust: Pchip::new(&speed, &thrust),
                    shaft,
                }),
                Some(default_max),
            ));
        }
    };
    Ok((model, None))
}

/// The keys of `raw` that are present (besides `type`), with their spans.
fn present_keys(raw: &RawThrustModel) -> Vec<(&'static str, Range<usize>)> {
    let mut out = Vec::new();
    let mut num = |k: &'static str, v: &Option<Spanned<f64>>| {
        if let Some(x) = v {
            out.push((k, x.span()));
        }
    };
    num("k_forward", &raw.k_forward);
    num("k_reverse", &raw.k_reverse);
    num("kq_forward", &raw.kq_forward);
    num("kq_reverse", &raw.kq_reverse);
    num("k_inflow", &raw.k_inflow);
    num("kq_inflow", &raw.kq_inflow);
    for (k, v) in [
        ("kt", &raw.kt),
        ("kq", &raw.kq),
        ("valid_j", &raw.valid_j),
        ("speed", &raw.speed),
        ("thrust", &raw.thrust),
        ("torque", &raw.torque),
        ("power", &raw.power),
    ] {
        if let Some(x) = v {
            out.push((k, x.span()));
        }
    }
    if let Some(f) = &raw.propeller_file {
        out.push(("propeller_file", f.span()));
    }
    if let Some(p) = &raw.propeller {
        out.push(("propeller", p.span()));
    }
    out.sort_by_key(|(_, s)| s.start);
    out
}

/// The thruster's `diameter`, required by `kind`.
fn diameter(
    src: &Source<'_>,
    r: &RawThruster,
    whole: Range<usize>,
    prefix: &str,
    kind: &str,
) -> Result<f64, SpecError> {
    match &r.diameter {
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
                "thruster `{}` needs `diameter` (the propeller diameter D, m) for its `{kind}` thrust model",
                r.name.get_ref()
            ),
        )),
    }
}

fn four_quadrant_propeller(
    src: &Source<'_>,
    file: Option<&Spanned<String>>,
    inline: Option<&Spanned<crate::raw::RawPropeller>>,
    whole: Range<usize>,
    prefix: &str,
    base_dir: &Path,
    name: &str,
) -> Result<crate::model::Propeller, SpecError> {
    match (file, inline) {
        (Some(_), Some(p)) => Err(src.error(
            ErrorKind::Conflict,
            p.span(),
            format!("{prefix}.propeller"),
            "give either `propeller_file` or an inline `propeller` table, not both",
        )),
        (None, None) => Err(src.error(
            ErrorKind::MissingField,
            whole,
            format!("{prefix}.propeller_file"),
            format!("thruster `{name}` has no propeller: give `propeller_file = \"…\"` or `propeller = {{ name = …, AT = […], BT = […], AQ = […], BQ = […] }}`, or another thrust model as `model = {{ type = \"quadratic\" | \"open_water\" | \"table\", … }}`"),
        )),
        (Some(f), None) => {
            propeller::load_referenced(src, base_dir, f, &format!("{prefix}.propeller_file"))
        }
        (None, Some(p)) => {
            propeller::from_raw(src, p.get_ref(), &format!("{prefix}.propeller"), None)
        }
    }
}

fn non_negative(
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

fn numbers(src: &Source<'_>, v: &Numbers, field: &str) -> Result<Vec<f64>, SpecError> {
    v.get_ref()
        .iter()
        .enumerate()
        .map(|(i, x)| finite(src, x, &format!("{field}[{i}]")))
        .collect()
}

fn polynomial(src: &Source<'_>, v: &Numbers, field: &str) -> Result<Vec<f64>, SpecError> {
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

fn row(src: &Source<'_>, v: &Numbers, field: &str) -> Result<Vec<f64>, SpecError> {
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

fn same_length(
    src: &Source<'_>,
    speed: &[f64],
    raw: &Numbers,
    v: &[f64],
    at: &str,
    key: &str,
) -> Result<(), SpecError> {
    if v.len() == speed.len() {
        return Ok(());
    }
    Err(src.error(
        ErrorKind::UnequalLengths,
        raw.span(),
        format!("{at}.{key}"),
        format!(
            "`{key}` has {} points but `speed` has {}: the rows of a table must have the same length",
            v.len(),
            speed.len()
        ),
    ))
}

fn increasing(
    src: &Source<'_>,
    raw: &Numbers,
    v: &[f64],
    field: &str,
    what: &str,
) -> Result<(), SpecError> {
    for i in 1..v.len() {
        if v[i] <= v[i - 1] {
            let why = if what == "thrust" {
                " (thrust must grow with speed, so that each thrust has one speed; forward and reverse rows go in one array, reverse speeds and thrusts negative)"
            } else {
                ""
            };
            return Err(src.error(
                ErrorKind::NotMonotone,
                raw.get_ref()[i].span(),
                format!("{field}[{i}]"),
                format!(
                    "`{what}` must be strictly increasing, but {what}[{i}] = {} ≤ {what}[{}] = {}{why}",
                    v[i],
                    i - 1,
                    v[i - 1]
                ),
            ));
        }
    }
    Ok(())
}
