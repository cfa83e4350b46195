//! The vehicle's equations, assembled from a validated [`Model`] as one expression graph.
//!
//! Fossen's 6-DOF model restricted to the spec's DOFs (the paper's Eqs. 1–13 are the surge,
//! heave, pitch case). Unmodelled states are the constant 0, so every 6-DOF formula reduces
//! exactly to its restriction by constant folding.
//!
//! State x = [η; ν] (η inertial positions / zyx Euler angles, ν body velocities, modelled
//! DOFs in Fossen's order), thruster speeds n (rev/s, spec order), generalized force τ (N,
//! N·m, modelled DOFs):
//!
//! - η̇ = J(η) ν                                            (Eq. 1–2)
//! - M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ                        (Eq. 3, d = 0)
//! - τ_T(x, n) = Σ_k [e_k; r_k × e_k] T_k(n_k, V_a,k(ν))    (Eqs. 8–13)
//!
//! Outputs: f(x, n), f_τ(x, τ), their Jacobians, per-thruster thrust and torque, M, M⁻¹ and
//! the feedback-linearization terms M_θ = M J⁻¹ and Λ = −M_θ J̇ν + C(ν)ν + D(ν)ν + g(η) (the
//! the correction of Eq. 15 in docs/guide/model.md: with τ = Λ + M_θ a the nominal model has η̈ = a).
//!
//! A public module of private parts, re-exported here: [`functions`] (the catalogue of the
//! generated functions, which `fathom_plant`'s trait and the JIT follow) and
//! [`plant_source`] (the generated parts of `fathom_plant`'s source) stay public as the
//! units other crates track by name.

pub mod functions;
mod kinematics;
mod module;
mod motor;
mod params;
pub mod plant_source;
mod rigid;
mod thrust;

pub use module::{compiled_module, configuration_values, module, plant_items};
pub use params::{symbolic_data, ParamSet, SymbolicData};
pub use thrust::four_quadrant::R2_MIN;
pub use thrust::table::{pchip, pchip_by_selects};
pub use thrust::{describe, equations, inflow, thrust_torque, Equations, ThrustBuild};

use crate::emit::Param;
use crate::expr::{Graph, Id};
use model_spec::Model;

/// Errors assembling the equations.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// The modelled DOF set is not closed under the kinematics (J restricted is not invertible
    /// by the restriction of J⁻¹), e.g. surge and yaw without sway.
    #[error("the modelled DOFs {dofs:?} are not closed under the kinematics J(η): {reason}")]
    DofSetNotClosed {
        /// The modelled DOFs.
        dofs: Vec<String>,
        /// Why the restriction is not closed.
        reason: String,
    },
}

/// Per-thruster outputs in terms of the scalar symbols `n` and `va`.
#[derive(Clone, Debug)]
pub struct ThrusterOutputs {
    /// T(n, V_a), N.
    pub thrust: Id,
    /// Q(n, V_a), N·m.
    pub torque: Id,
    /// ∂T/∂n, N·s.
    pub dthrust_dn: Id,
    /// ∂T/∂V_a, N·s/m.
    pub dthrust_dva: Id,
}

