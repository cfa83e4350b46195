//! Thrusters: the axial inflow, the thrust-model extension point and the generalized thrust
//! force.
//!
//! - Inflow (Eq. 13 corrected, docs/guide/model.md): V_a = e·(v + ω × r), m/s, for a thruster
//!   at r pushing along the unit vector e (body frame).
//! - Thrust T(n, V_a), N, and torque Q(n, V_a), N·m, at propeller speed n (rev/s): one file
//!   per [`ThrustModel`] — [`four_quadrant`] (Eqs. 9–12), [`quadratic`] (k n|n|),
//!   [`open_water`] (K_T(J), K_Q(J)), [`table`] (PCHIP of a bollard table). Each builds its
//!   expressions in the graph, so ∂T/∂n, ∂T/∂V_a, the Jacobians of ẋ and the emitted code
//!   follow for every model without model-specific code anywhere else.
//! - Generalized force: τ = Σ_k [e_k T_k; r_k × e_k T_k] (`vehicle::assemble`).
//!
//! A new model = one variant of `model_spec::ThrustModel` (with its validation) and one file
//! here, dispatched in [`thrust_torque`].

pub mod four_quadrant;
pub mod open_water;
pub mod quadratic;
pub mod table;

use crate::expr::{Graph, Id};
use model_spec::{Model, ThrustModel, Thruster};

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
/// returns (T, Q) from the thruster's model.
pub fn thrust_torque(g: &mut Graph, model: &Model, t: &Thruster, n: Id, va: Id) -> (Id, Id) {
    let rho = model.environment.water_density;
    match &t.model {
        ThrustModel::FourQuadrant(m) => four_quadrant::thrust_torque(g, rho, m, n, va),
        ThrustModel::Quadratic(m) => quadratic::thrust_torque(g, m, n, va),
        ThrustModel::OpenWater(m) => open_water::thrust_torque(g, rho, m, n, va),
        ThrustModel::Table(m) => table::thrust_torque(g, m, n),
    }
}

/// A one-line description of the model, for the doc comments of the generated per-thruster
/// functions.
pub fn describe(t: &Thruster) -> String {
    match &t.model {
        ThrustModel::FourQuadrant(m) => format!(
            "thruster `{}` (D = {} m, {} harmonics of `{}`)",
            t.name,
            m.diameter,
            m.propeller.at.len(),
            m.propeller.name
        ),
        ThrustModel::Quadratic(m) => format!(
            "thruster `{}` (quadratic: k = {} / {} N/(rev/s)² forward / reverse)",
            t.name, m.k_forward, m.k_reverse
        ),
        ThrustModel::OpenWater(m) => format!(
            "thruster `{}` (open water: D = {} m, K_T and K_Q of degree {} and {}, J in [{}, {}])",
            t.name,
            m.diameter,
            m.kt.len() - 1,
            m.kq.len() - 1,
            m.valid_j[0],
            m.valid_j[1]
        ),
        ThrustModel::Table(m) => format!(
            "thruster `{}` (bollard table of {} speeds, PCHIP)",
            t.name,
            m.thrust.x.len()
        ),
    }
}
