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

/// The `order`-th derivative of a piecewise cubic held constant outside its knots (see
/// [`super::Piecewise`]): knots `x₀ < … < x_{m−1}` (`knots`), on `[x_i, x_{i+1})` the cubic
/// `p_i(s) = ((d s + c) s + b) s + a` with `s = x − x_i` and `coeffs[i] = [a, b, c, d]`
/// (`coeffs.len() = m − 1`), the value `below` for `x < x₀` and `above` for `x ≥ x_{m−1}`.
///
/// The segment is the last knot `≤ x`, found by bisection (no loop over every segment), so a
/// knot is evaluated at `s = 0` of the segment it starts. Order 0 is the Horner form above,
/// order `k ≥ 1` the same Horner pass carrying the derivatives (synthetic division:
/// `p⁽ʲ⁾ ← p⁽ʲ⁾·s + p⁽ʲ⁻¹⁾` before `p ← p·s + coefficient`, then `k!` times the `k`-th),
/// which for order 1 is the expression the product rule gives for the Horner form, so the
/// slope has the bits of the derivative of the value's own expression. Held values have
/// derivative 0, and so has every order above 3. NaN gives NaN.
///
/// Written for `core` only (no allocation, no panic: every index goes through `get`); the
/// emitted code's `fathom_math::piecewise` is the same function.
pub fn piecewise(
    x: f64,
    knots: &[f64],
    coeffs: &[[f64; 4]],
    below: f64,
    above: f64,
    order: u32,
) -> f64 {
    if x.is_nan() {
        return x;
    }
    // Number of knots ≤ x: 0 below the first, m at or past the last.
    let i = knots.partition_point(|&k| k <= x);
    let segment = i
        .checked_sub(1)
        .and_then(|j| Some((knots.get(j)?, coeffs.get(j)?)));
    let Some((&xi, &[a, b, c, d])) = segment else {
        return match (order, i) {
            (0, 0) => below,
            (0, _) => above,
            _ => 0.0,
        };
    };
    let s = x - xi;
    match order {
        0 => ((d * s + c) * s + b) * s + a,
        1 => {
            // p = d; p' = d (0·s + d, s ≥ 0 finite)
            let p = d * s + c;
            let dp = d * s + p;
            let p2 = p * s + b;
            dp * s + p2
        }
        2 => {
            // p'' / 2 by the same pass, then × 2
            let p = d * s + c;
            let dp = d * s + p;
            let h = d * s + dp;
            2.0 * h
        }
        3 => 6.0 * d,
        _ => 0.0,
    }
}
