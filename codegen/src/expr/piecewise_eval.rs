// Included by `codegen::expr::ops` and copied, as text, into generated code that reads a
// piecewise table (`codegen::emit::lower::piecewise_shim`): one definition for both.

/// The `order`-th derivative of a piecewise cubic held constant outside its knots
/// (`codegen::expr::Piecewise`): knots `x₀ < … < x_{m−1}` (`knots`), on `[x_i, x_{i+1})` the cubic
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
/// Written for `core` only (no allocation, no panic: every index goes through `get`). This is
/// `codegen::expr::ops::piecewise`, and the emitted code's `fathom_math::piecewise` is the
/// same text (`codegen/src/expr/piecewise_eval.rs`).
#[inline]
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
