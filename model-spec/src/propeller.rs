//! Propeller coefficients: inline tables and propeller files.
//!
//! A propeller file is a TOML document with exactly the keys `name`, `AT`, `BT`, `AQ`, `BQ`
//! (the Fourier coefficients of C_T*(β) and C_Q*(β), see [`crate::Propeller`]). Errors inside
//! a propeller file name that file and its line.

use crate::error::{ErrorKind, Source, SpecError};
use crate::fields::finite;
use crate::input::read_input_file;
use crate::limits::{MAX_FOURIER_COEFFICIENTS, MAX_LABEL_LEN};
use crate::parse::deserialize;
use crate::raw_values::{Numbers, RawPropeller};
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Validate a raw propeller (from `src`, its keys under `prefix`).
pub(crate) fn from_raw(
    src: &Source<'_>,
    raw: &RawPropeller,
    prefix: &str,
    source: Option<PathBuf>,
) -> Result<Propeller, SpecError> {
    let at = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    if raw.name.get_ref().trim().is_empty() {
        return Err(src.error(
            ErrorKind::InvalidValue,
            raw.name.span(),
            at("name"),
            "the propeller name is empty",
        ));
    }
    let len = raw.name.get_ref().chars().count();
    if len > MAX_LABEL_LEN {
        return Err(src.error(
            ErrorKind::LimitExceeded,
            raw.name.span(),
            at("name"),
            format!("the propeller name has {len} characters, the limit is {MAX_LABEL_LEN}"),
        ));
    }
    let arrays: [(&str, &Numbers); 4] = [
        ("AT", &raw.at),
        ("BT", &raw.bt),
        ("AQ", &raw.aq),
        ("BQ", &raw.bq),
    ];
    let mut values: Vec<Vec<f64>> = Vec::with_capacity(4);
    for (key, arr) in arrays {
        if arr.get_ref().is_empty() {
            return Err(src.error(
                ErrorKind::Empty,
                arr.span(),
                at(key),
                format!("`{key}` is empty: expected the Fourier coefficients for k = 0, 1, …, N−1"),
            ));
        }
        if arr.get_ref().len() > MAX_FOURIER_COEFFICIENTS {
            return Err(src.error(
                ErrorKind::LimitExceeded,
                arr.span(),
                at(key),
                format!(
                    "`{key}` has {} coefficients, the limit is {MAX_FOURIER_COEFFICIENTS} (k = 0 … {})",
                    arr.get_ref().len(),
                    MAX_FOURIER_COEFFICIENTS - 1
                ),
            ));
        }
        let mut v = Vec::with_capacity(arr.get_ref().len());
        for (i, x) in arr.get_ref().iter().enumerate() {
            v.push(finite(src, x, &format!("{}[{i}]", at(key)))?);
        }
        values.push(v);
    }
    let n = values[0].len();
    for (k, (key, arr)) in arrays.iter().enumerate().skip(1) {
        if values[k].len() != n {
            return Err(src.error(
                ErrorKind::UnequalLengths,
                arr.span(),
                at(key),
                format!(
                    "`{key}` has {} coefficients but `AT` has {n}: AT, BT, AQ and BQ must have the same length",
                    values[k].len()
                ),
            ));
        }
    }
    let mut it = values.into_iter();
    let (at_, bt, aq, bq) = (it.next(), it.next(), it.next(), it.next());
    Ok(Propeller {
        name: raw.name.get_ref().clone(),
        source,
        at: at_.unwrap_or_default(),
        bt: bt.unwrap_or_default(),
        aq: aq.unwrap_or_default(),
        bq: bq.unwrap_or_default(),
    })
}

/// Parse and validate the text of a propeller file (`file` is used in messages).
pub fn parse_propeller_str(text: &str, file: &Path) -> Result<Propeller, SpecError> {
    let src = Source::new(text, file);
    let raw: RawPropeller = deserialize(&src)?;
    from_raw(&src, &raw, "", Some(file.to_path_buf()))
}

