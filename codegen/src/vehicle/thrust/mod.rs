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
//! here, dispatched in [`thrust_torque`], with its one-line description ([`describe`]) and its
//! equations for the generated doc comments ([`equations`]).

pub mod four_quadrant;
pub mod open_water;
pub mod quadratic;
pub mod table;

use crate::expr::{Graph, Id};
use model_spec::{Model, TableShaft, ThrustModel, Thruster};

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

/// The equations of a thrust model, for the doc comments of its generated functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Equations {
    /// T(n, V_a), with its unit.
    pub thrust: &'static str,
    /// Q(n, V_a), with its unit.
    pub torque: &'static str,
    /// The derivatives' convention where the model has one.
    pub derivatives: &'static str,
}

impl Equations {
    /// The four-quadrant propeller of the paper (Eqs. 9–11).
    pub const FOUR_QUADRANT: Equations = Equations {
        thrust: "Thrust T = C_T*(β) π/8 ρ (V_a² + (0.7πnD)²) D², N (Eq. 10), \
                 β = atan2(V_a, 0.7πnD) (Eq. 9)",
        torque: "Torque Q = C_Q*(β) π/8 ρ (V_a² + (0.7πnD)²) D³, N·m (Eq. 11)",
        derivatives: "at n = V_a = 0 the atan2 derivative is taken as 0",
    };
}

/// The equations of thruster `t`'s model (each model's file states them in full).
pub fn equations(t: &Thruster) -> Equations {
    match &t.model {
        ThrustModel::FourQuadrant(_) => Equations::FOUR_QUADRANT,
        ThrustModel::Quadratic(_) => Equations {
            thrust: "Thrust T = k n|n| − k_inflow |n| V_a, N (k = k_forward for n > 0, \
                     k_reverse otherwise)",
            torque: "Torque Q = kq n|n| − kq_inflow |n| V_a, N·m (kq = kq_forward for n > 0, \
                     kq_reverse otherwise)",
            derivatives: "d(n|n|)/dn = 2|n|, so T is C¹ in n",
        },
        ThrustModel::OpenWater(_) => Equations {
            thrust: "Thrust T = ρ D⁴ K_T(J) n|n|, N, J = V_a/(nD) (K_T extended linearly beyond \
                     valid_j; T = 0 at n = 0)",
            torque: "Torque Q = ρ D⁵ K_Q(J) n|n|, N·m (K_Q extended linearly beyond valid_j; \
                     Q = 0 at n = 0)",
            derivatives: "exact on each branch of J; 0 at n = 0 (the branch T = Q = 0)",
        },
        ThrustModel::Table(m) => Equations {
            thrust: "Thrust T(n), N: the monotone PCHIP of the bollard table, held beyond its \
                     ends (no V_a dependence)",
            torque: match m.shaft {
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
        },
    }
}
