//! Thrusters: axial inflow, the four-quadrant propeller model and the generalized thrust
//! force.
//!
//! - Inflow (Eq. 13 corrected, docs/guide/model.md): V_a = e·(v + ω × r), m/s, for a thruster at r pushing
//!   along the unit vector e (body frame).
//! - Advance angle (Eq. 9): β = atan2(V_a, 0.7 π n D), n in rev/s, four quadrants.
//! - Coefficients (Eq. 12): C*(β) = Σ_k A_k cos kβ + B_k sin kβ, with cos kβ and sin kβ from
//!   the angle-addition recurrence c_{k+1} = c_k c₁ − s_k s₁, s_{k+1} = s_k c₁ + c_k s₁ (one
//!   sin and one cos in all).
//! - Thrust and torque (Eqs. 10–11): T = C_T*(β) π/8 ρ (V_a² + (0.7 π n D)²) D², N;
//!   Q = C_Q*(β) π/8 ρ (V_a² + (0.7 π n D)²) D³, N·m.
//! - Generalized force: τ = Σ_k [e_k T_k; r_k × e_k T_k].

use crate::expr::{Graph, Id};
use model_spec::{Model, Thruster};
use std::f64::consts::PI;

/// V_a = e·(v + ω × r) for body velocity ν = [v; ω] (6 nodes).
pub fn inflow(g: &mut Graph, t: &Thruster, nu: &[Id; 6]) -> Id {
    let r = t.position;
    let e = t.direction;
    // ω × r with constant r.
    let w = [nu[3], nu[4], nu[5]];
    let mut terms = Vec::new();
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        // (ω × r)_i = ω_j r_k − ω_k r_j
        let cj = g.constant(r[k]);
        let ck = g.constant(-r[j]);
        let a = g.mul(w[j], cj);
        let b = g.mul(w[k], ck);
        let vi = g.add(nu[i], a);
        let vi = g.add(vi, b);
        let ei = g.constant(e[i]);
        terms.push(g.mul(ei, vi));
    }
    g.sum(&terms)
}

/// Thrust and torque of thruster `t` at propeller speed `n` (rev/s) and inflow `va` (m/s):
/// returns (T, Q).
pub fn thrust_torque(g: &mut Graph, model: &Model, t: &Thruster, n: Id, va: Id) -> (Id, Id) {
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
    let rho = model.environment.water_density;
    let kt = g.constant(PI / 8.0 * rho * d * d);
    let kq = g.constant(PI / 8.0 * rho * d * d * d);
    let ct_v2 = g.mul(ct, v2);
    let cq_v2 = g.mul(cq, v2);
    (g.mul(kt, ct_v2), g.mul(kq, cq_v2))
}
