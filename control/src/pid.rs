//! The PID family: PID per DOF, PD with restoring compensation and nonlinear PID. One law
//! ([`Pid`]) whose feedforward ([`Feedforward`]) tells the three apart.
//!
//! Per controlled DOF c (scenario order i), with the error e and rates in one of two frames
//! ([`Frame`]; each DOF's command drives its own row of τ):
//!
//!   τ_C,i = f_i + k_p,i e_c + k_i,i ξ_i + k_d,i (r_d,c − v_c),   ξ̇_i = e_c,
//!
//! - [`Frame::Earth`]: e = η̃ = η_d − η (earth-fixed positions and Euler angles), the rates
//!   r = η̇ and r_d = η̇_d, as an ROV's depth, heading and attitude autopilots do;
//! - [`Frame::Body`]: e = J(η)⁻¹ η̃ (the position error rotated into the body frame), r =
//!   J⁻¹ η̇ = ν and r_d = J⁻¹ η̇_d (η̃ and η̇_d taken on the controlled DOFs only), the
//!   station-keeping PID of vehicles that hold position at any heading;
//!
//! and v_c is the measured rate r_c, or with a derivative filter of time constant T_f its
//! first-order low-pass v̇_c = (r_c − v_c)/T_f (the derivative acts on the measurement, so a
//! reference step gives no derivative kick; the filter starts at η̇_c(0), which is ν_c(0) at
//! zero attitude and heading). The gains are force-level: k_p in N/m or
//! N·m/rad, k_i in N/(m·s) or N·m/(rad·s), k_d in N·s/m or N·m·s/rad. The feedforward f:
//!
//! - [`Feedforward::None`] (PID): f = 0;
//! - [`Feedforward::Restoring`] (PD with restoring compensation): f = g_C(η), the
//!   gravity and buoyancy forces of the controlled rows (k_i = 0: no integrator);
//! - [`Feedforward::Model`] (nonlinear PID): f = Λ_C(η, η̇), the restoring, Coriolis
//!   (rigid-body and added mass), damping and kinematic terms of the model.
//!
//! The uncontrolled rows get what the thrusters produce, τ_F = τ_fix,F + K (τ_C − τ_fix,C)
//! (as in [`crate::FeedbackLinearization`]).
//!
//! # Designed error dynamics
//!
//! A PID does not cancel the vehicle's dynamics, so its poles are those of the vehicle with
//! the PID around it. The design is per DOF ("decoupled", [`crate::DesignModel::axis`]):
//! axis c of the model linearized at the operating point, m η̈ + d η̇ + k η = τ (in the body
//! frame the axes of q = J⁻¹ δη, [`crate::DesignModel::body_axis`]), where the
//! feedforward removes what it compensates (restoring: k − ∂g_c/∂η_c; nonlinear PID: all of
//! d and k). The closed loop of the axis then has the characteristic polynomial
//!
//!   without filter: s (m s² + (d + k_d) s + k + k_p) + k_i,
//!   with filter:    (m s³ + d s² + (k + k_p) s + k_i)(T_f s + 1) + k_d s²
//!
//! (without the factor s and the k_i term when k_i = 0). Its roots are the designed poles
//! ([`crate::ModeKind::Designed`], the filter's among them: with a derivative filter the
//! filter and the loop share one polynomial, and its roots are often complex pairs that
//! mix both). They are the vehicle's closed-loop poles exactly when
//! its DOFs decouple at the operating point, and the stability check reports the distance
//! otherwise.
//!
//! # Anti-windup
//!
//! Conditional integration (on by default): while a thruster is at its limit
//! ([`crate::Achieved::limited`]), the thrusters do not deliver the demand of a row
//! (|τ_C,i − τ_ach,c| > [`SATURATED_FORCE`] (1 + |τ_C,i|)) and the error would drive the
//! integral further in the direction of the shortfall (k_i η̃ (τ_C,i − τ_ach,c) > 0), that
//! axis's integral is held (ξ̇_i = 0).

#![allow(clippy::needless_range_loop)] // index loops mirror the formulas

use crate::design::{poly_add, poly_mul, polynomial_roots, DesignModel};
use crate::law::{
    Achieved, ControlError, ControlLaw, ControllerInfo, Eigenvalues, LawInput, LawOutput,
};
use crate::pfl::{Structure, MAX_DOF};
use crate::poles::{pd_roots, DesignedPole};
use crate::scalar::Scalar;
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

/// A row counts as short of its demand for the anti-windup when the achieved force differs
/// from the demanded by more than this, relative to 1 + |τ_C| (the thrust inversion's
/// round-off is ~1e-12).
pub const SATURATED_FORCE: f64 = 1e-6;

/// What the PID adds to its feedback (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedforward {
    /// Nothing: the PID.
    None,
    /// The restoring forces g_C(η) (PD with restoring compensation).
    Restoring,
    /// The model's Λ_C(η, η̇): restoring, Coriolis, damping and kinematic terms (nonlinear
    /// PID).
    Model,
}

