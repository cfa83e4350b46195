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
//! A new model = its file in `model_spec` (a variant of `model_spec::ThrustModel`) and one
//! file here implementing [`ThrustBuild`] (its expressions, its one-line description for
//! [`describe`], its equations for [`equations`]), named by one line of `registry!`.

/// A thrust model's symbolic form, implemented by its file here for its `model_spec` type.
pub trait ThrustBuild {
    /// (T, Q) in water of density `rho` (kg/m³) at propeller speed `n` (rev/s) and inflow
    /// `va` (m/s).
    fn thrust_torque(&self, g: &mut Graph, rho: f64, n: Id, va: Id) -> (Id, Id);
    /// A one-line description of thruster `thruster` with this model, for the doc comments
    /// of the generated per-thruster functions.
    fn describe(&self, thruster: &str) -> String;
    /// The model's equations, for the doc comments of its generated functions.
    fn equations(&self) -> Equations;
}

/// The models: each line `Variant(module)` declares `thrust/<module>.rs`, whose
/// [`ThrustBuild`] serves `model_spec::ThrustModel::Variant`.
macro_rules! registry {
    ($($variant:ident($module:ident),)*) => {
        $(pub mod $module;)*

        /// The [`ThrustBuild`] of a thruster's model.
        fn build_of(m: &ThrustModel) -> &dyn ThrustBuild {
            match m {
                $(ThrustModel::$variant(m) => m,)*
            }
        }
    };
}

registry! {
    FourQuadrant(four_quadrant),
    Quadratic(quadratic),
    OpenWater(open_water),
    Table(table),
}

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
    build_of(&t.model).thrust_torque(g, rho, n, va)
}

/// A one-line description of the model, for the doc comments of the generated per-thruster
/// functions.
pub fn describe(t: &Thruster) -> String {
    build_of(&t.model).describe(&t.name)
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
    pub const FOUR_QUADRANT: Equations = four_quadrant::EQUATIONS;
}

/// The equations of thruster `t`'s model (each model's file states them in full).
pub fn equations(t: &Thruster) -> Equations {
    build_of(&t.model).equations()
}
