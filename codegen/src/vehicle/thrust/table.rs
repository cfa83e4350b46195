//! The table thruster: T(n) (N) and Q(n) (N·m) from a bollard table, n in rev/s, by the
//! monotone PCHIP of `model_spec::Pchip` (Fritsch–Carlson): on [n_i, n_{i+1}] with
//! s = n − n_i, p_i(s) = ((c3_i s + c2_i) s + d_i) s + y_i; below the first speed the first
//! value, from the last speed on the last value (held). T does not depend on V_a.
//!
//! The curve is one [`Piecewise`] node per table (`codegen::expr::piecewise`): the emitted
//! code, the tape and the JIT find the segment of the last knot ≤ n by bisection and evaluate
//! that segment's cubic alone (not a chain of every segment's cubic and a select per knot,
//! all computed at every call). At a knot the segment starting there is taken, at
//! s = 0, so every tabulated point is reproduced exactly; ∂T/∂n is the slope of the same
//! segment, by the same Horner pass (continuous: PCHIP is C¹; 0 where held). A power table
//! gives no torque: Q = 0 (the energy comes from P(n), `verify::metrics`).

use crate::expr::{Graph, Id, Piecewise};
use model_spec::{Pchip, TableShaft, ThrustTable};
use super::{Equations, ThrustBuild};

/// (T, Q) at speed `n` (rev/s).
pub fn thrust_torque(g: &mut Graph, m: &ThrustTable, n: Id) -> (Id, Id) {
    let t = pchip(g, &m.thrust, n);
    let q = match &m.shaft {
        TableShaft::Torque(p) => pchip(g, p, n),
        TableShaft::Power(_) => g.constant(0.0),
    };
    (t, q)
}

/// The PCHIP interpolant of `p` at `x`, held beyond the knots: segment i of `p` is
/// y_i + d_i s + c2_i s² + c3_i s³ ([`Pchip::segment`]), below x₀ the value y₀, from the last
/// knot on y_{m−1}. One [`Piecewise`] node; a table whose coefficients overflow `f64` (knots
/// closer than about 1e-150 rev/s) is built by [`pchip_by_selects`] instead, so that the
/// emitter names its non-finite constant.
pub fn pchip(g: &mut Graph, p: &Pchip, x: Id) -> Id {
    let m = p.x.len();
    let coeffs = (0..m.saturating_sub(1)).map(|i| p.segment(i)).collect();
    let (below, above) = match (p.y.first(), p.y.last()) {
        (Some(&lo), Some(&hi)) => (lo, hi),
        _ => (f64::NAN, f64::NAN), // no knots: rejected by `Piecewise::new`
    };
    match Piecewise::new(p.x.clone(), coeffs, below, above) {
        Ok(curve) => {
            let table = g.piecewise_table(curve);
            g.piecewise(x, table, 0)
        }
        Err(_) => pchip_by_selects(g, p, x),
    }
}

/// The same interpolant as a chain of selects over every segment: acc ← y₀, then for each
/// knot i in increasing order acc ← select(x_i − x, acc, p_i(x − x_i)) (the held last value
/// for the last knot). Every segment's cubic is a node, so this costs all of them at every
/// call; [`pchip`] uses it only for a table whose coefficients are not finite.
pub fn pchip_by_selects(g: &mut Graph, p: &Pchip, x: Id) -> Id {
    let m = p.x.len();
    let Some(&y0) = p.y.first() else {
        return g.constant(f64::NAN);
    };
    let mut acc = g.constant(y0);
    for i in 0..m {
        let xi = g.constant(p.x[i]);
        let piece = if i + 1 < m {
            let [a, b, c, d] = p.segment(i);
            let s = g.sub(x, xi);
            let (a, b, c, d) = (g.constant(a), g.constant(b), g.constant(c), g.constant(d));
            let h = g.mul(d, s);
            let h = g.add(h, c);
            let h = g.mul(h, s);
            let h = g.add(h, b);
            let h = g.mul(h, s);
            g.add(h, a)
        } else {
            g.constant(p.y[m - 1])
        };
        let cond = g.sub(xi, x);
        acc = g.select(cond, acc, piece);
    }
    acc
}

impl ThrustBuild for ThrustTable {
    fn thrust_torque(&self, g: &mut Graph, _rho: f64, n: Id, _va: Id) -> (Id, Id) {
        thrust_torque(g, self, n)
    }
    fn describe(&self, thruster: &str) -> String {
        format!(
            "thruster `{thruster}` (bollard table of {} speeds, PCHIP)",
            self.thrust.x.len()
        )
    }
    fn equations(&self) -> Equations {
        Equations {
            thrust: "Thrust T(n), N: the monotone PCHIP of the bollard table, held beyond its \
                     ends (no V_a dependence)",
            torque: match self.shaft {
                TableShaft::Torque(_) => {
                    "Torque Q(n), N·m: the PCHIP of the table's torque row, held beyond its ends"
                }
                TableShaft::Power(_) => {
                    "Torque Q = 0, N·m (the table gives electrical power P(n), which the \
                     energy integrates)"
                }
            },
            derivatives: "∂T/∂n is the slope of the PCHIP segment n lies in (the right-hand \
                          one at a knot, 0 where held), ∂T/∂V_a = 0",
        }
    }
}