/// The frame of the PID's error and rates (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Frame {
    /// η_d − η and η̇: earth-fixed positions and Euler angles.
    #[default]
    Earth,
    /// J(η)⁻¹ (η_d − η) and ν: the error rotated into the body frame.
    Body,
}

/// PID gains of one controlled DOF (force-level, module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    /// k_p, N/m or N·m/rad.
    pub k_p: f64,
    /// k_i, N/(m·s) or N·m/(rad·s); 0: no integrator on this DOF.
    pub k_i: f64,
    /// k_d, N·s/m or N·m·s/rad.
    pub k_d: f64,
}

/// The PID family's scenario configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct PidConfig {
    /// Gains per controlled DOF, in the scenario's `controlled` order.
    pub gains: Vec<PidGains>,
    /// The derivative filter's time constant T_f, s (`None`: the measured rate itself).
    pub derivative_filter: Option<f64>,
    /// Conditional-integration anti-windup.
    pub anti_windup: bool,
    /// The feedforward (which member of the family).
    pub feedforward: Feedforward,
    /// The frame of the error and rates.
    pub frame: Frame,
}

impl PidConfig {
    /// The law this configuration describes, labelled `name`, on a model's structure.
    pub fn build(&self, name: &str, structure: Structure) -> Pid {
        Pid::new(name.into(), structure, self.clone())
    }
}

/// A PID-family law (module doc).
#[derive(Clone, Debug)]
pub struct Pid {
    /// The scenario name.
    pub name: String,
    /// The structure (controlled and free DOFs, coupling K).
    pub structure: Structure,
    /// Gains, filter, anti-windup and feedforward.
    pub config: PidConfig,
    /// Per controlled DOF: the index of its integrator ξ in z (DOFs with k_i ≠ 0).
    integral: Vec<Option<usize>>,
    /// With a derivative filter: the index of the first filter state v in z (one per
    /// controlled DOF) and T_f.
    filter: Option<(usize, f64)>,
}

impl Pid {
    /// The law with `config` on `structure` (one gain per controlled DOF).
    pub fn new(name: String, structure: Structure, config: PidConfig) -> Self {
        let mut n = 0;
        let integral = config
            .gains
            .iter()
            .map(|g| {
                (g.k_i != 0.0).then(|| {
                    n += 1;
                    n - 1
                })
            })
            .collect();
        let filter = config.derivative_filter.map(|t_f| (n, t_f));
        Pid {
            name,
            structure,
            config,
            integral,
            filter,
        }
    }

    /// The characteristic polynomial of axis i's designed loop (module doc), highest power
    /// first, on the decoupled axis (m, d, k) after the feedforward.
    fn characteristic(&self, i: usize, design: &DesignModel) -> Vec<f64> {
        let c = self.structure.controlled[i];
        let ax = match self.config.frame {
            Frame::Earth => design.axis(c),
            Frame::Body => design.body_axis(c),
        };
        let (d, k) = match self.config.feedforward {
            Feedforward::None => (ax.d, ax.k),
            Feedforward::Restoring => (ax.d, ax.k - ax.k_restoring),
            Feedforward::Model => (0.0, 0.0),
        };
        let g = self.config.gains[i];
        let integrates = self.integral[i].is_some();
        match self.config.derivative_filter {
            None if integrates => alloc::vec![ax.m, d + g.k_d, k + g.k_p, g.k_i],
            None => alloc::vec![ax.m, d + g.k_d, k + g.k_p],
            Some(t_f) => {
                let plant = if integrates {
                    alloc::vec![ax.m, d, k + g.k_p, g.k_i]
                } else {
                    alloc::vec![ax.m, d, k + g.k_p]
                };
                let deriv = if integrates {
                    alloc::vec![g.k_d, 0.0, 0.0]
                } else {
                    alloc::vec![g.k_d, 0.0]
                };
                poly_add(&poly_mul(&plant, &[t_f, 1.0]), &deriv)
            }
        }
    }
}

