//! The exact `f64` semantics of every graph operation.
//!
//! [`super::Graph::eval`], [`crate::tape::Tape`] and constant folding call these functions,
//! and the emitter writes the same expressions (same operation order), so all agree bit for
//! bit (the transcendental functions excepted when the emitted code uses `libm`).

/// `|x|` as `if x < 0 { -x } else { x }`.
#[inline]
pub fn abs(x: f64) -> f64 {
    if x < 0.0 {
        -x
    } else {
        x
    }
}

/// `sign(x)`: 1 for `x > 0`, −1 for `x < 0`, `x` itself otherwise (±0 → ±0, NaN → NaN).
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

/// `min(a, b)` as `if b < a { b } else { a }`.
#[inline]
pub fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// `max(a, b)` as `if b > a { b } else { a }`.
#[inline]
pub fn max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// `if c > 0 { a } else { b }`.
#[inline]
pub fn select(c: f64, a: f64, b: f64) -> f64 {
    if c > 0.0 {
        a
    } else {
        b
    }
}

/// `x^n` by square-and-multiply, for `n ≥ 1`: `x^1 = x`, `x^(2k) = (x^k)²`,
/// `x^(2k+1) = x^(2k)·x`.
#[inline]
pub fn powi_pos(x: f64, n: u32) -> f64 {
    if n <= 1 {
        x
    } else if n & 1 == 0 {
        let h = powi_pos(x, n / 2);
        h * h
    } else {
        powi_pos(x, n - 1) * x
    }
}

/// `x^n`: `1` for `n = 0`, [`powi_pos`] for `n > 0`, `1 / powi_pos(x, −n)` for `n < 0`.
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

/// Number of multiplications [`powi_pos`] performs for exponent `n ≥ 1`.
pub fn powi_pos_mul_count(n: u32) -> usize {
    if n <= 1 {
        0
    } else if n & 1 == 0 {
        powi_pos_mul_count(n / 2) + 1
    } else {
        powi_pos_mul_count(n - 1) + 1
    }
}

// `piecewise`: the one definition, written for `core` only, which the emitter also copies
// into every generated file that reads a table (`emit::lower::piecewise_shim`).
include!("piecewise_eval.rs");
