//! The quadratic thruster: T = k n|n| − k_inflow |n| V_a with k = k_forward for n > 0 and
//! k_reverse for n ≤ 0 (N, n in rev/s, V_a in m/s), Q = kq n|n| − kq_inflow |n| V_a (N·m)
//! likewise (Fossen's and Blanke's affine-in-V_a form).
//!
//! The branch is `select(n, k_forward, k_reverse)`; n|n| has the continuous derivative 2|n|,
//! so T is C¹ in n (at n = 0 both branches give 0 with slope 0).

use crate::expr::{Graph, Id};
use model_spec::Quadratic;
use super::{Equations, ThrustBuild};

/// (T, Q) at speed `n` (rev/s) and inflow `va` (m/s).
pub fn thrust_torque(g: &mut Graph, m: &Quadratic, n: Id, va: Id) -> (Id, Id) {
    let abs_n = g.abs(n);
    let n_abs_n = g.mul(n, abs_n);
    let abs_n_va = g.mul(abs_n, va);
    let mut branch = |fwd: f64, rev: f64, inflow: f64| {
        let (kf, kr) = (g.constant(fwd), g.constant(rev));
        let k = g.select(n, kf, kr);
        let quad = g.mul(k, n_abs_n);
        let ki = g.constant(inflow);
        let lin = g.mul(ki, abs_n_va);
        g.sub(quad, lin)
    };
    let t = branch(m.k_forward, m.k_reverse, m.k_inflow);
    let q = branch(m.kq_forward, m.kq_reverse, m.kq_inflow);
    (t, q)
}

impl ThrustBuild for Quadratic {
    fn thrust_torque(&self, g: &mut Graph, _rho: f64, n: Id, va: Id) -> (Id, Id) {
        thrust_torque(g, self, n, va)
    }
    fn describe(&self, thruster: &str) -> String {
        format!(
            "thruster `{thruster}` (quadratic: k = {} / {} N/(rev/s)² forward / reverse)",
            self.k_forward, self.k_reverse
        )
    }
    fn equations(&self) -> Equations {
        Equations {
            thrust: "Thrust T = k n|n| − k_inflow |n| V_a, N (k = k_forward for n > 0, \
                     k_reverse otherwise)",
            torque: "Torque Q = kq n|n| − kq_inflow |n| V_a, N·m (kq = kq_forward for n > 0, \
                     kq_reverse otherwise)",
            derivatives: "d(n|n|)/dn = 2|n|, so T is C¹ in n",
        }
    }
}
