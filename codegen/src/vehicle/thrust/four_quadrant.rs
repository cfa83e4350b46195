//! The four-quadrant propeller (Eqs. 9–12).
//!
//! - Advance angle (Eq. 9): β = atan2(V_a, 0.7 π n D), n in rev/s, four quadrants.
//! - Coefficients (Eq. 12): C*(β) = Σ_k A_k cos kβ + B_k sin kβ, with cos kβ and sin kβ by
//!   angle addition from cos β, sin β (no further sin or cos), in a short dependency chain:
//!   kβ = aβ + bβ with a = ⌈k/2⌉, b = ⌊k/2⌋ ([`harmonics`]), so cos 20β is 5 rotations deep
//!   instead of 19; the series is summed as a balanced tree ([`Graph::sum`]).
//! - Derivative: dC*/dβ = Σ_k k (B_k cos kβ − A_k sin kβ), built once from the same
//!   harmonics and declared as C*'s chain rule ([`Graph::set_chain_rule`]), so every
//!   derivative of T and Q (∂/∂n, ∂/∂V_a, and through V_a every state) is dC*/dβ · ∂β/∂x.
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
    let h = harmonics(g, c1, s1, p.at.len());
    let ct = fourier_series(g, &h, &p.at, &p.bt, beta);
    let cq = fourier_series(g, &h, &p.aq, &p.bq, beta);
    let va2 = g.powi(va, 2);
    let vr2 = g.powi(vr, 2);
    let v2 = g.add(va2, vr2);
    let kt = g.constant(PI / 8.0 * rho * d * d);
    let kq = g.constant(PI / 8.0 * rho * d * d * d);
    let ct_v2 = g.mul(ct, v2);
    let cq_v2 = g.mul(cq, v2);
    (g.mul(kt, ct_v2), g.mul(kq, cq_v2))
}

/// `[(cos kβ, sin kβ)]` for k = 0 … len − 1 from `c1` = cos β, `s1` = sin β, by angle
/// addition with a = ⌈k/2⌉, b = ⌊k/2⌋:
///
/// cos kβ = cos aβ cos bβ − sin aβ sin bβ,  sin kβ = sin aβ cos bβ + cos aβ sin bβ
///
/// (a = b is the doubling cos 2aβ = cos² aβ − sin² aβ, sin 2aβ = 2 sin aβ cos aβ). Each
/// harmonic costs what a step of the serial recurrence c_{k+1} = c_k c₁ − s_k s₁ costs (4
/// multiplications, 2 additions), but harmonic k depends on ⌈log₂ k⌉ rotations instead of
/// k − 1. The rounding error of cos kβ grows like k ε in both (each rotation adds the errors
/// of its two factors); `harmonics_match_libm` checks it against `f64::cos(k β)`.
pub fn harmonics(g: &mut Graph, c1: Id, s1: Id, len: usize) -> Vec<(Id, Id)> {
    let mut h: Vec<(Id, Id)> = Vec::with_capacity(len);
    for k in 0..len {
        let cs = match k {
            0 => (g.constant(1.0), g.constant(0.0)),
            1 => (c1, s1),
            _ => {
                let (ca, sa) = h[k.div_ceil(2)];
                let (cb, sb) = h[k / 2];
                let cc = g.mul(ca, cb);
                let ss = g.mul(sa, sb);
                let sc = g.mul(sa, cb);
                let cs = g.mul(ca, sb);
                (g.sub(cc, ss), g.add(sc, cs))
            }
        };
        h.push(cs);
    }
    h
}