/// The assembled equations: one graph, all outputs.
#[derive(Clone)]
pub struct VehicleSystem {
    /// The expression graph holding every equation below (hash-consed, simplified).
    pub graph: Graph,
    /// The validated model the equations were built from.
    pub model: Model,
    /// Fossen indices of the modelled DOFs.
    pub dof_index: Vec<usize>,
    /// State symbols [η; ν; n_lag] (ns; the speeds of thrusters with a motor lag last).
    pub states: Vec<Id>,
    /// Propeller speed input symbols (nt): n_k, or the command n_cmd,k of a thruster with a
    /// motor lag ([`motor`]).
    pub speeds: Vec<Id>,
    /// Generalized force symbols τ_i (nd).
    pub forces: Vec<Id>,
    /// Scalar symbols of the per-thruster functions.
    pub n_scalar: Id,
    /// (`n_scalar`: n in rev/s; `va_scalar`: V_a in m/s.)
    pub va_scalar: Id,
    /// The runtime parameters (SNAME names, nominal values, docs), in `Plant::param` order.
    pub params: Vec<Param>,
    /// f(x, n) (with motor lags: ṅ = (n_cmd − n)/T_m in the speed rows).
    pub xdot: Vec<Id>,
    /// f_τ(x, τ) (the speed rows of lagged thrusters are 0: the force is given directly).
    pub xdot_tau: Vec<Id>,
    /// ∂f/∂x (ns × ns), exact.
    pub dfdx: Vec<Vec<Id>>,
    /// ∂f/∂n (ns × nt), exact.
    pub dfdn: Vec<Vec<Id>>,
    /// ∂f_τ/∂x (ns × ns), exact.
    pub dftau_dx: Vec<Vec<Id>>,
    /// ∂f_τ/∂τ (ns × nd), exact: [0; M⁻¹].
    pub dftau_dtau: Vec<Vec<Id>>,
    /// V_a,k(x) (nt).
    pub inflow: Vec<Id>,
    /// ∂V_a,k/∂x (nt × ns).
    pub dinflow_dx: Vec<Vec<Id>>,
    /// τ_T(x, n) (nd).
    pub thrust_force: Vec<Id>,
    /// Per thruster: T(n, V_a), Q(n, V_a) and their partial derivatives in the scalar symbols.
    pub thrusters: Vec<ThrusterOutputs>,
    /// M = M_RB + M_A (nd × nd, Eq. 4), constant.
    pub mass: Vec<Vec<Id>>,
    /// M⁻¹ (nd × nd), the symbolic SPD inverse.
    pub mass_inv: Vec<Vec<Id>>,
    /// M_θ(x) = M J⁻¹(η) (nd × nd), Eq. 15.
    pub m_theta: Vec<Vec<Id>>,
    /// Λ(x) = −M_θ J̇ν + C(ν)ν + D(ν)ν + g(η) (nd), so τ = Λ + M_θ a gives η̈ = a (Eq. 15).
    pub lambda: Vec<Id>,
    /// ∂(M_θ)_ij/∂x as rows i·nd + j (nd² × ns).
    pub dm_theta_dx: Vec<Vec<Id>>,
    /// ∂Λ/∂x (nd × ns).
    pub dlambda_dx: Vec<Vec<Id>>,
    /// Plant acceleration map η̈ = P(x) τ + p₀(x): P = J M⁻¹ (nd×nd).
    pub accel_p: Vec<Vec<Id>>,
    /// p₀ = η̈ at τ = 0: (∂η̇/∂x) f_τ(x, 0) (nd).
    pub accel_p0: Vec<Id>,
    /// ∂P_ij/∂x as rows i·nd + j (nd² × ns).
    pub daccel_p_dx: Vec<Vec<Id>>,
    /// ∂p₀/∂x (nd × ns).
    pub daccel_p0_dx: Vec<Vec<Id>>,
}

impl VehicleSystem {
    /// Number of modelled DOFs.
    pub fn n_dof(&self) -> usize {
        self.dof_index.len()
    }
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.states.len()
    }
    /// Number of thrusters.
    pub fn n_thrusters(&self) -> usize {
        self.speeds.len()
    }
}

