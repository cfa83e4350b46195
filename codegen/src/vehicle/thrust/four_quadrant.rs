//! The four-quadrant propeller (Eqs. 9–12).
//!
//! - Advance angle (Eq. 9): β = atan2(V_a, 0.7 π n D), n in rev/s, four quadrants; never
//!   evaluated as an angle: c = cos β = x/r, s = sin β = V_a/r with x = 0.7 π n D,
//!   r = √(x² + V_a²), one reciprocal 1/r for both (the graph's rule for the trigonometry of
//!   an atan2, [`Graph::cos`]). At n = V_a = 0: (c, s) = (1, 0), i.e. β = atan2(0, 0) = 0.
//! - Coefficients (Eq. 12): C*(β) = Σ_{k=0}^{N} A_k cos kβ + B_k sin kβ by Clenshaw's
//!   recurrence ([`fourier_sum`]): the degrees k ≡ r (mod m), m = [`STRIDE`], are one
//!   chain b_j = a_j + 2 cos mβ · b_{j+1} − b_{j+2} each (cos((j+1)m + r)β and
//!   sin((j+1)m + r)β satisfy φ_{j+1} = 2 cos mβ φ_j − φ_{j−1}), one multiplication and two
//!   additions per degree, 2m chains of N/m steps side by side. Only cos rβ, sin rβ for
//!   r < 2m are formed ([`AdvanceAngle`]).
//! - Derivative: dC*/dβ = Σ_k k B_k cos kβ − k A_k sin kβ, the same sum with coefficients
//!   (k B_k, −k A_k), declared as C*'s chain rule ([`Graph::set_chain_rule`]), so every
//!   derivative of T and Q (∂/∂n, ∂/∂V_a, and through V_a every state) is dC*/dβ · ∂β/∂x;
//!   the recurrences are never differentiated.
//! - Thrust and torque (Eqs. 10–11): T = C_T*(β) π/8 ρ (V_a² + (0.7 π n D)²) D², N;
//!   Q = C_Q*(β) π/8 ρ (V_a² + (0.7 π n D)²) D³, N·m.

use crate::expr::{Graph, Id};
use model_spec::FourQuadrant;
use super::{Equations, ThrustBuild};
use std::f64::consts::PI;

/// (T, Q) of propeller `t` in water of density `rho` (kg/m³) at speed `n` (rev/s) and
/// inflow `va` (m/s).
pub fn thrust_torque(g: &mut Graph, rho: f64, t: &FourQuadrant, n: Id, va: Id) -> (Id, Id) {
    let d = t.diameter;
    let k = g.constant(0.7 * PI * d);
    let vr = g.mul(k, n); // 0.7 π n D
    let beta = g.atan2(va, vr);
    let p = &t.propeller;
    let trig = AdvanceAngle::new(g, va, vr);
    // the constant factors π/8 ρ D² and π/8 ρ D³ are folded into the coefficients, so that
    // T = (Σ kt A_T,k cos kβ + kt B_T,k sin kβ) · (V_a² + (0.7πnD)²) ends in one multiplication
    let kt = PI / 8.0 * rho * d * d;
    let kq = PI / 8.0 * rho * d * d * d;
    let scaled = |c: &[f64], k: f64| -> Vec<f64> { c.iter().map(|&v| k * v).collect() };
    let ct = fourier_series(g, &trig, &scaled(&p.at, kt), &scaled(&p.bt, kt), beta);
    let cq = fourier_series(g, &trig, &scaled(&p.aq, kq), &scaled(&p.bq, kq), beta);
    let va2 = g.powi(va, 2);
    let vr2 = g.powi(vr, 2);
    let v2 = g.add(va2, vr2);
    (g.mul(ct, v2), g.mul(cq, v2))
}