/// C(β) = Σ_k a_k cos kβ + b_k sin kβ over the harmonics `h` ([`harmonics`] of `beta`),
/// summed as a balanced tree, with its chain rule dC = C'(β) dβ declared, C'(β) = Σ_k k (b_k
/// cos kβ − a_k sin kβ).
fn fourier_series(g: &mut Graph, h: &[(Id, Id)], a: &[f64], b: &[f64], beta: Id) -> Id {
    let mut terms = Vec::with_capacity(2 * h.len());
    let mut dterms = Vec::with_capacity(2 * h.len());
    for (kk, &(c, s)) in h.iter().enumerate() {
        let (ak, bk) = (g.constant(a[kk]), g.constant(b[kk]));
        terms.push(g.mul(ak, c));
        terms.push(g.mul(bk, s));
        let kf = kk as f64;
        let (dak, dbk) = (g.constant(-kf * a[kk]), g.constant(kf * b[kk]));
        dterms.push(g.mul(dak, s));
        dterms.push(g.mul(dbk, c));
    }
    let series = g.sum(&terms);
    let derivative = g.sum(&dterms);
    g.set_chain_rule(series, &[(beta, derivative)]);
    series
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// The harmonics evaluated in f64 (through the graph's evaluator) agree with
    /// `f64::cos(k β)`, `f64::sin(k β)` to a few k ε at every angle, no worse than the serial
    /// recurrence they replace.
    #[test]
    fn harmonics_match_libm() {
        let mut g = Graph::new();
        let (c1, s1) = (g.symbol("c"), g.symbol("s"));
        let h = harmonics(&mut g, c1, s1, 21);
        let outputs: Vec<Id> = h.iter().flat_map(|&(c, s)| [c, s]).collect();
        let mut worst = 0.0f64;
        let mut worst_serial = 0.0f64;
        for i in 0..2000 {
            let beta = -PI + 2.0 * PI * (i as f64 + 0.37) / 2000.0;
            let (cb, sb) = (beta.cos(), beta.sin());
            let vals = g.eval(&outputs, &|id| if id == c1 { cb } else { sb });
            let (mut c, mut s) = (1.0f64, 0.0f64);
            for k in 0..h.len() {
                if k > 0 {
                    (c, s) = (c * cb - s * sb, s * cb + c * sb);
                }
                let kb = k as f64 * beta;
                let ek = (vals[2 * k] - kb.cos())
                    .abs()
                    .max((vals[2 * k + 1] - kb.sin()).abs());
                let ek_serial = (c - kb.cos()).abs().max((s - kb.sin()).abs());
                worst = worst.max(ek);
                worst_serial = worst_serial.max(ek_serial);
            }
        }
        assert!(worst < 1e-14, "balanced harmonics: {worst:e}");
        assert!(
            worst <= 1.5 * worst_serial,
            "balanced {worst:e} vs serial {worst_serial:e}"
        );
    }

    /// Harmonic k is at most ⌈log₂ k⌉ rotations deep (the longest dependency chain).
    #[test]
    fn harmonics_have_a_logarithmic_chain() {
        let mut g = Graph::new();
        let (c1, s1) = (g.symbol("c"), g.symbol("s"));
        let h = harmonics(&mut g, c1, s1, 21);
        // depth in multiplication-then-addition steps of each node
        let mut depth: HashMap<Id, usize> = HashMap::from([(c1, 0), (s1, 0)]);
        fn depth_of(g: &Graph, id: Id, memo: &mut HashMap<Id, usize>) -> usize {
            if let Some(&d) = memo.get(&id) {
                return d;
            }
            let d = g
                .node(id)
                .operands()
                .into_iter()
                .map(|a| depth_of(g, a, memo) + 1)
                .max()
                .unwrap_or(0);
            memo.insert(id, d);
            d
        }
        for (k, &(c, s)) in h.iter().enumerate().skip(2) {
            let levels = (k as f64).log2().ceil() as usize;
            // one rotation is a product then a sum (a negation may sit between)
            let bound = 3 * levels;
            assert!(depth_of(&g, c, &mut depth) <= bound, "cos {k}β");
            assert!(depth_of(&g, s, &mut depth) <= bound, "sin {k}β");
        }
        assert!(depth_of(&g, h[20].0, &mut depth) <= 15);
    }
}