/// Assemble the equations of `model`.
pub fn assemble(model: &Model) -> Result<VehicleSystem, VehicleError> {
    let mut g = Graph::new();
    let idx: Vec<usize> = model.dofs.iter().map(|d| d.index()).collect();
    let nd = idx.len();
    let zero = g.constant(0.0);

    let (eta6, nu6, mut states) = state_symbols(&mut g, model, zero);
    let eta: Vec<Id> = states[..nd].to_vec();
    let nu: Vec<Id> = states[nd..].to_vec();
    // Propeller speeds: inputs, and the speed states of lagged thrusters after ν.
    let motor = motor::speeds(&mut g, model);
    states.extend_from_slice(&motor.states);
    let held = vec![zero; motor.states.len()];

    let (data, pset) = params::symbolic_data(&mut g, model);

    // Kinematics.
    let j6 = kinematics::j_full(&mut g, &eta6);
    let jinv6 = kinematics::j_inv_full(&mut g, &eta6);
    let j = kinematics::restrict(&j6, &idx);
    let jinv = kinematics::restrict(&jinv6, &idx);
    check_closed(&mut g, model, &j, &jinv, &eta)?;
    let eta_dot: Vec<Id> = j.iter().map(|row| g.dot(row, &nu)).collect();

    // Mass matrix, restricted, and its inverse.
    let mrb = rigid::rigid_body_mass(&mut g, &data);
    let ma = rigid::added_mass(&mut g, &data, false);
    let m6 = rigid::add6(&mut g, &mrb, &ma);
    let mass = kinematics::restrict(&m6, &idx);
    let mass_inv = rigid::inverse_spd(&mut g, &mass);

    // n(ν, η) = C(ν)ν + D(ν)ν + g(η), restricted.
    let c6 = rigid::coriolis_force(&mut g, &data, model.options.coriolis, &nu6);
    let d6 = rigid::damping_force(&mut g, &data, &nu6);
    let g6 = rigid::restoring_force(&mut g, &data, eta6[3], eta6[4]);
    let nonlinear: Vec<Id> = idx
        .iter()
        .map(|&i| {
            let cd = g.add(c6[i], d6[i]);
            g.add(cd, g6[i])
        })
        .collect();

    // f_τ(x, τ).
    let forces: Vec<Id> = model
        .dofs
        .iter()
        .map(|d| g.symbol(&format!("tau_{}", d.name())))
        .collect();
    let mut xdot_tau = dynamics(&mut g, &eta_dot, &mass_inv, &forces, &nonlinear);
    xdot_tau.extend_from_slice(&held);

    // Thrusters.
    let speeds = motor.inputs.clone();
    let inflow: Vec<Id> = model
        .thrusters
        .iter()
        .map(|t| thrust::inflow(&mut g, t, &nu6))
        .collect();
    let thrust_force = thrust_force(&mut g, model, &idx, &motor.shaft, &inflow);
    let mut xdot = dynamics(&mut g, &eta_dot, &mass_inv, &thrust_force, &nonlinear);
    xdot.extend_from_slice(&motor.rates);

    let n_scalar = g.symbol("n");
    let va_scalar = g.symbol("va");
    let thruster_outputs = thruster_outputs(&mut g, model, n_scalar, va_scalar);

    // Feedback-linearization terms.
    let m_theta = matmul(&mut g, &mass, &jinv);
    let jdot_nu = kinematics::j_dot_nu(&mut g, &j, &eta, &eta_dot, &nu);
    let lambda: Vec<Id> = (0..nd)
        .map(|i| {
            let mj = g.dot(&m_theta[i], &jdot_nu);
            g.sub(nonlinear[i], mj)
        })
        .collect();

    // Plant acceleration map: η̈ = d/dt J(η)ν = (∂η̇/∂x) ẋ, affine in τ.
    let accel_p = matmul(&mut g, &j, &mass_inv);
    let zeros = vec![zero; nd];
    let mut xdot_free = dynamics(&mut g, &eta_dot, &mass_inv, &zeros, &nonlinear);
    xdot_free.extend_from_slice(&held);
    let deta_dot_dx = g.jacobian(&eta_dot, &states);
    let accel_p0: Vec<Id> = deta_dot_dx
        .iter()
        .map(|row| g.dot(row, &xdot_free))
        .collect();
    let accel_p_flat: Vec<Id> = accel_p.iter().flatten().copied().collect();
    let daccel_p_dx = g.jacobian(&accel_p_flat, &states);
    let daccel_p0_dx = g.jacobian(&accel_p0, &states);

    let dfdx = g.jacobian(&xdot, &states);
    let dfdn = g.jacobian(&xdot, &speeds);
    let dftau_dx = g.jacobian(&xdot_tau, &states);
    let dftau_dtau = g.jacobian(&xdot_tau, &forces);
    let dinflow_dx = g.jacobian(&inflow, &states);
    let m_theta_flat: Vec<Id> = m_theta.iter().flatten().copied().collect();
    let dm_theta_dx = g.jacobian(&m_theta_flat, &states);
    let dlambda_dx = g.jacobian(&lambda, &states);

    Ok(VehicleSystem {
        graph: g,
        model: model.clone(),
        dof_index: idx,
        states,
        speeds,
        forces,
        n_scalar,
        va_scalar,
        params: pset.params,
        xdot,
        xdot_tau,
        dfdx,
        dfdn,
        dftau_dx,
        dftau_dtau,
        inflow,
        dinflow_dx,
        thrust_force,
        thrusters: thruster_outputs,
        mass,
        mass_inv,
        m_theta,
        lambda,
        dm_theta_dx,
        dlambda_dx,
        accel_p,
        accel_p0,
        daccel_p_dx,
        daccel_p0_dx,
    })
}