/// The smallest r² = x² + y² (x = 0.7 π n D, y = V_a; m²/s²) for which 2 cos 2β is formed
/// as (x² − y²)·(2/r²): below it 2/r² is within a factor 2 of overflowing, and at or below
/// it (r ≤ 1.5e-154 m/s) 2 cos 2β takes its value at the origin, 2 (β = 0), as at r = 0. The
/// thrust there is C·r² ≤ 2.3e-308·max|C| N and its derivatives O(r), so the convention
/// changes nothing measurable; without it a subnormal r² gave T = NaN
/// (`baked_selects_at_their_edges_equal_the_interpreter`).
pub const R2_MIN: f64 = 4.0 / f64::MAX;

/// How many interleaved Clenshaw chains each of the cosine and sine sums is split into: the
/// coefficients of degree k ≡ r (mod m) form chain r, a recurrence in 2 cos mβ of about N/m
/// steps ([`fourier_sum`]). For the 21-term testbed series (C_T alone, with c, s and the
/// cos rβ, sin rβ it needs; `the_series_is_small_and_so_is_its_derivative`), operations and
/// graph depth from c: m = 1: 122, 42; m = 2: 126, 21; m = 3: 129, 20; m = 4: 132, 14 (for
/// even m, 2 cos mβ comes from 2 cos 2β = 2(x² − y²)/r² without waiting for the square
/// root). The series by angle-addition harmonics it replaced: 203 operations.
pub const STRIDE: usize = 4;

/// The trigonometry of β = atan2(y, x) the series need, as graph nodes: cos rβ and sin rβ
/// for r = 0 … 2m − 1 and 2 cos mβ, m = [`STRIDE`], all from c = cos β = x/r and s = sin β =
/// y/r ([`Graph::cos`], [`Graph::sin`]; one 1/r) by the Chebyshev recurrence
/// cos (r+1)β = 2c cos rβ − cos (r−1)β, sin (r+1)β = 2c sin rβ − sin (r−1)β, where 2c is one
/// node ([`Graph::scaled_cos_of_atan2`]), so that every product with it is one multiplication.
#[derive(Clone, Debug)]
pub struct AdvanceAngle {
    /// cos rβ, r = 0 … 2m − 1.
    pub cos: Vec<Id>,
    /// sin rβ, r = 0 … 2m − 1.
    pub sin: Vec<Id>,
    /// 2 cos mβ (for m = 2: (2c)² − 2), the multiplier of every Clenshaw step.
    pub two_cos_m: Id,
}

impl AdvanceAngle {
    /// The trigonometry of β = atan2(`y`, `x`) for the stride m = [`STRIDE`].
    pub fn new(g: &mut Graph, y: Id, x: Id) -> Self {
        Self::with_stride(g, y, x, STRIDE)
    }