impl ControllerInfo for Pid {
    fn name(&self) -> &str {
        &self.name
    }
    fn structure(&self) -> &Structure {
        &self.structure
    }
    fn n_states(&self) -> usize {
        let ni = self.integral.iter().flatten().count();
        ni + if self.filter.is_some() {
            self.structure.n_controlled()
        } else {
            0
        }
    }
    fn needs_restoring(&self) -> bool {
        self.config.feedforward == Feedforward::Restoring
    }
    fn needs_kinematics(&self) -> bool {
        self.config.frame == Frame::Body
    }
    fn uses_achieved_force(&self) -> bool {
        self.config.anti_windup && self.integral.iter().any(Option::is_some)
    }
    fn state_names(&self, dof_names: &[String]) -> Vec<String> {
        let st = &self.structure;
        let mut out: Vec<String> = st
            .controlled
            .iter()
            .zip(&self.integral)
            .filter(|(_, xi)| xi.is_some())
            .map(|(&c, _)| format!("xi_{}", dof_names[c]))
            .collect();
        if self.filter.is_some() {
            out.extend(st.controlled.iter().map(|&c| format!("v_{}", dof_names[c])));
        }
        out
    }
    /// Integrators at 0; the derivative filter at the measured rate η̇(0).
    fn init(&self, eta_dot0: &[f64], z: &mut [f64], _mem: &mut [f64]) {
        z.iter_mut().for_each(|v| *v = 0.0);
        if let Some((f0, _)) = self.filter {
            for (i, &c) in self.structure.controlled.iter().enumerate() {
                z[f0 + i] = eta_dot0[c];
            }
        }
    }
    /// At rest at the reference the integral carries what the feedforward does not:
    /// ξ_i = (hold_c − f_c)/k_i (f_c = g_c with either feedforward, Λ = g at rest).
    fn trim_guess(&self, restoring: &[f64], hold: &[f64], z: &mut [f64]) {
        for (i, &c) in self.structure.controlled.iter().enumerate() {
            if let Some(xi) = self.integral[i] {
                let ff = match self.config.feedforward {
                    Feedforward::None => 0.0,
                    Feedforward::Restoring | Feedforward::Model => restoring[c],
                };
                z[xi] = (hold[c] - ff) / self.config.gains[i].k_i;
            }
        }
    }
    /// The roots of each axis's characteristic polynomial (module doc) on `design`.
    fn designed_poles(
        &self,
        dof_names: &[String],
        design: &DesignModel,
        eigenvalues: Eigenvalues<'_>,
    ) -> Vec<DesignedPole> {
        let mut designed = Vec::new();
        for (i, &c) in self.structure.controlled.iter().enumerate() {
            let p = self.characteristic(i, design);
            let roots = if p.len() == 3 {
                pd_roots(p[2] / p[0], p[1] / p[0]).to_vec()
            } else {
                polynomial_roots(&p, eigenvalues)
            };
            designed.extend(DesignedPole::designed(&dof_names[c], roots));
        }
        designed
    }
}

impl ControlLaw for Pid {
    fn evaluate<S: Scalar>(
        &self,
        inp: &LawInput<'_, S>,
        z: &[S],
        _mem: &[S],
        _continuous: bool,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        let st = &self.structure;
        let (nd, nc) = (st.nd, st.n_controlled());
        *out = LawOutput::zero();
        // η̃ and η̇_d on the controlled DOFs (zero elsewhere), for the body frame's J⁻¹.
        let (mut err, mut rate_d) = ([S::zero(); MAX_DOF], [S::zero(); MAX_DOF]);
        for &c in &st.controlled {
            err[c] = inp.eta_d[c] - inp.eta[c];
            rate_d[c] = inp.eta_d_dot[c];
        }
        let body = |v: &[S], c: usize| {
            let row = &inp.terms.j_inv[c * nd..(c + 1) * nd];
            let mut s = S::zero();
            for k in 0..nd {
                s += row[k] * v[k];
            }
            s
        };
        for (i, &c) in st.controlled.iter().enumerate() {
            let g = self.config.gains[i];
            let (e, measured, desired) = match self.config.frame {
                Frame::Earth => (err[c], inp.eta_dot[c], rate_d[c]),
                Frame::Body => (body(&err, c), body(inp.eta_dot, c), body(&rate_d, c)),
            };
            let rate = match self.filter {
                Some((f0, t_f)) => {
                    let v = z[f0 + i];
                    // v̇ = (r − v)/T_f.
                    out.zdot[f0 + i] = (measured - v) / t_f;
                    v
                }
                None => measured,
            };
            let mut tau = e * g.k_p + (desired - rate) * g.k_d;
            if let Some(xi) = self.integral[i] {
                tau += z[xi] * g.k_i;
                out.zdot[xi] = e;
            }
            let ff = match self.config.feedforward {
                Feedforward::None => S::zero(),
                Feedforward::Restoring => inp.terms.restoring[c],
                Feedforward::Model => inp.terms.lambda[c],
            };
            out.tau_c[i] = ff + tau;
            out.tau_total[c] = out.tau_c[i];
        }
        // τ_F = τ_fix,F + K (τ_C − τ_fix,C).
        let tf = inp.terms.tau_fixed;
        for (r, &f) in st.free.iter().enumerate() {
            let mut v = tf[f];
            for (i, &c) in st.controlled.iter().enumerate() {
                v += (out.tau_c[i] - tf[c]) * st.coupling[r * nc + i];
            }
            out.tau_total[f] = v;
        }
        Ok(())
    }

    /// Conditional integration (module doc).
    fn achieved<S: Scalar>(
        &self,
        ach: &Achieved<'_, S>,
        out: &mut LawOutput<S>,
    ) -> Result<(), ControlError> {
        if !self.config.anti_windup || !ach.limited {
            return Ok(());
        }
        for (i, &c) in self.structure.controlled.iter().enumerate() {
            let Some(xi) = self.integral[i] else {
                continue;
            };
            let demanded = out.tau_c[i].value();
            let short = demanded - ach.tau[c].value();
            let winding = self.config.gains[i].k_i * out.zdot[xi].value() * short > 0.0;
            if short.abs() > SATURATED_FORCE * (1.0 + demanded.abs()) && winding {
                out.zdot[xi] = S::zero();
            }
        }
        Ok(())
    }
}
