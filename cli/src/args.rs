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
//! - `--shard K/M` ([`shard`]) is two integers, validated by [`verify::sim::Shard::new`].
//! - Every message starts with the flag (`--x: …`) and echoes at most 24 characters of the
//!   offending text.

use verify::fmt;
use verify::sim::Shard;

pub use verify::fmt::echo;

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

/// `--shard K/M`: the K-th (1-based) of M sample ranges, 1 <= K <= M <= `MAX_SAMPLES`
/// ([`Shard::new`]); blanks around K and M are ignored.
pub fn shard(s: &str) -> Result<Shard, String> {
    let bad = || format!("--shard `{s}`: expected K/M with integers 1 <= K <= M (e.g. 3/8)");
    let (k, m) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let m: usize = m.trim().parse().map_err(|_| bad())?;
    Shard::new(k, m).map_err(|_| bad())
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

/// The Monte Carlo's [`Uncertainty`](verify::uncertainty::Uncertainty) from
/// `--uncertainty PCT`, `--uncertainty-group GROUP=PCT,...` (groups `added_mass`, `damping`,
/// `restoring`, `mass_inertia`) and `--correlate-weight-buoyancy`; every range in [0, 100) %.
pub fn uncertainty(
    pct: f64,
    groups: Option<&str>,
    correlate_weight_buoyancy: bool,
) -> Result<verify::uncertainty::Uncertainty, String> {
    use verify::uncertainty::{Group, Uncertainty};
    let valid: Vec<String> = Group::ALL.iter().map(|g| g.as_str().to_string()).collect();
    let groups = match groups {
        Some(s) => assignments_in("--uncertainty-group", s, "group", &valid)?
            .into_iter()
            .filter_map(|(n, p)| Group::from_name(&n).map(|g| (g, p)))
            .collect(),
        None => Vec::new(),
    };
    let u = Uncertainty {
        pct,
        groups,
        correlate_weight_buoyancy,
    };
    u.validate()?;
    Ok(u)
}

/// One `--sweep-var NAME=LO:HI:N`: N ≥ 1 equally spaced values from LO to HI (LO ≤ HI; N = 1
/// needs LO = HI), N at most `max_points`.
pub fn sweep_var(s: &str, max_points: usize) -> Result<(String, Vec<f64>), String> {
    const FLAG: &str = "--sweep-var";
    let (name, range) = s
        .split_once('=')
        .ok_or_else(|| format!("{FLAG}: `{}` is not `NAME=LO:HI:N`", echo(s)))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("{FLAG}: `{}` has no name", echo(s)));
    }
    let parts: Vec<&str> = range.split(':').collect();
    if parts.len() != 3 {
        return Err(format!(
            "{FLAG}: `{}`: the range must be `LO:HI:N` (e.g. `z=1:5:3`)",
            echo(s)
        ));
    }
    let lo = number(FLAG, parts[0])?;
    let hi = number(FLAG, parts[1])?;
    let n: usize = parts[2].trim().parse().map_err(|_| {
        format!(
            "{FLAG}: `{name}`: the point count `{}` is not a whole number",
            echo(parts[2].trim())
        )
    })?;
    if n == 0 {
        return Err(format!("{FLAG}: `{name}`: the range has no points (N = 0)"));
    }
    if n > max_points {
        return Err(format!(
            "{FLAG}: `{name}`: N = {n} points is more than the limit of {max_points}"
        ));
    }
    if lo > hi {
        return Err(format!(
            "{FLAG}: `{name}`: the range {}:{} is inverted (LO > HI)",
            fmt::num(lo),
            fmt::num(hi)
        ));
    }
    if n == 1 && lo != hi {
        return Err(format!(
            "{FLAG}: `{name}`: one point needs LO = HI (got {}:{}:1)",
            fmt::num(lo),
            fmt::num(hi)
        ));
    }
    if n > 1 && lo == hi {
        return Err(format!(
            "{FLAG}: `{name}`: the range {}:{} is empty for N = {n} points",
            fmt::num(lo),
            fmt::num(hi)
        ));
    }
    // lo + (hi − lo) t, or lo (1 − t) + hi t where hi − lo overflows (−1e308:1e308).
    let span = hi - lo;
    let values: Vec<f64> = (0..n)
        .map(|i| {
            let t = (i as f64) / ((n - 1).max(1) as f64);
            if i + 1 == n {
                hi
            } else if span.is_finite() {
                lo + span * t
            } else {
                lo * (1.0 - t) + hi * t
            }
        })
        .collect();
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(format!(
            "{FLAG}: `{name}`: the grid {}:{}:{n} has a point {v} that is not finite",
            fmt::num(lo),
            fmt::num(hi)
        ));
    }
    Ok((name.to_string(), values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_whose_span_overflows_is_still_finite() {
        let (_, v) = sweep_var("d_heave=-1e308:1e308:3", 100).unwrap();
        assert_eq!(v, [-1e308, 0.0, 1e308]);
        let (_, v) = sweep_var("z=1:5:3", 100).unwrap();
        assert_eq!(v, [1.0, 3.0, 5.0]);
    }

    #[test]
    fn shard_is_k_of_m() {
        assert_eq!(shard(" 2 / 3"), Ok(Shard::new(2, 3).unwrap()));
        for bad in ["0/3", "4/3", "x", "1/", "1/1000001", "-1/3"] {
            assert_eq!(
                shard(bad),
                Err(format!(
                    "--shard `{bad}`: expected K/M with integers 1 <= K <= M (e.g. 3/8)"
                ))
            );
        }
    }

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
    fn sweep_ranges() {
        let (n, v) = sweep_var("n_p=5:20:7", 100).unwrap();
        assert_eq!(n, "n_p");
        assert_eq!(v, [5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0]);
        assert_eq!(
            sweep_var("theta=-0.1:0.1:3", 100).unwrap().1,
            [-0.1, 0.0, 0.1]
        );
        assert_eq!(sweep_var("z=2:2:1", 100).unwrap().1, [2.0]);
        for (bad, what) in [
            ("z", "not `NAME=LO:HI:N`"),
            ("=1:2:3", "no name"),
            ("z=1:2", "LO:HI:N"),
            ("z=1:2:0", "no points"),
            ("z=5:1:3", "inverted"),
            ("z=1:2:1", "LO = HI"),
            ("z=1:1:4", "empty"),
            ("z=1:2:101", "limit of 100"),
            ("z=1:2:x", "whole number"),
            ("z=1:inf:2", "finite"),
        ] {
            let e = sweep_var(bad, 100).unwrap_err();
            assert!(
                e.starts_with("--sweep-var: ") && e.contains(what),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn uncertainty_groups() {
        use verify::uncertainty::Group;
        let u = uncertainty(10.0, Some("damping=30,mass_inertia=5"), true).unwrap();
        assert_eq!(u.pct_of(Group::AddedMass), 10.0);
        assert_eq!(u.pct_of(Group::Damping), 30.0);
        assert_eq!(u.pct_of(Group::MassInertia), 5.0);
        assert!(u.correlate_weight_buoyancy);
        assert_eq!(
            uncertainty(10.0, None, false)
                .unwrap()
                .pct_of(Group::MassInertia),
            0.0
        );
        let e = uncertainty(10.0, Some("drag=3"), false).unwrap_err();
        assert!(
            e.contains("no group `drag`") && e.contains("added_mass"),
            "{e}"
        );
        let e = uncertainty(10.0, Some("damping=150"), false).unwrap_err();
        assert!(e.contains("damping=150"), "{e}");
        assert!(uncertainty(100.0, None, false).is_err());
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
