//! Monotone piecewise-cubic Hermite interpolation (PCHIP) of one tabulated row y(x).
//!
//! Knots x₀ < x₁ < … < x_{m−1}, values y_i, and knot slopes d_i chosen by the
//! Fritsch–Carlson monotonicity conditions with the weighted-harmonic-mean slopes of
//! Fritsch & Butland (1984), the scheme of MATLAB's `pchip` and SciPy's
//! `PchipInterpolator`:
//!
//! - secants δ_i = (y_{i+1} − y_i)/h_i, h_i = x_{i+1} − x_i;
//! - interior knots: d_i = 0 where δ_{i−1} and δ_i differ in sign or either is 0 (a local
//!   extremum stays one), else (w₁ + w₂)/(w₁/δ_{i−1} + w₂/δ_i) with w₁ = 2h_i + h_{i−1},
//!   w₂ = h_i + 2h_{i−1};
//! - end knots: the one-sided three-point estimate ((2h₀ + h₁)δ₀ − h₀δ₁)/(h₀ + h₁), set to 0
//!   if its sign differs from δ₀ and to 3δ₀ if δ₀, δ₁ differ in sign and it exceeds 3δ₀ in
//!   magnitude (likewise at the right end); two knots: d = δ₀ (a straight line).
//!
//! On [x_i, x_{i+1}] with s = x − x_i the interpolant is the cubic
//! p_i(s) = y_i + d_i s + c2_i s² + c3_i s³, c2_i = (3δ_i − 2d_i − d_{i+1})/h_i,
//! c3_i = (d_i + d_{i+1} − 2δ_i)/h_i² — C¹ (value and slope match at every knot), equal to
//! y_i at every knot, and monotone on every interval where the data are. Outside
//! [x₀, x_{m−1}] it holds the end values (the table does not extrapolate).

/// One tabulated row with its PCHIP knot slopes (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct Pchip {
    /// Knot abscissae x_i, strictly increasing (at least 2).
    pub x: Vec<f64>,
    /// Knot values y_i.
    pub y: Vec<f64>,
    /// Knot slopes d_i = p′(x_i) (Fritsch–Carlson / Fritsch–Butland).
    pub d: Vec<f64>,
}

impl Pchip {
    /// The interpolant of (x, y); `x` strictly increasing with at least 2 points and `y` of
    /// the same length (the caller validates).
    pub fn new(x: &[f64], y: &[f64]) -> Pchip {
        Pchip {
            x: x.to_vec(),
            y: y.to_vec(),
            d: slopes(x, y),
        }
    }

    /// The cubic coefficients (y_i, d_i, c2_i, c3_i) of interval i (0 ≤ i < m − 1).
    pub fn segment(&self, i: usize) -> [f64; 4] {
        let h = self.x[i + 1] - self.x[i];
        let delta = (self.y[i + 1] - self.y[i]) / h;
        let (d0, d1) = (self.d[i], self.d[i + 1]);
        [
            self.y[i],
            d0,
            (3.0 * delta - 2.0 * d0 - d1) / h,
            (d0 + d1 - 2.0 * delta) / (h * h),
        ]
    }

    /// p(x): the end values held outside the knots; the interval is the last knot ≤ x (so
    /// every knot is reproduced exactly, at s = 0).
    pub fn eval(&self, x: f64) -> f64 {
        self.eval_by(x, |i| self.segment(i))
    }

    /// [`Pchip::eval`] with interval i's coefficients from `segment(i)` (the one definition
    /// of the evaluation, for [`SegmentedPchip`]).
    #[inline]
    fn eval_by(&self, x: f64, segment: impl Fn(usize) -> [f64; 4]) -> f64 {
        let m = self.x.len();
        if x.is_nan() {
            return f64::NAN;
        }
        if x < self.x[0] {
            return self.y[0];
        }
        if x >= self.x[m - 1] {
            return self.y[m - 1];
        }
        let i = self.x.partition_point(|&k| k <= x) - 1;
        let [a, b, c, d] = segment(i);
        let s = x - self.x[i];
        ((d * s + c) * s + b) * s + a
    }

    /// p′(x) (0 outside the knots, the right-hand slope at a knot).
    pub fn slope(&self, x: f64) -> f64 {
        let m = self.x.len();
        if x.is_nan() {
            return f64::NAN;
        }
        if x < self.x[0] || x >= self.x[m - 1] {
            return 0.0;
        }
        let i = self.x.partition_point(|&k| k <= x) - 1;
        let [_, b, c, d] = self.segment(i);
        let s = x - self.x[i];
        (3.0 * d * s + 2.0 * c) * s + b
    }
}

/// A [`Pchip`] with every interval's cubic coefficients ([`Pchip::segment`]) computed once:
/// [`SegmentedPchip::eval`] is [`Pchip::eval`] bit for bit without its two divisions per
/// call (for an interpolant evaluated at every step, as the energy's power row).
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentedPchip {
    pchip: Pchip,
    segments: Vec<[f64; 4]>,
}

