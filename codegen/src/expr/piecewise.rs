//! Piecewise cubics indexed at run time: the [`Node::Piecewise`] operation.
//!
//! A tabulated curve (a PCHIP thrust table, say) is one node `piecewise_k(x)` over a table
//! the graph owns ([`Graph::piecewise`]), not a chain of selects over every segment: the
//! evaluators find the segment by bisection and evaluate one cubic, so a 40-segment table
//! costs one segment's Horner form and a search of ⌈log₂ 41⌉ comparisons per call instead of
//! 40 cubics and 41 selects. The exact `f64` semantics are [`ops::piecewise`].
//!
//! Derivatives are nodes of the same table: `d piecewise_k(x) = piecewise_{k+1}(x)·dx`
//! (order `k` is the `k`-th derivative; held values and orders above 3 differentiate to 0),
//! so a table's slope shares the segment search with nothing else and needs no new table.

use super::{ops, Graph, Id, Node};

/// The highest derivative order that is not identically zero (a cubic's third).
pub const MAX_ORDER: u8 = 3;

/// A piecewise cubic held constant outside its knots: knots `x₀ < … < x_{m−1}` (m ≥ 2), on
/// `[x_i, x_{i+1})` the cubic `p_i(s) = ((d s + c) s + b) s + a`, `s = x − x_i`, and the
/// values `below` (x < x₀) and `above` (x ≥ x_{m−1}). See [`ops::piecewise`].
#[derive(Clone, Debug, PartialEq)]
pub struct Piecewise {
    knots: Vec<f64>,
    coeffs: Vec<[f64; 4]>,
    below: f64,
    above: f64,
}

/// Why a [`Piecewise`] could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PiecewiseError {
    /// Fewer than two knots, or not one coefficient row per segment.
    #[error("a piecewise cubic needs at least 2 knots and one coefficient row per segment ({knots} knots, {rows} rows)")]
    Shape {
        /// Knots given.
        knots: usize,
        /// Coefficient rows given.
        rows: usize,
    },
    /// Knots not finite and strictly increasing.
    #[error("piecewise cubic knots must be finite and strictly increasing (knot {index})")]
    Knots {
        /// The first offending knot.
        index: usize,
    },
    /// A coefficient or held value that is not finite.
    #[error("piecewise cubic coefficients and held values must be finite")]
    NonFinite,
}

impl Piecewise {
    /// The curve with `knots`, `coeffs[i] = [a, b, c, d]` of segment `i`, and the held values.
    /// `-0.0` is stored as `0.0` (as graph constants are).
    ///
    /// # Errors
    /// Fewer than 2 knots, `coeffs.len() ≠ knots.len() − 1`, knots not finite and strictly
    /// increasing, or a non-finite coefficient or held value.
    pub fn new(
        knots: Vec<f64>,
        coeffs: Vec<[f64; 4]>,
        below: f64,
        above: f64,
    ) -> Result<Piecewise, PiecewiseError> {
        if knots.len() < 2 || coeffs.len() + 1 != knots.len() {
            return Err(PiecewiseError::Shape {
                knots: knots.len(),
                rows: coeffs.len(),
            });
        }
        if let Some(index) =
            (0..knots.len()).find(|&i| !knots[i].is_finite() || (i > 0 && knots[i] <= knots[i - 1]))
        {
            return Err(PiecewiseError::Knots { index });
        }
        let finite = coeffs.iter().flatten().all(|c| c.is_finite());
        if !finite || !below.is_finite() || !above.is_finite() {
            return Err(PiecewiseError::NonFinite);
        }
        let canon = |v: f64| if v == 0.0 { 0.0 } else { v };
        Ok(Piecewise {
            knots: knots.into_iter().map(canon).collect(),
            coeffs: coeffs.into_iter().map(|r| r.map(canon)).collect(),
            below: canon(below),
            above: canon(above),
        })
    }

    /// The knots `x_i`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// `[a, b, c, d]` of each segment.
    pub fn coeffs(&self) -> &[[f64; 4]] {
        &self.coeffs
    }

    /// The value held below the first knot.
    pub fn below(&self) -> f64 {
        self.below
    }

    /// The value held from the last knot on.
    pub fn above(&self) -> f64 {
        self.above
    }

    /// The `order`-th derivative at `x` ([`ops::piecewise`]).
    pub fn eval(&self, x: f64, order: u32) -> f64 {
        ops::piecewise(x, &self.knots, &self.coeffs, self.below, self.above, order)
    }

    /// The bits that identify the curve (for sharing one table between equal curves).
    fn key(&self) -> Vec<u64> {
        let mut k: Vec<u64> = Vec::with_capacity(2 + 5 * self.knots.len());
        k.push(self.below.to_bits());
        k.push(self.above.to_bits());
        k.extend(self.knots.iter().map(|v| v.to_bits()));
        k.extend(self.coeffs.iter().flatten().map(|v| v.to_bits()));
        k
    }
}

impl Graph {
    /// Register `curve` and return its table index (an equal curve, bit for bit, gets the
    /// index it already has).
    pub fn piecewise_table(&mut self, curve: Piecewise) -> u32 {
        let key = curve.key();
        if let Some(&k) = self.piecewise_index.get(&key) {
            return k;
        }
        let k = u32::try_from(self.piecewise_tables.len()).expect("more than 2^32 tables");
        self.piecewise_tables.push(std::sync::Arc::new(curve));
        self.piecewise_index.insert(key, k);
        k
    }

    /// The curve of table `k`.
    ///
    /// # Panics
    /// If `k` is not a table of this graph (indices come from [`Graph::piecewise_table`]).
    pub fn piecewise_curve(&self, k: u32) -> &std::sync::Arc<Piecewise> {
        &self.piecewise_tables[k as usize]
    }

    /// The number of tables.
    pub fn piecewise_count(&self) -> usize {
        self.piecewise_tables.len()
    }

    /// The `order`-th derivative of table `table` at `x`: folded when `x` is a constant,
    /// `0` above [`MAX_ORDER`].
    pub fn piecewise(&mut self, x: Id, table: u32, order: u8) -> Id {
        if order > MAX_ORDER {
            return self.constant(0.0);
        }
        if let Some(v) = self.as_const(x) {
            let r = self.piecewise_curve(table).eval(v, u32::from(order));
            if r.is_finite() {
                return self.constant(r);
            }
        }
        self.intern(Node::Piecewise(x, table, order))
    }
}