    /// The same for any stride `m` ≥ 1.
    ///
    /// cos rβ and sin rβ for r ≤ m by φ_{r+1} = 2c φ_r − φ_{r−1}; 2 cos mβ for even m without
    /// the square root: 2 cos 2β = 2(x² − y²)/(x² + y²) (2 at the origin, where β = 0, and
    /// for r² ≤ [`R2_MIN`]), then
    /// 2 cos 2(j+1)β = 2 cos 2β · 2 cos 2jβ − 2 cos 2(j−1)β, so the recurrences start before
    /// √(x² + y²) is ready (cos rβ, sin rβ are only needed to close them); for odd m by the 2c
    /// recurrence. cos (m+q)β = 2 cos mβ cos qβ − cos (m−q)β and sin (m+q)β = 2 cos mβ sin qβ +
    /// sin (m−q)β for 0 < q < m (one step each instead of q more).
    pub fn with_stride(g: &mut Graph, y: Id, x: Id, m: usize) -> Self {
        assert!(m >= 1, "stride ≥ 1");
        let beta = g.atan2(y, x);
        let two_c = g.scaled_cos_of_atan2(y, x, 2.0);
        let mut cos = vec![g.constant(1.0), g.cos(beta)];
        let mut sin = vec![g.constant(0.0), g.sin(beta)];
        // φ_{r+1} = d φ_r − φ_{r−1}
        let step = |g: &mut Graph, d: Id, v: &[Id]| {
            let r = v.len();
            let p = g.mul(d, v[r - 1]);
            g.sub(p, v[r - 2])
        };
        while cos.len() <= m {
            let c = step(g, two_c, &cos);
            cos.push(c);
            let sn = step(g, two_c, &sin);
            sin.push(sn);
        }
        let two_cos_m = if m.is_multiple_of(2) {
            // 2 cos 2β = (x² − y²)·(2/r²), one node (a select) as 2c is
            let (x2, y2) = (g.powi(x, 2), g.powi(y, 2));
            let r2 = g.add(x2, y2);
            let diff = g.sub(x2, y2);
            let two = g.constant(2.0);
            let two_over_r2 = g.div(two, r2);
            let q = g.mul(diff, two_over_r2);
            // below R2_MIN, 2/r² would overflow (∞ · 0 = NaN): the origin's value
            let min = g.constant(-R2_MIN);
            let above = g.add(r2, min);
            let d2 = g.select(above, q, two);
            let mut even = vec![two, d2]; // 2 cos 2jβ
            while even.len() <= m / 2 {
                let t = step(g, d2, &even);
                even.push(t);
            }
            even[m / 2]
        } else {
            let mut two_cos = vec![g.constant(2.0), two_c];
            while two_cos.len() <= m {
                let t = step(g, two_c, &two_cos);
                two_cos.push(t);
            }
            two_cos[m]
        };
        for q in 1..m {
            let pc = g.mul(two_cos_m, cos[q]);
            let c = g.sub(pc, cos[m - q]);
            cos.push(c);
            let ps = g.mul(two_cos_m, sin[q]);
            let sn = g.add(ps, sin[m - q]);
            sin.push(sn);
        }
        AdvanceAngle {
            cos,
            sin,
            two_cos_m,
        }
    }

    /// The stride m.
    pub fn stride(&self) -> usize {
        self.cos.len() / 2
    }
}

/// Σ_j a_j φ_j for a sequence with φ_{j+1} = 2 cos mβ · φ_j − φ_{j−1}, by Clenshaw's
/// recurrence b_j = a_j + 2 cos mβ · b_{j+1} − b_{j+2} (b_L = b_{L+1} = 0, j = L − 1 … 1),
/// closed as φ_0 (a_0 − b_2) + φ_1 b_1 (= φ_0 b_0 + (φ_1 − 2 cos mβ φ_0) b_1 with b_0
/// substituted): for φ_j = cos((jm + r)β) that is cos rβ · (a_0 − b_2) + cos((m + r)β) · b_1,
/// for φ_j = sin((jm + r)β) the same with sin (both satisfy the recurrence, from
/// cos(a ± b), sin(a ± b)). One multiplication and two additions per step; the dependency
/// chain is one multiply-add per step (a_j − b_{j+2} is ready a step early). Stable for
/// |2 cos mβ| ≤ 2 (the b_j stay below Σ (i − j + 1)|a_i|); `clenshaw_matches_double_double`
/// checks the rounding against a double-double evaluation.
fn clenshaw(g: &mut Graph, two_cos_m: Id, a: &[f64], phi0: Id, phi_m: Id) -> Id {
    let zero = g.constant(0.0);
    let Some((&a0, rest)) = a.split_first() else {
        return zero;
    };
    let (mut b1, mut b2) = (zero, zero); // b_{j+1}, b_{j+2}
    for &aj in rest.iter().rev() {
        let k = g.constant(aj);
        let head = g.sub(k, b2); // a_j − b_{j+2}
        let prod = g.mul(two_cos_m, b1); // 2 cos mβ · b_{j+1}
        let bj = g.add(head, prod);
        (b1, b2) = (bj, b1);
    }
    let k0 = g.constant(a0);
    let head = g.sub(k0, b2);
    let first = g.mul(phi0, head);
    let second = g.mul(phi_m, b1);
    g.add(first, second)
}

