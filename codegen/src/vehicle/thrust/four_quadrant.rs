//! The four-quadrant propeller (Eqs. 9–12).
//!
//! - Advance angle (Eq. 9): β = atan2(V_a, 0.7 π n D), n in rev/s, four quadrants.
//! - Coefficients (Eq. 12): C*(β) = Σ_k A_k cos kβ + B_k sin kβ, with cos kβ and sin kβ from
//!   the angle-addition recurrence c_{k+1} = c_k c₁ − s_k s₁, s_{k+1} = s_k c₁ + c_k s₁ (one
//!   sin and one cos in all).
//! - Thrust and torque (Eqs. 10–11): T = C_T*(β) π/8 ρ (V_a² + (0.7 π n D)²) D², N;
//!   Q = C_Q*(β) π/8 ρ (V_a² + (0.7 π n D)²) D³, N·m.

use crate::expr::{Graph, Id};
use model_spec::FourQuadrant;
use std::f64::consts::PI;

/// (T, Q) of propeller `t` in water of density `rho` (kg/m³) at speed `n` (rev/s) and
/// inflow `va` (m/s).
pub fn thrust_torque(g: &mut Graph, rho: f64, t: &FourQuadrant, n: Id, va: Id) -> (Id, Id) {
    let d = t.diameter;
    let k = g.constant(0.7 * PI * d);
    let vr = g.mul(k, n); // 0.7 π n D
    let beta = g.atan2(va, vr);
    let c1 = g.cos(beta);
    let s1 = g.sin(beta);
    let p = &t.propeller;
    let one = g.constant(1.0);
    let zero = g.constant(0.0);
    let (mut c, mut s) = (one, zero);
    let mut ct_terms = Vec::new();
    let mut cq_terms = Vec::new();
    for kk in 0..p.at.len() {
        if kk > 0 {
            let cc = g.mul(c, c1);
            let ss = g.mul(s, s1);
            let sc = g.mul(s, c1);
            let cs = g.mul(c, s1);
            c = g.sub(cc, ss);
            s = g.add(sc, cs);
        }
        for (terms, a, b) in [
            (&mut ct_terms, p.at[kk], p.bt[kk]),
            (&mut cq_terms, p.aq[kk], p.bq[kk]),
        ] {
            let a = g.constant(a);
            let b = g.constant(b);
            let ta = g.mul(a, c);
            let tb = g.mul(b, s);
            terms.push(ta);
            terms.push(tb);
        }
    }
    let ct = g.sum(&ct_terms);
    let cq = g.sum(&cq_terms);
    let va2 = g.powi(va, 2);
    let vr2 = g.powi(vr, 2);
    let v2 = g.add(va2, vr2);
    let kt = g.constant(PI / 8.0 * rho * d * d);
    let kq = g.constant(PI / 8.0 * rho * d * d * d);
    let ct_v2 = g.mul(ct, v2);
    let cq_v2 = g.mul(cq, v2);
    (g.mul(kt, ct_v2), g.mul(kq, cq_v2))
}
