//! The one parser for the CLI's number lists and `name=value` overrides, with one set of
//! rules for every flag and subcommand:
//!
//! - Items are separated by commas; blanks around items are ignored; an empty item (`1,,2`,
//!   a trailing comma, an empty flag value) is refused.
//! - Every value must parse as a finite `f64` (`inf`, `NaN` and overflowing literals such as
//!   `1e400` are refused).
//! - Number lists ([`numbers`]) have exactly the expected length, and the message names the
//!   entries in order (e.g. the state names for `--x`).
//! - Overrides ([`assignments`]) are `name=value`; a name given twice is refused; with a list
//!   of valid names ([`assignments_in`]) an unknown name is refused with that list.
//! - `--uncertainty PCT` ([`uncertainty`]) is a percentage in [0, 100), for `stability` and
//!   `simulate` alike.
//! - Every message starts with the flag (`--x: …`) and echoes at most 24 characters of the
//!   offending text.

use crate::output::fmt;

/// The first 40 characters of `s` (with `…` when cut), for echoing user text in messages.
pub fn echo(s: &str) -> String {
    const MAX: usize = 24;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head}…")
    }
}

/// The comma-separated items of a flag's value, trimmed; empty items refused.
fn items<'a>(flag: &str, s: &'a str) -> Result<Vec<&'a str>, String> {
    if s.trim().is_empty() {
        return Err(format!("{flag}: empty value"));
    }
    s.split(',')
        .enumerate()
        .map(|(i, t)| {
            let t = t.trim();
            if t.is_empty() {
                Err(format!(
                    "{flag}: item {} of `{}` is empty",
                    i + 1,
                    echo(s.trim())
                ))
            } else {
                Ok(t)
            }
        })
        .collect()
}

/// One finite number of flag `flag`.
pub fn number(flag: &str, t: &str) -> Result<f64, String> {
    let t = t.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("{flag}: `{}` is not a finite number", echo(t))),
        Err(_) => Err(format!("{flag}: `{}` is not a number", echo(t))),
    }
}

/// Exactly `names.len()` comma-separated finite numbers, entry i for `names[i]`.
pub fn numbers(flag: &str, s: &str, names: &[String]) -> Result<Vec<f64>, String> {
    let v = items(flag, s)?
        .into_iter()
        .map(|t| number(flag, t))
        .collect::<Result<Vec<f64>, String>>()?;
    if v.len() != names.len() {
        return Err(format!(
            "{flag}: expected {} comma-separated values ({}), got {}",
            names.len(),
            names.join(", "),
            v.len()
        ));
    }
    Ok(v)
}

/// `name=value,...` with finite values and no name twice.
pub fn assignments(flag: &str, s: &str) -> Result<Vec<(String, f64)>, String> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for item in items(flag, s)? {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("{flag}: `{}` is not `name=value`", echo(item)))?;
        let name = name.trim();
        if name.is_empty() {
            return Err(format!("{flag}: `{}` has no name", echo(item)));
        }
        let v = number(flag, value)?;
        if let Some((_, first)) = out.iter().find(|(n, _)| n == name) {
            return Err(format!(
                "{flag}: `{}` given twice ({} and {})",
                echo(name),
                fmt::num(*first),
                fmt::num(v)
            ));
        }
        out.push((name.to_string(), v));
    }
    Ok(out)
}

/// Check `--uncertainty PCT`: the ± percentage of a Monte Carlo's uniform parameter factors
/// 1 + (PCT/100)·u, u ∈ [−1, 1], finite and in [0, 100) (a factor must stay positive).
pub fn uncertainty(pct: f64) -> Result<f64, String> {
    if pct.is_finite() && (0.0..100.0).contains(&pct) {
        Ok(pct)
    } else {
        Err("--uncertainty must be in [0, 100) percent".into())
    }
}

/// [`assignments`] whose names must be among `valid` (`what` names the kind, e.g.
/// "thruster"); an unknown name is refused with the valid ones.
pub fn assignments_in(
    flag: &str,
    s: &str,
    what: &str,
    valid: &[String],
) -> Result<Vec<(String, f64)>, String> {
    let v = assignments(flag, s)?;
    for (name, _) in &v {
        if !valid.iter().any(|n| n == name) {
            return Err(format!(
                "{flag}: no {what} `{}` ({what}s: {})",
                echo(name),
                valid.join(", ")
            ));
        }
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn number_lists() {
        let n = names(&["a", "b", "c"]);
        assert_eq!(
            numbers("--x", " 1, -2e0 ,3.5", &n).unwrap(),
            [1.0, -2.0, 3.5]
        );
        let e = numbers("--x", "1,2", &n).unwrap_err();
        assert!(
            e.starts_with("--x: expected 3") && e.contains("a, b, c"),
            "{e}"
        );
        for bad in [
            "1,,2",
            "1,2,",
            "",
            " ",
            "1,x,3",
            "1,inf,3",
            "1,NaN,3",
            "1,1e400,3",
        ] {
            let e = numbers("--tau", bad, &n).unwrap_err();
            assert!(e.starts_with("--tau: "), "{bad}: {e}");
        }
        assert!(numbers("--x", "1,1e400,3", &n)
            .unwrap_err()
            .contains("not a finite number"));
    }

    #[test]
    fn overrides() {
        assert_eq!(
            assignments("--at", "z=2, theta = 0.05,d_heave=-5e0").unwrap(),
            vec![
                ("z".to_string(), 2.0),
                ("theta".to_string(), 0.05),
                ("d_heave".to_string(), -5.0)
            ]
        );
        let e = assignments("--at", "z=1,z=2").unwrap_err();
        assert!(e.contains("`z` given twice (1 and 2)"), "{e}");
        for bad in ["z", "=1", "z=", "z=inf", "z=1,", "z=abc"] {
            let e = assignments("--fixed", bad).unwrap_err();
            assert!(e.starts_with("--fixed: "), "{bad}: {e}");
        }
        let valid = names(&["p", "vf", "va"]);
        let e = assignments_in("--fixed", "q=1", "thruster", &valid).unwrap_err();
        assert_eq!(e, "--fixed: no thruster `q` (thrusters: p, vf, va)");
        assert!(assignments_in("--fixed", "p=12.5", "thruster", &valid).is_ok());
    }

    #[test]
    fn uncertainty_is_a_percentage_below_100() {
        for ok in [0.0, 10.0, 99.9] {
            assert_eq!(uncertainty(ok), Ok(ok));
        }
        for bad in [-1e-9, 100.0, 150.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                uncertainty(bad).unwrap_err(),
                "--uncertainty must be in [0, 100) percent"
            );
        }
    }

    #[test]
    fn long_input_is_not_echoed_in_full() {
        let long = "9".repeat(400);
        let e = numbers("--x", &format!("{long}x"), &names(&["a"])).unwrap_err();
        assert!(e.len() < 100, "{e}");
        let e = assignments("--at", &format!("z=1e{long}")).unwrap_err();
        assert!(e.len() < 100, "{e}");
    }
}
