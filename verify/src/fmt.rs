//! One way to print numbers in messages and tables, so that no output holds a 300-digit
//! number: Rust's `{}` writes 1e300 as 301 digits and 1e-300 as 302 characters.
//!
//! - [`num`]: shortest round-trip form; plain decimal for 1e-4 ≤ |x| < 1e15 (and 0), else
//!   scientific (`1e300`, `-2.5e-7`). For values in messages (echoing user input, limits).
//! - [`fixed`]: `p` decimals for 10^-p ≤ |x| < 1e12 (and 0), else scientific with `p`
//!   decimals in the mantissa. For tables with a fixed number of decimals.
//! - [`count`]: an operation count; a saturated `usize::MAX` is written `> 1.8e19`.
//!
//! Non-finite values print as `inf`, `-inf`, `NaN`.

/// The shortest round-trip representation, bounded in length (module docs).
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return non_finite(x);
    }
    let a = x.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `p` decimals, or scientific when the decimals would show nothing or too much (module docs).
pub fn fixed(x: f64, p: usize) -> String {
    if !x.is_finite() {
        return non_finite(x);
    }
    let a = x.abs();
    let lo = 10f64.powi(-(p.min(300) as i32));
    if a == 0.0 || (lo..1e12).contains(&a) {
        format!("{x:.p$}")
    } else {
        format!("{x:.p$e}")
    }
}

/// An operation count; `usize::MAX` (a saturated count) as `> 1.8e19` (on 64-bit targets).
pub fn count(n: usize) -> String {
    if n == usize::MAX {
        format!("> {:.1e}", usize::MAX as f64)
    } else {
        n.to_string()
    }
}

fn non_finite(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// The first 24 characters of `s` (with `…` when cut), for echoing user text in messages.
pub fn echo(s: &str) -> String {
    const MAX: usize = 24;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head}…")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_lengths() {
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(-1e-300), "-1e-300");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(f64::INFINITY), "inf");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(fixed(430.4141, 3), "430.414");
        assert_eq!(fixed(1e300, 3), "1.000e300");
        assert_eq!(fixed(1e-7, 3), "1.000e-7");
        assert_eq!(fixed(0.0, 2), "0.00");
        #[cfg(target_pointer_width = "64")]
        assert_eq!(count(usize::MAX), "> 1.8e19");
        assert_eq!(count(790), "790");
        for x in [f64::MAX, f64::MIN_POSITIVE, 5e-324, -f64::MAX] {
            assert!(num(x).len() < 30 && fixed(x, 6).len() < 30, "{x:e}");
        }
    }
}
