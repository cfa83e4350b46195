// Included by `codegen::expr::ops` and copied, as text, into every generated file's
// `fathom_math` module (`codegen::emit::lower::math_shim`): one definition for both.

/// `|x|` as `if x < 0 { -x } else { x }`.
#[inline]
pub fn abs(x: f64) -> f64 {
    if x < 0.0 {
        -x
    } else {
        x
    }
}
/// 1 for `x > 0`, -1 for `x < 0`, `x` otherwise (±0, NaN).
#[inline]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x
    }
}
/// `if b < a { b } else { a }`.
#[inline]
pub fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}
/// `if b > a { b } else { a }`.
#[inline]
pub fn max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}
/// `if c > 0 { a } else { b }` (the bits of `a` or of `b`), by a bit mask: both
/// operands are computed anyway, and as an `if` the compiler turns a select with
/// a division or a square root behind it into a branch, which splits the body
/// into blocks its scheduler cannot interleave (the thrusters of a model then
/// run one after another).
#[inline]
pub fn select(c: f64, a: f64, b: f64) -> f64 {
    let m = 0u64.wrapping_sub((c > 0.0) as u64);
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}
/// `x^n` by square-and-multiply (`x^(2k) = (x^k)^2`, `x^(2k+1) = x^(2k) x`).
#[inline]
pub fn powi_pos(x: f64, n: u32) -> f64 {
    if n <= 1 {
        x
    } else if n % 2 == 0 {
        let h = powi_pos(x, n / 2);
        h * h
    } else {
        powi_pos(x, n - 1) * x
    }
}
/// `x^n`, `1 / x^|n|` for `n < 0`.
#[inline]
pub fn powi(x: f64, n: i32) -> f64 {
    if n == 0 {
        1.0
    } else if n > 0 {
        powi_pos(x, n.unsigned_abs())
    } else {
        1.0 / powi_pos(x, n.unsigned_abs())
    }
}