/// Σ_{k=0}^{N} a_k cos kβ + b_k sin kβ with the degrees split by residue r = k mod m
/// (m = the stride of `trig`): Σ_r Σ_j a_{jm+r} cos((jm + r)β) + b_{jm+r} sin((jm + r)β),
/// each inner sum by [`clenshaw`] in 2 cos mβ (2m chains of about N/m steps, summed as a
/// balanced tree). No cos kβ beyond k = 2m − 1 is formed.
pub fn fourier_sum(g: &mut Graph, trig: &AdvanceAngle, a: &[f64], b: &[f64]) -> Id {
    let m = trig.stride();
    let mut parts = Vec::with_capacity(2 * m);
    for r in 0..m {
        let ar: Vec<f64> = a.iter().skip(r).step_by(m).copied().collect();
        let br: Vec<f64> = b.iter().skip(r).step_by(m).copied().collect();
        parts.push(clenshaw(
            g,
            trig.two_cos_m,
            &ar,
            trig.cos[r],
            trig.cos[m + r],
        ));
        parts.push(clenshaw(
            g,
            trig.two_cos_m,
            &br,
            trig.sin[r],
            trig.sin[m + r],
        ));
    }
    g.sum(&parts)
}

/// C(β) = Σ_k a_k cos kβ + b_k sin kβ ([`fourier_sum`]), with its chain rule dC = C'(β) dβ
/// declared, C'(β) = Σ_k k b_k cos kβ − k a_k sin kβ (the same sum with coefficients
/// (k b_k, −k a_k)).
pub fn fourier_series(g: &mut Graph, trig: &AdvanceAngle, a: &[f64], b: &[f64], beta: Id) -> Id {
    let series = fourier_sum(g, trig, a, b);
    let kb: Vec<f64> = b.iter().enumerate().map(|(k, &v)| k as f64 * v).collect();
    let ka: Vec<f64> = a
        .iter()
        .enumerate()
        .map(|(k, &v)| -(k as f64) * v)
        .collect();
    let derivative = fourier_sum(g, trig, &kb, &ka);
    g.set_chain_rule(series, &[(beta, derivative)]);
    series
}

/// The four-quadrant propeller's equations (Eqs. 9–11).
pub const EQUATIONS: Equations = Equations {
    thrust: "Thrust T = C_T*(β) π/8 ρ (V_a² + (0.7πnD)²) D², N (Eq. 10), \
             β = atan2(V_a, 0.7πnD) (Eq. 9)",
    torque: "Torque Q = C_Q*(β) π/8 ρ (V_a² + (0.7πnD)²) D³, N·m (Eq. 11)",
    derivatives: "at n = V_a = 0 the atan2 derivative is taken as 0",
};

