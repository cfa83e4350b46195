//! The exact `f64` semantics of every graph operation.
//!
//! [`super::Graph::eval`], [`crate::tape::Tape`] and constant folding call these functions,
//! and the emitted code's `fathom_math` module is the text of the same definitions
//! (`scalar_eval.rs`, `piecewise_eval.rs`, included here and copied there), so all agree bit
//! for bit (the transcendental functions excepted when the emitted code uses `libm`).
//!
//! Public as `codegen::ops`, a namespace: its names (`abs`, `min`, `max`, `powi`, …) mirror
//! `f64`'s methods and read best qualified.

// The included text is also the emitted code's, whose bytes the golden files fix (`n % 2`).
#![allow(unknown_lints, clippy::manual_is_multiple_of)]

// `abs`, `sign`, `min`, `max`, `select`, `powi_pos`, `powi`: the one definition, which the
// emitter also copies into every generated file (`emit::lower::math_shim`).
include!("scalar_eval.rs");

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