/// The state symbols: η and ν of the modelled DOFs in Fossen's order (6-vectors with
/// constant `zero` for the others) and the state list [η; ν] so far.
fn state_symbols(g: &mut Graph, model: &Model, zero: Id) -> ([Id; 6], [Id; 6], Vec<Id>) {
    // States: symbols for the modelled DOFs, constant 0 for the others.
    let mut eta6 = [zero; 6];
    let mut nu6 = [zero; 6];
    let mut states = Vec::with_capacity(model.n_states());
    for d in &model.dofs {
        let s = g.symbol(d.position_name());
        eta6[d.index()] = s;
        states.push(s);
    }
    for d in &model.dofs {
        let s = g.symbol(d.velocity_name());
        nu6[d.index()] = s;
        states.push(s);
    }
    (eta6, nu6, states)
}

/// τ_r = Σ_k B_rk T_k over the modelled DOFs `idx`, with T_k at the shaft speeds and
/// inflows: each row a balanced sum over the thrusters.
fn thrust_force(
    g: &mut Graph,
    model: &Model,
    idx: &[usize],
    shaft: &[Id],
    inflow: &[Id],
) -> Vec<Id> {
    let nd = idx.len();
    let mut thrust_terms: Vec<Vec<Id>> = vec![Vec::new(); nd];
    // Column k of the configuration: [e_k; r_k × e_k] (model-spec computes it for Eq. 8 too).
    let unit_forces = model.configuration_matrix_full();
    for (k, t) in model.thrusters.iter().enumerate() {
        let (tk, _) = thrust::thrust_torque(g, model, t, shaft[k], inflow[k]);
        let unit = unit_forces[k];
        for (r, &i) in idx.iter().enumerate() {
            if unit[i] != 0.0 {
                let c = g.constant(unit[i]);
                thrust_terms[r].push(g.mul(c, tk));
            }
        }
    }
    thrust_terms.iter().map(|terms| g.sum(terms)).collect()
}

/// Each thruster's T, Q, ∂T/∂n and ∂T/∂V_a in the scalar symbols `n`, `va`.
fn thruster_outputs(g: &mut Graph, model: &Model, n: Id, va: Id) -> Vec<ThrusterOutputs> {
    model
        .thrusters
        .iter()
        .map(|t| {
            let (thrust, torque) = thrust::thrust_torque(g, model, t, n, va);
            let dthrust_dn = g.diff(thrust, n);
            let dthrust_dva = g.diff(thrust, va);
            ThrusterOutputs {
                thrust,
                torque,
                dthrust_dn,
                dthrust_dva,
            }
        })
        .collect()
}