impl ThrustBuild for FourQuadrant {
    fn thrust_torque(&self, g: &mut Graph, rho: f64, n: Id, va: Id) -> (Id, Id) {
        thrust_torque(g, rho, self, n, va)
    }
    fn describe(&self, thruster: &str) -> String {
        format!(
            "thruster `{thruster}` (D = {} m, {} harmonics of `{}`)",
            self.diameter,
            self.propeller.at.len(),
            self.propeller.name
        )
    }
    fn equations(&self) -> Equations {
        EQUATIONS
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Node;
    use std::collections::HashMap;

    /// Double-double arithmetic (hi + lo, ≈ 106 bits) for an independent reference: the
    /// harmonics by angle addition and the sums at ≈ 1e-30, far below f64 rounding.
    #[derive(Clone, Copy, Debug)]
    struct Dd(f64, f64);

    impl Dd {
        fn from(x: f64) -> Dd {
            Dd(x, 0.0)
        }
        fn two_sum(a: f64, b: f64) -> Dd {
            let s = a + b;
            let bb = s - a;
            Dd(s, (a - (s - bb)) + (b - bb))
        }
        fn add(self, o: Dd) -> Dd {
            let s = Dd::two_sum(self.0, o.0);
            let t = Dd::two_sum(self.1, o.1);
            let u = Dd::two_sum(s.0, s.1 + t.0);
            Dd::two_sum(u.0, u.1 + t.1)
        }
        fn neg(self) -> Dd {
            Dd(-self.0, -self.1)
        }
        fn mul(self, o: Dd) -> Dd {
            let p = self.0 * o.0;
            let e = self.0.mul_add(o.0, -p);
            Dd::two_sum(p, e + (self.0 * o.1 + self.1 * o.0))
        }
        fn div(self, o: Dd) -> Dd {
            let q1 = self.0 / o.0;
            let r = self.add(o.mul(Dd::from(q1)).neg());
            let q2 = r.0 / o.0;
            let r = r.add(o.mul(Dd::from(q2)).neg());
            let q3 = r.0 / o.0;
            Dd::two_sum(q1, q2).add(Dd::from(q3))
        }
        fn sqrt(self) -> Dd {
            let s = self.0.sqrt();
            let e = self.add(Dd::from(s).mul(Dd::from(s)).neg());
            Dd::two_sum(s, e.0 / (2.0 * s))
        }
        fn f(self) -> f64 {
            self.0 + self.1
        }
    }

    /// (C(β), C'(β)) of C = Σ a_k cos kβ + b_k sin kβ at β = atan2(y, x), in double-double,
    /// with cos kβ, sin kβ by the serial angle addition (no Chebyshev, no Clenshaw).
    fn reference(a: &[f64], b: &[f64], y: f64, x: f64) -> (f64, f64) {
        let r2 = Dd::from(x)
            .mul(Dd::from(x))
            .add(Dd::from(y).mul(Dd::from(y)));
        let (c1, s1) = if r2.0 > 0.0 {
            let r = r2.sqrt();
            (Dd::from(x).div(r), Dd::from(y).div(r))
        } else {
            (Dd::from(1.0), Dd::from(0.0))
        };
        let (mut c, mut s) = (Dd::from(1.0), Dd::from(0.0));
        let (mut f, mut df) = (Dd::from(0.0), Dd::from(0.0));
        for k in 0..a.len() {
            if k > 0 {
                (c, s) = (c.mul(c1).add(s.mul(s1).neg()), s.mul(c1).add(c.mul(s1)));
            }
            let kf = Dd::from(k as f64);
            f = f.add(Dd::from(a[k]).mul(c)).add(Dd::from(b[k]).mul(s));
            df = df
                .add(kf.mul(Dd::from(b[k])).mul(c))
                .add(kf.mul(Dd::from(a[k])).mul(s).neg());
        }
        (f.f(), df.f())
    }

    fn wageningen() -> model_spec::Propeller {
        let spec =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/testbed_auv.toml");
        let m = model_spec::load(&spec).expect("testbed spec loads");
        match &m.thrusters[0].model {
            model_spec::ThrustModel::FourQuadrant(t) => t.propeller.clone(),
            other => panic!("testbed thruster is four-quadrant, not {other:?}"),
        }
    }

    /// (x, y) = the propeller's (0.7 π n D, V_a) at angles all round the circle (several
    /// radii), on the axes (β = 0, ±π/2, π and −π by a −0 inflow), just off them, and at the
    /// origin n = V_a = 0.
    fn sample_points() -> Vec<(f64, f64)> {
        let mut pts = vec![
            (1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (-1.0, 0.0),
            (-1.0, -0.0),
            (0.0, 0.0),
            (2.5, 1e-300),
            (-2.5, 1e-12),
            (1e-12, -3.0),
            (1e-150, 1e-150),
        ];
        for i in 0..4000 {
            let beta = -PI + 2.0 * PI * (i as f64 + 0.37) / 4000.0;
            let radius = [0.3, 1.0, 7.1, 1e-3][i % 4];
            pts.push((radius * beta.cos(), radius * beta.sin()));
        }
        pts
    }

    /// C_T*, C_Q* by Clenshaw (through the graph's f64 evaluator, which the tape, the JIT and
    /// the emitted code reproduce bit for bit) agree with the double-double evaluation of the
    /// Fourier series to ≤ 1e-14 relative to the largest |C*| (C* itself crosses zero), in
    /// all four quadrants, on the axes and at the origin; so do their β-derivatives (through
    /// the declared chain rule: ∂C/∂y = C'(β) x/r², ∂C/∂x = −C'(β) y/r²). For the stride
    /// in use and the others (1 … 4).
    #[test]
    fn clenshaw_matches_double_double() {
        let p = wageningen();
        for stride in 1..=4 {
            clenshaw_matches_double_double_at(&p, stride);
        }
    }

    fn clenshaw_matches_double_double_at(p: &model_spec::Propeller, stride: usize) {
        let mut g = Graph::new();
        let (y, x) = (g.symbol("y"), g.symbol("x"));
        let beta = g.atan2(y, x);
        let trig = AdvanceAngle::with_stride(&mut g, y, x, stride);
        for (a, b, name) in [(&p.at, &p.bt, "C_T"), (&p.aq, &p.bq, "C_Q")] {
            let f = fourier_series(&mut g, &trig, a, b, beta);
            let (dfy, dfx) = (g.diff(f, y), g.diff(f, x));
            let pts = sample_points();
            let refs: Vec<(f64, f64)> = pts
                .iter()
                .map(|&(xv, yv)| reference(a, b, yv, xv))
                .collect();
            let scale = refs.iter().map(|r| r.0.abs()).fold(0.0, f64::max);
            let dscale = refs.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
            let (mut worst, mut dworst) = (0.0f64, 0.0f64);
            for (&(xv, yv), &(fr, dfr)) in pts.iter().zip(&refs) {
                let v = g.eval(&[f, dfy, dfx], &|id| if id == x { xv } else { yv });
                let r2 = xv * xv + yv * yv;
                let (dy_ref, dx_ref) = if r2 > 0.0 {
                    (dfr * xv / r2, -dfr * yv / r2)
                } else {
                    (0.0, 0.0)
                };
                assert!(
                    v.iter().all(|t| t.is_finite()),
                    "{name} at ({xv}, {yv}): {v:?}"
                );
                let e = (v[0] - fr).abs() / scale;
                worst = worst.max(e);
                // the derivative relative to C' at this point times ∂β, at its scale
                let dnorm = dscale * (xv.abs() + yv.abs()) / r2.max(f64::MIN_POSITIVE);
                if r2 > 1e-200 {
                    let de = (v[1] - dy_ref).abs().max((v[2] - dx_ref).abs()) / dnorm;
                    dworst = dworst.max(de);
                } else if r2 == 0.0 {
                    assert_eq!(
                        (v[1], v[2]),
                        (0.0, 0.0),
                        "{name}: d atan2 at the origin is 0"
                    );
                }
            }
            eprintln!("stride {stride} {name}: worst {worst:e} of max |C| = {scale}, derivative {dworst:e}");
            assert!(
                worst <= 1e-14,
                "{name}: worst error {worst:e} of max |C| = {scale}"
            );
            assert!(
                dworst <= 1e-14,
                "{name}': worst error {dworst:e} of max |C'| = {dscale}"
            );
        }
    }

    /// At n = V_a = 0 the convention β = atan2(0, 0) = 0 gives C*(0) = Σ A_k exactly as
    /// double-double does (c = 1, s = 0 from the select, not NaN), and at β = π (n < 0,
    /// V_a = 0) C*(π) = Σ (−1)^k A_k.
    #[test]
    fn origin_and_axes_are_the_closed_forms() {
        let p = wageningen();
        let mut g = Graph::new();
        let (y, x) = (g.symbol("y"), g.symbol("x"));
        let beta = g.atan2(y, x);
        let trig = AdvanceAngle::new(&mut g, y, x);
        let f = fourier_series(&mut g, &trig, &p.at, &p.bt, beta);
        let at0 = g.eval(&[f], &|_| 0.0)[0];
        let sum_a: f64 =
            p.at.iter()
                .map(|&v| Dd::from(v))
                .fold(Dd::from(0.0), Dd::add)
                .f();
        assert!((at0 - sum_a).abs() <= 1e-15, "{at0} vs {sum_a}");
        let at_pi = g.eval(&[f], &|id| if id == x { -2.0 } else { 0.0 })[0];
        let alt: f64 =
            p.at.iter()
                .enumerate()
                .map(|(k, &v)| Dd::from(if k % 2 == 0 { v } else { -v }))
                .fold(Dd::from(0.0), Dd::add)
                .f();
        assert!((at_pi - alt).abs() <= 1e-15, "{at_pi} vs {alt}");
        // β = π/2 (x = 0, y > 0): C = Σ A_k cos kπ/2 + B_k sin kπ/2 = A_0 − A_2 + … + B_1 − B_3 + …
        let at_half = g.eval(&[f], &|id| if id == x { 0.0 } else { 1.5 })[0];
        let mut q = Dd::from(0.0);
        for k in 0..p.at.len() {
            let (ck, sk) = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][k % 4];
            q = q.add(Dd::from(p.at[k] * ck)).add(Dd::from(p.bt[k] * sk));
        }
        assert!((at_half - q.f()).abs() <= 1e-15, "{at_half} vs {}", q.f());
    }

    /// The value of one series is about 3 arithmetic operations per degree (one multiplication
    /// by 2 cos mβ and two additions, plus the closing of the 2m chains) and its dependency
    /// chain one multiply-add per m degrees; the derivative
    /// of T(n, V_a) with respect to n and V_a adds the two derivative sums once (shared), not
    /// a differentiated recurrence per variable.
    #[test]
    fn the_series_is_small_and_so_is_its_derivative() {
        for stride in 1..=4 {
            series_size_at(stride);
        }
    }

    fn series_size_at(stride: usize) {
        let p = wageningen();
        let mut g = Graph::new();
        let (y, x) = (g.symbol("y"), g.symbol("x"));
        let beta = g.atan2(y, x);
        let trig = AdvanceAngle::with_stride(&mut g, y, x, stride);
        let f = fourier_series(&mut g, &trig, &p.at, &p.bt, beta);
        let n = p.at.len() - 1; // degree
                                // arithmetic (add mul div; a negation is absorbed into a subtraction when emitted)
        let ops = |g: &Graph, outs: &[Id]| {
            let c = crate::expr::dag_counts(g, outs);
            c.add + c.mul + c.div
        };
        let mut trig_nodes = trig.cos.clone();
        trig_nodes.extend(&trig.sin);
        trig_nodes.push(trig.two_cos_m);
        let value_ops = ops(&g, &[f]) - ops(&g, &trig_nodes);
        assert!(
            value_ops <= 6 * n + 10 * stride,
            "{value_ops} operations for degree {n}"
        );
        let (dy, dx) = (g.diff(f, y), g.diff(f, x));
        let all = ops(&g, &[f, dy, dx]);
        assert!(
            all <= 2 * value_ops + 40,
            "{all} operations with both derivatives"
        );
        // dependency chain of the value: about 2 (multiply, add) per m degrees
        let mut memo: HashMap<Id, usize> = HashMap::new();
        fn depth_of(g: &Graph, id: Id, memo: &mut HashMap<Id, usize>) -> usize {
            if let Some(&d) = memo.get(&id) {
                return d;
            }
            let d = match g.node(id) {
                Node::Neg(a) => depth_of(g, *a, memo), // absorbed into a subtraction
                node => node
                    .operands()
                    .into_iter()
                    .map(|a| depth_of(g, a, memo) + 1)
                    .max()
                    .unwrap_or(0),
            };
            memo.insert(id, d);
            d
        }
        // from c = cos β (the select of x/r) on: includes forming 2 cos mβ and cos rβ, sin rβ
        let base = depth_of(&g, trig.cos[1], &mut memo);
        let chain = depth_of(&g, f, &mut memo) - base;
        eprintln!(
            "stride {stride}: {value_ops} operations (value; {} with c, s, 2c, cos rβ, sin rβ), {all} with ∂/∂y, ∂/∂x; chain {chain}",
            ops(&g, &[f])
        );
        let m = trig.stride();
        assert!(
            chain <= 2 * n.div_ceil(m) + 2 * m + 4,
            "chain {chain} for degree {n}, stride {m}"
        );
    }
}