impl SegmentedPchip {
    /// `pchip` with its coefficients.
    pub fn new(pchip: Pchip) -> Self {
        let segments = (0..pchip.x.len().saturating_sub(1))
            .map(|i| pchip.segment(i))
            .collect();
        SegmentedPchip { pchip, segments }
    }

    /// The interpolant.
    pub fn pchip(&self) -> &Pchip {
        &self.pchip
    }

    /// p(x), equal to [`Pchip::eval`].
    pub fn eval(&self, x: f64) -> f64 {
        self.pchip.eval_by(x, |i| self.segments[i])
    }
}

fn slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let m = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..m - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    if m == 2 {
        return vec![delta[0], delta[0]];
    }
    let mut d = vec![0.0; m];
    for i in 1..m - 1 {
        let (a, b) = (delta[i - 1], delta[i]);
        if a * b > 0.0 {
            let w1 = 2.0 * h[i] + h[i - 1];
            let w2 = h[i] + 2.0 * h[i - 1];
            d[i] = (w1 + w2) / (w1 / a + w2 / b);
        }
    }
    d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
    d[m - 1] = end_slope(h[m - 2], h[m - 3], delta[m - 2], delta[m - 3]);
    d
}

/// The shape-preserving three-point end slope (MATLAB `pchip`, SciPy `_edge_case`).
fn end_slope(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if d.signum() != m0.signum() || m0 == 0.0 {
        0.0
    } else if m0.signum() != m1.signum() && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The segmented interpolant has `eval`'s bits at the knots, the quarter points of every
    /// interval, just below every knot, outside, at ±∞ and NaN (NaN there too).
    #[test]
    fn segmented_pchip_has_the_bits_of_eval() {
        let x = [-3.0, -1.0, 0.0, 0.5, 2.0, 5.0];
        let y = [-9.0, -1.2, 0.0, 0.1, 4.0, 4.5];
        let p = Pchip::new(&x, &y);
        let q = SegmentedPchip::new(p.clone());
        assert_eq!(q.pchip(), &p);
        let mut at = vec![-10.0, 10.0, f64::INFINITY, f64::NEG_INFINITY];
        for w in x.windows(2) {
            for k in 0..4 {
                at.push(w[0] + (w[1] - w[0]) * k as f64 / 4.0);
            }
            at.push(w[1]);
            at.push(w[1] - 1e-9 * (1.0 + w[1].abs()));
        }
        for t in at {
            assert_eq!(q.eval(t).to_bits(), p.eval(t).to_bits(), "at {t}");
        }
        assert!(q.eval(f64::NAN).is_nan());
    }

    #[test]
    fn reproduces_knots_and_is_monotone_and_c1() {
        let x = [-3.0, -1.0, 0.0, 0.5, 2.0, 5.0];
        let y = [-9.0, -1.2, 0.0, 0.1, 4.0, 4.5];
        let p = Pchip::new(&x, &y);
        for (xi, yi) in x.iter().zip(&y) {
            assert_eq!(p.eval(*xi), *yi);
        }
        let mut prev = f64::NEG_INFINITY;
        for k in 0..=8000 {
            let t = -3.0 + 8.0 * k as f64 / 8000.0;
            let v = p.eval(t);
            assert!(v >= prev, "not monotone at {t}");
            prev = v;
        }
        // C¹: the left limit of the slope equals the knot slope.
        for i in 1..x.len() - 1 {
            let [_, b, c, d] = p.segment(i - 1);
            let h = x[i] - x[i - 1];
            let left = (3.0 * d * h + 2.0 * c) * h + b;
            assert!((left - p.d[i]).abs() < 1e-12 * (1.0 + p.d[i].abs()));
        }
        // Held outside.
        assert_eq!(p.eval(-10.0), -9.0);
        assert_eq!(p.eval(10.0), 4.5);
    }

    #[test]
    fn slopes_match_the_fritsch_butland_formula_by_hand() {
        // x = 0, 1, 3; y = 0, 1, 5: δ = 1, 2; interior w1 = 2·2 + 1 = 5, w2 = 2 + 2 = 4,
        // d1 = 9 / (5/1 + 4/2) = 9/7; left end ((2·1 + 2)·1 − 1·2)/3 = 2/3;
        // right end ((2·2 + 1)·2 − 2·1)/3 = 8/3.
        let p = Pchip::new(&[0.0, 1.0, 3.0], &[0.0, 1.0, 5.0]);
        assert!((p.d[1] - 9.0 / 7.0).abs() < 1e-15);
        assert!((p.d[0] - 2.0 / 3.0).abs() < 1e-15);
        assert!((p.d[2] - 8.0 / 3.0).abs() < 1e-15);
        // A local maximum keeps slope 0.
        let q = Pchip::new(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0]);
        assert_eq!(q.d[1], 0.0);
    }
}