/// Check, without assembling the equations, that the modelled DOFs are closed under the
/// kinematics: the restriction of J⁻¹(η) inverts the restriction of J(η) (see
/// [`VehicleError::DofSetNotClosed`]). Heave and pitch without surge are not: ż = −u sin θ +
/// w cos θ needs u. Cheap (no thrusters, no dynamics), so `fathom check` runs it on every spec.
///
/// # Errors
/// [`VehicleError::DofSetNotClosed`] naming the DOFs and the entry of J·J⁻¹ that differs.
pub fn check_dofs(model: &Model) -> Result<(), VehicleError> {
    let mut g = Graph::new();
    let idx: Vec<usize> = model.dofs.iter().map(|d| d.index()).collect();
    let zero = g.constant(0.0);
    let mut eta6 = [zero; 6];
    let mut eta = Vec::with_capacity(idx.len());
    for d in &model.dofs {
        let s = g.symbol(d.position_name());
        eta6[d.index()] = s;
        eta.push(s);
    }
    let j6 = kinematics::j_full(&mut g, &eta6);
    let jinv6 = kinematics::j_inv_full(&mut g, &eta6);
    let j = kinematics::restrict(&j6, &idx);
    let jinv = kinematics::restrict(&jinv6, &idx);
    check_closed(&mut g, model, &j, &jinv, &eta)
}

/// ẋ = [J(η)ν; M⁻¹(τ − C(ν)ν − D(ν)ν − g(η))].
fn dynamics(
    g: &mut Graph,
    eta_dot: &[Id],
    minv: &[Vec<Id>],
    tau: &[Id],
    nonlinear: &[Id],
) -> Vec<Id> {
    let rhs: Vec<Id> = tau
        .iter()
        .zip(nonlinear)
        .map(|(&t, &n)| g.sub(t, n))
        .collect();
    let mut out = eta_dot.to_vec();
    for row in minv {
        out.push(g.dot(row, &rhs));
    }
    out
}

fn matmul(g: &mut Graph, a: &[Vec<Id>], b: &[Vec<Id>]) -> Vec<Vec<Id>> {
    let n = b.first().map_or(0, |r| r.len());
    a.iter()
        .map(|row| {
            (0..n)
                .map(|j| {
                    let col: Vec<Id> = b.iter().map(|r| r[j]).collect();
                    g.dot(row, &col)
                })
                .collect()
        })
        .collect()
}

/// Check numerically, at a few attitudes, that the restriction of J⁻¹ inverts the restriction
/// of J (true when the modelled DOFs are closed under the kinematics).
fn check_closed(
    g: &mut Graph,
    model: &Model,
    j: &[Vec<Id>],
    jinv: &[Vec<Id>],
    eta: &[Id],
) -> Result<(), VehicleError> {
    let n = j.len();
    let prod = matmul(g, j, jinv);
    let flat: Vec<Id> = prod.iter().flatten().copied().collect();
    for (a, b, c) in [(0.3, -0.4, 0.7), (-0.9, 0.2, -1.3), (1.1, 0.8, 2.0)] {
        let angles = [a, b, c];
        let vals = g.eval(&flat, &|s| {
            eta.iter()
                .position(|&e| e == s)
                .map(|p| {
                    let d = model.dofs[p].index();
                    if d >= 3 {
                        angles[d - 3]
                    } else {
                        0.5
                    }
                })
                .unwrap_or(0.0)
        });
        for r in 0..n {
            for c in 0..n {
                let want = if r == c { 1.0 } else { 0.0 };
                if (vals[r * n + c] - want).abs() > 1e-9 {
                    return Err(VehicleError::DofSetNotClosed {
                        dofs: model.dofs.iter().map(|d| d.name().to_string()).collect(),
                        reason: format!(
                            "J·J⁻¹ differs from the identity at entry ({r}, {c}); model the \
                             DOFs the kinematics couple (e.g. sway with surge and yaw)"
                        ),
                    });
                }
            }
        }
    }
    Ok(())
}
