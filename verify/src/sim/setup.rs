//! Binding a [`Scenario`] to a [`VehicleModel`]: index sets, fixed speeds, allocation matrix,
//! reference and disturbance tables in the model's DOF order.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix formulas

use super::SimError;
use crate::allocation::{InverseAllocator, LimitNodes, ThrusterRole};
use crate::model::{PlantExt, VehicleModel};
use crate::scenario::{Allocation, Disturbance, Reference, Scenario, ScenarioError};
use fathom_control::Structure;
use std::sync::Arc;

/// A scenario resolved against a model (everything the step loop needs, precomputed).
#[derive(Clone, Debug)]
pub struct Setup {
    /// nd, the number of modelled DOFs.
    pub nd: usize,
    /// ns = 2 nd, the number of plant states x = [η; ν].
    pub ns: usize,
    /// nt, the number of thrusters.
    pub nt: usize,
    /// State names (length ns), e.g. `x, z, theta, u, w, q`.
    pub state_names: Vec<String>,
    /// DOF names (length nd), e.g. `surge, heave, pitch`.
    pub dof_names: Vec<String>,
    /// Thruster names in spec order (length nt).
    pub thruster_names: Vec<String>,
    /// Fixed speed per thruster (rev/s), `None` for thrusters the controller drives.
    pub fixed_speed: Vec<Option<f64>>,
    /// Plant-state index of each thruster's speed (`None`: no motor lag, n = n_cmd;
    /// [`super::actuator`]).
    pub speed_state: Vec<Option<usize>>,
    /// Indices of the free (driven) thrusters.
    pub free_thrusters: Vec<usize>,
    /// B, nd×nt row-major.
    pub b: Vec<f64>,
    /// Inverse allocation T_free = B[C, free]⁻¹ (τ_C − τ_fix,C) (Eq. 8 inverted on the
    /// controlled rows) or the pseudo-inverse; `None` with `allocation = "qp"`.
    pub inverse: Option<InverseAllocator>,
    /// M⁻¹, nd×nd row-major.
    pub m_inv: Vec<f64>,
    /// The PFL structure for the controllers.
    pub structure: Structure,
    /// Reference per DOF (its position state), if any.
    pub references: Vec<Option<Reference>>,
    /// Disturbance per DOF (zero if none).
    pub disturbances: Vec<Disturbance>,
    /// x(0).
    pub x0: Vec<f64>,
    /// The allocation method.
    pub allocation: Allocation,
    /// QP slack priority per model DOF (scenario `thrusters.priority`, default 1).
    pub priority: Vec<f64>,
    /// Number of steps: round(duration / step).
    pub n_steps: usize,
    /// Control and integration step, s (the scenario's `step`).
    pub dt: f64,
    /// The thrust-limit nodes of this model, shared by every run's
    /// [`crate::allocation::LimitTable`] on it (the controllers of a scenario, every sample of
    /// a Monte Carlo study); sharing changes no result ([`LimitNodes`]).
    pub limit_nodes: Arc<LimitNodes>,
}

