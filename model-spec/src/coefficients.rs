//! Parsing SNAME hydrodynamic-derivative keys.
//!
//! * Added mass: `<F>_<v>dot`, e.g. `X_udot`, `Z_qdot`, `M_wdot`: ∂F/∂v̇.
//! * Linear damping: `<F>_<v>`, e.g. `X_u`, `Z_q`: ∂F/∂v.
//! * Quadratic damping: `<F>_<v><v>` (or, quoted, `"<F>_|<v>|<v>"`), e.g. `X_uu`: F_{|v|v},
//!   the coefficient of |v| v in F.
//!
//! F is one of `X Y Z K M N` (surge … yaw force/moment), v one of `u v w p q r`.

use crate::model::{FORCE_LETTERS, VELOCITY_LETTERS};

/// A recognised damping derivative.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DampingKey {
    /// `linear_damping[force][vel]`.
    Linear {
        /// Index (Fossen order) of the force or moment X, Y, Z, K, M, N.
        force: usize,
        /// Index (Fossen order) of the velocity u, v, w, p, q, r.
        vel: usize,
    },
    /// `quadratic_damping[force][vel]` (coefficient of |ν_vel| ν_vel).
    Quadratic {
        /// Index (Fossen order) of the force or moment X, Y, Z, K, M, N.
        force: usize,
        /// Index (Fossen order) of the velocity u, v, w, p, q, r.
        vel: usize,
    },
}

const LETTERS_HELP: &str = "F one of X Y Z K M N (force/moment), v one of u v w p q r (velocity)";

fn split(key: &str) -> Option<(usize, &str)> {
    let (f, rest) = key.split_once('_')?;
    let force = FORCE_LETTERS.iter().position(|l| *l == f)?;
    Some((force, rest))
}

fn velocity(s: &str) -> Option<usize> {
    VELOCITY_LETTERS.iter().position(|l| *l == s)
}

/// `(force, vel)` of an added-mass key, or a message saying what was expected.
pub fn parse_added_mass_key(key: &str) -> Result<(usize, usize), String> {
    let parsed = split(key).and_then(|(force, rest)| {
        let v = rest.strip_suffix("dot")?;
        Some((force, velocity(v)?))
    });
    parsed.ok_or_else(|| {
        format!(
            "unknown added-mass derivative `{key}`: expected `<F>_<v>dot` (e.g. `X_udot`, `Z_qdot`, `M_wdot`) \
             with {LETTERS_HELP}, or `matrix = [[...6...], ...]`"
        )
    })
}

/// A damping key, or a message saying what was expected.
pub fn parse_damping_key(key: &str) -> Result<DampingKey, String> {
    let expected = format!(
        "expected `<F>_<v>` (linear, e.g. `X_u`, `Z_q`) or `<F>_<v><v>` (quadratic F_|v|v, e.g. `X_uu`, `M_qq`) with {LETTERS_HELP}"
    );
    let Some((force, rest)) = split(key) else {
        return Err(format!("unknown damping derivative `{key}`: {expected}"));
    };
    if let Some(vel) = velocity(rest) {
        return Ok(DampingKey::Linear { force, vel });
    }
    // `|v|v` spelled out (needs a quoted key in TOML).
    if let Some(inner) = rest.strip_prefix('|') {
        if let Some((a, b)) = inner.split_once('|') {
            if a == b {
                if let Some(vel) = velocity(a) {
                    return Ok(DampingKey::Quadratic { force, vel });
                }
            }
        }
    }
    let chars: Vec<char> = rest.chars().collect();
    if chars.len() == 2 {
        let (a, b) = (chars[0].to_string(), chars[1].to_string());
        if let (Some(va), Some(vb)) = (velocity(&a), velocity(&b)) {
            if va == vb {
                return Ok(DampingKey::Quadratic { force, vel: va });
            }
            return Err(format!(
                "unsupported damping derivative `{key}`: quadratic cross terms (|{a}|{b}) are not part of the model; {expected}"
            ));
        }
    }
    Err(format!("unknown damping derivative `{key}`: {expected}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{added_mass_name, linear_damping_name, quadratic_damping_name};

    #[test]
    fn round_trips_every_name() {
        for i in 0..6 {
            for j in 0..6 {
                assert_eq!(parse_added_mass_key(&added_mass_name(i, j)), Ok((i, j)));
                assert_eq!(
                    parse_damping_key(&linear_damping_name(i, j)),
                    Ok(DampingKey::Linear { force: i, vel: j })
                );
            }
            for j in 0..6 {
                assert_eq!(
                    parse_damping_key(&quadratic_damping_name(i, j)),
                    Ok(DampingKey::Quadratic { force: i, vel: j })
                );
            }
        }
        assert_eq!(
            parse_damping_key("X_|u|u"),
            Ok(DampingKey::Quadratic { force: 0, vel: 0 })
        );
    }

    #[test]
    fn rejects_malformed() {
        for bad in ["X_u", "Q_udot", "X_adot", "Xudot", "X_udott", "", "_"] {
            assert!(parse_added_mass_key(bad).is_err(), "{bad}");
        }
        for bad in ["X_udot", "X_uw", "X_uuu", "A_u", "X_", "Xu", "X_|u|w"] {
            assert!(parse_damping_key(bad).is_err(), "{bad}");
        }
        assert!(parse_damping_key("X_uw")
            .unwrap_err()
            .contains("cross terms"));
    }
}