/// Load the propeller file referenced by `reference` (a path relative to `base_dir`); a
/// missing file is reported at the reference in the spec (`src`, key `field`).
pub(crate) fn load_referenced(
    src: &Source<'_>,
    base_dir: &Path,
    reference: &Spanned<String>,
    field: &str,
) -> Result<Propeller, SpecError> {
    let rel = reference.get_ref();
    if rel.trim().is_empty() {
        return Err(src.error(
            ErrorKind::InvalidValue,
            reference.span(),
            field,
            "the propeller file path is empty",
        ));
    }
    let path = base_dir.join(rel);
    if !path.exists() {
        return Err(src.error(
            ErrorKind::PropellerFileMissing,
            reference.span(),
            field,
            format!("propeller file `{rel}` not found (looked for `{}`, relative to the spec's directory)", path.display()),
        ));
    }
    // An I/O failure is told at the reference (spec line, `thruster[k].propeller_file`);
    // errors inside the file (syntax, UTF-8, values) are located in the file itself.
    let text = read_input_file(&path, "propeller file").map_err(|e| {
        if e.kind == ErrorKind::Io {
            src.error(
                ErrorKind::Io,
                reference.span(),
                field,
                format!("propeller file `{}`: {}", path.display(), e.message),
            )
        } else {
            e
        }
    })?;
    parse_propeller_str(&text, &path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_shared_stand_in_file() {
        let text = include_str!("../../specs/propellers/wageningen-b4-70-pd1.0.toml");
        let p = parse_propeller_str(text, Path::new("w.toml")).unwrap();
        assert_eq!(p.at.len(), 21);
        assert_eq!(p.bq.len(), 21);
        // The file's own check: C_T*(0) π³ 0.49 / 8 = 0.445 = K_T0 (sum of AT).
        let sum_at: f64 = p.at.iter().sum();
        assert!((p.kt0() - sum_at * 0.49 * std::f64::consts::PI.powi(3) / 8.0).abs() < 1e-15);
        assert!((p.kt0() - 0.445).abs() < 5e-4, "{}", p.kt0());
    }

    #[test]
    fn errors_name_the_propeller_file() {
        let text = "name = \"x\"\nAT = [1.0, 2.0]\nBT = [0.0]\nAQ = [1.0, 2.0]\nBQ = [0.0, 1.0]\n";
        let e = parse_propeller_str(text, Path::new("props/x.toml")).unwrap_err();
        assert_eq!(
            (e.kind, e.line, e.field.as_str()),
            (ErrorKind::UnequalLengths, 3, "BT")
        );
        assert_eq!(e.file, Path::new("props/x.toml"));
        let e = parse_propeller_str(&text.replace("[0.0]", "[]"), Path::new("p.toml")).unwrap_err();
        assert_eq!((e.kind, e.line), (ErrorKind::Empty, 3));
        let e = parse_propeller_str(&text.replace("2.0]\nBT", "nan]\nBT"), Path::new("p.toml"))
            .unwrap_err();
        assert_eq!(
            (e.kind, e.line, e.field.as_str()),
            (ErrorKind::NonFinite, 2, "AT[1]")
        );
    }
}

/// A propeller's four-quadrant open-water characteristics as Fourier series in the advance
/// angle β = atan2(V_a, 0.7 π n D) (radians):
/// `C_T*(β) = Σ_k AT[k] cos kβ + BT[k] sin kβ`, C_Q*(β) likewise with AQ, BQ.
/// Invariant: the four arrays are non-empty, of equal length, and finite.
#[derive(Clone, Debug, PartialEq)]
pub struct Propeller {
    /// Human-readable name.
    pub name: String,
    /// File the coefficients were read from (`None` when given inline).
    pub source: Option<PathBuf>,
    /// `AT[k]`, the cosine coefficients of C_T*(β) (dimensionless).
    pub at: Vec<f64>,
    /// `BT[k]`, the sine coefficients of C_T*(β).
    pub bt: Vec<f64>,
    /// `AQ[k]`, the cosine coefficients of C_Q*(β).
    pub aq: Vec<f64>,
    /// `BQ[k]`, the sine coefficients of C_Q*(β).
    pub bq: Vec<f64>,
}

impl Propeller {
    /// C_T*(β).
    pub fn ct(&self, beta: f64) -> f64 {
        fourier(&self.at, &self.bt, beta)
    }
    /// C_Q*(β).
    pub fn cq(&self, beta: f64) -> f64 {
        fourier(&self.aq, &self.bq, beta)
    }
    /// Bollard-pull thrust coefficient K_T0 = C_T*(0) · 0.49 π³ / 8 (T = K_T ρ n² D⁴).
    pub fn kt0(&self) -> f64 {
        self.ct(0.0) * 0.49 * std::f64::consts::PI.powi(3) / 8.0
    }
    /// Bollard-pull torque coefficient K_Q0 = C_Q*(0) · 0.49 π³ / 8 (Q = K_Q ρ n² D⁵).
    pub fn kq0(&self) -> f64 {
        self.cq(0.0) * 0.49 * std::f64::consts::PI.powi(3) / 8.0
    }
}

fn fourier(a: &[f64], b: &[f64], beta: f64) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(k, (ak, bk))| ak * (k as f64 * beta).cos() + bk * (k as f64 * beta).sin())
        .sum()
}