impl Setup {
    /// Resolve `scenario` on `model`; model-dependent scenario errors keep their position.
    pub fn new(model: &dyn VehicleModel, scenario: &Scenario) -> Result<Setup, SimError> {
        let dofs = model.dofs().to_vec();
        let nd = dofs.len();
        let nt = model.n_thrusters();
        let speed_state = super::actuator::speed_states(model);
        let ns = 2 * nd + speed_state.iter().flatten().count();
        if model.n_states() != ns {
            return Err(SimError::Setup(format!(
                "the model reports {} states, expected 2·{nd} DOF states plus {} motor speeds",
                model.n_states(),
                ns - 2 * nd
            )));
        }
        let state_names = model.state_names();
        let thruster_names = model.thruster_names();
        scenario.check_model(&dofs, &state_names, &thruster_names)?;
        if nd > fathom_control::MAX_DOF {
            return Err(SimError::Setup(format!(
                "{nd} DOFs: at most {} supported",
                fathom_control::MAX_DOF
            )));
        }
        let controlled: Vec<usize> = scenario
            .controlled
            .iter()
            .map(|c| dofs.iter().position(|d| *d == c.value).unwrap_or(0))
            .collect();
        let free: Vec<usize> = (0..nd).filter(|i| !controlled.contains(i)).collect();
        let fixed_speed: Vec<Option<f64>> = thruster_names
            .iter()
            .map(|n| scenario.fixed_speed_of(n))
            .collect();
        let free_thrusters: Vec<usize> = (0..nt).filter(|&k| fixed_speed[k].is_none()).collect();
        let mut b = vec![0.0; nd * nt];
        model.configuration_matrix(&mut b);
        let mut m_inv = vec![0.0; nd * nd];
        model.mass_matrix_inv(&mut m_inv);
        let nc = controlled.len();
        let alloc_err = |msg: String| {
            SimError::Scenario(ScenarioError {
                file: scenario.file.clone(),
                line: scenario.allocation.pos.line,
                column: scenario.allocation.pos.column,
                field: scenario.allocation.field.clone(),
                message: msg,
            })
        };
        let nf = free.len();
        let mut coupling = vec![0.0; nf * nc];
        let mut inverse = None;
        let mut roles = ThrusterRole::of_fixed_speeds(&fixed_speed);
        let alloc = match scenario.allocation.value {
            // B[C, free] (square by check_model) and its inverse.
            Allocation::Inverse => Some(
                InverseAllocator::for_rows(&b, nd, &roles, &controlled).map_err(|e| {
                    alloc_err(format!(
                        "the free thrusters cannot produce the controlled forces: B[controlled, free] is singular ({e})"
                    ))
                })?,
            ),
            // The weighted minimum-norm right inverse of B[C, free].
            Allocation::PseudoInverse => {
                for (k, role) in roles.iter_mut().enumerate() {
                    if let (ThrusterRole::Free { weight, .. }, Some(w)) =
                        (role, scenario.weights.iter().find(|w| w.value.0 == thruster_names[k]))
                    {
                        *weight = w.value.1;
                    }
                }
                Some(
                    InverseAllocator::pseudo_for_rows(&b, nd, &roles, &controlled)
                        .map_err(|e| alloc_err(e.to_string()))?,
                )
            }
            Allocation::Qp => None,
        };
        if let Some(alloc) = alloc {
            // K = B[F, free] P (P = B[C, free]⁻¹ or the pseudo-inverse).
            coupling = alloc.map().coupling(&free);
            inverse = Some(alloc);
        }
        // With the QP the coupling K is taken as 0: the QP is asked for τ_F = τ_fix,F on the
        // uncontrolled rows (the free thrusters should add nothing there).
        let structure = Structure {
            nd,
            controlled,
            free,
            uncontrolled: scenario.uncontrolled,
            coupling,
        };
        let references = dofs
            .iter()
            .map(|d| scenario.reference(d.position_name()).cloned())
            .collect();
        let disturbances = dofs
            .iter()
            .map(|d| scenario.disturbance(*d).copied().unwrap_or_default())
            .collect();
        // A scenario from a file is checked at parsing; one built in code is checked here.
        let steps = (scenario.duration / scenario.step).round().max(1.0);
        if !(steps <= crate::scenario::MAX_STEPS as f64) {
            return Err(SimError::Setup(format!(
                "duration / step = {} steps exceeds the limit of {} steps (fields `duration`, \
                 `step`)",
                crate::fmt::num(steps),
                crate::scenario::MAX_STEPS
            )));
        }
        let n_steps = steps as usize;
        super::actuator::check_step(model, scenario.step)?;
        Ok(Setup {
            nd,
            ns,
            nt,
            dof_names: dofs.iter().map(|d| d.name().to_string()).collect(),
            state_names,
            thruster_names,
            fixed_speed,
            speed_state,
            free_thrusters,
            b,
            inverse,
            m_inv,
            structure,
            references,
            disturbances,
            x0: scenario.initial_state(&model.state_names()),
            allocation: scenario.allocation.value,
            priority: dofs
                .iter()
                .map(|d| {
                    scenario
                        .priority
                        .iter()
                        .find(|p| p.value.0 == *d)
                        .map_or(1.0, |p| p.value.1)
                })
                .collect(),
            n_steps,
            dt: scenario.step,
            limit_nodes: Arc::new(LimitNodes::new()),
        })
    }

    /// Is DOF `i` a rotation (its position an Euler angle, rad; its force a moment, N·m)?
    pub fn dof_is_rotation(&self, i: usize) -> bool {
        !matches!(self.state_names[i].as_str(), "x" | "y" | "z")
    }

    /// Reference sample (η_d, η̇_d, η̈_d) per DOF at time t (0 without a reference).
    pub fn reference_at(
        &self,
        t: f64,
        eta_d: &mut [f64],
        eta_d_dot: &mut [f64],
        eta_d_ddot: &mut [f64],
    ) {
        for i in 0..self.nd {
            let (a, b, c) = self.references[i]
                .as_ref()
                .map_or((0.0, 0.0, 0.0), |r| r.sample(t));
            eta_d[i] = a;
            eta_d_dot[i] = b;
            eta_d_ddot[i] = c;
        }
    }

    /// Body-frame disturbance d(t) per DOF (a constant one without evaluating its cosine).
    pub fn disturbance_at(&self, t: f64, d: &mut [f64]) {
        for (o, dist) in d.iter_mut().zip(&self.disturbances) {
            *o = if dist.amplitude == 0.0 {
                dist.constant
            } else {
                dist.at(t)
            };
        }
    }
}
