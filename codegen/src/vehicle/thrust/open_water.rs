//! The open-water thruster: K_T(J), K_Q(J) polynomials in the advance ratio J = V_a/(nD),
//! T = ρ D⁴ K_T(J) n|n| (N), Q = ρ D⁵ K_Q(J) n|n| (N·m), n in rev/s, V_a in m/s, D in m.
//!
//! Three branches, chosen without dividing by n (`model_spec::OpenWater` states the model):
//!
//! - J within valid_j = [j_lo, j_hi]: the polynomial, by Horner in J.
//! - J > j_hi, i.e. V_a sign(n) − j_hi |n| D > 0 (the same inequality multiplied by
//!   |n| D > 0), and J < j_lo likewise: K extended linearly from the end j_b,
//!   T = ρ D⁴ [(K(j_b) − K′(j_b) j_b) n|n| + K′(j_b) |n| V_a / D] — no J, finite at n = 0.
//! - n = 0 (`select(n², …, 0)`): T = Q = 0, the limit of the extended form.
//!
//! Every branch is built in the graph, so the derivatives follow; K and K′ are continuous
//! at the ends, so T is C¹ in (n, V_a) away from n = 0.

use crate::expr::{Graph, Id};
use model_spec::OpenWater;
use super::{Equations, ThrustBuild};

/// (T, Q) in water of density `rho` (kg/m³) at speed `n` (rev/s) and inflow `va` (m/s).
pub fn thrust_torque(g: &mut Graph, rho: f64, m: &OpenWater, n: Id, va: Id) -> (Id, Id) {
    let d = m.diameter;
    let [lo, hi] = m.valid_j;
    let abs_n = g.abs(n);
    let sign_n = g.sign(n);
    let n_abs_n = g.mul(n, abs_n);
    let dc = g.constant(d);
    let nd = g.mul(n, dc);
    let j = g.div(va, nd);
    // V_a sign(n) and |n| D, for the branch conditions.
    let va_s = g.mul(va, sign_n);
    let abs_nd = g.mul(abs_n, dc);
    let c_hi = {
        let k = g.constant(hi);
        let b = g.mul(k, abs_nd);
        g.sub(va_s, b)
    };
    let c_lo = {
        let k = g.constant(lo);
        let b = g.mul(k, abs_nd);
        g.sub(b, va_s)
    };
    // |n| V_a / D
    let inv_d = g.constant(1.0 / d);
    let abs_n_va = g.mul(abs_n, va);
    let abs_n_va_d = g.mul(abs_n_va, inv_d);
    let n2 = g.powi(n, 2);
    let zero = g.constant(0.0);
    let mut curve = |coeffs: &[f64], scale: f64| {
        // In range: K(J) by Horner.
        let mut k = g.constant(coeffs[coeffs.len() - 1]);
        for &c in coeffs.iter().rev().skip(1) {
            let kj = g.mul(k, j);
            let cc = g.constant(c);
            k = g.add(kj, cc);
        }
        let inside = g.mul(k, n_abs_n);
        let mut extended = |jb: f64| {
            let (p, dp) = model_spec::poly(coeffs, jb);
            let a = g.constant(p - dp * jb);
            let b = g.constant(dp);
            let t1 = g.mul(a, n_abs_n);
            let t2 = g.mul(b, abs_n_va_d);
            g.add(t1, t2)
        };
        let above = extended(hi);
        let below = extended(lo);
        let lower = g.select(c_lo, below, inside);
        let k_n = g.select(c_hi, above, lower);
        let nonzero = g.select(n2, k_n, zero);
        let s = g.constant(scale);
        g.mul(s, nonzero)
    };
    let t = curve(&m.kt, rho * d.powi(4));
    let q = curve(&m.kq, rho * d.powi(5));
    (t, q)
}

impl ThrustBuild for OpenWater {
    fn thrust_torque(&self, g: &mut Graph, rho: f64, n: Id, va: Id) -> (Id, Id) {
        thrust_torque(g, rho, self, n, va)
    }
    fn describe(&self, thruster: &str) -> String {
        format!(
            "thruster `{thruster}` (open water: D = {} m, K_T and K_Q of degree {} and {}, J in [{}, {}])",
            self.diameter,
            self.kt.len() - 1,
            self.kq.len() - 1,
            self.valid_j[0],
            self.valid_j[1]
        )
    }
    fn equations(&self) -> Equations {
        Equations {
            thrust: "Thrust T = ρ D⁴ K_T(J) n|n|, N, J = V_a/(nD) (K_T extended linearly beyond \
                     valid_j; T = 0 at n = 0)",
            torque: "Torque Q = ρ D⁵ K_Q(J) n|n|, N·m (K_Q extended linearly beyond valid_j; \
                     Q = 0 at n = 0)",
            derivatives: "exact on each branch of J; 0 at n = 0 (the branch T = Q = 0)",
        }
    }
}
