//! The table thruster: T(n) (N) and Q(n) (N·m) from a bollard table, n in rev/s, by the
//! monotone PCHIP of `model_spec::Pchip` (Fritsch–Carlson): on [n_i, n_{i+1}] with
//! s = n − n_i, p_i(s) = ((c3_i s + c2_i) s + d_i) s + y_i; below the first speed the first
//! value, from the last speed on the last value (held). T does not depend on V_a.
//!
//! The emitted code finds the segment by a fixed chain of selects, one per knot (no loop, no
//! heap): acc ← y₀; for each knot i in increasing order acc ← select(n_i − n, acc, p_i), i.e.
//! the interval of the last knot ≤ n. At a knot the segment starting there is taken, at
//! s = 0, so every tabulated point is reproduced exactly. The derivative of a select is the
//! select of the derivatives, so ∂T/∂n is the slope of the same segment (continuous: PCHIP
//! is C¹; 0 where held). A power table gives no torque: Q = 0 (the energy comes from P(n),
//! `verify::metrics`).

use crate::expr::{Graph, Id};
use model_spec::{Pchip, TableShaft, ThrustTable};

/// (T, Q) at speed `n` (rev/s).
pub fn thrust_torque(g: &mut Graph, m: &ThrustTable, n: Id) -> (Id, Id) {
    let t = pchip(g, &m.thrust, n);
    let q = match &m.shaft {
        TableShaft::Torque(p) => pchip(g, p, n),
        TableShaft::Power(_) => g.constant(0.0),
    };
    (t, q)
}

/// The PCHIP interpolant of `p` at `x`, held beyond the knots.
pub fn pchip(g: &mut Graph, p: &Pchip, x: Id) -> Id {
    let m = p.x.len();
    let mut acc = g.constant(p.y[0]);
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
